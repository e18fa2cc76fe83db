// MuJoCo against the closed forms: where Eq. 1 holds, and by how much it stops holding.
// A MuJoCo warning in any test is an error (the plant throws), so a warning fails the test.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "fixture.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/sim/mujoco_world.h"
#include "knuckle/sim/plant.h"
#include "knuckle/worlds/noisy_sensor_world.h"
#include "mujoco_fixture.h"
#include "sim/sim_fixture.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

TEST(Plant, BothModelsLoadWithoutWarningAndStartAtTheNeutralPose) {
  for (const char* model : {"finger.xml", "finger_spatial.xml"}) {
    Plant p(plant_world(pinch(false, model)));
    const Observation o = p.observe();
    EXPECT_NEAR(deg(o.theta_rad[0]), 50.0, 1e-6) << model;
    EXPECT_NEAR(deg(o.theta_rad[1]), 0.0, 1e-6) << model;
    EXPECT_EQ(p.model()->nu, 4);
    EXPECT_EQ(p.model()->na, 3);
  }
}

TEST(Plant, GravityOffSettledAnglesEqualEq1OnAGridIncludingTheCorners) {
  const Scenario s = pinch(false);
  Plant plant(plant_world(s));
  const double ps[] = {0.0, 2.5, 5.0};
  const double ts[] = {0.0, 30.0, 60.0, 90.0};
  int n = 0;
  double worst = 0;
  for (double p1 : ps)
    for (double p2 : ps)
      for (double p3 : ps)
        for (double t : ts) {
          const Joints p = Eigen::Vector3d(p1, p2, p3);
          const Observation o = plant.execute(p, t);
          ASSERT_TRUE(o.settled) << p.transpose() << " T " << t;
          const Joints diff = o.theta_rad - joint_angles(s.finger, p, t);
          worst = std::max(worst, diff.cwiseAbs().maxCoeff());
          ++n;
        }
  EXPECT_EQ(n, 108);
  EXPECT_LT(deg(worst), 0.05);
}

TEST(Plant, SettledAnglesAreThePlannersBalanceForEveryPlantOption) {
  // belief.model: plant (equilibrium.h) against the MuJoCo plant on a grid of controls, each option
  // on its own and all together: within 0.001° (the settle test stops at 1e-6 rad/s) inside the ranges.
  struct Option {
    const char* name;
    Medium medium;
    double stiffening, sealed;
  };
  for (const Option& op : {Option{"air", Medium::air, 0, 0}, Option{"water", Medium::water, 0, 0},
                           Option{"stiffening 0.5", Medium::water, 0.5, 0}, Option{"sealed 0.02", Medium::water, 0, 0.02},
                           Option{"all, in air", Medium::air, 0.5, 0.02}}) {
    Scenario s = pinch(true, "finger.xml", op.medium);
    s.plant.stiffening_at_90deg = op.stiffening;
    s.plant.sealed_psi_per_deg = op.sealed;
    s.belief.model = BeliefModel::plant;
    const FingerParams model = nominal_belief(s).finger;
    ASSERT_TRUE(model.statics.any());
    Plant plant(plant_world(s));
    double worst = 0, worst_eq1 = 0;
    int n = 0;
    for (double p1 : {0.0, 5.0})
      for (double p2 : {0.0, 2.5, 5.0})
        for (double p3 : {0.0, 2.5, 5.0})
          for (double t : {0.0, 30.0, 60.0, 90.0}) {
            const Joints p = Eigen::Vector3d(p1, p2, p3);
            const Observation o = plant.execute(p, t);
            ASSERT_TRUE(o.settled) << op.name << " P " << p.transpose() << " T " << t;
            EXPECT_LT(o.limit_torque_nm.cwiseAbs().maxCoeff(), 1e-12) << op.name;  // inside the ranges
            worst = std::max(worst, (o.theta_rad - joint_angles(model, p, t)).cwiseAbs().maxCoeff());
            worst_eq1 = std::max(worst_eq1, (o.theta_rad - joint_angles(s.finger, p, t)).cwiseAbs().maxCoeff());
            ++n;
          }
    EXPECT_EQ(n, 72);
    EXPECT_LT(deg(worst), 0.001) << op.name;
    EXPECT_GT(deg(worst_eq1), 0.2) << op.name;  // where Eq. 1 is off, by more than the balance
  }
}

