// The exact lattice search (lattice_search.h): the shape of its optimum, and the problem's target
// (finger_problem.h) whose closed-form cost bounds it.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "fixture.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(LatticeSearch, OptimalPathIsMonotoneForTheDefaultGrasps) {
  for (const char* g : {"pinch", "wrap"}) {
    const PlanResult opt = plan_optimal(grasp(g));
    EXPECT_EQ(opt.reversals, 0) << g;
    // Pressure while the tendon is slack, tension last (the structure Eq. 2 rewards). The first
    // tension step is free (Δθ_i−1 = 0), so the optimum may take it before pumping: ties.
    for (const auto& row : opt.trace)
      if (row.action >= 0 && row.action < T_up) {
        EXPECT_LE(row.t_n, 1.0) << g << " step " << row.step;
      }
  }
}

TEST(Target, ClosedFormMonotoneCostMatchesItsReplayAndBoundsTheOptimum) {
  for (const char* g : {"pinch", "wrap"}) {
    const Scenario sc = shipped(std::string(g) + ".yaml");
    const FingerProblem prob(nominal_belief(sc));
    const auto& tg = prob.target();
    ASSERT_TRUE(tg.exists) << g;
    EXPECT_TRUE(prob.ideal_is_goal(tg.p, tg.t)) << g;
    // Replay the monotone path: pressures at T = 0, then tension.
    FingerState s = prob.start();
    double pw = 0;
    StepCost c;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < tg.p[j]; ++i) s = prob.step_ideal(s, 2 * j, c), pw += c.positive_work;
    for (int t = 0; t < tg.t; ++t) s = prob.step_ideal(s, T_up, c), pw += c.positive_work;
    EXPECT_NEAR(pw, tg.cost_nmm, 1e-9) << g;
    const PlanResult opt = plan_optimal(sc);
    ASSERT_EQ(opt.status, PlanStatus::reached) << g;
    EXPECT_LE(opt.total().positive_work, tg.cost_nmm + 1e-9) << g;
  }
}

TEST(LatticeSearch, OnThePlantsBalanceTheOptimumIsBellmanFordsOverTheSameLattice) {
  // A coarse lattice (5 pressures per knuckle, 31 tensions: 3,875 points) of the pinch in air with
  // a stiffening, sealed knuckle: the search's optimum against label correction over every point.
  Scenario s = grasp("pinch");
  s.plant.medium = Medium::air;
  s.plant.stiffening_at_90deg = 0.3;
  s.plant.sealed_psi_per_deg = 0.01;
  s.problem.pressure_step_psi = 1.25;
  s.problem.tension_step_n = 5;
  s.goal.tolerance_rad = 3 * M_PI / 180;
  const FingerProblem prob(nominal_belief(s));
  ASSERT_TRUE(prob.has_statics());
  const int nt = prob.tension_steps() + 1, np = prob.pressure_steps(0) + 1;
  const size_t n = static_cast<size_t>(np * np * np * nt);
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  auto state_of = [&](uint64_t id) {
    FingerState x;
    x.t = static_cast<int>(id % nt);
    id /= nt;
    for (int j = 2; j >= 0; --j) x.p[j] = static_cast<int>(id % np), id /= np;
    x.dtheta = prob.ideal_dtheta(x.p, x.t);
    return x;
  };
  dist[prob.key(prob.start())] = 0;
  for (bool changed = true; changed;) {
    changed = false;
    for (uint64_t id = 0; id < n; ++id) {
      if (!std::isfinite(dist[id])) continue;
      const FingerState x = state_of(id);
      if (prob.is_goal(x)) continue;  // a path ends at its first goal point
      for (int a = 0; a < prob.num_actions(); ++a) {
        if (!prob.available(x, a)) continue;
        StepCost c;
        const uint64_t to = prob.key(prob.step_ideal(x, a, c));
        if (dist[id] + c.positive_work < dist[to] - 1e-12) dist[to] = dist[id] + c.positive_work, changed = true;
      }
    }
  }
  double best = std::numeric_limits<double>::infinity();
  for (uint64_t id = 0; id < n; ++id)
    if (prob.is_goal(state_of(id))) best = std::min(best, dist[id]);
  ASSERT_TRUE(std::isfinite(best));
  const PlanResult opt = plan_optimal(s);
  ASSERT_EQ(opt.status, PlanStatus::reached);
  EXPECT_NEAR(opt.total().positive_work, best, 1e-9);
  // Eq. 1's optimum of the same lattice is another number: the terms matter here.
  s.belief.model = BeliefModel::eq1;
  EXPECT_GT(std::fabs(plan_optimal(s).total().positive_work - best), 0.1);
}
