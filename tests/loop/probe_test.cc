// The probe (mcts_planner.h ProbeRule, planner.probe_sd, docs/DESIGN.md §6) in whole runs of the
// plan (plan.h): it comes close to the oracle, and only a belief over the stiffness probes.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

// The probe (planner.probe_sd, loop.h ProbeRule, docs/DESIGN.md §6): with a per-episode error and the
// stiffness posterior, the planner pulls the tendon before it sets any pressure, until the belief is
// sure of every knuckle (or the probe's tension cap), and then plans knowing the stiffness.
TEST(Probe, TheUnsureBeliefProbesFirstAndComesWithinFivePercentOfTheOracle) {
  for (const char* g : {"pinch", "wrap"}) {
    double probed = 0, unprobed = 0, oracle = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      Scenario s = grasp(g);
      s.plant.noise = PlantNoise::per_episode;
      s.finger.sigma = 0.1;
      s.planner.seed = seed;
      s.belief.estimator = EstimatorKind::posterior;
      const PlanResult r = plan_mcts(s), ref = plan_oracle(s);
      ASSERT_EQ(r.status, PlanStatus::reached) << g << " seed " << seed;
      ASSERT_EQ(ref.status, PlanStatus::reached) << g << " seed " << seed;
      // T+ from the start, no pressure while probing, at most to the cap, and then pressures.
      ASSERT_GT(r.probe_steps, 0) << g << " seed " << seed;
      for (int i = 1; i <= r.probe_steps; ++i) {
        EXPECT_EQ(r.trace[i].action, T_up) << g << " seed " << seed << " step " << i;
        EXPECT_EQ(r.trace[i].p_psi, Eigen::Vector3d::Zero());
      }
      EXPECT_LE(r.trace[r.probe_steps].t_n, s.planner.probe_tension_n);
      // The probe costs next to nothing: the tendon work of the soft finger up to its tension.
      EXPECT_LT(r.trace[r.probe_steps].cumulative.positive_work, 3.0) << g << " seed " << seed;
      s.planner.probe_sd = 0;
      const PlanResult plain = plan_mcts(s);
      EXPECT_EQ(plain.probe_steps, 0);
      ASSERT_EQ(plain.status, PlanStatus::reached) << g << " seed " << seed;
      probed += r.total().positive_work;
      unprobed += plain.total().positive_work;
      oracle += ref.total().positive_work;
    }
    EXPECT_LE(probed, 1.05 * oracle) << g;
    EXPECT_LT(probed, unprobed) << g;  // committing pressures at T = 0 is what it saves
  }
}

TEST(Probe, NoBeliefOverTheStiffnessNoProbe) {
  for (const bool fit : {false, true}) {
    Scenario s = grasp("pinch");
    s.plant.noise = PlantNoise::per_episode;
    s.finger.sigma = 0.1;
    s.planner.seed = 2;
    // a point estimate (or the offset filter): sd 0, nothing to probe for (auto is the posterior here)
    s.belief.estimator = fit ? EstimatorKind::fit : EstimatorKind::offset;
    const PlanResult with = plan_mcts(s);
    s.planner.probe_sd = 0;
    const PlanResult without = plan_mcts(s);
    EXPECT_EQ(with.probe_steps, 0);
    ASSERT_EQ(with.steps(), without.steps()) << "fit " << fit;
    for (int i = 1; i <= with.steps(); ++i) EXPECT_EQ(with.trace[i].action, without.trace[i].action) << i;
    EXPECT_EQ(with.total().positive_work, without.total().positive_work) << "fit " << fit;
  }
  // σ = 0: the posterior is sure from the start, the plan is the exact optimum's.
  Scenario s = grasp("pinch");
  s.belief.estimator = EstimatorKind::posterior;
  s.plant.noise = PlantNoise::per_episode;
  const PlanResult quiet = plan_mcts(s);
  EXPECT_EQ(quiet.probe_steps, 0);
  EXPECT_NEAR(quiet.total().positive_work, plan_optimal(s).total().positive_work, 1e-9);
  // The cap: a probe never pulls past planner.probe_tension_n.
  s.finger.sigma = 0.1;
  s.planner.probe_tension_n = 3;
  const PlanResult capped = plan_mcts(s);
  EXPECT_EQ(capped.probe_steps, 3);
  EXPECT_DOUBLE_EQ(capped.trace[3].t_n, 3.0);
}

// Under per-episode error the default estimator (belief.estimator: auto) is the posterior with its
// probe: the default run is the posterior's, step for step; with belief.estimator: offset it is the
// offset filter's, which does not probe and pays more (5 seeds a grasp; the filter
// does not reach wrap seed 4 at all).
TEST(Probe, UnderPerEpisodeErrorThePosteriorIsTheDefault) {
  for (const char* g : {"pinch", "wrap"}) {
    double by_default = 0, filter = 0, filtered_default = 0, oracle = 0;
    for (uint64_t seed = 1; seed <= 5; ++seed) {
      Scenario s = grasp(g);
      s.plant.noise = PlantNoise::per_episode;
      s.finger.sigma = 0.1;
      s.planner.seed = seed;
      const PlanResult d = plan_mcts(s);
      Scenario asked = s;
      asked.belief.estimator = EstimatorKind::posterior;
      const PlanResult p = plan_mcts(asked);
      ASSERT_GT(d.probe_steps, 0) << g << " seed " << seed;
      ASSERT_EQ(d.steps(), p.steps()) << g << " seed " << seed;
      for (int i = 1; i <= d.steps(); ++i) ASSERT_EQ(d.trace[i].action, p.trace[i].action) << g << " " << seed << " " << i;
      s.belief.estimator = EstimatorKind::offset;
      const PlanResult f = plan_mcts(s);
      EXPECT_EQ(f.probe_steps, 0);
      ASSERT_EQ(d.status, PlanStatus::reached) << g << " seed " << seed;
      by_default += d.total().positive_work;
      oracle += plan_oracle(s).total().positive_work;
      if (f.status == PlanStatus::reached) {  // the filter's wrap seed 4 cycles to the step cap
        filter += f.total().positive_work;
        filtered_default += d.total().positive_work;
      }
    }
    EXPECT_LE(by_default, 1.05 * oracle) << g;
    EXPECT_LT(filtered_default, filter) << g;
  }
}
