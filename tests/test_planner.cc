// The planner against the exact lattice optimum, its statuses, and its determinism.
#include <gtest/gtest.h>

#include <chrono>
#include <set>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/loop/loop.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/planners/root_sampling.h"
#include "knuckle/records/trace.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/planners/replay_planner.h"
#include "knuckle/worlds/quasi_static_world.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario grasp(const std::string& name) { return shipped(name + ".yaml"); }

void expect_consistent(const FingerProblem& prob, const PlanResult& r) {
  double eq2 = 0, pw = 0;
  for (size_t i = 1; i < r.trace.size(); ++i) {
    eq2 += r.trace[i].cost.eq2;
    pw += r.trace[i].cost.positive_work;
    EXPECT_NEAR(r.trace[i].cumulative.eq2, eq2, 1e-9);
    EXPECT_NEAR(r.trace[i].cumulative.positive_work, pw, 1e-9);
  }
  if (r.status == PlanStatus::reached) {
    const TraceRow& f = r.trace.back();
    EXPECT_LE((f.theta_rad - prob.goal().angles_rad).cwiseAbs().maxCoeff(), prob.goal().tolerance_rad + 1e-12);
  }
}
}  // namespace

class PlannerGrasp : public ::testing::TestWithParam<const char*> {};

TEST_P(PlannerGrasp, ReachesWithinTwoPercentOfTheExactOptimumAtSigmaZero) {
  const Scenario s = grasp(GetParam());
  const PlanResult opt = plan_optimal(s);
  ASSERT_EQ(opt.status, PlanStatus::reached);
  for (uint64_t seed : {1, 2, 3}) {
    Scenario t = s;
    t.planner.seed = seed;
    const PlanResult r = plan_mcts(t);
    ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
    // The target is 1.10 × the optimum (docs/results.md, "Figures"); the design does much better,
    // so hold it to that.
    EXPECT_LE(r.total().positive_work, 1.02 * opt.total().positive_work);
    EXPECT_LE(r.steps(), opt.steps() + 4);  // no wandering
    EXPECT_EQ(r.pressure_reversals, 0);
    expect_consistent(FingerProblem(nominal_belief(t)), r);
  }
  expect_consistent(FingerProblem(nominal_belief(s)), opt);
}

TEST_P(PlannerGrasp, ReachesUnderTenPercentStiffnessNoise) {
  Scenario s = grasp(GetParam());
  s.finger.sigma = 0.10;
  int reached = 0;
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    s.planner.seed = seed;
    const PlanResult r = plan_mcts(s);
    reached += r.status == PlanStatus::reached;
    expect_consistent(FingerProblem(nominal_belief(s)), r);
  }
  EXPECT_GE(reached, 5);
}

INSTANTIATE_TEST_SUITE_P(Grasps, PlannerGrasp, ::testing::Values("pinch", "wrap"));

TEST(Planner, SameSeedGivesTheIdenticalTrace) {
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.10;
  s.planner.seed = 42;
  const PlanResult a = plan_mcts(s), b = plan_mcts(s);
  // The CSV holds every control, angle and cost to 9 significant digits; plan_s is wall time.
  auto without_time = [](PlanResult r) {
    for (auto& row : r.trace) row.plan_s = 0;
    return trace_csv(r);
  };
  EXPECT_EQ(without_time(a), without_time(b));
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (size_t i = 0; i < a.trace.size(); ++i) EXPECT_EQ(a.trace[i].theta_rad, b.trace[i].theta_rad);
}

TEST(Planner, DifferentSeedsUnderNoiseGiveDifferentTraces) {
  Scenario s = grasp("wrap");
  s.finger.sigma = 0.10;
  s.planner.seed = 1;
  const PlanResult a = plan_mcts(s);
  s.planner.seed = 2;
  const PlanResult b = plan_mcts(s);
  EXPECT_NE(trace_csv(a), trace_csv(b));
}

TEST(Planner, SampledNoiseModelAlsoPlansAndIsSeeded) {
  Scenario s = grasp("pinch");
  s.planner.mcts.noise = NoiseModel::sampled;
  const PlanResult r = plan_mcts(s);  // σ = 0: sampling changes nothing
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_NEAR(r.total().positive_work, plan_optimal(s).total().positive_work, 1e-9);
}

