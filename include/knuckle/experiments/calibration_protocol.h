// `knuckle calibrate --from-plant`: the calibration protocol a lab would run on the finger, run on
// the MuJoCo plant (docs/calibration.md, "The protocol"). A grid of pressures, the same on every
// knuckle (Eq. 1 decouples them: each sees r_j T), and at each pressure a zero-tension reading (the
// baseline) and tensions rising to what bends the softest knuckle to the largest deflection aimed
// at, inside every joint's range. Readings that did not settle, or that rest against a joint stop,
// are dropped and counted. The result is the CSV layout of estimators/calibration.h.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/estimators/calibration.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

struct CalibrationProtocol {
  int pressure_levels = 6;         // 0 … finger.pressure_max_psi, evenly; at least 2
  int tension_levels = 4;          // per pressure, above the zero-tension reading; at least 1
  double max_deflection_deg = 60;  // the largest deflection aimed at, at the scenario's nominal map
  double range_margin_deg = 5;     // kept from each joint's upper stop
  double dwell_s = -1;             // per reading; ≤ 0: the scenario's plant.dwell_s
};

struct ProtocolResult {
  CalibrationData data;  // the settled readings, in the order taken (angles as the sensor read them)
  int readings = 0;      // taken
  int unsettled = 0;     // dropped: not settled within the dwell
  int at_stop = 0;       // dropped: some joint rests against its stop
  std::vector<double> pressures_psi;           // the levels
  std::vector<std::vector<double>> tensions_n;  // at each level, 0 first
  // What the medium (gravity, buoyancy) turns each joint by, deg, at the plant's nominal stiffness:
  // the largest at zero tension (the rest pose's sag), the largest left after the zero-tension reading
  // at the same pressure is taken away, and that as a fraction of the reading's deflection.
  Eigen::VectorXd bias_at_rest_deg, bias_after_baseline_deg, bias_after_baseline_relative;
};

// Runs the protocol on the plant of `s` (finger.sigma drawn per reading as the plant does,
// plant.sensor_noise_deg from the sensor's stream). Throws InputError for a gripper scenario, a
// grid out of range, or a finger whose neutral pose leaves no room before a joint's stop.
ProtocolResult run_calibration_protocol(const Scenario& s, const CalibrationProtocol& p);

// The protocol's own lines for the report: the grid, what was dropped, the medium's bias, and each
// knuckle's fit against the plant's own K0 and α (the truth a simulation knows).
std::string protocol_report(const Scenario& s, const ProtocolResult& r, const Calibration& c);

}  // namespace knuckle
