// The sweep's tables from its trials: Table I, Figs. 7 and 8 and the noise rows, as CSV and
// Markdown (docs/results.md, docs/uncertainty.md), and the statistics they print.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "knuckle/records/trials.h"

namespace knuckle {

// Sample mean; NaN for none.
double mean(const std::vector<double>& v);
// Sample standard deviation (n − 1); 0 for one value, NaN for none.
double sd(const std::vector<double>& v);
// `v` with `digits` decimals; "—" for NaN.
std::string f2(double v, int digits = 2);

// table1/fig7/fig8 .csv and .md (name → text) from the trials.
std::vector<std::pair<std::string, std::string>> aggregate_sweep(const std::vector<TrialResult>& rs);

}  // namespace knuckle