TEST(Planner, UnreachableNeutralIsReportedAtOnce) {
  Scenario s = grasp("pinch");
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(25), 0, 0);
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r = plan_mcts(s);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.status, PlanStatus::unreachable);
  EXPECT_NE(r.reason.find("K_max/K_min"), std::string::npos) << r.reason;
  EXPECT_EQ(r.steps(), 0);
  EXPECT_LT(secs, 1.0);  // a verdict, not a 100 s wait (a bound, not a benchmark)
  EXPECT_EQ(plan_optimal(s).status, PlanStatus::unreachable);
}

TEST(Planner, GoalOffTheLatticeIsUnreachableWithTheReason) {
  // Reachable with continuous controls, but with 2.5 psi steps no pressure lattice value puts the
  // middle joint within a 0.1° band for any tension that also fits the other joints.
  Scenario s = grasp("pinch");
  s.problem.pressure_step_psi = 2.5;
  s.goal.tolerance_rad = deg2rad(0.1);
  const PlanResult r = plan_mcts(s);
  ASSERT_EQ(r.status, PlanStatus::unreachable);
  EXPECT_NE(r.reason.find("lattice"), std::string::npos) << r.reason;
}

TEST(Planner, PrintedEq2MakesThePlannerFarmPressureCycles) {
  // docs/DESIGN.md §2: minimising the signed Eq. 2 rewards releasing pressure. The planner is not
  // changed for it; it is measured (`knuckle bench` reports the figures).
  Scenario s = grasp("pinch");
  s.problem.cost = CostMode::eq2;
  s.planner.step_cap = 300;
  const PlanResult r = plan_mcts(s);
  EXPECT_GT(r.pressure_reversals, 10);
  EXPECT_LT(r.total().eq2, 0.0);
}

TEST(Planner, AFreeReversalIsOneWhoseStepsBothCostNothing) {
  // Eq. 2 charges the pump γ P_{i−1} ΔP and the tendon Σ (Δθ_i − Δθ_{i−1}) K_i Δθ_{i−1}: at T = 0
  // a pressure step up from 0 and its release are free, and so are T 0 → 1 and back; a step up
  // from ΔP costs γ ΔP² = 1.25 N·mm, and a tension step under tension costs tendon work.
  const FingerProblem prob(nominal_belief(grasp("pinch")));
  FingerState at0;  // P = 0, T = 0
  EXPECT_TRUE(prob.is_free_reversal(at0, P1_up));
  EXPECT_TRUE(prob.is_free_reversal(at0, T_up));
  FingerState p1 = at0;
  p1.p[0] = 1;
  EXPECT_FALSE(prob.is_free_reversal(p1, P1_up));
  EXPECT_TRUE(prob.is_free_reversal(p1, P1_down));  // 0.25 → 0 → 0.25 psi: release and first step free
  FingerState t5 = at0;
  t5.t = 5;
  EXPECT_FALSE(prob.is_free_reversal(t5, T_up));
  EXPECT_FALSE(prob.is_free_reversal(t5, T_down));
  EXPECT_FALSE(prob.is_free_reversal(at0, P1_down)) << "not available";
}

