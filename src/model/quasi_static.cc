#include "knuckle/model/quasi_static.h"

#include <algorithm>
#include <cstdio>

#include "knuckle/model/equilibrium.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {

Joints joint_angles(const FingerParams& f, const Joints& p_psi, double tension_n) {
  return f.neutral_rad + model_deflection(f, p_psi, tension_n);
}

Reachability check_reachability(const FingerParams& f, const GoalParams& g) {
  const Joints k_min = f.k0_nmm_per_rad;
  const Joints k_max = ideal_stiffness(f, f.pressure_max_psi);
  const Joints need = g.angles_rad - f.neutral_rad;
  const double tol = g.tolerance_rad;
  const int n = f.knuckles();
  std::string names_s[kMaxKnuckles];
  const char* names[kMaxKnuckles];
  for (int j = 0; j < n; ++j) names_s[j] = knuckle_name(j, n), names[j] = names_s[j].c_str();
  char buf[512];
  Reachability r;

  for (int j = 0; j < n; ++j) {
    if (need[j] + tol < 0) {
      std::snprintf(buf, sizeof buf,
                    "joint %d (%s) must move %.1f deg below its neutral angle, but the tendon only flexes",
                    j + 1, names[j], -rad2deg(need[j]));
      return {false, buf, 0, 0};
    }
  }
  // T must satisfy lo_j K_min,j / r_j ≤ T ≤ hi_j K_max,j / r_j for every j.
  double t_lo = 0, t_hi = f.tension_max_n;
  int j_lo = -1, j_hi = -1;
  for (int j = 0; j < n; ++j) {
    const double lo = std::max(0.0, need[j] - tol), hi = need[j] + tol;
    const double a = lo * k_min[j] / f.moment_arm_mm[j], b = hi * k_max[j] / f.moment_arm_mm[j];
    if (a > t_lo) t_lo = a, j_lo = j;
    if (b < t_hi) t_hi = b, j_hi = j;
  }
  r.t_min_n = t_lo;
  r.t_max_n = t_hi;
  if (t_lo <= t_hi) return r;

  r.reachable = false;
  if (j_hi < 0) {
    std::snprintf(buf, sizeof buf,
                  "joint %d (%s) needs a tension of at least %.1f N to bend %.1f deg at its softest, above "
                  "tension_max_n = %.1f N",
                  j_lo + 1, names[j_lo], t_lo, rad2deg(need[j_lo]), f.tension_max_n);
  } else if (j_lo < 0) {
    std::snprintf(buf, sizeof buf, "joint %d (%s) cannot stay within tolerance under any tension", j_hi + 1,
                  names[j_hi]);
  } else {
    // Deflection ratio needed between the joint that must bend most (relative to its softest)
    // and the one that must bend least (relative to its stiffest).
    const double lo = std::max(0.0, need[j_lo] - tol), hi = need[j_hi] + tol;
    const double ratio_needed = (lo / f.moment_arm_mm[j_lo]) / (hi / f.moment_arm_mm[j_hi]);
    const double ratio_avail = k_max[j_hi] / k_min[j_lo];
    std::snprintf(buf, sizeof buf,
                  "joint %d (%s) must bend %.1f deg and joint %d (%s) only %.1f deg: even at the tolerance "
                  "edges their deflection ratio is %.2f, above K_max/K_min = %.2f",
                  j_lo + 1, names[j_lo], rad2deg(need[j_lo]), j_hi + 1, names[j_hi], rad2deg(need[j_hi]),
                  ratio_needed, ratio_avail);
  }
  r.reason = buf;
  return r;
}

}  // namespace knuckle
