// `belief.estimator: auto` in the loop: the estimator it picks by the world's error, and the same
// run as the value it stands for.
#include <gtest/gtest.h>

#include <string>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/loop/plan.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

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

}  // namespace