TEST(Planner, NeverReturnsToAZeroTensionPointItStoodOn) {
  // Nothing can be gained by coming back to a T = 0 lattice point (Δθ = 0 there whatever
  // the stiffness), so the planner does not; with positive work a run has no free reversal.
  for (const char* g : {"pinch", "wrap"})
    for (const PlantNoise noise : {PlantNoise::per_action, PlantNoise::per_episode})
      for (uint64_t seed = 1; seed <= 4; ++seed) {
        Scenario s = grasp(g);
        s.finger.sigma = 0.10;
        s.finger.neutral_rad[0] = deg2rad(45);
        s.plant.noise = noise;
        s.planner.seed = seed;
        const PlanResult r = plan_mcts(s);
        // Per episode a run may end in a limit cycle under tension or on a draw that leaves no goal
        // (the bench's per-episode block); neither is dithering at a free state.
        if (noise == PlantNoise::per_action) {
          EXPECT_EQ(r.status, PlanStatus::reached) << g << " seed " << seed;
        }
        EXPECT_EQ(r.free_reversals, 0) << g << " seed " << seed;
        std::set<std::array<double, 3>> at_zero;
        for (const TraceRow& row : r.trace)
          if (row.t_n == 0) {
            EXPECT_TRUE(at_zero.insert({row.p_psi[0], row.p_psi[1], row.p_psi[2]}).second)
                << g << " seed " << seed << " step " << row.step;
          }
      }
}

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
  const Eigen::Vector3d f = episode_stiffness_factors(0.1, world_seed);
  EXPECT_GT((f - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff(), 0.01);  // a real draw
  // The world shows Eq. 1 with K × f at every step, the same on every visit of a lattice point.
  QuasiStaticWorld world(nominal_belief(s), world_seed, PlantNoise::per_episode);
  EXPECT_EQ(world.stiffness_factors(), f);
  const FingerProblem prob(nominal_belief(s));
  world.start();
  Controls c;
  std::vector<Eigen::Vector3d> seen;
  FingerState st = prob.start();
  for (const int a : {int(T_up), int(T_up), int(P1_up), int(P1_down), int(P1_up)}) {
    st = prob.apply(st, a);
    c = {st.p, st.t, prob.pressures_psi(st), prob.tension_n(st), a};
    seen.push_back(world.execute(c).theta_rad);
  }
  EXPECT_EQ(seen[2], seen[4]);  // P1+ again: the same angles (no redraw)
  const Eigen::Vector3d k = ideal_stiffness(s.finger, c.p_psi).cwiseProduct(f);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(seen[4][j] - s.finger.neutral_rad[j], s.finger.moment_arm_mm[j] * c.t_n / k[j], 1e-12);  // Eq. 1

  // The oracle is a lower bound: no planner that does not know the draw does better on it.
  for (const char* grasp : {"pinch.yaml", "wrap.yaml"})
    for (uint64_t seed = 1; seed <= 4; ++seed) {
      Scenario t = shipped(grasp);
      t.plant.noise = PlantNoise::per_episode;
      t.finger.sigma = 0.1;
      t.planner.seed = seed;
      Eigen::Vector3d drawn;
      const PlanResult oracle = plan_oracle(t, &drawn), run = plan_mcts(t);
      EXPECT_EQ(oracle.method, "oracle");
      EXPECT_EQ(drawn, episode_stiffness_factors(0.1, Rng::derive(seed, streams::kQuasiStaticWorld)));
      if (oracle.status != PlanStatus::reached || run.status != PlanStatus::reached) continue;
      EXPECT_GE(run.total().positive_work, oracle.total().positive_work - 1e-9) << grasp << " seed " << seed;
      // Walking the oracle's actions in that world costs what the oracle says.
      QuasiStaticWorld w(nominal_belief(t), Rng::derive(seed, streams::kQuasiStaticWorld), PlantNoise::per_episode);
      std::vector<int> actions;
      for (size_t i = 1; i < oracle.trace.size(); ++i) actions.push_back(oracle.trace[i].action);
      ReplayPlanner replay(actions);
      NominalModel none;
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

// Root sampling (root_sampling.h). Its particles are the belief's: K0 scaled by
// factors spread as the belief's sd, each showing the root's reading at the root's controls; with a
// belief all but sure the search is certainty equivalence's, action and value; and a run is seeded.
TEST(RootSampling, ParticlesSpreadAsTheBeliefAndAgreeWithTheRoot) {
  Scenario s = grasp("pinch");
  Belief b = nominal_belief(s);
  b.stiffness_sd = Eigen::Vector3d(0.03, 0.06, 0.10);
  const FingerProblem mean(b);
  FingerState root = mean.observed({4, 2, 0}, 40, mean.finger().neutral_rad + Eigen::Vector3d(0.50, 0.21, 0.07));
  Rng rng(7);
  const ParticleProblem particles(mean, root, 4000, rng);
  for (int j = 0; j < 3; ++j) {
    double sum = 0, sq = 0;
    for (int k = 0; k < particles.size(); ++k) {
      const double f = particles.particle(k).finger().k0_nmm_per_rad[j] / mean.finger().k0_nmm_per_rad[j];
      sum += f, sq += f * f;
    }
    const double m = sum / particles.size(), sd = std::sqrt(sq / particles.size() - m * m);
    EXPECT_NEAR(m, 1.0, 4 * b.stiffness_sd[j] / std::sqrt(4000.0)) << j;
    EXPECT_NEAR(sd, b.stiffness_sd[j], 0.05 * b.stiffness_sd[j]) << j;
  }
  // Each particle, at the root's controls, shows the angles the root observed.
  for (int k = 0; k < 50; ++k) {
    const FingerProblem& q = particles.particle(k);
    const Eigen::Vector3d shown = q.finger().neutral_rad + q.ideal_dtheta(root.p, root.t);
    EXPECT_LT((shown - mean.angles_rad(root)).cwiseAbs().maxCoeff(), 1e-12) << k;
  }
  // The root in a particle's frame: from a root off the model, particle k's step is the particle's
  // own from that reading (its θ0 already moved by the shift).
  for (int k = 0; k < 5; ++k) {
    particles.begin_iteration(k);
    const FingerProblem& q = particles.particle(k);
    const FingerState own = q.observed(root.p, root.t, mean.angles_rad(root));
    for (int a : {T_up, P2_up, P1_down}) {
      double c1 = 0, c2 = 0;
      const FingerState n1 = particles.step_mean(root, a, c1), n2 = q.step_mean(own, a, c2);
      EXPECT_LT((n1.dtheta - n2.dtheta).cwiseAbs().maxCoeff(), 1e-15) << k << " " << a;
      EXPECT_NEAR(c1, c2, 1e-12) << k << " " << a;
      if (a == T_up)  // the tendon's work is charged from the root's deflection: there the frame tells
        EXPECT_GT(std::fabs(c1 - [&] { double c = 0; q.step_mean(root, a, c); return c; }()), 1e-3)
            << "the mapping must matter here: " << k;
    }
    EXPECT_EQ(particles.is_goal(root), q.is_goal(own));
  }
  particles.begin_iteration(-1);
  // A sure belief (sd 0: every particle is the mean): the root-sampled search is certainty
  // equivalence's, action and value, from a state on the way to the goal (noise-free, so the reading
  // is the model's own). (An sd of 1e-12 already moves K0 enough to break the tree's exact ties.)
  b.stiffness_sd = Eigen::Vector3d::Zero();
  const FingerProblem sure(b);
  FingerState x = sure.start();
  for (int a : {P1_up, P1_up, T_up, T_up, T_up}) {
    StepCost c;
    x = sure.step_ideal(x, a, c);
  }
  Rng draws(3);
  const ParticleProblem one(sure, x, 16, draws);
  MctsSettings m = s.planner.mcts;
  Mcts<FingerProblem> ce(sure, m, 11);
  Mcts<ParticleProblem> rs(one, m, 11);
  const SearchStats a = ce.search(x), r = rs.search(x);
  EXPECT_EQ(a.action, r.action);
  EXPECT_EQ(a.root_value, r.root_value);
  EXPECT_EQ(a.nodes, r.nodes);
}

TEST(RootSampling, APerEpisodeRunIsSeededAndReaches) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.1;
  s.planner.seed = 2;
  s.planner.experimental.root_particles = 8;
  const PlanResult r1 = plan_mcts(s), r2 = plan_mcts(s);
  ASSERT_EQ(r1.status, PlanStatus::reached);
  ASSERT_EQ(r1.steps(), r2.steps());
  for (int i = 1; i <= r1.steps(); ++i) EXPECT_EQ(r1.trace[i].action, r2.trace[i].action) << i;
  EXPECT_EQ(r1.total().positive_work, r2.total().positive_work);
  EXPECT_EQ(r1.free_reversals, 0);
  s.planner.experimental.root_particles = 0;  // certainty equivalence: another run
  EXPECT_NE(plan_mcts(s).total().positive_work, r1.total().positive_work);
}

// The probe opens a run and ends for good at the first step a search chooses: a later return to
// P = 0 under the cap, the belief still unsure, is searched like any other root.
TEST(Probe, ItEndsForTheRunAtTheFirstSearchedStep) {
  Belief b = nominal_belief(grasp("pinch"));
  b.stiffness_sd = Eigen::Vector3d(0.1, 0.1, 0.1);
  const FingerProblem prob(b);
  MctsPlanner planner(grasp("pinch").planner.mcts, 1, /*reuse_tree=*/false, {0.02, 10.0}, {0.1 * M_PI / 180});
  FingerState root = prob.start();
  for (int step = 0; step < 3; ++step) {
    const SearchStats st = planner.choose(prob, root, step, {});
    EXPECT_TRUE(st.probe) << step;
    EXPECT_EQ(st.action, T_up) << step;
    EXPECT_EQ(st.iterations, 0) << step;
    root = prob.apply(root, T_up);
  }
  FingerState pressed = root;
  pressed.p[2] = 1;
  EXPECT_FALSE(planner.choose(prob, pressed, 3, {}).probe);  // a pressurised root: the search
  const SearchStats back = planner.choose(prob, root, 4, {});  // P = 0 again, T = 3 N, sd 0.1
  EXPECT_FALSE(back.probe);
  EXPECT_GT(back.iterations, 0);
  // A new run (step 0) probes again; a sure belief never does.
  EXPECT_TRUE(planner.choose(prob, prob.start(), 0, {}).probe);
  b.stiffness_sd.setZero();
  const FingerProblem sure(b);
  EXPECT_FALSE(planner.choose(sure, sure.start(), 0, {}).probe);
}

// Holding the course acts only under a belief without transition noise: a belief that assumes
// per-action noise (belief.sigma 0.05) in a world that has none (every step exactly as predicted)
// reverses on purpose to redraw its goal test, hundreds of times here, with the rule on or off.
// (With the noise-free step costs: the expected ones end that dithering, next test.)
TEST(Loop, HoldingTheCourseLeavesANoisyBeliefAlone) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;  // finger.sigma 0: the world is Eq. 1 exactly
  s.belief.sigma = 0.05;
  s.planner.expected_step_costs = false;
  const PlanResult on = plan_mcts(s);
  s.planner.undo_surprise_deg = 0;
  const PlanResult off = plan_mcts(s);
  EXPECT_GT(on.reversals, 100);
  ASSERT_EQ(on.steps(), off.steps());
  for (int i = 1; i <= on.steps(); ++i) ASSERT_EQ(on.trace[i].action, off.trace[i].action) << i;
  for (int i = 1; i <= on.steps(); ++i)  // the world did what the belief's Eq. 1 said
    ASSERT_LT((on.trace[i].theta_rad - on.trace[i].theta_pred_rad).cwiseAbs().maxCoeff(), 1e-9) << i;
}

