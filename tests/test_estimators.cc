// The estimators on their own (estimator.h): fed Eq. 1 observations of a finger whose truth is
// known, they must find it.
#include <cmath>
#include <stdexcept>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/estimators/offset_filter.h"
#include "knuckle/estimators/stiffness_fit.h"
#include "knuckle/estimators/stiffness_posterior.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/cost.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/io/rng.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/loop/plan.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// The angles a finger shows whose stiffness is `factor` × nominal and whose pose is shifted by
// `offset` (what gravity does), with the stiffness redrawn by σ per observation.
Eigen::Vector3d truth(const FingerParams& f, const Eigen::Vector3d& p, double t, const Eigen::Vector3d& factor,
                      const Eigen::Vector3d& offset, double sigma, Rng& rng) {
  Eigen::Vector3d k = ideal_stiffness(f, p).cwiseProduct(factor);
  for (int j = 0; j < 3; ++j) k[j] *= 1 + sigma * rng.normal();
  return f.neutral_rad + offset + deflection(k, f.moment_arm_mm, t);
}

TEST(OffsetFilter, WithoutNoiseItFollowsTheResidualAtOnce) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d offset(0.03, -0.01, 0.002);
  OffsetFilter est(f, 0.2, 0.0);
  Rng rng(1);
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, Eigen::Vector3d::Ones(), offset, 0, rng), true);
  EXPECT_LT((est.offset_rad() - offset).norm(), 1e-12);
  const Eigen::Vector3d p(1, 2, 3);
  est.observe(p, 40, truth(f, p, 40, Eigen::Vector3d::Ones(), offset, 0, rng), false);
  EXPECT_LT((est.offset_rad() - offset).norm(), 1e-12);
  EXPECT_EQ(est.stiffness_factor(), Eigen::Vector3d::Ones());
}

TEST(OffsetFilter, UnderNoiseItAveragesAndItsVarianceShrinks) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d offset(0.02, 0.01, -0.01), p(1, 1, 1);
  const double sigma = 0.1, t = 50;
  OffsetFilter est(f, 0.0, sigma);  // no drift: the offset is a constant, so the filter averages
  Rng rng(7);
  est.observe(p, t, truth(f, p, t, Eigen::Vector3d::Ones(), offset, sigma, rng), true);
  const Eigen::Vector3d var0 = est.variance();
  for (int k = 0; k < 400; ++k) est.observe(p, t, truth(f, p, t, Eigen::Vector3d::Ones(), offset, sigma, rng), false);
  // One observation's error is σ x ≈ 0.1 × 0.4 rad; 400 of them average to about a 20th of it.
  const Eigen::Vector3d x = deflection(ideal_stiffness(f, p), f.moment_arm_mm, t);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(est.offset_rad()[j], offset[j] + 0.01 * x[j] /* E[1/(1+σε)] − 1 ≈ σ² */, 4 * sigma * x[j] / 20) << j;
    EXPECT_LT(est.variance()[j], var0[j] / 100) << j;
  }
}

TEST(StiffnessFit, ItConvergesToADrawnStiffnessAfterAFewTensionedSteps) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d factor(1.12, 0.91, 1.05), offset(0.01, 0.0, -0.005);
  StiffnessFit est(f);
  Rng rng(3);
  est.observe(Eigen::Vector3d::Zero(), 0, truth(f, Eigen::Vector3d::Zero(), 0, factor, offset, 0, rng), true);
  // A pinch-like path: pressures first, then the tension in steps of 5 N.
  const Eigen::Vector3d p(0, 1.25, 2.25);
  for (int t = 5; t <= 60; t += 5) est.observe(p, t, truth(f, p, t, factor, offset, 0, rng), false);
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(est.stiffness_factor()[j], factor[j], 0.01 * factor[j]) << j;
    EXPECT_NEAR(est.offset_rad()[j], offset[j], 2e-3) << j;
  }
  // The corrected belief predicts what the finger shows.
  Belief b;
  b.finger = f;
  const Belief c = est.corrected(b);
  EXPECT_LT((joint_angles(c.finger, p, 60) - truth(f, p, 60, factor, offset, 0, rng)).cwiseAbs().maxCoeff(), 2e-3);
}

