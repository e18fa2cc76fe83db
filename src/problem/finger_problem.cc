#include "knuckle/problem/finger_problem.h"

#include <cassert>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include "knuckle/model/equilibrium.h"
#include "knuckle/problem/expected_cost.h"
#include "knuckle/problem/quadrature.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {

std::string action_name(int a, int knuckles) {
  if (a < 0 || a >= num_actions(knuckles)) return "start";
  if (a >= tension_up(knuckles)) return a == tension_up(knuckles) ? "T+" : "T-";
  char b[16];  // (std::string + to_string trips GCC 12's false -Wrestrict, PR 105651)
  std::snprintf(b, sizeof b, "P%d%c", a / 2 + 1, (a & 1) == 0 ? '+' : '-');
  return b;
}

namespace {
JointIndices steps_per_knuckle(const FingerParams& f, double step) {
  JointIndices n{};
  // A small slack so that 5 / 0.25 is 20 steps, not 19.999…
  for (int j = 0; j < f.knuckles(); ++j) n[j] = static_cast<int>(std::floor(f.pressure_max_psi[j] / step + 1e-9));
  return n;
}
}  // namespace

FingerProblem::FingerProblem(const Belief& b)
    : finger_(b.finger),
      goal_(b.goal),
      pressure_step_(b.problem.pressure_step_psi),
      tension_step_(b.problem.tension_step_n),
      gamma_(b.problem.gamma),
      cost_mode_(b.problem.cost),
      n_(b.finger.knuckles()),
      n_p_(steps_per_knuckle(b.finger, b.problem.pressure_step_psi)),
      n_t_(static_cast<int>(std::floor(b.finger.tension_max_n / b.problem.tension_step_n + 1e-9))),
      penalty_per_rad_(b.terminal_penalty_per_deg * 180.0 / M_PI),
      step_penalty_(b.step_penalty_nmm),
      stiffness_sd_(b.stiffness_sd),
      expected_costs_(b.expected_step_costs && b.finger.sigma > 0 && b.problem.cost == CostMode::positive_work),
      noise_aware_target_(b.noise_aware_target && b.finger.sigma > 0 && b.problem.cost == CostMode::positive_work) {
  build_tables();
}

FingerProblem FingerProblem::with_stiffness_factor(const Joints& factor, const Joints& offset_rad) const {
  FingerProblem q = *this;
  q.finger_ = scaled_stiffness(finger_, factor);
  q.finger_.neutral_rad += offset_rad;
  q.stiffness_sd_.setZero();
  q.cost_cache_ = std::make_shared<CostCache>();  // the expected costs are the model's: not shared
  q.equilibria_ = std::make_shared<EquilibriumCache>();
  q.build_tables();
  return q;
}

void FingerProblem::build_tables() {
  for (int j = 0; j < n_; ++j) {
    k_ideal_[j].resize(n_p_[j] + 1);
    for (int i = 0; i <= n_p_[j]; ++i) k_ideal_[j][i] = knuckle_stiffness(finger_, j, i * pressure_step_);
  }
  statics_ = finger_.statics.any();
  if (statics_) {
    // Each joint's balance alone, the weight's torque taken at the goal pose: the per-joint tables
    // below (goal probabilities, the target, the miss) read it where Eq. 1 has r T / K.
    const Joints load = gravity_torque_nmm(finger_, goal_.angles_rad);
    for (int j = 0; j < n_; ++j) {
      joint_d_[j].resize(static_cast<size_t>(n_p_[j] + 1) * (n_t_ + 1));
      for (int i = 0; i <= n_p_[j]; ++i)
        for (int t = 0; t <= n_t_; ++t) {
          bool converged;
          joint_d_[j][static_cast<size_t>(i) * (n_t_ + 1) + t] =
              joint_equilibrium_rad(finger_, j, i * pressure_step_, t * tension_step_, load[j], 1.0, &converged);
          if (!converged)
            throw std::runtime_error("the planner's quasi-static balance of joint " + std::to_string(j + 1) +
                                     " did not converge at P = " + std::to_string(i * pressure_step_) + " psi, T = " +
                                     std::to_string(t * tension_step_) + " N");
        }
    }
  }
  // Per-joint goal probabilities (see goal_probability): a joint's band depends only on its own
  // pressure index and the tension index.
  for (int j = 0; j < n_; ++j) {
    p_goal_[j].resize(static_cast<size_t>(n_p_[j] + 1) * (n_t_ + 1));
    const double lo = goal_.angles_rad[j] - goal_.tolerance_rad - finger_.neutral_rad[j];
    const double hi = goal_.angles_rad[j] + goal_.tolerance_rad - finger_.neutral_rad[j];
    const double sigma = finger_.sigma;
    for (int i = 0; i <= n_p_[j]; ++i)
      for (int t = 0; t <= n_t_; ++t) {
        const double d = statics_ ? joint_dtheta(j, i, t) : finger_.moment_arm_mm[j] * t * tension_step_ / k_ideal_[j][i];
        double p, f_lo, f_hi;
        if (sigma == 0.0 || d == 0.0) p = (d >= lo && d <= hi) ? 1.0 : 0.0;
        else if (!factor_band(j, d, f_lo, f_hi)) p = 0.0;
        else {
          const double a = (f_lo - 1.0) / sigma;  // f = 1 + σ ε
          p = std::isfinite(f_hi) ? normal_cdf((f_hi - 1.0) / sigma) - normal_cdf(a) : 1.0 - normal_cdf(a);
        }
        p_goal_[j][static_cast<size_t>(i) * (n_t_ + 1) + t] = p;
      }
  }
  find_target();
}

