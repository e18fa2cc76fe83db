// Eq. 2 in both modes on a hand-computed three-step sequence (K0 = 100, α = 0.3, r = 1, γ = 20).
#include <gtest/gtest.h>

#include "knuckle/problem/cost.h"
#include "knuckle/problem/finger_problem.h"

using namespace knuckle;

namespace {
// A: P = (1, 0, 0) psi, T = 10 N → K = (130, 100, 100), Δθ = (10/130, 0.1, 0.1)
// 1. T → 11 N:             tendon (1/130)·130·(10/130) + 2·0.01·100·0.1 = 0.2769231, pumps 0
// 2. P1 → 2 psi (at 11 N): K1 = 160, tendon (11/160 − 11/130)·160·(11/130) = −0.2147929,
//                          pump 20·1·1 = 20           → eq2 19.7852071, positive work 20
// 3. P1 → 1 psi (release): tendon (11/130 − 11/160)·130·(11/160) = 0.1417969,
//                          pump 20·2·(−1) = −40       → eq2 −39.8582031, positive work 0.1417969
const Eigen::Vector3d kA(130, 100, 100), kB(160, 100, 100);
const Eigen::Vector3d dA(10.0 / 130, 0.1, 0.1), d1(11.0 / 130, 0.11, 0.11), d2(11.0 / 160, 0.11, 0.11);
const Eigen::Vector3d p1(1, 0, 0), p2(2, 0, 0);
}  // namespace

TEST(Eq2, HandComputedThreeSteps) {
  const StepCost c1 = step_cost(dA, d1, kA, p1, p1, 20);
  const StepCost c2 = step_cost(d1, d2, kB, p1, p2, 20);
  const StepCost c3 = step_cost(d2, d1, kA, p2, p1, 20);
  EXPECT_NEAR(c1.eq2, 0.2769231, 1e-7);
  EXPECT_NEAR(c1.positive_work, 0.2769231, 1e-7);
  EXPECT_NEAR(c2.eq2, 19.7852071, 1e-7);
  EXPECT_NEAR(c2.positive_work, 20.0, 1e-12);  // the tendon's negative work is not recovered
  EXPECT_NEAR(c3.eq2, -39.8582031, 1e-7);      // a release earns negative cost as printed …
  EXPECT_NEAR(c3.positive_work, 0.1417969, 1e-7);  // … and costs only the tendon's work here
  EXPECT_NEAR(c1.eq2 + c2.eq2 + c3.eq2, -19.7960729, 1e-7);
  EXPECT_NEAR(c1.positive_work + c2.positive_work + c3.positive_work, 20.4187200, 1e-7);
}

TEST(Eq2, FingerProblemStepsReproduceTheHandValues) {
  Scenario s;
  s.problem.pressure_step_psi = 1.0;
  const FingerProblem prob(nominal_belief(s));
  FingerState x{{1, 0, 0}, 10, dA};
  StepCost c;
  x = prob.step_ideal(x, T_up, c);
  EXPECT_NEAR(c.eq2, 0.2769231, 1e-7);
  x = prob.step_ideal(x, P1_up, c);
  EXPECT_NEAR(c.eq2, 19.7852071, 1e-7);
  EXPECT_NEAR(c.positive_work, 20.0, 1e-12);
  x = prob.step_ideal(x, P1_down, c);
  EXPECT_NEAR(c.eq2, -39.8582031, 1e-7);
  EXPECT_NEAR(c.positive_work, 0.1417969, 1e-7);
}

TEST(Eq2, PressureCycleNetsMinusGammaDeltaPSquared) {
  // With a slack tendon, up-then-down from P nets γ P ΔP − γ (P + ΔP) ΔP = −γ ΔP² in eq2 and
  // +γ P ΔP in positive work: the farm docs/DESIGN.md §2 describes.
  const Eigen::Vector3d z = Eigen::Vector3d::Zero(), k(100, 100, 100);
  const Eigen::Vector3d pa(2.0, 0, 0), pb(2.25, 0, 0);
  const StepCost up = step_cost(z, z, k, pa, pb, 20), down = step_cost(z, z, k, pb, pa, 20);
  EXPECT_NEAR(up.eq2 + down.eq2, -20 * 0.25 * 0.25, 1e-12);
  EXPECT_NEAR(up.positive_work + down.positive_work, 20 * 2.0 * 0.25, 1e-12);
}

TEST(Eq2, PositiveWorkClampsTheTendonAsAWhole) {
  // One joint's negative tendon term offsets another's: one motor, so the sum is clamped, not each.
  const Eigen::Vector3d k(100, 100, 100), z = Eigen::Vector3d::Zero();
  const StepCost c = step_cost(Eigen::Vector3d(0.1, 0.1, 0), Eigen::Vector3d(0.2, 0.05, 0), k, z, z, 20);
  // tendon = 0.1·100·0.1 + (−0.05)·100·0.1 = 1.0 − 0.5 = 0.5
  EXPECT_NEAR(c.eq2, 0.5, 1e-12);
  EXPECT_NEAR(c.positive_work, 0.5, 1e-12);
}
