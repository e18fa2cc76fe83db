// A per-episode stiffness error in the quasi-static world (quasi_static_world.h, plant.noise:
// per_episode) and its oracle (lattice_search.h plan_oracle), through the loop and the CLI.
#include <gtest/gtest.h>

#include <vector>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/io/rng.h"
#include "knuckle/loop/loop.h"
#include "knuckle/loop/plan.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/planners/replay_planner.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/worlds/quasi_static_world.h"

using namespace knuckle;
using namespace knuckle::test;

// Per-episode stiffness error in the quasi-static world (plant.noise: per_episode) and its oracle,
// the exact optimum knowing the draw (the reference for that error).
TEST(PerEpisode, TheWorldDrawsOneErrorARunAndTheOracleIsItsExactOptimum) {
  Scenario s = shipped("pinch.yaml");
  s.plant.noise = PlantNoise::per_episode;
  // σ = 0: the same world as per action, the same plan; the oracle is the optimum.
  const PlanResult quiet = plan_mcts(s), nominal = plan_mcts(shipped("pinch.yaml"));
  EXPECT_EQ(quiet.steps(), nominal.steps());
  EXPECT_DOUBLE_EQ(quiet.total().positive_work, nominal.total().positive_work);
  EXPECT_DOUBLE_EQ(plan_oracle(s).total().positive_work, plan_optimal(s).total().positive_work);
  EXPECT_DOUBLE_EQ(plan_optimal_for(s, Eigen::Vector3d::Ones()).total().positive_work,
                   plan_optimal(s).total().positive_work);
  // A stiffer knuckle bends less for the same tension: the oracle for K × 1.1 on the distal knuckle
  // is the optimum of the finger whose K0 says so.
  Scenario stiff = s;
  stiff.finger.k0_nmm_per_rad[2] *= 1.1;
  EXPECT_DOUBLE_EQ(plan_optimal_for(s, Eigen::Vector3d(1, 1, 1.1)).total().positive_work,
                   plan_optimal(stiff).total().positive_work);

  s.finger.sigma = 0.1;
  s.planner.seed = 4;
  const uint64_t world_seed = Rng::derive(4, streams::kQuasiStaticWorld);
  const Joints f = episode_stiffness_factors(0.1, world_seed, 3);
  EXPECT_GT((f - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff(), 0.01);  // a real draw
  // The world shows Eq. 1 with K × f at every step, the same on every visit of a lattice point.
  QuasiStaticWorld world(nominal_belief(s), world_seed, PlantNoise::per_episode);
  EXPECT_EQ(world.stiffness_factors(), f);
  const FingerProblem prob(nominal_belief(s));
  world.start();
  Controls c;
  std::vector<Joints> seen;
  FingerState st = prob.start();
  for (const int a : {int(T_up), int(T_up), int(P1_up), int(P1_down), int(P1_up)}) {
    st = prob.apply(st, a);
    c = {st.p, st.t, prob.pressures_psi(st), prob.tension_n(st), a};
    seen.push_back(world.execute(c).theta_rad);
  }
  EXPECT_EQ(seen[2], seen[4]);  // P1+ again: the same angles (no redraw)
  const Joints k = ideal_stiffness(s.finger, c.p_psi).cwiseProduct(f);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(seen[4][j] - s.finger.neutral_rad[j], s.finger.moment_arm_mm[j] * c.t_n / k[j], 1e-12);  // Eq. 1

  // The oracle is a lower bound: no planner that does not know the draw does better on it.
  for (const char* grasp : {"pinch.yaml", "wrap.yaml"})
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      Scenario t = shipped(grasp);
      t.plant.noise = PlantNoise::per_episode;
      t.finger.sigma = 0.1;
      t.planner.seed = seed;
      Joints drawn;
      const PlanResult oracle = plan_oracle(t, &drawn), run = plan_mcts(t);
      EXPECT_EQ(oracle.method, "oracle");
      EXPECT_EQ(drawn, episode_stiffness_factors(0.1, Rng::derive(seed, streams::kQuasiStaticWorld), 3));
      if (oracle.status != PlanStatus::reached || run.status != PlanStatus::reached) continue;
      EXPECT_GE(run.total().positive_work, oracle.total().positive_work - 1e-9) << grasp << " seed " << seed;
      // Walking the oracle's actions in that world costs what the oracle says.
      QuasiStaticWorld w(nominal_belief(t), Rng::derive(seed, streams::kQuasiStaticWorld), PlantNoise::per_episode);
      std::vector<int> actions;
      for (size_t i = 1; i < oracle.trace.size(); ++i) actions.push_back(oracle.trace[i].action);
      ReplayPlanner replay(actions);
      NominalModel none(3);
      Stop stop;
      const LoopResult lr = run_loop(w, nominal_belief(t), none, replay, stop);
      EXPECT_EQ(lr.status, PlanStatus::reached);
      EXPECT_NEAR(lr.steps.back().cumulative.positive_work, oracle.total().positive_work, 1e-9);
    }
}

TEST(PerEpisode, OptimalNamesTheOracleAndTheDraw) {
  const CliRun r = cli("optimal " + model("pinch.yaml") + " --sigma 0.1 --plant-noise per_episode --seed 4");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("method           oracle"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sigma 0.1 per episode, seed 4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("the world's error for seed 4: K x "), std::string::npos) << r.output;
  const CliRun bad = cli("plan " + model("pinch.yaml") + " --plant-noise sometimes");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--plant-noise"), std::string::npos) << bad.output;
}
