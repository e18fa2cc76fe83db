#include "knuckle/experiments/calibration_protocol.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/sim/joint_ranges.h"
#include "knuckle/sim/plant.h"

namespace knuckle {
namespace {

// The plant's per-knuckle vectors (its controls and readings), whatever their size type.
using KnuckleVector = decltype(Observation::theta_rad);

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

ProtocolResult run_calibration_protocol(const Scenario& s, const CalibrationProtocol& p) {
  if (s.gripper.enabled)
    throw InputError(s.source, "key 'gripper'", "calibrate runs one finger; expected a finger scenario (no gripper section)");
  if (p.pressure_levels < 2 || p.pressure_levels > 101)
    throw InputError("command line", "--pressures", "expected 2 to 101 pressure levels, got " + std::to_string(p.pressure_levels));
  if (p.tension_levels < 1 || p.tension_levels > 100)
    throw InputError("command line", "--tensions", "expected 1 to 100 tensions a pressure, got " + std::to_string(p.tension_levels));
  if (!(p.max_deflection_deg > 0 && p.max_deflection_deg <= 180))
    throw InputError("command line", "--max-deflection-deg", "expected a deflection in (0, 180] deg, got " + fmt("%g", p.max_deflection_deg));

  const KnuckleMaps m = knuckle_maps(s.finger);
  const int n = m.knuckles();
  Plant plant(plant_world(s));
  const std::vector<JointRange> ranges = knuckle_joint_ranges(plant);
  if (static_cast<int>(ranges.size()) != n)
    throw InputError(s.plant.model_path, "", "the model has " + std::to_string(ranges.size()) +
                                                 " knuckle actuators and the scenario's finger " + std::to_string(n) +
                                                 " knuckles; expected the same number");
  // How far each knuckle may bend: the aim, less what its joint's stop leaves.
  std::vector<double> room_rad(n);
  for (int j = 0; j < n; ++j) {
    room_rad[j] = deg2rad(p.max_deflection_deg);
    if (ranges[j].limited) room_rad[j] = std::min(room_rad[j], ranges[j].hi_rad - m.neutral_rad[j] - deg2rad(p.range_margin_deg));
    if (room_rad[j] < deg2rad(1))
      throw InputError(s.source, "key 'finger.neutral_deg'",
                       "knuckle " + std::to_string(j + 1) + " rests within " + fmt("%g", p.range_margin_deg + 1) +
                           "° of its joint's stop (" + fmt("%.1f", rad2deg(ranges[j].hi_rad)) +
                           "°): no room to bend it for a calibration");
  }

  ProtocolResult r;
  r.data.knuckles = n;
  r.data.source = "the protocol on " + s.source;
  r.bias_at_rest_deg = r.bias_after_baseline_deg = r.bias_after_baseline_relative = Eigen::VectorXd::Zero(n);
  Rng sensor(Rng::derive(s.planner.seed, streams::kSensor));
  const double sensor_sd_rad = deg2rad(s.plant.sensor_noise_deg);
  plant.reset();
  for (int l = 0; l < p.pressure_levels; ++l) {
    // Every knuckle alike, so up to the lowest knuckle's limit.
    const double psi = s.finger.pressure_max_psi.minCoeff() * l / (p.pressure_levels - 1);
    // The tension that bends the knuckle with the least room for its stiffness to its room.
    double top = s.finger.tension_max_n;
    Eigen::VectorXd k_nominal(n);  // N·m/rad
    for (int j = 0; j < n; ++j) {
      k_nominal[j] = knuckle_stiffness(s.finger, j, psi) * 1e-3;
      top = std::min(top, k_nominal[j] * 1e3 * room_rad[j] / m.moment_arm_mm[j]);
    }
    r.pressures_psi.push_back(psi);
    r.tensions_n.emplace_back();
    Eigen::VectorXd rest_bias = Eigen::VectorXd::Constant(n, std::nan("")), rest_theta = rest_bias;
    for (int t = 0; t <= p.tension_levels; ++t) {
      const double tension = top * t / p.tension_levels;
      r.tensions_n.back().push_back(tension);
      const Observation o = plant.execute(KnuckleVector::Constant(n, psi), tension, p.dwell_s);
      ++r.readings;
      if (!o.settled) {
        ++r.unsettled;
        continue;
      }
      bool at_stop = false;
      for (int j = 0; j < n; ++j) at_stop = at_stop || std::fabs(o.limit_torque_nm[j]) > 1e-9;
      if (at_stop) {
        ++r.at_stop;
        continue;
      }
      CalibrationRow row;
      row.p_psi = Eigen::VectorXd::Constant(n, psi);
      row.t_n = tension;
      row.theta_rad.resize(n);
      row.line = static_cast<int>(r.data.rows.size()) + 2;  // as data.csv will number it
      for (int j = 0; j < n; ++j) {
        row.theta_rad[j] = o.theta_rad[j] + (sensor_sd_rad > 0 ? sensor_sd_rad * sensor.normal() : 0.0);
        const double bias = rad2deg((o.gravity_torque_nm[j] + o.buoyancy_torque_nm[j]) / k_nominal[j]);
        if (t == 0) {
          rest_bias[j] = bias;
          rest_theta[j] = o.theta_rad[j];
          r.bias_at_rest_deg[j] = std::max(r.bias_at_rest_deg[j], std::fabs(bias));
        } else if (std::isfinite(rest_bias[j])) {
          const double left = std::fabs(bias - rest_bias[j]);
          const double deflection = std::fabs(rad2deg(o.theta_rad[j] - rest_theta[j]));
          r.bias_after_baseline_deg[j] = std::max(r.bias_after_baseline_deg[j], left);
          if (deflection > 0) r.bias_after_baseline_relative[j] = std::max(r.bias_after_baseline_relative[j], left / deflection);
        }
      }
      r.data.rows.push_back(std::move(row));
    }
  }
  return r;
}

std::string protocol_report(const Scenario& s, const ProtocolResult& r, const Calibration& c) {
  const KnuckleMaps m = knuckle_maps(s.finger);
  std::string t = "## The protocol on " + s.source + "\n\n";
  t += std::to_string(r.pressures_psi.size()) + " pressures (0 … " + fmt("%g", s.finger.pressure_max_psi.minCoeff()) +
       " psi, every knuckle alike) × " + std::to_string(r.tensions_n.empty() ? 0 : r.tensions_n[0].size() - 1) +
       " tensions and a zero-tension reading each: " + std::to_string(r.readings) + " readings, " +
       std::to_string(r.unsettled) + " dropped unsettled, " + std::to_string(r.at_stop) +
       " dropped against a joint stop. Plant: " + to_string(s.plant.medium) + ", gravity " +
       (s.plant.gravity ? "on" : "off") + ", σ = " + fmt("%g", s.finger.sigma) + " (" + to_string(s.plant.noise) +
       "), sensor noise " + fmt("%g", s.plant.sensor_noise_deg) + "°, stiffening at 90° " +
       fmt("%g", s.plant.stiffening_at_90deg) + ".\n\nTensions (N) at each pressure:\n\n";
  for (size_t l = 0; l < r.pressures_psi.size(); ++l) {
    t += "- " + fmt("%g", r.pressures_psi[l]) + " psi:";
    for (double x : r.tensions_n[l]) {
      t += ' ';
      t += fmt("%.1f", x);
    }
    t += "\n";
  }
  t += "\nThe medium's torque (gravity less buoyancy) as an angle at the plant's nominal stiffness, per knuckle: at "
       "rest up to ";
  for (int j = 0; j < r.bias_at_rest_deg.size(); ++j) t += (j ? ", " : "") + fmt("%.3f", r.bias_at_rest_deg[j]) + "°";
  t += "; left after the zero-tension reading at the same pressure is taken away, up to ";
  for (int j = 0; j < r.bias_after_baseline_deg.size(); ++j)
    t += (j ? ", " : "") + fmt("%.3f", r.bias_after_baseline_deg[j]) + "° (" +
         fmt("%.2f", 100 * r.bias_after_baseline_relative[j]) + " % of the deflection)";
  t += ".\n\nThe fit against the plant's own map:\n\n| knuckle | K0 plant | K0 fitted | error | α plant | α fitted | error |\n";
  t += "|---|---|---|---|---|---|---|\n";
  for (const KnuckleCalibration& k : c.knuckles) {
    const int j = k.knuckle;
    const double k0 = m.k0_nmm_per_rad[j], a = m.alpha_per_psi[j];
    t += "| " + std::to_string(j + 1) + " | " + fmt("%.4g", k0) + " | " + fmt("%.4g", k.linear.k0) + " | " +
         fmt("%+.2f", 100 * (k.linear.k0 / k0 - 1)) + " % | " + fmt("%.4g", a) + " | " + fmt("%.4g", k.linear.alpha) +
         " | " + (a != 0 ? fmt("%+.2f", 100 * (k.linear.alpha / a - 1)) + " %" : std::string("—")) + " |\n";
  }
  return t;
}

}  // namespace knuckle
