// The decision problem (finger_problem.h): the 8 actions and their bounds, keys, the goal test and
// its closed-form probability under noise, the noise-aware rollout target, free reversals.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "fixture.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/equilibrium.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario pinch() { return shipped("pinch.yaml"); }
}  // namespace

TEST(Actions, NoneLeavesTheBoundsAtTheStart) {
  const FingerProblem prob(nominal_belief(pinch()));
  const FingerState s = prob.start();
  for (int a : {P1_up, P2_up, P3_up, T_up}) EXPECT_TRUE(prob.available(s, a)) << action_name(a, 3);
  for (int a : {P1_down, P2_down, P3_down, T_down}) EXPECT_FALSE(prob.available(s, a)) << action_name(a, 3);
}

TEST(Actions, NoneLeavesTheBoundsAtTheTop) {
  const FingerProblem prob(nominal_belief(pinch()));
  EXPECT_EQ(prob.pressure_steps(0), 20);  // 5 psi / 0.25 psi
  EXPECT_EQ(prob.tension_steps(), 150);  // 150 N / 1 N
  const FingerState s{{20, 20, 20}, 150, Eigen::Vector3d::Zero()};
  for (int a : {P1_up, P2_up, P3_up, T_up}) EXPECT_FALSE(prob.available(s, a)) << action_name(a, 3);
  for (int a : {P1_down, P2_down, P3_down, T_down}) EXPECT_TRUE(prob.available(s, a)) << action_name(a, 3);
}

TEST(Actions, RandomWalkStaysInsideAndChangesOneControlByOneStep) {
  const FingerProblem prob(nominal_belief(pinch()));
  Rng rng(11);
  FingerState s = prob.start();
  for (int i = 0; i < 20000; ++i) {
    int a;
    do a = rng.below(8);
    while (!prob.available(s, a));
    StepCost c;
    const FingerState n = prob.step_ideal(s, a, c);
    const Joints p = prob.pressures_psi(n);
    ASSERT_GE(p.minCoeff(), 0.0);
    ASSERT_LE(p.maxCoeff(), 5.0);
    ASSERT_GE(prob.tension_n(n), 0.0);
    ASSERT_LE(prob.tension_n(n), 150.0);
    int changed = 0;
    for (int j = 0; j < 3; ++j) changed += std::abs(n.p[j] - s.p[j]);
    changed += std::abs(n.t - s.t);
    ASSERT_EQ(changed, 1);
    ASSERT_EQ(prob.successor_key(s, a), prob.key(n));
    ASSERT_GE(c.positive_work, 0.0);
    ASSERT_GE(c.positive_work, c.eq2 - 1e-12);  // clamping only ever removes negative parts
    s = n;
  }
}

TEST(Actions, KeysAreDistinctPerLatticePoint) {
  Scenario sc = pinch();
  sc.problem.pressure_step_psi = 1.0;
  sc.problem.tension_step_n = 10.0;
  const FingerProblem prob(nominal_belief(sc));
  std::set<uint64_t> keys;
  for (int a = 0; a <= 5; ++a)
    for (int b = 0; b <= 5; ++b)
      for (int c = 0; c <= 5; ++c)
        for (int t = 0; t <= 15; ++t) keys.insert(prob.key_of({a, b, c}, t));
  EXPECT_EQ(keys.size(), 6u * 6 * 6 * 16);
}

TEST(Goal, ToleranceIsOneDegreeOnEveryJoint) {
  const Scenario sc = pinch();
  const FingerProblem prob(nominal_belief(sc));
  FingerState s;
  s.dtheta = sc.goal.angles_rad - sc.finger.neutral_rad + Eigen::Vector3d(deg2rad(0.99), -deg2rad(0.99), 0);
  EXPECT_TRUE(prob.is_goal(s));
  s.dtheta[2] += deg2rad(1.01);
  EXPECT_FALSE(prob.is_goal(s));
}

TEST(GoalProbability, MatchesMonteCarloOfTheNoisyGoalTest) {
  Scenario s;
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(50), 0, 0);
  s.goal.angles_rad = Eigen::Vector3d(deg2rad(85), deg2rad(25), deg2rad(20));
  s.finger.sigma = 0.1;
  const FingerProblem prob(nominal_belief(s));
  const FingerState at{{0, 5, 9}, 60, Eigen::Vector3d::Zero()};
  Rng rng(3);
  const int n = 400000;
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    FingerState x = at;
    x.dtheta = deflection(noisy_stiffness(s.finger, prob.pressures_psi(at), rng), s.finger.moment_arm_mm,
                          prob.tension_n(at));
    hits += prob.is_goal(x);
  }
  const double p = prob.goal_probability(at), mc = static_cast<double>(hits) / n;
  EXPECT_GT(p, 0.01);
  EXPECT_NEAR(mc, p, 4 * std::sqrt(p * (1 - p) / n));
  // σ = 0: the probability is the deterministic goal test.
  s.finger.sigma = 0;
  const FingerProblem exact(nominal_belief(s));
  EXPECT_EQ(exact.goal_probability(at), exact.ideal_is_goal(at.p, at.t) ? 1.0 : 0.0);
  EXPECT_EQ(exact.goal_probability(FingerState{}), 0.0);
}