bool FingerProblem::factor_band(int j, double d, double& f_lo, double& f_hi) const {
  const double lo = goal_.angles_rad[j] - goal_.tolerance_rad - finger_.neutral_rad[j];
  const double hi = goal_.angles_rad[j] + goal_.tolerance_rad - finger_.neutral_rad[j];
  if (hi <= 0.0) return false;
  // d / f ∈ [lo, hi], f > 0  ⇔  f ∈ [d / hi, d / lo] (no upper end if lo ≤ 0).
  f_lo = d / hi;
  f_hi = lo > 0.0 ? d / lo : std::numeric_limits<double>::infinity();
  return true;
}

double FingerProblem::goal_probability(const State& s) const {
  // On the plant's balance the per-joint tables are a guide (each joint alone, the weight's torque
  // at the goal pose); without noise the goal test itself decides, so that a search's goal is the
  // one target() was checked on and the loop tests (the two disagreed at the tolerance's edge).
  if (statics_ && finger_.sigma == 0.0) return is_goal(s) ? 1.0 : 0.0;
  double p = 1.0;
  for (int j = 0; j < n_; ++j) p *= p_goal_[j][static_cast<size_t>(s.p[j]) * (n_t_ + 1) + s.t];
  return p;
}

FingerState FingerProblem::observed(const JointIndices& p, int t, const Joints& theta_rad) const {
  for (int j = 0; j < n_; ++j) assert(p[j] >= 0 && p[j] <= n_p_[j]);
  assert(t >= 0 && t <= n_t_);
  return State{p, t, theta_rad - finger_.neutral_rad};
}

Joints FingerProblem::pressures_psi(const State& s) const {
  Joints p(n_);
  for (int j = 0; j < n_; ++j) p[j] = s.p[j] * pressure_step_;
  return p;
}

bool FingerProblem::available(const State& s, int a) const {
  const bool up = (a & 1) == 0;
  if (a < 0 || a >= num_actions()) return false;
  if (a < t_up()) {
    const int i = s.p[a / 2];
    return up ? i < n_p_[a / 2] : i > 0;
  }
  return up ? s.t < n_t_ : s.t > 0;
}

FingerState FingerProblem::apply(const State& s, int a) const {
  assert(available(s, a));
  State n = s;
  const int d = (a & 1) == 0 ? 1 : -1;
  if (a < t_up()) n.p[a / 2] += d;
  else n.t += d;
  return n;
}

uint64_t FingerProblem::successor_key(const State& s, int a) const { return key(apply(s, a)); }

Joints FingerProblem::ideal_dtheta(const JointIndices& p, int t) const {
  if (statics_) return equilibrium(p, t);
  Joints k(n_);
  for (int j = 0; j < n_; ++j) k[j] = k_ideal_[j][p[j]];
  return deflection(k, finger_.moment_arm_mm, t * tension_step_);
}

Joints FingerProblem::equilibrium(const JointIndices& p, int t, const Joints* factors) const {
  const uint64_t key = key_of(p, t);
  Joints ideal;
  bool cached = false;
  {
    std::lock_guard<std::mutex> lock(equilibria_->m);
    if (auto it = equilibria_->at.find(key); it != equilibria_->at.end()) ideal = it->second, cached = true;
  }
  const Joints pressures = pressures_psi(State{p, t, {}});
  auto solve = [&](const Joints& f, const Joints* guess) {
    const Equilibrium e = solve_equilibrium(finger_, pressures, t * tension_step_, f, guess);
    if (!e.converged) throw std::runtime_error("the planner's " + equilibrium_failure(e, pressures, t * tension_step_));
    return e.dtheta_rad;
  };
  if (!cached) {
    ideal = solve(Joints::Ones(n_), nullptr);
    std::lock_guard<std::mutex> lock(equilibria_->m);
    equilibria_->at.emplace(key, ideal);
  }
  if (!factors) return ideal;
  const Joints guess = ideal.cwiseQuotient(*factors);  // Eq. 1's scaling: a near start
  return solve(*factors, &guess);
}

