// The finger description (scenario.h FingerParams): the knuckle count sizes every per-knuckle key,
// stiffness tables are read and checked, and a bad description names its key.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

const char* kFour = R"(finger:
  knuckles: 4
  neutral_deg: [40, 0, 0, 0]
  link_length_mm: [45, 35, 28, 20]
  link_radius_mm: [8, 7, 6, 5]
  range_max_deg: [120, 115, 110, 100]
goal:
  angles_deg: [75, 30, 25, 20]
)";

// The error a scenario text with `settings` gives (its key and message), or "" if it loads.
std::string refusal(const std::string& text, const std::vector<Setting>& settings = {}) {
  try {
    parse_scenario(text, "four.yaml", settings);
  } catch (const ScenarioError& e) {
    return e.key() + ": " + e.what();
  }
  return "";
}

TEST(FingerDescription, TheKnuckleCountSizesEveryPerKnuckleKey) {
  const Scenario s = parse_scenario(kFour, "four.yaml");
  EXPECT_EQ(s.finger.knuckles(), 4);
  // Left out, a default that is the same for every knuckle is taken for each of the four.
  EXPECT_EQ(s.finger.k0_nmm_per_rad, Joints::Constant(4, 100));
  EXPECT_EQ(s.finger.alpha_per_psi, Joints::Constant(4, 0.3));
  EXPECT_EQ(s.finger.pressure_max_psi, Joints::Constant(4, 5));
  EXPECT_EQ(s.finger.range_min_rad.size(), 4);
  EXPECT_EQ(s.goal.angles_rad.size(), 4);
  EXPECT_EQ(s.finger.tables.size(), 4u);
  // One number is taken for every knuckle where a key allows it.
  const Scenario t = parse_scenario(kFour, "four.yaml", {{"finger.alpha_per_psi", "0.2"}, {"finger.moment_arm_mm", "[1, 1.5, 2, 2.5]"}});
  EXPECT_EQ(t.finger.alpha_per_psi, Joints::Constant(4, 0.2));
  EXPECT_DOUBLE_EQ(t.finger.moment_arm_mm[3], 2.5);
  // The paper's finger is the default description: three knuckles and DESIGN's links.
  const Scenario p = grasp("pinch");
  EXPECT_EQ(p.finger.knuckles(), 3);
  EXPECT_EQ(p.finger.link_length_mm, Eigen::Vector3d(50, 35, 25));
  EXPECT_EQ(p.finger.link_radius_mm, Eigen::Vector3d(8, 7, 6));
}

TEST(FingerDescription, BadDescriptionsNameTheirKey) {
  auto expect = [](const std::string& why, const std::string& key, const std::string& words) {
    EXPECT_EQ(why.rfind(key, 0), 0u) << why;
    EXPECT_NE(why.find(words), std::string::npos) << why;
  };
  expect(refusal(kFour, {{"finger.knuckles", "7"}}), "finger.knuckles", "expected a whole number in [1, 6]");
  expect(refusal(kFour, {{"finger.knuckles", "0"}}), "finger.knuckles", "expected a whole number in [1, 6]");
  expect(refusal(kFour, {{"finger.neutral_deg", "[40, 0, 0]"}}), "finger.neutral_deg",
         "expected a list of 4 numbers, one per knuckle (finger.knuckles: 4)");
  expect(refusal(kFour, {{"goal.angles_deg", "[75, 30, 25]"}}), "goal.angles_deg", "a list of 4 numbers");
  expect(refusal(kFour, {{"finger.link_length_mm", "[45, 0, 28, 20]"}}), "finger.link_length_mm[1]", "a link length");
  expect(refusal(kFour, {{"finger.moment_arm_mm", "[1, 1, 0, 1]"}}), "finger.moment_arm_mm[2]", "a moment arm > 0");
  expect(refusal(kFour, {{"finger.moment_arm_mm", "-1"}}), "finger.moment_arm_mm[0]", "a moment arm > 0");
  // A finger of 4 without its own links: the defaults describe the paper's three.
  std::string no_links = kFour;
  no_links.erase(no_links.find("  link_length_mm"), std::string("  link_length_mm: [45, 35, 28, 20]\n").size());
  expect(refusal(no_links), "finger.link_length_mm", "the default is the paper's 3");
  // Stiffness tables: monotone, positive, from 0 psi to the limit, one map per knuckle.
  const std::string table = "[linear, linear, linear, {p_psi: [0, 2.5, 5], k_nmm_per_rad: [80, ";
  expect(refusal(kFour, {{"finger.stiffness_maps", table + "120, 110]}]"}}), "finger.stiffness_maps[3].k_nmm_per_rad[2]",
         "does not fall");
  expect(refusal(kFour, {{"finger.stiffness_maps", table + "-1, 110]}]"}}), "finger.stiffness_maps[3].k_nmm_per_rad[1]",
         "a stiffness > 0");
  expect(refusal(kFour, {{"finger.stiffness_maps", "[linear, linear, linear, {p_psi: [0, 3, 2], k_nmm_per_rad: [1, 2, 3]}]"}}),
         "finger.stiffness_maps[3].p_psi[2]", "strictly increasing");
  expect(refusal(kFour, {{"finger.stiffness_maps", "[linear, linear, linear, {p_psi: [0, 4], k_nmm_per_rad: [1, 2]}]"}}),
         "finger.stiffness_maps[3].p_psi", "reach finger.pressure_max_psi");
  expect(refusal(kFour, {{"finger.stiffness_maps", "[linear, linear, linear]"}}), "finger.stiffness_maps",
         "a list of 4 maps");
  expect(refusal(kFour, {{"finger.stiffness_maps", "[linear, linear, linear, cubic]"}}), "finger.stiffness_maps[3]",
         "expected 'linear' or a table");
}

