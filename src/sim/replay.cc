#include "knuckle/sim/replay.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "knuckle/io/csv.h"
#include "knuckle/io/files.h"
#include "knuckle/model/quasi_static.h"

namespace knuckle {

std::vector<ControlRow> read_trace_controls(const std::string& path, const Scenario& s) {
  const std::string expected = "a trace written by 'knuckle plan --out x.csv'";
  const CsvTable t(read_text_file(path, kMaxTableBytes, expected), path);
  const size_t step = t.column("step", expected), action = t.column("action", expected), t_n = t.column("t_n", expected);
  const int n = s.finger.knuckles();
  size_t p[kMaxKnuckles];
  for (int j = 0; j < n; ++j) p[j] = t.column("p" + std::to_string(j + 1) + "_psi", expected);
  std::vector<ControlRow> rows;
  for (size_t i = 0; i < t.rows(); ++i) {
    ControlRow r;
    r.step = static_cast<int>(t.integer(i, step, 0, 100000000));
    r.action = t.text(i, action);
    // The controls the finger can take (NaN, infinities and negative values are refused).
    r.p_psi = Joints::Zero(n);
    for (int j = 0; j < n; ++j)
      r.p_psi[j] = t.number_in(i, p[j], 0, s.finger.pressure_max_psi[j], "psi (finger.pressure_max_psi)");
    r.t_n = t.number_in(i, t_n, 0, s.finger.tension_max_n, "N (finger.tension_max_n)");
    rows.push_back(r);
  }
  if (rows.empty()) throw InputError(path, "", "no rows; expected at least the start row");
  return rows;
}

ReplayResult replay(Plant& plant, const std::vector<ControlRow>& controls) {
  const auto t0 = std::chrono::steady_clock::now();
  const FingerParams& f = plant.world().finger;
  ReplayResult r;
  r.max_abs_diff_rad = r.mean_abs_diff_rad = Joints::Zero(f.knuckles());
  Observation o = plant.reset();
  for (size_t i = 0; i < controls.size(); ++i) {
    const ControlRow& c = controls[i];
    // Row 0 is the start: the reset pose (settled at its controls, zero for a planned trace).
    if (i > 0 || c.p_psi.squaredNorm() > 0 || c.t_n > 0) o = plant.execute(c.p_psi, c.t_n);
    ReplayRow row;
    row.controls = c;
    row.theta_mujoco_rad = o.theta_rad;
    row.theta_eq1_rad = joint_angles(f, c.p_psi, c.t_n);
    row.settled = i == 0 ? true : o.settled;
    row.step_s = i == 0 ? 0 : o.step_s;
    r.unsettled += !row.settled;
    const Joints d = (row.theta_mujoco_rad - row.theta_eq1_rad).cwiseAbs();
    r.max_abs_diff_rad = r.max_abs_diff_rad.cwiseMax(d);
    r.mean_abs_diff_rad += d;
    r.rows.push_back(row);
  }
  r.mean_abs_diff_rad /= static_cast<double>(r.rows.size());
  r.sim_s = o.time_s;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string replay_table(const ReplayResult& r) {
  std::ostringstream o;
  const int n = static_cast<int>(r.rows.front().controls.p_psi.size());
  char b[512];
  const int wide = 9 * n - 1;  // a column of n angles "%8.3f" apart
  std::string head = "";
  for (int j = 0; j < n; ++j) {
    char name[16];
    std::snprintf(name, sizeof name, "P%d", j + 1);
    std::snprintf(b, sizeof b, " %6s", name);
    head += b;
  }
  std::snprintf(b, sizeof b, "%5s %-6s%s %7s | %*s | %*s | %*s %s\n", "step", "action", head.c_str(), "T N", wide,
                "MuJoCo theta deg", wide, "Eq. 1 theta deg", wide, "difference deg", "");
  o << b;
  for (const ReplayRow& w : r.rows) {
    const Joints a = w.theta_mujoco_rad * (180 / M_PI), q = w.theta_eq1_rad * (180 / M_PI), d = a - q;
    std::snprintf(b, sizeof b, "%5d %-6s ", w.controls.step, w.controls.action.c_str());
    o << b << joined(w.controls.p_psi, "%6.2f", 1, " ");
    std::snprintf(b, sizeof b, " %7.2f | ", w.controls.t_n);
    o << b << joined(a, "%8.3f", 1, " ") << " | " << joined(q, "%8.3f", 1, " ") << " | " << joined(d, "%8.3f", 1, " ")
      << ' ' << (w.settled ? "" : "(not settled)") << '\n';
  }
  const Joints mx = r.max_abs_diff_rad * (180 / M_PI), mn = r.mean_abs_diff_rad * (180 / M_PI);
  const Joints fin = (r.rows.back().theta_mujoco_rad - r.rows.back().theta_eq1_rad) * (180 / M_PI);
  std::snprintf(b, sizeof b, "total: %zu steps, %.2f s simulated in %.3f s wall (%.0f× real time), %d not settled\n",
                r.rows.size() - 1, r.sim_s, r.wall_s, r.wall_s > 0 ? r.sim_s / r.wall_s : 0.0, r.unsettled);
  o << b << "|MuJoCo − Eq. 1| max  " << joined(mx, "%.3f", 1, " ") << " deg\n"
    << "|MuJoCo − Eq. 1| mean " << joined(mn, "%.3f", 1, " ") << " deg\n"
    << "final MuJoCo − Eq. 1  " << joined(fin, "%.3f", 1, " ") << " deg\n";
  return o.str();
}

std::string replay_csv(const ReplayResult& r) {
  std::ostringstream o;
  const int n = static_cast<int>(r.rows.front().controls.p_psi.size());
  o << "step,action," << knuckle_columns("p", "_psi", n) << ",t_n," << knuckle_columns("mj_theta", "_deg", n) << ','
    << knuckle_columns("eq1_theta", "_deg", n) << ",settled,step_s\n";
  char b[128];
  for (const ReplayRow& w : r.rows) {
    const Joints a = w.theta_mujoco_rad * (180 / M_PI), q = w.theta_eq1_rad * (180 / M_PI);
    o << w.controls.step << ',' << w.controls.action << ',' << joined(w.controls.p_psi, "%.4f", 1, ",");
    std::snprintf(b, sizeof b, ",%.4f,", w.controls.t_n);
    o << b << joined(a, "%.6f", 1, ",") << ',' << joined(q, "%.6f", 1, ",");
    std::snprintf(b, sizeof b, ",%d,%.4f\n", w.settled ? 1 : 0, w.step_s);
    o << b;
  }
  return o.str();
}

}  // namespace knuckle
