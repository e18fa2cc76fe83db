// What `knuckle calibrate` prints and writes of a calibration (calibration.h): the report (Markdown,
// which reads as plain text on a terminal too), fit.json and the scenario fragment.
#pragma once

#include <string>

#include "knuckle/estimators/calibration.h"
#include "knuckle/io/json.h"

namespace knuckle {

// Per knuckle the fitted K0 and α with their simultaneous intervals, σ with its interval, the fit's
// quality, the lack-of-fit bins and verdict, and the table map.
std::string calibration_report(const Calibration& c);

// Everything the report says, and every fitted point (for the plot, tools/plot_calibration.py).
Json calibration_json(const Calibration& c);

// The scenario's finger section as fitted, to paste in: per-knuckle lists of K0 and α, and
// `stiffness_maps` (one entry per knuckle, "linear" or its table) when some knuckle takes a table.
std::string scenario_fragment(const Calibration& c);

}  // namespace knuckle
