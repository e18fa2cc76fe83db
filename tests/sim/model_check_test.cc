// A user's MJCF against the scenario's finger (sim/model_check.h): the shipped and the generated
// models pass; a model with another number of hinges, a missing knuckle, a tendon over too few
// joints or a tension that extends the finger is refused in one line that says what was expected.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <string>
#include <utility>
#include <vector>

#include "fixture.h"
#include "knuckle/sim/mjcf_writer.h"
#include "knuckle/sim/model_check.h"
#include "mujoco_fixture.h"
#include "sim/mjcf_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// `text` with `from` (which must occur) replaced by `to`.
std::string edited(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}
// The shipped finger with each `from` replaced by its `to`, checked as a 3-knuckle finger.
std::string finger_xml_mismatch(const std::vector<std::pair<std::string, std::string>>& edits) {
  std::string text = read_file(model("finger.xml"));
  for (const auto& [from, to] : edits) text = edited(text, from, to);
  ModelPtr m = load_mjcf_text(text);
  return m ? finger_model_mismatch(m.get(), 3, "") : "not loaded";
}
std::string finger_xml_mismatch(const std::string& from, const std::string& to) { return finger_xml_mismatch({{from, to}}); }
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(ModelCheck, TheShippedModelsPass) {
  for (const char* f : {"finger.xml", "finger_spatial.xml"}) {
    ModelPtr m = load_mjcf_file(model(f));
    ASSERT_TRUE(m);
    EXPECT_EQ(finger_model_mismatch(m.get(), 3, ""), "") << f;
  }
  ModelPtr g = load_mjcf_file(model("gripper.xml"));
  ASSERT_TRUE(g);
  // The lift slide and the objects' free joints are not the fingers'.
  for (const char* side : {"left_", "right_"}) EXPECT_EQ(finger_model_mismatch(g.get(), 3, side), "") << side;
}

TEST(ModelCheck, TheGeneratedModelsPassForEveryKnuckleCountAndOnlyForTheirOwn) {
  for (int n = 1; n <= 6; ++n) {
    ModelPtr f = load_mjcf_text(finger_mjcf(described(n))), g = load_mjcf_text(gripper_mjcf(described(n)));
    ASSERT_TRUE(f && g);
    EXPECT_EQ(finger_model_mismatch(f.get(), n, ""), "") << n;
    EXPECT_EQ(finger_model_mismatch(g.get(), n, "left_"), "") << n;
    EXPECT_EQ(finger_model_mismatch(g.get(), n, "right_"), "") << n;
    const int other = n == 6 ? 5 : n + 1;
    EXPECT_TRUE(has(finger_model_mismatch(f.get(), other, ""), "where the scenario's finger has " + std::to_string(other))) << n;
  }
}

TEST(ModelCheck, AFourHingeModelIsRefusedForAThreeKnuckleFingerNamingBothCounts) {
  // A fourth link, "tip", on the distal one.
  const std::string tip =
      "<body name=\"tip\" pos=\"0.025 0 0\"><joint name=\"tip\" range=\"-20 90\"/>"
      "<geom fromto=\"0 0 0 0.015 0 0\" size=\"0.005\"/></body>\n            <site name=\"tip\"";
  const std::string e = finger_xml_mismatch("<site name=\"tip\"", tip);
  EXPECT_EQ(e,
            "has 4 hinge joints (proximal, middle, distal, tip) where the scenario's finger has 3 knuckles "
            "(finger.knuckles): expected hinges proximal, middle, distal");
  // And the 3-knuckle model against a 4-knuckle scenario.
  ModelPtr m = load_mjcf_file(model("finger.xml"));
  ASSERT_TRUE(m);
  EXPECT_EQ(finger_model_mismatch(m.get(), 4, ""),
            "has 3 hinge joints (proximal, middle, distal) where the scenario's finger has 4 knuckles (finger.knuckles): "
            "expected hinges proximal, middle1, middle2, distal");
}

