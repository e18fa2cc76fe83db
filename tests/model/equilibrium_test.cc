// The quasi-static balance with the plant's terms (equilibrium.h) against closed forms: Eq. 1 when
// there is no term, a single link under gravity, a stiffening and a sealed knuckle, and the weight's
// torque against the links' centres computed from their positions.
#include <gtest/gtest.h>

#include <cmath>

#include "knuckle/model/equilibrium.h"
#include "knuckle/scenario/belief.h"
#include "fixture.h"
#include "model/model_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// A finger of one knuckle: K0 = 100 N·mm/rad, α = 0.3 /psi, r = 1 mm, link 50 mm, neutral 0.
FingerParams one_link() {
  FingerParams f;
  f.neutral_rad = Joints::Zero(1);
  f.k0_nmm_per_rad = Joints::Constant(1, 100.0);
  f.alpha_per_psi = Joints::Constant(1, 0.3);
  f.tables.resize(1);
  f.moment_arm_mm = Joints::Ones(1);
  f.link_length_mm = Joints::Constant(1, 50.0);
  f.link_radius_mm = Joints::Constant(1, 8.0);
  f.range_min_rad = Joints::Constant(1, -1.0);
  f.range_max_rad = Joints::Constant(1, 2.0);
  f.pressure_max_psi = Joints::Constant(1, 5.0);
  return f;
}

// G_j from first principles: every link's centre from the joint positions, torque w (x_i − X_j).
Joints weight_torque_from_positions(const FingerParams& f, const Joints& theta) {
  const int n = f.knuckles();
  Joints joint_x(n), centre_x(n);
  double x = 0, phi = 0;
  for (int i = 0; i < n; ++i) {
    phi += theta[i];
    joint_x[i] = x;
    centre_x[i] = x + 0.5 * f.link_length_mm[i] * std::cos(phi);
    x += f.link_length_mm[i] * std::cos(phi);
  }
  Joints g = Joints::Zero(n);
  for (int j = 0; j < n; ++j)
    for (int i = j; i < n; ++i) g[j] += f.statics.link_weight_n[i] * (centre_x[i] - joint_x[j]);
  return g;
}

}  // namespace