// Each belief.estimator value builds the estimator it names.
TEST(Estimators, EachValueBuildsTheEstimatorItNames) {
  const Scenario s = shipped("pinch.yaml");
  for (const EstimatorKind k : {EstimatorKind::none, EstimatorKind::offset, EstimatorKind::fit, EstimatorKind::posterior}) {
    const auto e = make_estimator(k, s.planner.offset_drift_deg, s.finger, 0.1, 0.1);
    EXPECT_STREQ(e->name(), to_string(k));
    EXPECT_EQ(e->corrects(), k != EstimatorKind::none) << to_string(k);
  }
  EXPECT_NE(dynamic_cast<NominalModel*>(make_estimator(EstimatorKind::none, 0.2, s.finger, 0).get()), nullptr);
  EXPECT_NE(dynamic_cast<OffsetFilter*>(make_estimator(EstimatorKind::offset, 0.2, s.finger, 0).get()), nullptr);
  EXPECT_NE(dynamic_cast<StiffnessFit*>(make_estimator(EstimatorKind::fit, 0.2, s.finger, 0).get()), nullptr);
  EXPECT_NE(dynamic_cast<StiffnessPosterior*>(make_estimator(EstimatorKind::posterior, 0.2, s.finger, 0, 0.1).get()), nullptr);
  EXPECT_THROW(make_estimator(EstimatorKind::automatic, 0.2, s.finger, 0), std::invalid_argument);
  // An explicit value is what every loop builds, whatever the world's error.
  for (const EstimatorKind k : {EstimatorKind::none, EstimatorKind::offset, EstimatorKind::fit, EstimatorKind::posterior})
    for (const EstimatorLoop loop : {EstimatorLoop::episode, EstimatorLoop::quasi_static, EstimatorLoop::gripper_finger})
      for (const PlantNoise noise : {PlantNoise::per_action, PlantNoise::per_episode})
        EXPECT_EQ(resolve_estimator(k, loop, noise, 0.1, 0.1), k);
}

// What `auto` stands for (resolve_estimator): the rule the four planner flags' defaults made before
// belief.estimator (planner.adapt_stiffness and stiffness_posterior false,
// posterior_under_episode_noise true, offset_under_action_noise false, offset_drift_deg 0.2). In an
// episode: the offset filter at σ = 0, none under per-action noise with a noisy belief, the posterior
// under a per-episode error; in the quasi-static world the same but none under per-action noise
// always; a gripper finger's the offset filter.
TEST(Estimators, AutoIsTheOldDefaultInBothNoiseModes) {
  auto kind = [](EstimatorLoop loop, PlantNoise noise, double belief_sigma, double world_sigma) {
    return std::string(to_string(resolve_estimator(EstimatorKind::automatic, loop, noise, belief_sigma, world_sigma)));
  };
  for (const EstimatorLoop loop : {EstimatorLoop::episode, EstimatorLoop::quasi_static}) {
    const bool eq1 = loop == EstimatorLoop::quasi_static;
    EXPECT_EQ(kind(loop, PlantNoise::per_action, 0, 0), eq1 ? "none" : "offset");
    EXPECT_EQ(kind(loop, PlantNoise::per_action, 0.1, 0.1), "none");
    EXPECT_EQ(kind(loop, PlantNoise::per_action, 0, 0.1), eq1 ? "none" : "offset");  // belief.sigma 0 set
    EXPECT_EQ(kind(loop, PlantNoise::per_episode, 0, 0), "offset");
    EXPECT_EQ(kind(loop, PlantNoise::per_episode, 0, 0.1), "posterior");
    EXPECT_EQ(kind(loop, PlantNoise::per_episode, 0.05, 0.1), "posterior");  // belief.sigma set
  }
  for (const PlantNoise noise : {PlantNoise::per_action, PlantNoise::per_episode})
    EXPECT_EQ(kind(EstimatorLoop::gripper_finger, noise, 0, 0.1), "offset");
  // The runs: auto and the value it stands for are the same run, step for step (Eq. 1 world, both
  // noise modes; the episodes' equality is the shipped scenarios' identity check, docs/planner.md).
  for (const PlantNoise noise : {PlantNoise::per_action, PlantNoise::per_episode}) {
    Scenario s = shipped("pinch.yaml");
    s.plant.noise = noise;
    s.finger.sigma = 0.1;
    s.planner.seed = 3;
    s.planner.mcts.iterations = 60;
    const PlanResult a = plan_mcts(s);
    s.belief.estimator = noise == PlantNoise::per_action ? EstimatorKind::none : EstimatorKind::posterior;
    const PlanResult b = plan_mcts(s);
    ASSERT_EQ(a.steps(), b.steps()) << to_string(noise);
    for (int i = 1; i <= a.steps(); ++i) EXPECT_EQ(a.trace[i].action, b.trace[i].action) << i;
    EXPECT_EQ(a.total().positive_work, b.total().positive_work);
    EXPECT_EQ(a.probe_steps, b.probe_steps);
    EXPECT_EQ(a.probe_steps > 0, noise == PlantNoise::per_episode);  // the posterior probes
  }
}

