// A scenario as YAML (scenario.h parse_scenario, to_yaml): duplicate and complex keys and a second
// document refused; what a run folder's scenario.yaml holds reads back as what was run.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fixture.h"
#include "knuckle/io/errors.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// Complex keys, duplicate keys and a second document.
TEST(ScenarioYaml, DuplicateKeysComplexKeysAndASecondDocumentAreRefused) {
  const std::string base = "finger:\n  neutral_deg: [50, 0, 0]\n";
  const std::string goal = "goal:\n  angles_deg: [85, 25, 20]\n";
  auto key_of = [&](const std::string& text) {
    try {
      parse_scenario(text, "x.yaml");
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), "x.yaml");
      return e.key() + " | " + e.detail();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(key_of(base + "  sigma: 0\n  sigma: 0.2\n" + goal).rfind("finger.sigma | given twice", 0), 0u);
  EXPECT_EQ(key_of(base + goal + "goal:\n  angles_deg: [1, 2, 3]\n").rfind("goal | given twice", 0), 0u);
  EXPECT_NE(key_of(base + "  ? [a, b]\n  : 1\n" + goal).find("plain name as a key"), std::string::npos);
  EXPECT_NE(key_of(base + goal + "---\nfinger: {}\n").find("more than one YAML document"), std::string::npos);
  EXPECT_EQ(key_of(base + goal), "accepted");
  // Found by tests/fuzz/: NUL bytes (yaml-cpp took minutes) and a malformed second document
  // (YAML::LoadAll never returned) are refused at once.
  EXPECT_NE(key_of(std::string("\0\0\0, 100]\n", 11) + base + goal).find("control character 0x00"), std::string::npos);
  EXPECT_NE(key_of(",20]\n---\nx: ine ?: andeg: [825---\nx: 1\n ! ef25,20]\n---\nx: ine ?: andeg: [825---\n").find(
                "more than one YAML document"),
            std::string::npos);
  EXPECT_NE(key_of(base + goal + "  name: wr\xff\xfe" + "ap\n").find("not UTF-8 text"), std::string::npos);
}

// What a run folder's scenario.yaml holds reads back as what was run: angles given in degrees
// with four decimals come back to the last bit.
TEST(ScenarioYaml, AnglesInDegreesRoundTripExactly) {
  Scenario s = shipped("pinch.yaml");
  int differ = 0;
  for (int k = -1800000; k <= 1800000; k += 7919) {
    const double deg = k / 10000.0;
    s.finger.neutral_rad = Eigen::Vector3d(deg, std::round(deg * 5000) / 10000, -deg) * (M_PI / 180);
    const Scenario back = parse_scenario(to_yaml(s), "run/scenario.yaml");
    differ += back.finger.neutral_rad != s.finger.neutral_rad;
  }
  EXPECT_EQ(differ, 0);
}

}  // namespace
