// The belief (belief.h): the scenario says what the planner assumes apart from what the world
// draws; a run planned on each differs (plan.h, hence this folder).
#include <gtest/gtest.h>

#include <optional>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

// The scenario says the world and the belief apart: `belief.sigma` is the noise the planner
// assumes, the world keeps drawing finger.sigma.
TEST(Belief, TheFileSaysWhatThePlannerAssumesApartFromTheWorld) {
  const std::string base = read_file(model("pinch.yaml"));
  Scenario told = parse_scenario(base, "pinch.yaml");
  EXPECT_FALSE(told.belief.sigma.has_value());
  EXPECT_EQ(planner_belief(told, true).finger.sigma, 0.0);
  told.finger.sigma = 0.1;
  EXPECT_EQ(planner_belief(told, true).finger.sigma, 0.1);   // the world redraws per action: the truth
  EXPECT_EQ(planner_belief(told, false).finger.sigma, 0.0);  // per episode: a bias, not noise
  Scenario blind = parse_scenario(base + "belief:\n  sigma: 0\n", "pinch.yaml");
  blind.finger.sigma = 0.1;
  ASSERT_TRUE(blind.belief.sigma.has_value());
  EXPECT_EQ(planner_belief(blind, true).finger.sigma, 0.0);
  EXPECT_EQ(nominal_belief(blind).finger.sigma, 0.1);  // the world still draws its noise
  const Scenario back = parse_scenario(to_yaml(blind), "run/scenario.yaml");
  EXPECT_EQ(back.belief.sigma, std::optional<double>(0.0));
  // Planned on a belief without noise in a noisy world, the run differs from the one told the truth.
  told.planner.seed = blind.planner.seed = 4;
  EXPECT_NE(plan_mcts(told).trace.size() * 1000 + plan_mcts(told).reversals,
            plan_mcts(blind).trace.size() * 1000 + plan_mcts(blind).reversals);
  try {
    parse_scenario(base + "belief:\n  sigma: -1\n", "pinch.yaml");
    FAIL() << "accepted a negative belief.sigma";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "belief.sigma");
  }
  EXPECT_THROW(parse_scenario(base + "belief:\n  sigmaa: 0\n", "pinch.yaml"), ScenarioError);
}

}  // namespace