// The stiffness posterior: fed readings of a drawn stiffness through a noisy sensor, its mean
// converges to the drawn stiffness after a few tensioned steps and its spread shrinks from the
// prior's σ.
TEST(StiffnessPosterior, ItConvergesToADrawnStiffnessAndItsVarianceShrinks) {
  const FingerParams f = shipped("pinch.yaml").finger;
  const Eigen::Vector3d factor(0.88, 1.12, 1.05), offset(0.008, -0.005, 0.003);  // rad: 0.46°, −0.29°, 0.17°
  const double sensor_deg = 0.2, prior = 0.10;
  StiffnessPosterior est(f, prior, sensor_deg, 0.0);  // a fixed offset here (no drift)
  Rng rng(5);
  auto read = [&](const Eigen::Vector3d& p, double t) {
    Eigen::Vector3d th = truth(f, p, t, factor, offset, 0, rng);
    for (int j = 0; j < 3; ++j) th[j] += sensor_deg * M_PI / 180 * rng.normal();
    return th;
  };
  est.observe(Eigen::Vector3d::Zero(), 0, read(Eigen::Vector3d::Zero(), 0), true);
  // At T = 0 nothing is learnt of the stiffness (Δθ = 0 whatever K): the prior stands.
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(est.factor_sd()[j], prior, 0.01) << j;
  const Eigen::Vector3d p(0, 1.25, 2.25);
  Eigen::Vector3d sd_after2;
  for (int t = 5, n = 1; t <= 60; t += 5, ++n) {
    est.observe(p, t, read(p, t), false);
    if (n == 2) sd_after2 = est.factor_sd();
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT(sd_after2[j], 0.75 * prior) << j;  // two small steps (5, 10 N) already tell
    EXPECT_LT(est.factor_sd()[j], sd_after2[j]) << j;
    EXPECT_LT(est.factor_sd()[j], 0.02) << j;
    EXPECT_NEAR(est.stiffness_factor()[j], factor[j], std::max(0.02, 3 * est.factor_sd()[j])) << j;
    EXPECT_NEAR(est.offset_rad()[j], offset[j], 0.3 * M_PI / 180) << j;
  }
  // σ = 0: no belief to move, the factor stays 1 and the offset is still followed.
  StiffnessPosterior none(f, 0.0, sensor_deg);
  none.observe(Eigen::Vector3d::Zero(), 0, read(Eigen::Vector3d::Zero(), 0), true);
  EXPECT_EQ(none.stiffness_factor(), Eigen::Vector3d::Ones());
  EXPECT_NEAR(none.offset_rad()[0], offset[0], 0.5 * M_PI / 180);
}

// Sensor noise (plant.sensor_noise_deg): the readings scatter by the sensor's σ around the true
// angles, the costs are charged on the true angles, the goal test on the readings.
TEST(SensorNoise, ReadingsScatterCostsAreOnTheTruthAndTheGoalOnTheReadings) {
  Scenario s = shipped("pinch.yaml");
  s.plant.sensor_noise_deg = 0.5;
  const PlanResult r = plan_mcts(s);  // σ = 0: the true angles are Eq. 1's exactly
  ASSERT_EQ(r.status, PlanStatus::reached);
  double sum = 0, sum2 = 0, pw = 0;
  int n = 0;
  for (size_t i = 0; i < r.trace.size(); ++i) {
    const TraceRow& w = r.trace[i];
    EXPECT_LT((w.theta_true_rad - joint_angles(s.finger, w.p_psi, w.t_n)).cwiseAbs().maxCoeff(), 1e-12) << i;
    for (int j = 0; j < 3; ++j) {
      const double e = (w.theta_rad[j] - w.theta_true_rad[j]) * 180 / M_PI;
      sum += e, sum2 += e * e, ++n;
    }
    if (i > 0) {
      const TraceRow& v = r.trace[i - 1];
      pw += step_cost(v.theta_true_rad - s.finger.neutral_rad, w.theta_true_rad - s.finger.neutral_rad,
                      ideal_stiffness(s.finger, w.p_psi), v.p_psi, w.p_psi, s.problem.gamma)
                .positive_work;
    }
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(sd, 0.5, 0.1);
  EXPECT_LT(std::fabs(mean), 0.15);
  EXPECT_NEAR(r.total().positive_work, pw, 1e-9);
  const TraceRow& end = r.trace.back();
  const double tol = s.goal.tolerance_rad;
  EXPECT_LE((end.theta_rad - s.goal.angles_rad).cwiseAbs().maxCoeff(), tol + 1e-12);  // the readings pass
  // The same seed reads the same noise.
  EXPECT_EQ(plan_mcts(s).trace.back().theta_rad, end.theta_rad);
}

}  // namespace
