// Sensor noise (noisy_sensor_world.h, plant.sensor_noise_deg) in the plan (plan.h, hence this
// folder): readings scatter, costs are charged on the truth, the goal is tested on the readings, or on
// the estimator's estimate of the angles where it keeps one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/cost.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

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

// Per-episode error with a 1° encoder: the stiffness posterior keeps an estimate of the angles, and
// with belief.aim_inside_sd set the loop judges the goal on it, one of its deviations inside the
// tolerance.
// Every run ends truly at the goal, though a last reading may lie outside the tolerance (the goal
// test on readings would have gone on, or stopped on a lucky reading off the goal).
TEST(SensorNoise, UnderPerEpisodeErrorTheGoalIsJudgedOnTheEstimateAndTheTruthEndsWithinIt) {
  Scenario s = shipped("pinch.yaml");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.10;
  s.plant.sensor_noise_deg = 1.0;
  s.belief.aim_inside_sd = 1.0;
  const double tol = s.goal.tolerance_rad;
  int reading_outside = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    s.planner.seed = seed;
    const PlanResult r = plan_mcts(s);
    ASSERT_EQ(r.status, PlanStatus::reached) << seed << ": " << r.reason;
    const TraceRow& end = r.trace.back();
    EXPECT_LE((end.theta_true_rad - s.goal.angles_rad).cwiseAbs().maxCoeff(), tol) << seed;
    reading_outside += (end.theta_rad - s.goal.angles_rad).cwiseAbs().maxCoeff() > tol;
  }
  EXPECT_GE(reading_outside, 1);
}

// The pinch under per-episode error σ 0.10 on sealed knuckles (0.02 psi/deg), read through their
// pressures alone at 0.002 psi (0.1° of angle).
Scenario pinch_read_through_fine_pressures() {
  Scenario s = shipped("pinch.yaml");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.10;
  s.plant.sealed_psi_per_deg = 0.02;
  s.plant.sensors = PlantSensors::pressures;
  s.plant.pressure_sensor_noise_psi = 0.002;
  return s;
}

// A fine pressure reading (0.002 psi through a sealed knuckle: 0.1° of angle) moves the stiffness
// posterior every step, and with it the near-tie between two final pressures: without the release rule
// the planner releases a pressure (free) and raises it back (not free) as the tie flips; with
// planner.release_margin a release must save more than its undoing costs: fewer pressures retraced.
TEST(SensorNoise, UnderAFinePressureReadingTheReleaseRuleRetracesFewerPressuresAndCostsLess) {
  Scenario s = pinch_read_through_fine_pressures();
  int retraced_without = 0, retraced_with = 0;
  double cost_without = 0, cost_with = 0, oracle = 0;
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    s.planner.seed = seed;
    s.planner.release_margin = 0;
    const PlanResult without = plan_mcts(s);
    s.planner.release_margin = 1;
    const PlanResult with = plan_mcts(s);
    const PlanResult ref = plan_reference(s);
    ASSERT_EQ(without.status, PlanStatus::reached) << seed;
    ASSERT_EQ(with.status, PlanStatus::reached) << seed;
    ASSERT_EQ(ref.status, PlanStatus::reached) << seed;
    retraced_without += without.pressure_reversals, retraced_with += with.pressure_reversals;
    cost_without += without.total().positive_work, cost_with += with.total().positive_work;
    oracle += ref.total().positive_work;
  }
  EXPECT_GE(retraced_without, 4);
  EXPECT_LE(retraced_with, retraced_without / 2);
  EXPECT_LT(cost_with, 0.9 * cost_without);
  EXPECT_LT(cost_with, 1.2 * oracle);
}

// Whether the run raises a knuckle's pressure back to a level it released it from earlier (at any
// later step, not only the next): how many times.
int pressures_raised_back(const PlanResult& r) {
  int n = 0;
  for (int j = 0; j < r.knuckles(); ++j) {
    double highest = 0;
    for (size_t k = 1; k < r.trace.size(); ++k) {
      const double before = r.trace[k - 1].p_psi[j], after = r.trace[k].p_psi[j];
      if (after > before && after <= highest + 1e-9) ++n;
      highest = std::max(highest, after);
    }
  }
  return n;
}

// The release rule holds a release back however many searches in a row choose it, while the finger
// moves on: there the tree values the release and the tension step it defers alike, and a release
// taken at such a tie is raised back later (on these seeds, where the searches choose one for ten
// steps and more).
TEST(SensorNoise, AReleaseHeldBackWhileTheFingerMovesOnIsNeverRaisedBackLater) {
  Scenario s = pinch_read_through_fine_pressures();
  double cost = 0, oracle = 0;
  for (const uint64_t seed : {2, 10}) {
    s.planner.seed = seed;
    const PlanResult r = plan_mcts(s);
    const PlanResult ref = plan_reference(s);
    ASSERT_EQ(r.status, PlanStatus::reached) << seed;
    ASSERT_EQ(ref.status, PlanStatus::reached) << seed;
    EXPECT_EQ(pressures_raised_back(r), 0) << seed;
    cost += r.total().positive_work, oracle += ref.total().positive_work;
  }
  EXPECT_LT(cost, 1.05 * oracle);
}

// A release that only the goal needs still stands: held back at a root the run already held one back
// at, the hold has gone round in a circle (T+ and T- in turn) and the release is taken. Held for
// ever, these runs (coarse encoders, the goal on the estimate) are cut off at the step cap.
TEST(SensorNoise, AReleaseOnlyTheGoalNeedsStandsOnceHoldingItGoesRoundInACircle) {
  Scenario s = shipped("pinch.yaml");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.10;
  s.plant.sealed_psi_per_deg = 0.02;
  s.plant.sensor_noise_deg = 1.0;
  s.belief.aim_inside_sd = 1.0;
  for (const uint64_t seed : {3, 4}) {
    s.planner.seed = seed;
    const PlanResult r = plan_mcts(s);
    ASSERT_EQ(r.status, PlanStatus::reached) << seed << ": " << r.reason;
    int releases = 0;
    for (size_t k = 1; k < r.trace.size(); ++k)
      releases += (r.trace[k].p_psi - r.trace[k - 1].p_psi).minCoeff() < 0;
    EXPECT_GE(releases, 1) << seed;
  }
}

// The rule holds only where the readings are noisy: with exact encoders a run is the same step for
// step whatever planner.release_margin says (seeds on which the wrap releases a pressure, which the
// rule, were it applied, could hold back).
TEST(SensorNoise, WithExactReadingsTheReleaseRuleChangesNothing) {
  Scenario s = shipped("wrap.yaml");
  s.plant.noise = PlantNoise::per_episode;
  s.finger.sigma = 0.10;
  for (const uint64_t seed : {2, 5, 8}) {
    s.planner.seed = seed;
    s.planner.release_margin = 0;
    const PlanResult without = plan_mcts(s);
    s.planner.release_margin = 1;
    const PlanResult with = plan_mcts(s);
    ASSERT_EQ(without.trace.size(), with.trace.size()) << seed;
    for (size_t i = 0; i < with.trace.size(); ++i) EXPECT_EQ(without.trace[i].action, with.trace[i].action) << seed << " " << i;
    EXPECT_EQ(without.total().positive_work, with.total().positive_work) << seed;
  }
}

}  // namespace