// The noise-aware rollout target (experimental.noise_aware_target): the lattice point minimising its
// monotone path's replayed cost plus (1 − p)/p redraws, each the replayed T+ back onto it, p its
// closed-form goal probability — found by brute force over every lattice point; the default policy
// walks to it; without noise, or with the key off, it is the noise-free target.
TEST(Target, UnderNoiseTheRolloutsHeadForThePointCheapestWithItsRedraws) {
  for (const char* g : {"pinch", "wrap"})
    for (const double sigma : {0.05, 0.10}) {
      Scenario sc = shipped(std::string(g) + ".yaml");
      sc.finger.sigma = sigma;
      sc.planner.experimental.noise_aware_target = true;
      const FingerProblem prob(nominal_belief(sc));
      double best = INFINITY;
      FingerState arg;
      StepCost c;
      for (int a = 0; a <= prob.pressure_steps(0); ++a)
        for (int b = 0; b <= prob.pressure_steps(0); ++b)
          for (int d = 0; d <= prob.pressure_steps(0); ++d) {
            FingerState x;
            x.p = {a, b, d};
            // The monotone path's cost in closed form, checked below by replay at the optimum.
            double pump = 0;
            for (int i : x.p) pump += prob.gamma() * std::pow(prob.pressure_step_psi(), 2) * i * (i - 1) / 2.0;
            for (int t = 1; t <= prob.tension_steps(); ++t) {
              x.t = t;
              const double p = prob.goal_probability(x);
              if (p < 1e-6) continue;
              const Joints k = prob.stiffness(x);
              double tendon = 0, back = 0;
              for (int j = 0; j < 3; ++j) {
                const double r = prob.finger().moment_arm_mm[j], dt = prob.tension_step_n();
                tendon += r * r * dt * dt * t * (t - 1.0) / (2 * k[j]);
                back += r * r * dt * dt * (t - 1.0) / k[j];
              }
              const double score = pump + tendon + (1 / p - 1) * back;
              if (score < best) best = score, arg = x;
            }
          }
      const auto& rt = prob.rollout_target();
      ASSERT_TRUE(rt.exists);
      // Joint goal probabilities below 0.01 are not searched: the brute force agrees where it matters.
      EXPECT_EQ(rt.p, arg.p) << g << " " << sigma;
      EXPECT_EQ(rt.t, arg.t) << g << " " << sigma;
      // The replayed T+ back onto it is the redraw's price, and the default policy walks there.
      FingerState s = prob.start();
      for (int n = 0; n < 400 && !s.same_controls(arg); ++n) s = prob.step_ideal(s, prob.greedy_action(s), c);
      ASSERT_TRUE(s.same_controls(arg)) << g << " " << sigma;
      FingerState off = prob.step_ideal(s, T_down, c);
      EXPECT_EQ(c.positive_work, 0.0);
      prob.step_ideal(off, T_up, c);
      double back = 0;
      for (int j = 0; j < 3; ++j)
        back += std::pow(prob.finger().moment_arm_mm[j] * prob.tension_step_n(), 2) * (arg.t - 1.0) / prob.stiffness(arg)[j];
      EXPECT_NEAR(c.positive_work, back, 1e-9 * back) << g << " " << sigma;
      // The pinch: not the noise-free optimum's pressures.
      if (std::string(g) == "pinch") {
        EXPECT_NE(rt.p, prob.target().p) << sigma;
      }
      sc.planner.experimental.noise_aware_target = false;
      const FingerProblem fixed(nominal_belief(sc));
      EXPECT_EQ(fixed.rollout_target().p, fixed.target().p);
      EXPECT_EQ(fixed.rollout_target().t, fixed.target().t);
      sc.planner.experimental.noise_aware_target = true;
      sc.finger.sigma = 0;
      const FingerProblem quiet(nominal_belief(sc));
      EXPECT_EQ(quiet.rollout_target().p, quiet.target().p);
      EXPECT_EQ(quiet.rollout_target().t, quiet.target().t);
    }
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

TEST(PlantTerms, TheProblemStepsOnTheBalanceAndDrawsItsNoiseOnIt) {
  Scenario s = pinch();
  s.plant.medium = Medium::air;
  s.plant.stiffening_at_90deg = 0.5;
  s.finger.sigma = 0.1;
  const Belief b = nominal_belief(s);
  const FingerProblem prob(b);
  ASSERT_TRUE(prob.has_statics());
  // Noise-free: the lattice point's balance, solved once and kept.
  const JointIndices p{0, 4, 9};
  const Equilibrium e = solve_equilibrium(b.finger, prob.pressures_psi(FingerState{p, 60, {}}), 60.0, Joints::Ones(3));
  ASSERT_TRUE(e.converged);
  EXPECT_LT((prob.ideal_dtheta(p, 60) - e.dtheta_rad).cwiseAbs().maxCoeff(), 1e-12);
  // A noisy step: its deflection balances the drawn stiffness (the K it returns is the map's × f).
  Rng rng(7);
  FingerState x{p, 59, prob.ideal_dtheta(p, 59)};
  Joints k;
  const FingerState y = prob.draw_step(x, T_up, rng, k);
  const Joints factors = k.cwiseQuotient(prob.stiffness(y));
  EXPECT_GT((factors - Joints::Ones(3)).cwiseAbs().maxCoeff(), 1e-3);
  const Joints g = gravity_torque_nmm(b.finger, b.finger.neutral_rad + y.dtheta);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(knuckle_torque_nmm(b.finger, j, prob.pressures_psi(y)[j], y.dtheta[j], factors[j]), 60.0 + g[j], 1e-7);
  // A root-sampling particle keeps the terms, at its own stiffness.
  const FingerProblem particle = prob.with_stiffness_factor(Eigen::Vector3d(0.9, 1.0, 1.1));
  ASSERT_TRUE(particle.has_statics());
  const Equilibrium scaled = solve_equilibrium(b.finger, prob.pressures_psi(FingerState{p, 60, {}}), 60.0,
                                               Eigen::Vector3d(0.9, 1.0, 1.1));
  EXPECT_LT((particle.ideal_dtheta(p, 60) - scaled.dtheta_rad).cwiseAbs().maxCoeff(), 1e-10);
  // The start is the balance at P = 0, T = 0: in air the links' weight bends the finger (degrees).
  EXPECT_GT(prob.start().dtheta.cwiseAbs().maxCoeff(), 1.0 * M_PI / 180);
  EXPECT_LT((prob.start().dtheta - prob.ideal_dtheta(JointIndices{}, 0)).cwiseAbs().maxCoeff(), 1e-15);
  // A target exists, and the goal's miss says so (≤ 0 exactly when reachable, as under Eq. 1).
  ASSERT_TRUE(prob.target().exists);
  EXPECT_LE(prob.goal_miss_rad(), 0);
}

// Without noise a search's goal is the goal test itself on the balance, as target() was checked: the
// per-joint tables (each joint alone, the weight's torque at the goal pose) are only a guide, and at
// the tolerance's edge they can say 0 at the target (here a sealed pinch at one stiffness draw; a run
// at such a draw never saw a goal in its searches and wandered to the step cap).
TEST(PlantTerms, WithoutNoiseTheGoalProbabilityIsTheGoalTestOnTheBalance) {
  Scenario s = pinch();
  s.plant.sealed_psi_per_deg = 0.02;
  const FingerProblem prob = FingerProblem(nominal_belief(s)).with_stiffness_factor(Eigen::Vector3d(1.0493, 1.1583, 1.0607));
  ASSERT_TRUE(prob.has_statics());
  ASSERT_TRUE(prob.target().exists);
  const FingerProblem::Target& tg = prob.target();
  EXPECT_EQ(prob.goal_probability(FingerState{tg.p, tg.t, prob.ideal_dtheta(tg.p, tg.t)}), 1.0);
  int goals = 0;
  for (int a = -2; a <= 2; ++a)
    for (int b = -2; b <= 2; ++b)
      for (int c = -2; c <= 2; ++c)
        for (int t = tg.t - 3; t <= tg.t + 3; ++t) {
          const JointIndices p{tg.p[0] + a, tg.p[1] + b, tg.p[2] + c};
          if (p[0] < 0 || p[1] < 0 || p[2] < 0 || p[0] > prob.pressure_steps(0) || p[1] > prob.pressure_steps(1) ||
              p[2] > prob.pressure_steps(2) || t < 0 || t > prob.tension_steps())
            continue;
          const FingerState x{p, t, prob.ideal_dtheta(p, t)};
          EXPECT_EQ(prob.goal_probability(x), prob.is_goal(x) ? 1.0 : 0.0) << p[0] << " " << p[1] << " " << p[2] << " " << t;
          goals += prob.is_goal(x);
        }
  EXPECT_GE(goals, 1);
}