TEST(Equilibrium, WithoutTermsItIsEq1) {
  const FingerParams f = defaults(50, 0, 0);
  ASSERT_FALSE(f.statics.any());
  for (const double t : {0.0, 30.0, 90.0}) {
    const Joints p = Eigen::Vector3d(0.5, 2.0, 4.75);
    const Joints eq1 = deflection(ideal_stiffness(f, p), f.moment_arm_mm, t);
    const Equilibrium e = solve_equilibrium(f, p, t, Joints::Ones(3));
    ASSERT_TRUE(e.converged);
    EXPECT_LT((e.dtheta_rad - eq1).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_EQ(model_deflection(f, p, t), eq1);  // the same expression, bit for bit
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(joint_equilibrium_rad(f, j, p[j], t, 0.0), eq1[j], 1e-12);
    // Stiffness factors scale it as Eq. 1 does: Δθ / f.
    const Joints factors = Eigen::Vector3d(0.8, 1.0, 1.3);
    EXPECT_LT((solve_equilibrium(f, p, t, factors).dtheta_rad - eq1.cwiseQuotient(factors)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Equilibrium, ASingleLinkUnderGravityBalancesItsWeightAtItsCentre) {
  // K x = r T + w (L / 2) cos x: pick x, then T from it, and solve back.
  FingerParams f = one_link();
  f.statics.link_weight_n = Joints::Constant(1, 0.2);  // N
  const double k = 100.0 * (1 + 0.3 * 2.0);             // at 2 psi
  for (const double x : {0.05, 0.6, 1.4, 1.9}) {         // rad; past 90° the weight extends
    const double t = k * x - 0.2 * 25.0 * std::cos(x);
    if (t < 0) continue;
    const Equilibrium e = solve_equilibrium(f, Joints::Constant(1, 2.0), t, Joints::Ones(1));
    ASSERT_TRUE(e.converged) << x;
    EXPECT_NEAR(e.dtheta_rad[0], x, 1e-10) << "T " << t;
    EXPECT_NEAR(joint_equilibrium_rad(f, 0, 2.0, t, 0.2 * 25.0 * std::cos(x)), x, 1e-10);
  }
  // At T = 0 the link sags by w L / (2 K) to first order: 0.2 · 25 / 160 = 0.03125 rad.
  const Equilibrium sag = solve_equilibrium(f, Joints::Constant(1, 2.0), 0.0, Joints::Ones(1));
  EXPECT_NEAR(sag.dtheta_rad[0], 5.0 * std::cos(sag.dtheta_rad[0]) / k, 1e-10);  // 1e-8 N·mm / K
  EXPECT_NEAR(sag.dtheta_rad[0], 0.03125, 2e-5);
}

TEST(Equilibrium, TheWeightsTorqueIsThatOfTheLinksCentres) {
  FingerParams f = defaults(50, 10, 5);
  f.statics.link_weight_n = Eigen::Vector3d(0.12, 0.07, 0.04);
  for (const Joints& th : {Joints(Eigen::Vector3d(0.2, 0.4, 0.1)), Joints(Eigen::Vector3d(1.6, 0.9, 0.5)),
                           Joints(Eigen::Vector3d(-0.3, 0.0, 1.2))}) {
    EXPECT_LT((gravity_torque_nmm(f, th) - weight_torque_from_positions(f, th)).cwiseAbs().maxCoeff(), 1e-12);
  }
  // And the solved three-link balance leaves every joint's torque at zero, G from the positions.
  const Joints p = Eigen::Vector3d(0, 1.25, 2.25);
  const Equilibrium e = solve_equilibrium(f, p, 60.0, Joints::Ones(3));
  ASSERT_TRUE(e.converged);
  const Joints g = weight_torque_from_positions(f, f.neutral_rad + e.dtheta_rad);
  const Joints k = ideal_stiffness(f, p);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(k[j] * e.dtheta_rad[j], 60.0 * f.moment_arm_mm[j] + g[j], 1e-8);
}

TEST(Equilibrium, AStiffeningAndASealedKnuckleSolveTheirQuadratics) {
  FingerParams f = one_link();
  const double t = 60.0, p = 1.0, k = 100.0 * (1 + 0.3 * p);
  // Stiffening s per 90°: k (1 + s x / (π/2)) x = r T ⇒ (k s / (π/2)) x² + k x − r T = 0.
  f.statics.stiffening_at_90deg = 0.5;
  const double q = k * 0.5 / (M_PI / 2);
  const double x_stiff = (-k + std::sqrt(k * k + 4 * q * t)) / (2 * q);
  EXPECT_NEAR(solve_equilibrium(f, Joints::Constant(1, p), t, Joints::Ones(1)).dtheta_rad[0], x_stiff, 1e-12);
  EXPECT_NEAR(joint_equilibrium_rad(f, 0, p, t, 0.0), x_stiff, 1e-12);
  // Sealed, c psi/rad: K0 (1 + α (P + c x)) x = r T ⇒ K0 α c x² + k x − r T = 0.
  f.statics.stiffening_at_90deg = 0;
  f.statics.sealed_psi_per_deg = 0.02;
  const double c = 0.02 * 180 / M_PI, qs = 100.0 * 0.3 * c;
  const double x_sealed = (-k + std::sqrt(k * k + 4 * qs * t)) / (2 * qs);
  const Equilibrium e = solve_equilibrium(f, Joints::Constant(1, p), t, Joints::Ones(1));
  ASSERT_TRUE(e.converged);
  EXPECT_NEAR(e.dtheta_rad[0], x_sealed, 1e-12);
  // At rest the sealed knuckle holds its fill pressure plus what the bend squeezed into it.
  EXPECT_NEAR(knuckle_pressure_psi(f, Joints::Constant(1, p), e.dtheta_rad)[0], p + c * x_sealed, 1e-12);
  EXPECT_NEAR(knuckle_pressure_psi(f, Joints::Constant(1, p), Joints::Zero(1))[0], p, 0);
  // The torque's slope is its derivative (central difference).
  double slope;
  knuckle_torque_nmm(f, 0, p, 0.4, 1.1, &slope);
  const double h = 1e-6;
  EXPECT_NEAR(slope, (knuckle_torque_nmm(f, 0, p, 0.4 + h, 1.1) - knuckle_torque_nmm(f, 0, p, 0.4 - h, 1.1)) / (2 * h), 1e-5);
}

TEST(Equilibrium, AFailedSolveIsReportedNotReturnedAsAnAnswer) {
  FingerParams f = one_link();
  f.statics.link_weight_n = Joints::Constant(1, 0.2);
  const Joints nan_guess = Joints::Constant(1, std::nan(""));
  const Equilibrium e = solve_equilibrium(f, Joints::Zero(1), 30.0, Joints::Ones(1), &nan_guess);
  EXPECT_FALSE(e.converged);
}

TEST(Equilibrium, ThePlantsTermsAreTheBeliefsWhereTheModelSaysPlant) {
  Scenario s = shipped("pinch.yaml");
  // Under water with gravity (the default) auto keeps Eq. 1; air, stiffening or sealing take the plant's.
  EXPECT_EQ(resolved_belief_model(s), BeliefModel::eq1);
  EXPECT_FALSE(nominal_belief(s).finger.statics.any());
  s.plant.medium = Medium::air;
  EXPECT_EQ(resolved_belief_model(s), BeliefModel::plant);
  const StaticTerms air = nominal_belief(s).finger.statics;
  ASSERT_EQ(air.link_weight_n.size(), 3);
  // A capsule of 50 × 8 mm at 1100 kg/m³: (π r² L + 4/3 π r³) ρ g.
  const double v = M_PI * 0.008 * 0.008 * 0.05 + 4.0 / 3.0 * M_PI * std::pow(0.008, 3);
  EXPECT_NEAR(air.link_weight_n[0], 1100 * v * 9.81, 1e-12);
  s.plant.medium = Medium::water;
  s.belief.model = BeliefModel::plant;  // forced: the links weigh (1100 − 1000) / 1100 of that
  EXPECT_NEAR(nominal_belief(s).finger.statics.link_weight_n[0], 100 * v * 9.81, 1e-12);
  s.plant.gravity = false;
  EXPECT_FALSE(nominal_belief(s).finger.statics.any());  // nothing beyond Eq. 1 left
  s.plant.stiffening_at_90deg = 0.5;
  s.belief.model = BeliefModel::eq1;  // forced back: the planner keeps Eq. 1 on a stiffening plant
  EXPECT_FALSE(nominal_belief(s).finger.statics.any());
  s.belief.model = BeliefModel::automatic;
  EXPECT_EQ(nominal_belief(s).finger.statics.stiffening_at_90deg, 0.5);
  // The scenario's own finger, which the plant reads, never carries them.
  EXPECT_FALSE(s.finger.statics.any());
}