TEST(Plant, GravityOnTorquesBalanceAndTheOffsetIsNetWeightOverStiffness) {
  for (const Medium medium : {Medium::air, Medium::water}) {
    const Scenario s = pinch(true, "finger.xml", medium);
    Plant plant(plant_world(s));
    double largest_deg = 0;
    for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 0.0}, std::pair{Eigen::Vector3d(1, 2, 3), 40.0},
                               std::pair{Eigen::Vector3d(0, 1.25, 2.25), 60.0}}) {
      const Observation o = plant.execute(p, t);
      ASSERT_TRUE(o.settled);
      const Joints sum = o.knuckle_torque_nm + o.tendon_torque_nm + o.gravity_torque_nm + o.limit_torque_nm +
                                  o.damping_torque_nm + o.buoyancy_torque_nm;
      EXPECT_LT(sum.cwiseAbs().maxCoeff(), 1e-7) << "N·m, at P " << p.transpose() << " T " << t;
      EXPECT_LT(o.limit_torque_nm.cwiseAbs().maxCoeff(), 1e-12);  // no joint at its limit here
      EXPECT_NEAR(o.tendon_torque_nm[0], 1e-3 * t, 1e-12);       // r T
      // Archimedes on links of one density: the buoyancy is ρ_water / ρ_link of the weight, opposed.
      const double ratio = medium == Medium::water ? 1000.0 / 1100.0 : 0.0;
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(o.buoyancy_torque_nm[j], -ratio * o.gravity_torque_nm[j], 1e-12);
      // −K (θ − θ0) + r T + g(θ) + b(θ) = 0  ⇒  θ − θ_Eq1 = (g(θ) + b(θ)) / K.
      const Joints k_nm = ideal_stiffness(s.finger, p) * 1e-3;
      const Joints predicted = (o.gravity_torque_nm + o.buoyancy_torque_nm).cwiseQuotient(k_nm);
      const Joints offset = o.theta_rad - joint_angles(s.finger, p, t);
      for (int j = 0; j < 3; ++j) EXPECT_NEAR(deg(offset[j]), deg(predicted[j]), 1e-4) << "joint " << j + 1;
      largest_deg = std::max(largest_deg, deg(offset.cwiseAbs().maxCoeff()));
    }
    // In air the sag is not negligible on this finger (4° at the pinch's start); under water the
    // links weigh 9 % of that.
    if (medium == Medium::air) {
      EXPECT_GT(largest_deg, 1.0);
    }
    if (medium == Medium::water) {
      EXPECT_LT(largest_deg, 0.5);
    }
  }
}

// A model copy with every link of the given density.
static Scenario with_link_density(const std::string& dir, double density) {
  std::ifstream in(KNUCKLE_MODELS "/finger.xml");
  std::string xml(std::istreambuf_iterator<char>(in), {});
  const std::string from = "density=\"1100\"";
  const size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos);
  xml.replace(at, from.size(), "density=\"" + std::to_string(density) + "\"");
  fs::create_directories(dir);
  const std::string path = dir + "/finger.xml";
  std::ofstream(path) << xml;
  Scenario s = pinch(true);
  s.plant.model = s.plant.model_path = path;
  return s;
}

