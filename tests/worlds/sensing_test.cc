// The finger's sensors (noisy_sensor_world.h, Sensing): the angle a sealed knuckle's pressure reading
// implies, the encoder and the pressure fused, the noise each leaves, and the stiffness posterior
// finding a drawn stiffness from pressure readings alone (the paper's POMDP observation).
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/estimators/stiffness_posterior.h"
#include "knuckle/io/rng.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/worlds/noisy_sensor_world.h"
#include "knuckle/worlds/quasi_static_world.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// A world that always shows the same settled state (its knuckles' pressures left to the sensor).
class StillWorld final : public World {
 public:
  StillWorld(const FingerParams& f, const Joints& theta) : f_(f), theta_(theta) {}
  Sensed start() override { return {theta_, Joints::Ones(f_.knuckles())}; }
  Sensed execute(const Controls&) override { return start(); }
  const FingerParams& finger() const override { return f_; }
  const char* name() const override { return "still"; }

 private:
  FingerParams f_;
  Joints theta_;
};

Sensing sealed(PlantSensors kind, double angle_sd_deg, double pressure_sd_psi) {
  return Sensing{angle_sd_deg, kind, pressure_sd_psi, 0.02};
}

}  // namespace

TEST(Sensing, TheReadingsNoiseIsTheEncodersThePressuresOrBothFused) {
  EXPECT_DOUBLE_EQ(sealed(PlantSensors::angles, 1.0, 0.01).reading_sd_deg(), 1.0);
  EXPECT_DOUBLE_EQ(sealed(PlantSensors::pressures, 1.0, 0.01).reading_sd_deg(), 0.5);  // 0.01 psi / 0.02 psi/deg
  EXPECT_NEAR(sealed(PlantSensors::angles_and_pressures, 1.0, 0.01).reading_sd_deg(), 1 / std::sqrt(1.0 + 4.0), 1e-15);
  EXPECT_DOUBLE_EQ(sealed(PlantSensors::angles_and_pressures, 0.0, 0.01).reading_sd_deg(), 0.0);  // an exact encoder
  const Scenario s = shipped("pinch.yaml");
  EXPECT_EQ(plant_sensing(s.plant).sensors, PlantSensors::angles);
  EXPECT_DOUBLE_EQ(plant_sensing(s.plant).pressure_sd_psi, 0.01);
}

TEST(Sensing, APressureReadingIsTheAngleThroughTheSealAndItsNoiseIsAsStated) {
  FingerParams f = shipped("pinch.yaml").finger;
  const Joints theta = f.neutral_rad + Eigen::Vector3d(0.6, 0.4, 0.3);
  StillWorld still(f, theta);
  Controls c;
  c.p_psi = Eigen::Vector3d(0, 1.25, 2.25);
  // Exact pressure sensors: the angle they imply is the angle.
  NoisySensorWorld exact(still, sealed(PlantSensors::pressures, 0, 0), 1);
  EXPECT_LT((exact.execute(c).theta_rad - theta).cwiseAbs().maxCoeff(), 1e-12);
  // Noisy: unbiased, with the stated spread (4,000 readings, within 5 %); the truth rides along.
  for (const PlantSensors kind : {PlantSensors::pressures, PlantSensors::angles_and_pressures}) {
    const Sensing sensing = sealed(kind, 1.0, 0.01);
    NoisySensorWorld w(still, sensing, 7);
    ASSERT_TRUE(w.noisy());
    double sum = 0, sum2 = 0;
    const int n = 4000;
    for (int i = 0; i < n; ++i) {
      const Sensed r = w.execute(c);
      EXPECT_EQ(r.true_theta(), theta);
      const double e = (r.theta_rad[1] - theta[1]) * 180 / M_PI;
      sum += e, sum2 += e * e;
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_LT(std::fabs(mean), 4 * sensing.reading_sd_deg() / std::sqrt(n)) << to_string(kind);
    EXPECT_NEAR(sd, sensing.reading_sd_deg(), 0.05 * sensing.reading_sd_deg()) << to_string(kind);
  }
}

TEST(Sensing, FromPressureReadingsAloneThePosteriorFindsADrawnStiffness) {
  // A sealed finger (0.02 psi/deg) with a per-episode error σ 0.10, the planner on the plant's balance;
  // no encoder, pressure readings of 0.01 psi (0.5° through the seal).
  Scenario s = shipped("pinch.yaml");
  s.plant.sealed_psi_per_deg = 0.02;
  s.plant.sensors = PlantSensors::pressures;
  s.finger.sigma = 0.10;
  const Belief truth = nominal_belief(s);
  ASSERT_GT(truth.finger.statics.sealed_psi_per_deg, 0);
  QuasiStaticWorld world(truth, 11, PlantNoise::per_episode);
  NoisySensorWorld sensed(world, plant_sensing(s.plant), 12);
  StiffnessPosterior est(truth.finger, 0.10, plant_sensing(s.plant).reading_sd_deg(), 0.0);
  const FingerProblem prob(truth);
  FingerState x = prob.start();
  Sensed r = sensed.start();
  est.observe(prob.pressures_psi(x), 0, r.theta_rad, true);
  auto act = [&](int a) {
    x = prob.apply(x, a);
    Controls c;
    c.p_idx = x.p, c.t_idx = x.t, c.p_psi = prob.pressures_psi(x), c.t_n = prob.tension_n(x), c.action = a;
    r = sensed.execute(c);
    est.observe(c.p_psi, c.t_n, r.theta_rad, false);
  };
  for (int i = 0; i < 4; ++i) act(P2_up);
  for (int i = 0; i < 8; ++i) act(P3_up);
  for (int i = 0; i < 60; ++i) act(T_up);
  const Joints drawn = world.stiffness_factors();
  for (int j = 0; j < 3; ++j) {
    EXPECT_LT(est.factor_sd()[j], 0.03) << j;
    EXPECT_NEAR(est.stiffness_factor()[j], drawn[j], std::max(0.01, 3 * est.factor_sd()[j])) << j << " drawn " << drawn[j];
  }
  EXPECT_GT((drawn - Joints::Ones(3)).cwiseAbs().maxCoeff(), 0.03);  // a draw far enough from 1 to tell
}