StepCost FingerProblem::transition(const State& s, State& next, Rng* rng, Joints* k_out) const {
  Joints k = stiffness(next);
  if (statics_) {
    // The plant's terms: the balance at the drawn stiffness (the factors scale the map, Fig. 4);
    // Eq. 2 charges the map's K at the control pressures times the factors, as the worlds do.
    if (rng && finger_.sigma > 0) {
      Joints f(n_);
      for (int j = 0; j < n_; ++j) f[j] = stiffness_factor(finger_.sigma, *rng);
      next.dtheta = equilibrium(next.p, next.t, &f);
      k = k.cwiseProduct(f);
    } else {
      next.dtheta = equilibrium(next.p, next.t);
    }
  } else {
    if (rng && finger_.sigma > 0)
      for (int j = 0; j < n_; ++j) k[j] *= stiffness_factor(finger_.sigma, *rng);  // Fig. 4, drawn afresh
    next.dtheta = deflection(k, finger_.moment_arm_mm, next.t * tension_step_);  // Eq. 1
  }
  if (k_out) *k_out = k;
  return step_cost(s.dtheta, next.dtheta, k, pressures_psi(s), pressures_psi(next), gamma_);  // Eq. 2
}

FingerState FingerProblem::step(const State& s, int a, Rng& rng, StepCost& cost) const {
  State n = apply(s, a);
  cost = transition(s, n, &rng);
  return n;
}

FingerState FingerProblem::draw_step(const State& s, int a, Rng& rng, Joints& k) const {
  State n = apply(s, a);
  transition(s, n, &rng, &k);
  return n;
}

Joints FingerProblem::stiffness(const State& s) const {
  Joints k(n_);
  for (int j = 0; j < n_; ++j) k[j] = k_ideal_[j][s.p[j]];
  return k;
}

FingerState FingerProblem::step_ideal(const State& s, int a, StepCost& cost) const {
  State n = apply(s, a);
  cost = transition(s, n, nullptr);
  return n;
}

FingerState FingerProblem::step_mean(const State& s, int a, double& cost) const {
  StepCost c;
  State n = step_ideal(s, a, c);
  cost = c.of(cost_mode_) + step_penalty_;
  if (!expected_costs_) return n;
  const uint64_t k = key(s) * kMaxActions + static_cast<uint64_t>(a);
  {
    std::lock_guard<std::mutex> lock(cost_cache_->m);
    if (auto it = cost_cache_->nmm.find(k); it != cost_cache_->nmm.end()) {
      cost = it->second + step_penalty_;
      return n;
    }
  }
  // Conditioned on the test having failed at s (the step is taken only then); where it cannot
  // fail (p = 1: a sure goal, never left) the unconditioned mean stands in.
  const double go_on = 1.0 - goal_probability(s);
  const double e = go_on > 1e-12 ? expected_step_cost(*this, s, a) / go_on : expected_step_cost(*this, s, a, true);
  {
    std::lock_guard<std::mutex> lock(cost_cache_->m);
    cost_cache_->nmm.emplace(k, e);
  }
  cost = e + step_penalty_;
  return n;
}

FingerState FingerProblem::step(const State& s, int a, Rng& rng, double& cost) const {
  StepCost c;
  State n = step(s, a, rng, c);
  cost = c.of(cost_mode_) + step_penalty_;
  return n;
}

double FingerProblem::goal_error_rad(const State& s) const {
  return (finger_.neutral_rad + s.dtheta - goal_.angles_rad).cwiseAbs().maxCoeff();
}

bool FingerProblem::is_goal(const State& s) const { return goal_error_rad(s) <= goal_.tolerance_rad; }

bool FingerProblem::ideal_is_goal(const JointIndices& p, int t) const {
  return is_goal(State{p, t, ideal_dtheta(p, t)});
}

bool FingerProblem::is_free_reversal(const State& back_at, int prev_action) const {
  const State x{back_at.p, back_at.t, ideal_dtheta(back_at.p, back_at.t)};
  if (!available(x, prev_action)) return false;
  StepCost there, back;
  const State y = step_ideal(x, prev_action, there);
  step_ideal(y, reverse_of(prev_action), back);
  return there.positive_work <= 0.0 && back.positive_work <= 0.0;
}