TEST(Plant, ALinkAsDenseAsWaterFloatsNeutrallyAndEq1HoldsUnderGravity) {
  const std::string dir = (fs::temp_directory_path() / ("knuckle_float_" + std::to_string(::getpid()))).string();
  const Scenario s = with_link_density(dir, 1000);
  Plant plant(plant_world(s));
  // At rest at the neutral pose: gravity and buoyancy cancel on every joint (closed form: the same
  // volume, ρ V g both ways), so the start does not sag and every settled angle is Eq. 1's.
  EXPECT_LT(deg((plant.observe().theta_rad - s.finger.neutral_rad).cwiseAbs().maxCoeff()), 1e-6);
  for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 30.0}, std::pair{Eigen::Vector3d(1, 2, 3), 60.0},
                             std::pair{Eigen::Vector3d(5, 0, 2.5), 90.0}}) {
    const Observation o = plant.execute(p, t);
    ASSERT_TRUE(o.settled);
    EXPECT_LT((o.gravity_torque_nm + o.buoyancy_torque_nm).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_GT(o.gravity_torque_nm.cwiseAbs().maxCoeff(), 1e-4);  // there is weight to balance
    EXPECT_LT(deg((o.theta_rad - joint_angles(s.finger, p, t)).cwiseAbs().maxCoeff()), 0.05);
  }
  // In air the same finger sags by its full weight.
  Scenario dry = s;
  dry.plant.medium = Medium::air;
  Plant air(plant_world(dry));
  EXPECT_GT(deg(air.observe().theta_rad[0] - s.finger.neutral_rad[0]), 1.0);
  fs::remove_all(dir);
}

TEST(Plant, WaterDampsAMovingLinkAndChangesNoSettledAngle) {
  // Drag and added mass act only on motion: with gravity off, water and air settle to the same
  // Eq. 1 angles; the fluid's drag shows in the passive torque while the finger moves.
  const Joints p = Eigen::Vector3d(0, 1.25, 2.25);
  Scenario wet = pinch(false), dry = pinch(false, "finger.xml", Medium::air);
  Plant a(plant_world(wet)), b(plant_world(dry));
  const Observation ow = a.execute(p, 60.0), od = b.execute(p, 60.0);
  EXPECT_LT(deg((ow.theta_rad - joint_angles(wet.finger, p, 60.0)).cwiseAbs().maxCoeff()), 0.05);
  EXPECT_LT(deg((ow.theta_rad - od.theta_rad).cwiseAbs().maxCoeff()), 0.01);
  EXPECT_EQ(a.model()->opt.density, 1000);
  EXPECT_EQ(b.model()->opt.density, 0);
  // 20 ms into a 60 N step the water's drag and added mass have held the finger back.
  Plant c(plant_world(wet)), d(plant_world(dry));
  c.execute(p, 0.0);
  d.execute(p, 0.0);
  const double start = c.observe().theta_rad[0];
  const Observation mw = c.execute(p, 60.0, 0.02), md = d.execute(p, 60.0, 0.02);
  EXPECT_LT(mw.theta_rad[0] - start, 0.98 * (md.theta_rad[0] - start));
  EXPECT_GT(mw.theta_rad[0] - start, 0.1 * (md.theta_rad[0] - start));
}

// The knuckle beyond Eq. 1: K(P, θ) = K0 (1 + α P_k)(1 + s |Δθ| / 90°), P_k = P + c Δθ.
// At rest r T = K(P, θ) Δθ, a quadratic in Δθ when one of s, c is set.
static double stiffening_deflection(double k, double s_per_rad, double torque) {
  const double a = k * s_per_rad;  // a Δθ² + k Δθ − τ = 0
  return (-k + std::sqrt(k * k + 4 * a * torque)) / (2 * a);
}

