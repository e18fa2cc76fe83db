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
  const size_t p[3] = {t.column("p1_psi", expected), t.column("p2_psi", expected), t.column("p3_psi", expected)};
  std::vector<ControlRow> rows;
  for (size_t i = 0; i < t.rows(); ++i) {
    ControlRow r;
    r.step = static_cast<int>(t.integer(i, step, 0, 100000000));
    r.action = t.text(i, action);
    // The controls the finger can take (NaN, infinities and negative values are refused).
    for (int j = 0; j < 3; ++j)
      r.p_psi[j] = t.number_in(i, p[j], 0, s.finger.pressure_max_psi, "psi (finger.pressure_max_psi)");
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
    const Eigen::Vector3d d = (row.theta_mujoco_rad - row.theta_eq1_rad).cwiseAbs();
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
  char b[512];
  std::snprintf(b, sizeof b, "%5s %-6s %6s %6s %6s %7s | %26s | %26s | %26s %s\n", "step", "action", "P1", "P2", "P3",
                "T N", "MuJoCo theta deg", "Eq. 1 theta deg", "difference deg", "");
  o << b;
  for (const ReplayRow& w : r.rows) {
    const Eigen::Vector3d a = w.theta_mujoco_rad * (180 / M_PI), q = w.theta_eq1_rad * (180 / M_PI), d = a - q;
    std::snprintf(b, sizeof b, "%5d %-6s %6.2f %6.2f %6.2f %7.2f | %8.3f %8.3f %8.3f | %8.3f %8.3f %8.3f | %8.3f %8.3f %8.3f %s\n",
                  w.controls.step, w.controls.action.c_str(), w.controls.p_psi[0], w.controls.p_psi[1],
                  w.controls.p_psi[2], w.controls.t_n, a[0], a[1], a[2], q[0], q[1], q[2], d[0], d[1], d[2],
                  w.settled ? "" : "(not settled)");
    o << b;
  }
  const Eigen::Vector3d mx = r.max_abs_diff_rad * (180 / M_PI), mn = r.mean_abs_diff_rad * (180 / M_PI);
  const Eigen::Vector3d fin = (r.rows.back().theta_mujoco_rad - r.rows.back().theta_eq1_rad) * (180 / M_PI);
  std::snprintf(b, sizeof b,
                "total: %zu steps, %.2f s simulated in %.3f s wall (%.0f× real time), %d not settled\n"
                "|MuJoCo − Eq. 1| max  %.3f %.3f %.3f deg\n"
                "|MuJoCo − Eq. 1| mean %.3f %.3f %.3f deg\n"
                "final MuJoCo − Eq. 1  %.3f %.3f %.3f deg\n",
                r.rows.size() - 1, r.sim_s, r.wall_s, r.wall_s > 0 ? r.sim_s / r.wall_s : 0.0, r.unsettled, mx[0], mx[1],
                mx[2], mn[0], mn[1], mn[2], fin[0], fin[1], fin[2]);
  o << b;
  return o.str();
}

std::string replay_csv(const ReplayResult& r) {
  std::ostringstream o;
  o << "step,action,p1_psi,p2_psi,p3_psi,t_n,mj_theta1_deg,mj_theta2_deg,mj_theta3_deg,eq1_theta1_deg,"
       "eq1_theta2_deg,eq1_theta3_deg,settled,step_s\n";
  char b[512];
  for (const ReplayRow& w : r.rows) {
    const Eigen::Vector3d a = w.theta_mujoco_rad * (180 / M_PI), q = w.theta_eq1_rad * (180 / M_PI);
    std::snprintf(b, sizeof b, "%d,%s,%.4f,%.4f,%.4f,%.4f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%.4f\n", w.controls.step,
                  w.controls.action.c_str(), w.controls.p_psi[0], w.controls.p_psi[1], w.controls.p_psi[2],
                  w.controls.t_n, a[0], a[1], a[2], q[0], q[1], q[2], w.settled ? 1 : 0, w.step_s);
    o << b;
  }
  return o.str();
}

}  // namespace knuckle
