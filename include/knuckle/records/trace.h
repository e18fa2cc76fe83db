// What a planned trajectory looks like to a user: the per-step trace (CSV or JSON) and the summary.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "knuckle/io/files.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

std::string trace_csv(const PlanResult& r);
std::string trace_json(const PlanResult& r);
// By the file's extension: ".json" → JSON, anything else → CSV.
void write_trace(const std::string& path, const PlanResult& r);

// The human summary: status, steps, both costs, planning time, final P, T, θ (deg).
std::string summary_text(const Scenario& s, const PlanResult& r);
std::string summary_json(const Scenario& s, const PlanResult& r);
// The summaries' "probe" line (a run whose planner probed first: planner.probe_sd), else "".
std::string probe_line(const RunSummary& r);

}  // namespace knuckle