// The same noisy belief with the expected step costs (the default): a step off the target and back
// costs what the draws make it cost, so the planner no longer redraws a test that cannot change
// for ever (it went to the step cap, 521 reversals) but walks the optimum.
TEST(Loop, ANoisyBeliefWithExpectedStepCostsDoesNotDitherInANoiseFreeWorld) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;
  s.belief.sigma = 0.05;
  ASSERT_TRUE(s.planner.expected_step_costs);
  const PlanResult r = plan_mcts(s);
  ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
  EXPECT_EQ(r.reversals, 0);
  EXPECT_NEAR(r.total().positive_work, plan_optimal(s).total().positive_work, 1e-9);
}

namespace {
// An estimate that says the finger sits `b` off Eq. 1 (a sag), and a planner that records its roots.
class FixedOffset final : public Estimator {
 public:
  FixedOffset(Eigen::Vector3d b, bool model_frame) : b_(std::move(b)), model_frame_(model_frame) {}
  void observe(const Eigen::Vector3d&, double, const Eigen::Vector3d&, bool) override {}
  Eigen::Vector3d offset_rad() const override { return b_; }
  Eigen::Vector3d stiffness_factor() const override { return Eigen::Vector3d::Ones(); }
  bool root_in_model_frame() const override { return model_frame_; }
  const char* name() const override { return "fixed offset"; }