class FingerTable : public ScratchTest {};

TEST_F(FingerTable, ATableFromACsvNamesItsFileLineAndColumn) {
  struct {
    const fs::path& path() const { return d; }
    fs::path d;
  } dir{dir_};
  write_file(dir.path() / "distal.csv", "p_psi,k_nmm_per_rad\n0,80\n2.5,120\n5,nan\n");
  std::string yaml = kFour;
  yaml.insert(yaml.find("goal:"), "  stiffness_maps: [linear, linear, linear, {csv: distal.csv}]\n");
  write_file(dir.path() / "four.yaml", yaml);
  try {
    load_scenario((dir.path() / "four.yaml").string());
    FAIL() << "a NaN in the table was accepted";
  } catch (const InputError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find("distal.csv"), std::string::npos) << why;
    EXPECT_NE(why.find("line 4"), std::string::npos) << why;
    EXPECT_NE(why.find("k_nmm_per_rad"), std::string::npos) << why;
  }
  write_file(dir.path() / "distal.csv", "p_psi,stiffness\n0,80\n5,120\n");
  try {
    load_scenario((dir.path() / "four.yaml").string());
    FAIL() << "a table without its column was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k_nmm_per_rad"), std::string::npos) << e.what();
  }
  write_file(dir.path() / "distal.csv", "p_psi,k_nmm_per_rad,sigma\n0,80,0.05\n2.5,120,0.04\n5,200,0.06\n");
  const Scenario s = load_scenario((dir.path() / "four.yaml").string());
  ASSERT_FALSE(s.finger.tables[3].empty());
  EXPECT_DOUBLE_EQ(s.finger.k0_nmm_per_rad[3], 80);                  // the table's K at 0 psi
  EXPECT_DOUBLE_EQ(s.finger.alpha_per_psi[3], (200.0 / 80 - 1) / 5);  // its mean slope
  // Written back inline: a run folder's scenario loads wherever it is.
  const Scenario back = parse_scenario(to_yaml(s), "run/scenario.yaml");
  EXPECT_EQ(back.finger.tables[3].k_nmm_per_rad, s.finger.tables[3].k_nmm_per_rad);
  EXPECT_EQ(back.finger.tables[3].sigma, s.finger.tables[3].sigma);
}

TEST(StiffnessTable, LinearAndMonotoneInterpolation) {
  StiffnessTable m;
  m.p_psi = {0, 1, 2, 5};
  m.k_nmm_per_rad = {100, 100, 160, 250};
  for (size_t i = 0; i < m.p_psi.size(); ++i) EXPECT_DOUBLE_EQ(table_stiffness(m, m.p_psi[i]), m.k_nmm_per_rad[i]);
  EXPECT_DOUBLE_EQ(table_stiffness(m, 1.5), 130);
  EXPECT_DOUBLE_EQ(table_stiffness(m, 9), 250);  // constant beyond the last point
  m.monotone_spline = true;
  double last = 0;
  for (int i = 0; i <= 500; ++i) {
    const double p = 5.0 * i / 500, k = table_stiffness(m, p);
    EXPECT_GE(k, last - 1e-12) << p;  // never falls, never overshoots the flat start
    EXPECT_LE(k, 250 + 1e-12);
    if (p <= 1) {
      EXPECT_NEAR(k, 100, 1e-12) << p;
    }
    last = k;
  }
  for (size_t i = 0; i < m.p_psi.size(); ++i) EXPECT_NEAR(table_stiffness(m, m.p_psi[i]), m.k_nmm_per_rad[i], 1e-12);
  // A finger with the table: the planner's map is the table, scaled with the knuckle's factor.
  FingerParams f = grasp("pinch").finger;
  f.tables[2] = m;
  derive_table_parameters(f);
  EXPECT_DOUBLE_EQ(knuckle_stiffness(f, 2, 1.5), table_stiffness(m, 1.5));
  EXPECT_DOUBLE_EQ(knuckle_stiffness(scaled_stiffness(f, Eigen::Vector3d(1, 1, 1.2)), 2, 1.5), 1.2 * table_stiffness(m, 1.5));
}

}  // namespace