double FingerProblem::terminal_penalty(const State& s) const {
  const Joints err = finger_.neutral_rad + s.dtheta - goal_.angles_rad;
  return penalty_per_rad_ * (err.cwiseAbs().array() - goal_.tolerance_rad).cwiseMax(0.0).sum();
}

double FingerProblem::goal_miss_rad(double* path_nmm) const {
  // Eq. 1 is diagonal once the tension is fixed: per tension, each joint's best pressure alone.
  const double dp2 = pressure_step_ * pressure_step_, dt2 = tension_step_ * tension_step_;
  double least = std::numeric_limits<double>::infinity(), least_path = 0;
  for (int t = 0; t <= n_t_; ++t) {
    const double tension = t * tension_step_;
    double worst = -std::numeric_limits<double>::infinity(), path = 0;
    for (int j = 0; j < n_; ++j) {
      const double r = finger_.moment_arm_mm[j];
      double best = std::numeric_limits<double>::infinity();
      int at = 0;
      for (int i = 0; i <= n_p_[j]; ++i) {
        const double d = statics_ ? joint_dtheta(j, i, t) : r * tension / k_ideal_[j][i];
        const double e = std::fabs(finger_.neutral_rad[j] + d - goal_.angles_rad[j]) - goal_.tolerance_rad;
        if (e < best) best = e, at = i;
      }
      worst = std::max(worst, best);
      path += gamma_ * dp2 * at * (at - 1) / 2.0 + r * r * dt2 * t * (t - 1.0) / (2.0 * k_ideal_[j][at]);
    }
    if (worst < least) least = worst, least_path = path;
  }
  if (path_nmm) *path_nmm = least_path;
  // Under the plant's terms the tables are each joint's balance alone: their miss is an estimate,
  // kept on the side of the whole balance's verdict (target()), so "≤ 0 exactly when reachable" holds.
  if (statics_) return target_.exists ? std::min(least, 0.0) : std::max(least, 1e-9);
  return least;
}

void FingerProblem::find_target_statics() {
  // The per-joint tables take the weight's torque at the goal pose, so they are a guide, not the
  // verdict: per tension, each joint's candidates within the tolerance widened by kSlackRad, their
  // cheapest kPerJoint combined, and the combinations checked on the whole balance cheapest first.
  constexpr double kSlackRad = 0.25 * M_PI / 180;
  constexpr size_t kPerJoint = 4;
  const double dp2 = pressure_step_ * pressure_step_, dt2 = tension_step_ * tension_step_;
  double best = std::numeric_limits<double>::infinity();
  std::array<std::vector<std::pair<double, int>>, kMaxKnuckles> cand;  // (cost, pressure index)
  for (int t = 0; t <= n_t_; ++t) {
    bool ok = true;
    for (int j = 0; j < n_ && ok; ++j) {
      cand[j].clear();
      const double r = finger_.moment_arm_mm[j];
      for (int i = 0; i <= n_p_[j]; ++i) {
        if (std::fabs(finger_.neutral_rad[j] + joint_dtheta(j, i, t) - goal_.angles_rad[j]) > goal_.tolerance_rad + kSlackRad)
          continue;
        cand[j].push_back({gamma_ * dp2 * i * (i - 1) / 2.0 + r * r * dt2 * t * (t - 1.0) / (2.0 * k_ideal_[j][i]), i});
      }
      std::sort(cand[j].begin(), cand[j].end());
      if (cand[j].size() > kPerJoint) cand[j].resize(kPerJoint);
      ok = !cand[j].empty();
    }
    if (!ok) continue;
    std::vector<std::pair<double, JointIndices>> combos;
    std::array<size_t, kMaxKnuckles> at{};
    for (;;) {
      double total = 0;
      JointIndices p{};
      for (int j = 0; j < n_; ++j) total += cand[j][at[j]].first, p[j] = cand[j][at[j]].second;
      combos.push_back({total, p});
      int j = n_ - 1;
      while (j >= 0 && ++at[j] == cand[j].size()) at[j--] = 0;
      if (j < 0) break;
    }
    std::stable_sort(combos.begin(), combos.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [total, p] : combos) {
      if (total >= best) break;
      if (!is_goal(State{p, t, ideal_dtheta(p, t)})) continue;
      best = total;
      target_ = Target{true, p, t, total};
      break;
    }
  }
}