TEST(ModelCheck, AGripperFingerIsCountedByItsPrefix) {
  ModelPtr g = load_mjcf_file(model("gripper.xml"));
  ASSERT_TRUE(g);
  const std::string e = finger_model_mismatch(g.get(), 2, "left_");
  EXPECT_EQ(e,
            "has 3 hinge joints in the finger 'left_' (left_proximal, left_middle, left_distal) where the scenario's finger "
            "has 2 knuckles (finger.knuckles): expected hinges left_proximal, left_distal");
}

TEST(ModelCheck, AMissingKnuckleActuatorIsRefused) {
  const std::string knuckle2 =
      "<general name=\"knuckle2\" joint=\"middle\" dyntype=\"filter\" dynprm=\"0.05\" gaintype=\"affine\" gainprm=\"0 -0.03 0\"\n"
      "             biastype=\"affine\" biasprm=\"0 -0.1 0\" ctrllimited=\"true\" ctrlrange=\"0 5\"/>";
  const std::string e = finger_xml_mismatch(knuckle2, "");
  EXPECT_TRUE(has(e, "has no actuator 'knuckle2'")) << e;
  EXPECT_TRUE(has(e, "expected general actuators knuckle1 … knuckle3 on proximal, middle, distal")) << e;
  // On the wrong joint, or without the filter.
  EXPECT_TRUE(has(finger_xml_mismatch("name=\"knuckle2\" joint=\"middle\"", "name=\"knuckle2\" joint=\"distal\""),
                  "'knuckle2' on something other than the hinge 'middle'"));
  EXPECT_TRUE(has(finger_xml_mismatch("dynprm=\"0.05\" gaintype=\"affine\" gainprm=\"0 -0.03 0\"\n             biastype=\"affine\" biasprm=\"0 -0.1 0\" ctrllimited=\"true\" ctrlrange=\"0 5\"/>\n  </actuator>",
                                      "dynprm=\"0.05\" gaintype=\"fixed\" gainprm=\"1\" ctrllimited=\"true\" ctrlrange=\"0 5\"/>\n  </actuator>"),
                  "'knuckle3' without filter dynamics and affine gain and bias"));
}

TEST(ModelCheck, ATendonOverTwoOfThreeJointsIsRefused) {
  const std::string e = finger_xml_mismatch("<joint joint=\"distal\" coef=\"-0.001\"/>", "");
  EXPECT_EQ(e, "has the tendon 'flexor' over proximal, middle: expected a tendon 'flexor' over the hinges proximal, middle, "
               "distal and nothing else");
  EXPECT_TRUE(has(finger_xml_mismatch({{"<fixed name=\"flexor\">", "<fixed name=\"extensor\">"},
                                       {"tendon=\"flexor\"", "tendon=\"extensor\""}}),
                  "has no tendon 'flexor'"));
  // Over a joint that is not the finger's: a fixed tendon over the hinges and a slide beside them.
  const std::string slide = "<body name=\"base\" pos=\"0 0 0.12\">\n      <joint name=\"rail\" type=\"slide\" axis=\"1 0 0\" range=\"-0.01 0.01\"/>";
  const std::string e2 = finger_xml_mismatch({{"<body name=\"base\" pos=\"0 0 0.12\">", slide},
                                              {"<joint joint=\"distal\" coef=\"-0.001\"/>",
                                               "<joint joint=\"distal\" coef=\"-0.001\"/><joint joint=\"rail\" coef=\"1\"/>"}});
  EXPECT_TRUE(has(e2, "over proximal, middle, distal, rail: expected")) << e2;
}

TEST(ModelCheck, ATensionThatExtendsTheFingerIsRefused) {
  const std::string e = finger_xml_mismatch("tendon=\"flexor\" gear=\"-1\"", "tendon=\"flexor\" gear=\"1\"");
  EXPECT_TRUE(has(e, "'tension' (gear 1) extending the hinge 'proximal'")) << e;
  EXPECT_TRUE(has(finger_xml_mismatch("<motor name=\"tension\"", "<motor name=\"pull\""), "has no actuator 'tension'"));
}