 private:
  Eigen::Vector3d b_;
  bool model_frame_;
};
class RootSpy final : public Planner {
 public:
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline&) override {
    seen.push_back(prob.angles_rad(root));
    deflection.push_back(root.dtheta);
    SearchStats st;
    st.action = step < 3 ? int(T_up) : -1;
    return st;
  }
  std::vector<Eigen::Vector3d> seen, deflection;
};
}  // namespace

// Where the planner's root stands (Estimator::root_in_model_frame): in the model's frame its angles
// are what the world showed and its deflection is taken from the corrected neutral pose (θ0 + the
// offset), as the model's are; in the world's frame its deflection is the world's, the offset in it.
TEST(Loop, TheRootIsTheReadingInTheFrameTheEstimatorAsksFor) {
  const Scenario s = grasp("pinch");
  const Belief nominal = nominal_belief(s);
  const Eigen::Vector3d b(0.01, -0.02, 0.005);  // rad
  for (const bool model_frame : {true, false}) {
    QuasiStaticWorld world(nominal, 1, PlantNoise::per_episode);
    FixedOffset est(b, model_frame);
    RootSpy spy;
    Stop stop;
    stop.at_goal = false;
    const LoopResult r = run_loop(world, nominal, est, spy, stop);
    ASSERT_EQ(spy.seen.size(), 4u);
    for (size_t i = 0; i < spy.seen.size(); ++i) {
      const Eigen::Vector3d reading = r.steps[i].theta_rad, world_deflection = reading - s.finger.neutral_rad;
      const Eigen::Vector3d expected = model_frame ? Eigen::Vector3d(world_deflection - b) : world_deflection;
      EXPECT_LT((spy.deflection[i] - expected).cwiseAbs().maxCoeff(), 1e-12) << i << " model frame " << model_frame;
      EXPECT_LT((spy.seen[i] - (model_frame ? reading : Eigen::Vector3d(reading + b))).cwiseAbs().maxCoeff(), 1e-12) << i;
    }
  }
}