void FingerProblem::find_target() {
  // Joints are independent once the tension is fixed (Eq. 1 is diagonal), so for each tension
  // index pick, per joint, the cheapest pressure that puts that joint within tolerance.
  const double dp2 = pressure_step_ * pressure_step_, dt2 = tension_step_ * tension_step_;
  target_ = Target{};
  if (statics_) {
    find_target_statics();
    rollout_target_ = target_;
    if (noise_aware_target_) find_noisy_target();
    return;
  }
  double best = std::numeric_limits<double>::infinity();
  for (int t = 0; t <= n_t_; ++t) {
    const double tension = t * tension_step_;
    JointIndices p{};
    double total = 0;
    bool ok = true;
    for (int j = 0; j < n_ && ok; ++j) {
      const double r = finger_.moment_arm_mm[j];
      double bj = std::numeric_limits<double>::infinity();
      for (int i = 0; i <= n_p_[j]; ++i) {
        const double dth = r * tension / k_ideal_[j][i];
        if (std::fabs(finger_.neutral_rad[j] + dth - goal_.angles_rad[j]) > goal_.tolerance_rad) continue;
        const double c = gamma_ * dp2 * i * (i - 1) / 2.0 + r * r * dt2 * t * (t - 1.0) / (2.0 * k_ideal_[j][i]);
        if (c < bj) bj = c, p[j] = i;
      }
      ok = std::isfinite(bj);
      total += bj;
    }
    if (ok && total < best) {
      best = total;
      target_ = Target{true, p, t, total};
    }
  }
  rollout_target_ = target_;
  if (noise_aware_target_) find_noisy_target();
}

void FingerProblem::find_noisy_target() {
  // Under per-transition noise the goal test at a point passes with p = Π_j p_j, and each failure
  // costs the default policy's redraw (T− free, T+ back: Σ_j r_j² (t−1) ΔT² / K_j), on average
  // (1 − p)/p of them: the point to head for minimises the monotone path's cost plus that.
  const double dp2 = pressure_step_ * pressure_step_, dt2 = tension_step_ * tension_step_;
  double best = std::numeric_limits<double>::infinity();
  std::array<std::vector<int>, kMaxKnuckles> cand;
  for (int t = 1; t <= n_t_; ++t) {
    bool ok = true;
    for (int j = 0; j < n_ && ok; ++j) {
      cand[j].clear();
      for (int i = 0; i <= n_p_[j]; ++i)
        if (p_goal_[j][static_cast<size_t>(i) * (n_t_ + 1) + t] >= 0.01) cand[j].push_back(i);
      ok = !cand[j].empty();
    }
    if (!ok) continue;
    auto joint = [&](int j, int i, double& path, double& redraw, double& p) {
      const double r = finger_.moment_arm_mm[j], k = k_ideal_[j][i];
      path = gamma_ * dp2 * i * (i - 1) / 2.0 + r * r * dt2 * t * (t - 1.0) / (2.0 * k);
      redraw = r * r * (t - 1.0) * dt2 / k;
      p = p_goal_[j][static_cast<size_t>(i) * (n_t_ + 1) + t];
    };
    // Every combination of the knuckles' candidates, the last knuckle's varying fastest.
    std::array<size_t, kMaxKnuckles> at{};
    for (;;) {
      double path = 0, redraw = 0, p = 1;
      JointIndices ids{};
      for (int j = 0; j < n_; ++j) {
        double pj, rj, qj;
        ids[j] = cand[j][at[j]];
        joint(j, ids[j], pj, rj, qj);
        path += pj, redraw += rj, p *= qj;
      }
      const double score = path + (1.0 / p - 1.0) * redraw;
      if (score < best) {
        best = score;
        rollout_target_ = Target{true, ids, t, path};
      }
      int j = n_ - 1;
      while (j >= 0 && ++at[j] == cand[j].size()) at[j--] = 0;
      if (j < 0) break;
    }
  }
}

int FingerProblem::greedy_action(const State& s) const {
  if (!rollout_target_.exists) return t_up();  // nothing to head for: keep the rollout moving (penalised)
  // Pressures first: at low tension a pressure step costs only its pump work.
  int worst = -1, gap = 0;
  for (int j = 0; j < n_; ++j)
    if (rollout_target_.p[j] - s.p[j] > gap) gap = rollout_target_.p[j] - s.p[j], worst = j;
  if (worst >= 0) return 2 * worst;  // Pj+
  for (int j = 0; j < n_; ++j)
    if (s.p[j] - rollout_target_.p[j] > gap) gap = s.p[j] - rollout_target_.p[j], worst = j;
  if (worst >= 0) return 2 * worst + 1;  // Pj−
  if (s.t < rollout_target_.t) return t_up();
  if (s.t > rollout_target_.t) return t_down();
  // On the target but the (noisy) goal test failed: step off and back to redraw.
  return s.t > 0 ? t_down() : t_up();
}

}  // namespace knuckle
