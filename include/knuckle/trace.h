// What a planned trajectory looks like to a user: the per-step trace (CSV or JSON) and the summary.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "knuckle/planner.h"
#include "knuckle/scenario.h"

namespace knuckle {

// Writes `text` to `path` through a temporary file in the same folder and a rename, so a reader
// never sees half a file. Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& text);

// Writes a folder of files (name → text) as a whole: built in a sibling temporary folder, then
// renamed into place (replacing an older one). Throws std::runtime_error naming the folder.
void write_folder_atomic(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& files);

std::string trace_csv(const PlanResult& r);
std::string trace_json(const PlanResult& r);
// By the file's extension: ".json" → JSON, anything else → CSV.
void write_trace(const std::string& path, const PlanResult& r);

// The human summary: status, steps, both costs, planning time, final P, T, θ (deg).
std::string summary_text(const Scenario& s, const PlanResult& r);
std::string summary_json(const Scenario& s, const PlanResult& r);

}  // namespace knuckle
