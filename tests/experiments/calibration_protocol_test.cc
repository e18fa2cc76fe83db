// The calibration protocol on the MuJoCo plant (calibration_protocol.h) and `knuckle calibrate`: in
// water under gravity the fit recovers the plant's own map, a knuckle that stiffens as it bends is
// caught, and the command refuses a bad table with exit status 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "fixture.h"
#include "knuckle/estimators/calibration.h"
#include "knuckle/estimators/calibration_report.h"
#include "knuckle/experiments/calibration_protocol.h"

using namespace knuckle;
using namespace knuckle::test;
namespace fs = std::filesystem;

namespace {

// A coarse grid, a fraction of a second of simulation a reading.
CalibrationProtocol coarse() {
  CalibrationProtocol p;
  p.pressure_levels = 3;
  p.tension_levels = 4;
  return p;
}

Calibration fit(const Scenario& s, const ProtocolResult& r) {
  const KnuckleMaps m = knuckle_maps(s.finger);
  CalibrationOptions o;
  o.neutral_rad = m.neutral_rad;
  o.moment_arm_mm = m.moment_arm_mm;
  return calibrate(r.data, o);
}

TEST(CalibrationProtocol, InWaterUnderGravityTheFitRecoversThePlantsMapWithin3Percent) {
  const Scenario s = grasp("pinch");  // water, gravity on, σ = 0
  ASSERT_EQ(s.plant.medium, Medium::water);
  ASSERT_TRUE(s.plant.gravity);
  const ProtocolResult r = run_calibration_protocol(s, coarse());
  EXPECT_EQ(r.readings, 15);
  EXPECT_EQ(r.unsettled, 0);
  EXPECT_EQ(r.at_stop, 0);
  ASSERT_EQ(r.data.rows.size(), 15u);
  const Calibration c = fit(s, r);
  EXPECT_EQ(c.baseline, Baseline::per_pressure);
  const KnuckleMaps m = knuckle_maps(s.finger);
  for (const KnuckleCalibration& k : c.knuckles) {
    const int j = k.knuckle;
    EXPECT_NEAR(k.linear.k0 / m.k0_nmm_per_rad[j], 1, 0.03) << "knuckle " << j + 1 << "\n" << calibration_report(c);
    EXPECT_NEAR(k.linear.alpha / m.alpha_per_psi[j], 1, 0.03) << "knuckle " << j + 1;
    EXPECT_FALSE(k.linear_rejected) << calibration_report(c);
    // The medium turns the joints at rest; the baseline takes most of it away.
    EXPECT_GT(r.bias_at_rest_deg[j], 0);
    EXPECT_LT(r.bias_after_baseline_relative[j], 0.03);
  }
  // The largest deflection aimed at is inside every joint's range (the proximal's stop is 120°).
  double largest = 0;
  for (const CalibrationRow& row : r.data.rows) largest = std::max(largest, rad2deg(row.theta_rad[0]));
  EXPECT_LT(largest, 116);
  EXPECT_GT(largest, 100);
}

TEST(CalibrationProtocol, AKnuckleThatStiffensAsItBendsIsFlaggedInTheLargeDeflectionBins) {
  Scenario s = grasp("pinch");
  s.plant.stiffening_at_90deg = 0.5;
  const Calibration c = fit(s, run_calibration_protocol(s, coarse()));
  for (const KnuckleCalibration& k : c.knuckles) {
    EXPECT_TRUE(k.linear_rejected) << calibration_report(c);
    const LackOfFit& by_deflection = k.lack_of_fit[0];
    ASSERT_FALSE(by_deflection.bins.empty());
    EXPECT_TRUE(by_deflection.bins.back().flagged) << calibration_report(c);
    EXPECT_GT(by_deflection.bins.back().mean, 0.03);  // stiffer than the map where it bends most
    EXPECT_TRUE(k.use_table);
  }
}

// The plant's own stiffness error (finger.sigma, drawn per reading): the fit's σ interval holds it,
// and K0 and α are inside their simultaneous intervals.
TEST(CalibrationProtocol, ThePlantsStiffnessErrorIsWithinTheFitsSigmaInterval) {
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.05;
  const Calibration c = fit(s, run_calibration_protocol(s, CalibrationProtocol{}));
  const KnuckleMaps m = knuckle_maps(s.finger);
  for (const KnuckleCalibration& k : c.knuckles) {
    EXPECT_TRUE(k.linear.sigma_ci.contains(0.05)) << calibration_report(c);
    EXPECT_TRUE(k.linear.k0_ci.contains(m.k0_nmm_per_rad[k.knuckle])) << calibration_report(c);
    EXPECT_TRUE(k.linear.alpha_ci.contains(m.alpha_per_psi[k.knuckle])) << calibration_report(c);
  }
}

class CalibrateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("knuckle_calibrate_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CalibrateCli, ABadTableExitsWith2NamingTheFileTheLineAndTheColumn) {
  std::string text = "p1_psi,p2_psi,p3_psi,t_n,theta1_deg,theta2_deg,theta3_deg\n";
  for (int i = 0; i < 4; ++i) text += "0,0,0," + std::to_string(10 * i) + ",50,0,0\n";
  text += "1,1,1,0,50,0,0\n";
  text += "1,1,1,10,55,nan,5\n";  // line 7
  const fs::path csv = dir_ / "lab.csv";
  write_file(csv, text);
  const CliRun r = run_cli({"calibrate", csv.string(), "--scenario", model("pinch.yaml")});
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(csv.string() + ": line 7, column 'theta2_deg': expected a finite number, got 'nan'"),
            std::string::npos)
      << r.output;
  // A table of two knuckles for a finger of three: both numbers named.
  write_file(csv, "p1_psi,p2_psi,t_n,theta1_deg,theta2_deg\n0,0,10,55,5\n");
  const CliRun n = run_cli({"calibrate", csv.string(), "--scenario", model("pinch.yaml")});
  EXPECT_EQ(n.status, 2) << n.output;
  EXPECT_NE(n.output.find("the table has 2 knuckles"), std::string::npos) << n.output;
  EXPECT_NE(n.output.find(model("pinch.yaml") + " has 3"), std::string::npos) << n.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(CalibrateCli, FromThePlantItWritesTheFolderAndItsDataFitsTheSameAgain) {
  const fs::path out = dir_ / "cal";
  const CliRun r = run_cli({"calibrate", "--from-plant", model("pinch.yaml"), "--pressures", "3", "--tensions", "3",
                            "--out", out.string(), "--no-plot"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("```yaml\nfinger:\n  k0_nmm_per_rad: ["), std::string::npos) << r.output;
  for (const char* f : {"report.md", "fit.json", "fragment.yaml", "data.csv"}) EXPECT_TRUE(fs::exists(out / f)) << f;
  const CliRun again = run_cli({"calibrate", (out / "data.csv").string(), "--scenario", model("pinch.yaml")});
  ASSERT_EQ(again.status, 0) << again.output;
  const std::string fragment = read_file(out / "fragment.yaml");
  const std::string body = fragment.substr(fragment.find('\n') + 1);
  EXPECT_NE(again.output.find(body), std::string::npos) << fragment << "\n---\n" << again.output;
}

}  // namespace
