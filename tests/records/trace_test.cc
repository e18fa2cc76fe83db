// A plan's records (trace.h): the same seed writes the identical trace CSV and different seeds
// under noise different ones; hostile names round-trip through the scenario and the summary's JSON.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/records/trace.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(Planner, SameSeedGivesTheIdenticalTrace) {
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.10;
  s.planner.seed = 42;
  const PlanResult a = plan_mcts(s), b = plan_mcts(s);
  // The CSV holds every control, angle and cost to 9 significant digits; plan_s is wall time.
  auto without_time = [](PlanResult r) {
    for (auto& row : r.trace) row.plan_s = 0;
    return trace_csv(r);
  };
  EXPECT_EQ(without_time(a), without_time(b));
  ASSERT_EQ(a.trace.size(), b.trace.size());
  for (size_t i = 0; i < a.trace.size(); ++i) EXPECT_EQ(a.trace[i].theta_rad, b.trace[i].theta_rad);
}

TEST(Planner, DifferentSeedsUnderNoiseGiveDifferentTraces) {
  Scenario s = grasp("wrap");
  s.finger.sigma = 0.10;
  s.planner.seed = 1;
  const PlanResult a = plan_mcts(s);
  s.planner.seed = 2;
  const PlanResult b = plan_mcts(s);
  EXPECT_NE(trace_csv(a), trace_csv(b));
}

namespace {

// A goal named "a: b" or "#x", a model in "dir #1", a quote in a summary.
TEST(ScenarioYaml, HostileNamesRoundTripThroughTheScenarioAndTheSummary) {
  Scenario s = shipped("pinch.yaml");
  const PlanResult r = plan_optimal(s);
  for (const std::string& name : {std::string("a: b"), std::string("#x"), std::string("say \"hi\""), std::string("back\\slash"),
                                  std::string("tab\there"), std::string("~"), std::string("- x"),
                                  std::string("[x]"), std::string("ünïcödé")}) {
    s.goal.name = name;
    s.plant.model = s.plant.model_path = "/tmp/dir #1/it's: here/finger.xml";
    const Scenario back = parse_scenario(to_yaml(s), "/tmp/run/scenario.yaml");
    EXPECT_EQ(back.goal.name, name);
    EXPECT_EQ(back.plant.model_path, s.plant.model_path);
    EXPECT_EQ(back.finger.neutral_rad, s.finger.neutral_rad);  // numbers exactly, too
    EXPECT_EQ(back.goal.angles_rad, s.goal.angles_rad);
    const nlohmann::json j = nlohmann::json::parse(summary_json(s, r));
    EXPECT_EQ(j["goal"], name);
    EXPECT_EQ(j["status"], "reached");
  }
  // Control characters are refused in a name as they are in a file's bytes, however they came.
  for (const std::string& name : {std::string("line\nbreak"), std::string("\x01\x1f")}) {
    s.goal.name = name;
    try {
      validate(s);
      ADD_FAILURE() << "accepted a name with a control character";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("goal.name': holds the control character 0x"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
