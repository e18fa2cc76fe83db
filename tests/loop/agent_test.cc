// The agent (loop/agent.h) asked for one action at a time, stepping a world with the loop's own
// steps, gives `knuckle plan`'s run exactly: the same actions, costs and verdicts.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/io/rng.h"
#include "knuckle/loop/agent.h"
#include "knuckle/loop/plan.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/worlds/noisy_sensor_world.h"
#include "knuckle/worlds/quasi_static_world.h"

namespace knuckle::test {
namespace {

struct Driven {
  std::vector<int> actions;
  StepCost total;
  bool reached = false;
  PlanStatus status = PlanStatus::reached;
  std::string reason;
};

// The agent drives Eq. 1's world (as plan_mcts builds it) until it stops.
Driven drive(const Scenario& s, Agent& agent) {
  const bool per_action = s.plant.noise == PlantNoise::per_action;
  const FingerProblem nominal(planner_belief(s, per_action));
  QuasiStaticWorld eq1(nominal_belief(s), Rng::derive(s.planner.seed, streams::kQuasiStaticWorld), s.plant.noise);
  NoisySensorWorld world(eq1, s.plant.sensor_noise_deg, Rng::derive(s.planner.seed, streams::kSensor));
  LoopState ls;
  TraceRow row = start_world(world, nominal, ls);
  Driven d;
  agent.reset(s.planner.seed);
  for (;;) {
    const int a = agent.act(ls.controls.p_psi, ls.controls.t_n, ls.seen.theta_rad);
    if (a < 0) break;
    d.actions.push_back(a);
    row = execute_action(world, nominal, nominal.finger(), row, a, ls);
  }
  d.total = row.cumulative;
  d.status = agent.status();
  d.reason = agent.reason();
  return d;
}

std::vector<int> actions_of(const PlanResult& r) {
  std::vector<int> a;
  for (size_t i = 1; i < r.trace.size(); ++i) a.push_back(r.trace[i].action);
  return a;
}

class AgentRun : public ::testing::TestWithParam<std::tuple<std::string, double, std::string>> {};

TEST_P(AgentRun, AskedStepByStepGivesThePlanOfTheClosedLoop) {
  const auto& [goal, sigma, noise] = GetParam();
  Scenario s = grasp(goal);
  s.planner.mcts.iterations = 150;
  s.finger.sigma = sigma;
  s.plant.noise = noise == "per_episode" ? PlantNoise::per_episode : PlantNoise::per_action;
  s.planner.seed = 4;
  const PlanResult r = plan_mcts(s);
  Agent agent(s, AgentWorld::quasi_static);
  const Driven d = drive(s, agent);
  EXPECT_EQ(d.actions, actions_of(r));
  EXPECT_EQ(d.total.positive_work, r.total().positive_work);  // exactly: the same run
  EXPECT_EQ(d.total.eq2, r.total().eq2);
  EXPECT_EQ(d.status, r.status);
  EXPECT_EQ(d.reason, r.reason);
}

INSTANTIATE_TEST_SUITE_P(Grasps, AgentRun,
                         ::testing::Values(std::make_tuple("pinch", 0.0, "per_action"),
                                           std::make_tuple("wrap", 0.0, "per_action"),
                                           std::make_tuple("pinch", 0.1, "per_action"),
                                           std::make_tuple("wrap", 0.1, "per_episode")));

TEST(Agent, ResetsWithoutASeedMoveOnAndTheSameSeedRepeats) {
  Scenario s = grasp("pinch");
  s.finger.sigma = 0.1;
  s.planner.mcts.iterations = 80;
  Agent agent(s, AgentWorld::quasi_static);
  agent.reset();
  EXPECT_EQ(agent.seed(), s.planner.seed);
  agent.reset();
  EXPECT_EQ(agent.seed(), s.planner.seed + 1);
  Scenario at9 = s;
  at9.planner.seed = 9;
  Agent a(at9, AgentWorld::quasi_static), b(at9, AgentWorld::quasi_static);
  EXPECT_EQ(drive(at9, a).actions, drive(at9, b).actions);
}

TEST(Agent, SaysWhyTheLoopWouldStop) {
  Scenario s = grasp("pinch");
  s.finger.neutral_rad = Eigen::Vector3d(deg2rad(25), 0, 0);  // beyond the stiffness range (K_max/K_min)
  Agent agent(s, AgentWorld::quasi_static);
  const Driven d = drive(s, agent);
  EXPECT_TRUE(d.actions.empty());
  EXPECT_EQ(d.status, PlanStatus::unreachable);
  EXPECT_EQ(d.reason, plan_mcts(s).reason);
  EXPECT_NE(d.reason.find("K_max/K_min"), std::string::npos) << d.reason;
  // Controls off the lattice are not what an environment shows.
  agent.reset();
  EXPECT_THROW(agent.act(Eigen::Vector3d(0.1, 0, 0), 0, s.finger.neutral_rad), InputError);
  // Nor are controls beyond its limits, or numbers that are none.
  const double dp = s.problem.pressure_step_psi, top = s.finger.pressure_max_psi[0];
  for (const Joints p : {Eigen::Vector3d(-dp, 0, 0), Eigen::Vector3d(0, top + dp, 0),
                                   Eigen::Vector3d(0, 0, NAN), Eigen::Vector3d(1e300, 0, 0)})
    EXPECT_THROW(agent.act(p, 0, s.finger.neutral_rad), InputError) << p.transpose();
  EXPECT_THROW(agent.act(Eigen::Vector3d::Zero(), -s.problem.tension_step_n, s.finger.neutral_rad), InputError);
  EXPECT_THROW(agent.act(Eigen::Vector3d::Zero(), s.finger.tension_max_n + 1, s.finger.neutral_rad), InputError);
  EXPECT_THROW(agent.act(Eigen::Vector3d::Zero(), NAN, s.finger.neutral_rad), InputError);
  EXPECT_THROW(agent.act(Eigen::Vector3d::Zero(), 0, Eigen::Vector3d(NAN, 0, 0)), InputError);
}

}  // namespace
}  // namespace knuckle::test