TEST(Plant, AStiffeningKnuckleSettlesWhereItsClosedFormSays) {
  Scenario s = pinch(false);
  s.plant.stiffening_at_90deg = 0.5;
  Plant plant(plant_world(s));
  const double s_per_rad = 0.5 / (M_PI / 2);
  for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 30.0}, std::pair{Eigen::Vector3d(1, 2, 3), 60.0},
                             std::pair{Eigen::Vector3d(5, 0, 2.5), 90.0}}) {
    const Observation o = plant.execute(p, t);
    ASSERT_TRUE(o.settled);
    const Joints k = ideal_stiffness(s.finger, p) * 1e-3;  // N·m/rad
    const Joints eq1 = joint_angles(s.finger, p, t);
    for (int j = 0; j < 3; ++j) {
      const double expected = s.finger.neutral_rad[j] + stiffening_deflection(k[j], s_per_rad, 1e-3 * t);
      EXPECT_NEAR(deg(o.theta_rad[j]), deg(expected), 0.05) << "joint " << j + 1 << " at T " << t;
      EXPECT_GT(deg(eq1[j] - o.theta_rad[j]), 1.0);  // stiffer than Eq. 1: it bends less
    }
    // The torques still balance, with the knuckle's torque the stiffened one.
    EXPECT_LT((o.knuckle_torque_nm + o.tendon_torque_nm + o.damping_torque_nm).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(Plant, ASealedKnuckleGainsPressureAsItBendsAndReportsIt) {
  Scenario s = pinch(false);
  s.plant.sealed_psi_per_deg = 0.02;
  Plant plant(plant_world(s));
  const double c_per_rad = 0.02 * 180 / M_PI, a = s.finger.alpha_per_psi[0];
  for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 0, 0), 30.0}, std::pair{Eigen::Vector3d(1, 2, 3), 60.0}}) {
    const Observation o = plant.execute(p, t);
    ASSERT_TRUE(o.settled);
    for (int j = 0; j < 3; ++j) {
      // r T = K0 (1 + α (P + c Δθ)) Δθ: K0 α c Δθ² + K0 (1 + α P) Δθ − r T = 0.
      const double k0 = s.finger.k0_nmm_per_rad[j] * 1e-3, kp = k0 * (1 + a * p[j]), q = k0 * a * c_per_rad;
      const double dth = (-kp + std::sqrt(kp * kp + 4 * q * 1e-3 * t)) / (2 * q);
      EXPECT_NEAR(deg(o.theta_rad[j]), deg(s.finger.neutral_rad[j] + dth), 0.05) << "joint " << j + 1;
      // The knuckle's pressure sensor reads the fill pressure plus the squeeze.
      EXPECT_NEAR(o.knuckle_pressure_psi[j], p[j] + c_per_rad * (o.theta_rad[j] - s.finger.neutral_rad[j]), 1e-6);
      EXPECT_GT(o.knuckle_pressure_psi[j] - p[j], 0.2);
    }
  }
  // Pump-held (the default): the sensor reads the filtered control.
  Plant held(plant_world(pinch(false)));
  const Observation o = held.execute(Eigen::Vector3d(1, 2, 3), 60.0);
  EXPECT_LT((o.knuckle_pressure_psi - Eigen::Vector3d(1, 2, 3)).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(Plant, TooShortADwellLeavesTheFingerShortOfTheQuasiStaticAngle) {
  const Scenario s = pinch(false);
  const Joints p = Eigen::Vector3d(0, 1.25, 2.25);
  const Joints eq1 = joint_angles(s.finger, p, 60.0);
  {
    Plant plant(plant_world(s));
    const Observation o = plant.execute(p, 0.0);  // pressurise first, slack tendon
    ASSERT_TRUE(o.settled);
    const Observation quick = plant.execute(p, 60.0, 0.02);  // a 60 N step, 20 ms
    EXPECT_FALSE(quick.settled);
    EXPECT_GT(deg(eq1[0] - quick.theta_rad[0]), 1.0) << "short by " << deg(eq1[0] - quick.theta_rad[0]) << " deg";
  }
  Plant plant(plant_world(s));
  plant.execute(p, 0.0);
  const Observation full = plant.execute(p, 60.0);
  ASSERT_TRUE(full.settled);
  EXPECT_LT(full.step_s, s.plant.dwell_s);
  EXPECT_LT(deg((full.theta_rad - eq1).cwiseAbs().maxCoeff()), 0.05);
}

TEST(Plant, PressureFilterDelaysTheResponseByItsTimeConstant) {
  Scenario s = pinch(false);
  s.plant.fill_time_s = 0.2;
  Plant plant(plant_world(s));
  const Eigen::Vector3d p0(0, 0, 0), p1(0, 0, 5);
  plant.execute(p0, 60.0);
  const double dt = plant.timestep_s();
  double t_act = -1;
  Observation at_tau;
  for (int i = 1; i <= 400; ++i) {
    const Observation o = plant.execute(p1, 60.0, dt);  // one step at a time
    if (t_act < 0 && o.act_psi[2] >= 5.0 * (1 - std::exp(-1.0))) t_act = i * dt;
    if (i == 200) at_tau = o;
  }
  // The filter itself: 63.2 % of the step after one time constant (explicit Euler, dt ≪ τ).
  EXPECT_NEAR(t_act, 0.2, 0.002);
  // At t = τ the finger sits close to the quasi-static angle of the *filtered* pressure (it lags
  // that only by its damping), far from the one of the commanded pressure: the knuckle's response
  // is delayed by the fill time, not by the mechanics.
  const Joints filtered = Eigen::Vector3d(0, 0, at_tau.act_psi[2]);
  const double to_filtered = deg(std::fabs(at_tau.theta_rad[2] - joint_angles(s.finger, filtered, 60.0)[2]));
  const double to_commanded = deg(std::fabs(at_tau.theta_rad[2] - joint_angles(s.finger, p1, 60.0)[2]));
  EXPECT_LT(to_filtered, 1.0);             // measured 0.86°: the damping's lag behind a moving target
  EXPECT_GT(to_commanded, 4 * to_filtered);  // measured 4.75°
  std::printf("at t = tau: %.3f deg from Eq. 1 at the filtered pressure, %.3f deg from the commanded\n",
              to_filtered, to_commanded);
}

TEST(Plant, SpatialTendonArmsAreOneMillimetreWhileWrappedThenBowstring) {
  Plant plant(plant_world(pinch(false, "finger_spatial.xml")));
  mjData* d = mj_makeData(plant.model());
  for (double a : {-10.0, 0.0, 30.0, 60.0, 83.0, 90.0, 100.0, 110.0}) {
    for (int j = 0; j < 3; ++j) d->qpos[j] = a * M_PI / 180;
    mj_forward(plant.model(), d);
    // Closed form: the pulley's 1 mm while the chord cuts it (1.5 mm · sin(θ/2) < 1 mm, θ < 83.6°),
    // then the chord's distance from the axis.
    const double expected_mm = std::max(1.0, 1.5 * std::sin(std::fabs(a) * M_PI / 360));
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(-d->ten_J[j] * 1e3, expected_mm, 1e-6) << a << " deg, joint " << j + 1;
  }
  mj_deleteData(d);
}

TEST(Plant, SpatialTendonPartsFromEq1BeyondEightyFourDegrees) {
  const Scenario s = pinch(false, "finger_spatial.xml");
  Plant plant(plant_world(s));
  // T = 30 N: every joint stays below 83.6°, the tendon wraps, Eq. 1 holds.
  Observation o = plant.execute(Eigen::Vector3d::Zero(), 30.0);
  EXPECT_LT(deg((o.theta_rad - joint_angles(s.finger, Eigen::Vector3d::Zero(), 30.0)).cwiseAbs().maxCoeff()), 0.05);
  // T = 90 N: the proximal joint passes 83.6° and bowstrings; the arm 1.5 mm · sin(θ/2) makes the
  // equilibrium K (θ − θ0) = 1.5e-3 sin(θ/2) T, solved here by fixed point: 115.37° against
  // Eq. 1's 101.57°, 13.80° apart. The middle and distal joints (51.6°) still wrap.
  o = plant.execute(Eigen::Vector3d::Zero(), 90.0);
  const double th0 = s.finger.neutral_rad[0];
  double th = th0 + 0.9;
  for (int i = 0; i < 200; ++i) th = th0 + 1.5e-3 * std::sin(th / 2) * 90.0 / 0.1;
  const Joints eq1 = joint_angles(s.finger, Eigen::Vector3d::Zero(), 90.0);
  EXPECT_NEAR(deg(o.theta_rad[0]), deg(th), 0.05);
  EXPECT_NEAR(deg(o.theta_rad[0] - eq1[0]), 13.80, 0.05);
  EXPECT_LT(deg(std::fabs(o.theta_rad[1] - eq1[1])), 0.05);
  EXPECT_LT(deg(std::fabs(o.theta_rad[2] - eq1[2])), 0.05);
}

TEST(Plant, PerEpisodeNoiseMatchesEq1WithTheDrawnStiffness) {
  Scenario s = pinch(false);
  s.finger.sigma = 0.10;
  s.plant.noise = PlantNoise::per_episode;
  Plant plant(plant_world(s));
  const Joints f = plant.stiffness_factor();
  EXPECT_GT((f - Eigen::Vector3d::Ones()).cwiseAbs().maxCoeff(), 1e-3);  // something was drawn
  for (const auto& [p, t] : {std::pair{Eigen::Vector3d(0, 1, 2), 50.0}, std::pair{Eigen::Vector3d(3, 0, 5), 80.0}}) {
    const Observation o = plant.execute(p, t);
    EXPECT_EQ(plant.stiffness_factor(), f);  // once per episode
    const Joints k = ideal_stiffness(s.finger, p).cwiseProduct(f);
    const Joints drawn = s.finger.neutral_rad + deflection(k, s.finger.moment_arm_mm, t);
    EXPECT_LT(deg((o.theta_rad - drawn).cwiseAbs().maxCoeff()), 0.05);
    EXPECT_GT(deg((o.theta_rad - joint_angles(s.finger, p, t)).cwiseAbs().maxCoeff()), 0.1);
  }
  // A new episode draws a new error; per action, every execute draws one.
  plant.reset();
  EXPECT_NE(plant.stiffness_factor(), f);
  s.plant.noise = PlantNoise::per_action;
  Plant per_action(plant_world(s));
  per_action.execute(Eigen::Vector3d::Zero(), 10.0);
  const Joints f1 = per_action.stiffness_factor();
  per_action.execute(Eigen::Vector3d::Zero(), 11.0);
  EXPECT_NE(per_action.stiffness_factor(), f1);
}

TEST(Plant, SameSeedSameNoise) {
  Scenario s = pinch(false);
  s.finger.sigma = 0.10;
  Plant a(plant_world(s)), b(plant_world(s));
  EXPECT_EQ(a.execute(Eigen::Vector3d(1, 1, 1), 20).theta_rad, b.execute(Eigen::Vector3d(1, 1, 1), 20).theta_rad);
}

class BadModels : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("knuckle_models_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    std::ifstream in(KNUCKLE_MODELS "/finger.xml");
    good_ = std::string(std::istreambuf_iterator<char>(in), {});
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const std::string p = (dir_ / name).string();
    std::ofstream(p) << text;
    return p;
  }
  std::string with(const std::string& from, const std::string& to) {
    std::string t = good_;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return t.replace(at, from.size(), to);
  }
  std::string error_of(const std::string& path) {
    Scenario s = pinch(false);
    s.plant.model = s.plant.model_path = path;
    try {
      Plant p(plant_world(s));
    } catch (const PlantError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
  std::string good_;
};

TEST_F(BadModels, EachCaseNamesTheFileAndWhatIsWrong) {
  const std::string missing = (dir_ / "none.xml").string();
  std::string e = error_of(missing);
  EXPECT_NE(e.find(missing), std::string::npos) << e;
  EXPECT_NE(e.find("missing: no such file"), std::string::npos) << e;

  const std::string garbage = write("garbage.xml", "<mujoco><worldbody><body></mujoco>");
  e = error_of(garbage);
  EXPECT_NE(e.find(garbage), std::string::npos) << e;
  EXPECT_NE(e.find("cannot load the MJCF model"), std::string::npos) << e;

  std::string renamed = good_;  // the middle joint (and its body, geom, references) renamed: valid MJCF
  for (size_t at; (at = renamed.find("\"middle\"")) != std::string::npos;) renamed.replace(at, 8, "\"mid\"");
  e = error_of(write("nojoint.xml", renamed));
  EXPECT_NE(e.find("has 3 hinge joints (proximal, mid, distal) where the scenario's finger has 3 knuckles (finger.knuckles): "
                   "expected hinges proximal, middle, distal"), std::string::npos) << e;

  e = error_of(write("noactuator.xml", with("name=\"knuckle2\"", "name=\"pump2\"")));
  EXPECT_NE(e.find("has no actuator 'knuckle2': expected general actuators knuckle1 … knuckle3"), std::string::npos) << e;

  e = error_of(write("notendon.xml", with("<motor name=\"tension\" tendon=\"flexor\"", "<motor name=\"pull\" tendon=\"flexor\"")));
  EXPECT_NE(e.find("has no actuator 'tension': expected a motor 'tension' on the tendon 'flexor'"), std::string::npos) << e;
}

TEST_F(BadModels, AnUnstableSimulationIsAnErrorNotAWarning) {
  // A 50 ms step with no armature: the explicit knuckle springs blow up.
  std::string t = with("timestep=\"0.001\"", "timestep=\"0.05\"");
  t.replace(t.find("armature=\"1e-5\""), 15, "armature=\"0\"");
  Scenario s = pinch(false);
  s.plant.model = s.plant.model_path = write("unstable.xml", t);
  s.plant.dwell_s = 10;
  s.plant.settle_hold_s = 0.5;
  bool threw = false;
  try {
    Plant p(plant_world(s));
    p.execute(Eigen::Vector3d(5, 5, 5), 150.0);
  } catch (const SimulationError& e) {
    threw = true;
    EXPECT_NE(std::string(e.what()).find("MuJoCo warning"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(threw);
}

TEST_F(BadModels, ReplayCommandExitsWithTwoOnABadModelOrTrace) {
  const std::string trace = write("t.csv", "step,action,p1_psi,p2_psi,p3_psi,t_n\n0,start,0,0,0,0\n1,T+,0,0,0,1\n");
  const std::string cmd = std::string(KNUCKLE_CLI) + " replay " + trace + " --scenario " KNUCKLE_MODELS "/pinch.yaml";
  auto run = [](const std::string& c, std::string* out) {
    const CliRun r = run_shell(c);
    *out += r.output;
    return r.status;
  };
  std::string out;
  EXPECT_EQ(run(cmd, &out), 0) << out;
  out.clear();
  EXPECT_EQ(run(cmd + " --model " + (dir_ / "none.xml").string(), &out), 2) << out;
  EXPECT_NE(out.find("none.xml"), std::string::npos) << out;
  out.clear();
  const std::string bad = write("bad.csv", "step,action,p1_psi,p2_psi,t_n\n0,start,0,0,0\n");
  EXPECT_EQ(run(std::string(KNUCKLE_CLI) + " replay " + bad + " --scenario " KNUCKLE_MODELS "/pinch.yaml", &out), 2) << out;
  EXPECT_NE(out.find("p3_psi"), std::string::npos) << out;
}

TEST(Plant, ASealedKnucklesPressureReadingIsItsAngleThroughTheSeal) {
  // MujocoWorld passes the plant's knuckle pressures on; without noise the pressure sensors alone
  // read the settled angles (the fill pressure has settled on its control).
  Scenario s = pinch(false);
  s.plant.sealed_psi_per_deg = 0.02;
  s.plant.sensors = PlantSensors::pressures;
  s.plant.pressure_sensor_noise_psi = 0;
  Plant plant(plant_world(s));
  MujocoWorld mujoco(plant, s.finger);
  NoisySensorWorld world(mujoco, plant_sensing(s.plant), 3);
  world.start();
  Controls c;
  c.p_psi = Eigen::Vector3d(1, 2, 3);
  c.t_n = 60;
  const Sensed r = world.execute(c);
  ASSERT_EQ(r.pressure_psi.size(), 3);
  const Joints dth = r.true_theta() - s.finger.neutral_rad;
  EXPECT_LT((r.pressure_psi - c.p_psi - 0.02 * 180 / M_PI * dth).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_LT(deg((r.theta_rad - r.true_theta()).cwiseAbs().maxCoeff()), 1e-3);
  EXPECT_GT(deg(dth.cwiseAbs().minCoeff()), 5);  // a real bend, read from the pressure alone
}
