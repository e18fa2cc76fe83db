// The environment (episodes/env.h): Gymnasium's rules (every action can be stepped, a no-op at a
// limit costs nothing), the CLI's runs replayed exactly, the agent in MuJoCo equal to `knuckle
// episode`, and the vector of environments: autoreset on the next step, and results that do not
// depend on the thread count.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/episodes/env.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"
#include "knuckle/loop/agent.h"
#include "knuckle/loop/plan.h"

namespace knuckle::test {
namespace {

TEST(Env, AnActionAtAControlLimitIsANoOpThatCostsNothing) {
  Env env(grasp("pinch"), EnvWorld::quasi_static);
  env.reset(1);
  double before[7], after[7];
  env.observation(before);
  EXPECT_FALSE(env.available(P1_down));
  EXPECT_FALSE(env.step(P1_down));  // P1 is 0 already
  env.observation(after);
  EXPECT_TRUE(std::equal(before, before + 7, after));
  EXPECT_EQ(env.reward(), 0.0);
  EXPECT_FALSE(std::signbit(env.reward()));
  EXPECT_EQ(env.steps(), 1);
  EXPECT_EQ(env.last().cumulative.positive_work, 0.0);
  EXPECT_TRUE(env.step(T_up));
  env.observation(after);
  EXPECT_EQ(after[6], grasp("pinch").problem.tension_step_n);  // applied: the tendon pulls
  // Strict: the same action is refused, naming the mask.
  EnvOptions strict;
  strict.strict_actions = true;
  Env refusing(grasp("pinch"), EnvWorld::quasi_static, strict);
  refusing.reset(1);
  try {
    refusing.step(P1_down);
    ADD_FAILURE() << "accepted an action at a limit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("action_mask"), std::string::npos) << e.what();
  }
  EXPECT_EQ(refusing.steps(), 0);
}

TEST(Env, TheAgentInMujocoGivesTheEpisodeExactly) {
  Scenario s = grasp("pinch");
  s.planner.mcts.iterations = 60;
  s.planner.seed = 3;
  const EpisodeResult e = run_episode(s);
  Env env(s, EnvWorld::mujoco);
  Agent agent(s, AgentWorld::mujoco);
  env.reset(3);
  agent.reset(3);
  while (!env.terminated() && !env.truncated()) {
    const Joints p = env.state().controls.p_psi;
    const int a = agent.act(p, env.state().controls.t_n, env.state().seen.theta_rad);
    ASSERT_GE(a, 0) << agent.reason();
    env.step(a);
  }
  ASSERT_EQ(env.steps(), e.steps());
  EXPECT_EQ(env.last().cumulative.positive_work, e.total().positive_work);
  EXPECT_EQ(env.last().cumulative.eq2, e.total().eq2);
  for (size_t i = 0; i < e.trace.size(); ++i) EXPECT_EQ(env.trace()[i].action, e.trace[i].action) << "row " << i;
}

TEST(Env, ReplaysThePlanOfTheCliAndItsSeed) {
  Scenario s = grasp("wrap");
  s.finger.sigma = 0.1;
  s.planner.seed = 8;
  const PlanResult r = plan_mcts(s);
  Env env(s, EnvWorld::quasi_static);
  env.reset(8);
  for (size_t i = 1; i < r.trace.size(); ++i) EXPECT_TRUE(env.step(r.trace[i].action));
  EXPECT_EQ(env.last().cumulative.positive_work, r.total().positive_work);
  EXPECT_EQ(env.terminated(), r.status == PlanStatus::reached);
  // The same seed and actions again: the same run, to the bit (how a pickled environment restores).
  Env again(s, EnvWorld::quasi_static);
  again.reset(env.seed());
  for (int a : env.actions()) again.step(a);
  EXPECT_EQ(again.last().theta_rad, env.last().theta_rad);
}

// Random actions from a seeded stream, the same for every run of the test.
std::vector<int> random_actions(uint64_t seed, size_t n) {
  Rng rng(seed);
  std::vector<int> a(n);
  for (int& x : a) x = static_cast<int>(rng.uniform() * 8) % 8;
  return a;
}

TEST(VectorEnv, AutoresetsOnTheNextStepWithTheNextSeed) {
  Scenario s = grasp("pinch");
  s.planner.step_cap = 3;  // every run is truncated at its third step
  const int n = 4;
  VectorEnv v(s, EnvWorld::quasi_static, n, 2);
  std::vector<double> obs(n * 7), reward(n);
  std::vector<char> term(n), trunc(n), applied(n);
  auto* te = reinterpret_cast<bool*>(term.data());
  auto* tr = reinterpret_cast<bool*>(trunc.data());
  auto* ap = reinterpret_cast<bool*>(applied.data());
  v.reset(std::nullopt, obs.data());
  for (int i = 0; i < n; ++i) EXPECT_EQ(v.env(i).seed(), s.planner.seed + static_cast<uint64_t>(i));
  const std::vector<int> up(n, T_up);
  for (int k = 1; k <= 3; ++k) {
    v.step(up.data(), obs.data(), reward.data(), te, tr, ap);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(tr[i], k == 3);
      EXPECT_TRUE(ap[i]);
      EXPECT_DOUBLE_EQ(obs[i * 7 + 6], k * s.problem.tension_step_n);
    }
  }
  // The step after: each is reset (its action ignored), reward 0, neither flag, a new seed.
  v.step(up.data(), obs.data(), reward.data(), te, tr, ap);
  for (int i = 0; i < n; ++i) {
    EXPECT_FALSE(te[i] || tr[i] || ap[i]);
    EXPECT_EQ(reward[i], 0.0);
    EXPECT_EQ(obs[i * 7 + 6], 0.0);
    EXPECT_EQ(v.env(i).steps(), 0);
    EXPECT_EQ(v.env(i).seed(), s.planner.seed + static_cast<uint64_t>(i + n));
  }
}

TEST(VectorEnv, TheThreadCountDoesNotChangeAResultInMujoco) {
  // MuJoCo's settles are long enough for the pool (VectorEnv::on_pool), Eq. 1's steps are not.
  Scenario s = grasp("pinch");
  s.planner.step_cap = 6;
  const int n = 4, steps = 10;
  const std::vector<int> a = random_actions(11, static_cast<size_t>(n * steps));
  auto run = [&](int threads, bool* pooled) {
    VectorEnv v(s, EnvWorld::mujoco, n, threads);
    std::vector<double> obs(n * 7), reward(n), all;
    bool te[n], tr[n], ap[n];
    v.reset(uint64_t{2}, obs.data());
    for (int k = 0; k < steps; ++k) {
      v.step(a.data() + k * n, obs.data(), reward.data(), te, tr, ap);
      all.insert(all.end(), obs.begin(), obs.end());
      all.insert(all.end(), reward.begin(), reward.end());
      *pooled |= v.on_pool();
    }
    return all;
  };
  bool inline_pooled = false, pooled = false;
  const std::vector<double> one = run(1, &inline_pooled);
  EXPECT_EQ(one, run(2, &pooled));
  EXPECT_FALSE(inline_pooled);
  EXPECT_TRUE(pooled);
}

TEST(VectorEnv, TheThreadCountDoesNotChangeAResult) {
  Scenario s = grasp("wrap");
  s.finger.sigma = 0.1;
  s.planner.step_cap = 40;
  const int n = 16, steps = 200;
  auto run = [&](int threads) {
    VectorEnv v(s, EnvWorld::quasi_static, n, threads);
    std::vector<double> obs(n * 7), reward(n), all;
    bool te[n], tr[n], ap[n];
    v.reset(uint64_t{5}, obs.data());
    const std::vector<int> a = random_actions(7, static_cast<size_t>(n * steps));
    for (int k = 0; k < steps; ++k) {
      v.step(a.data() + k * n, obs.data(), reward.data(), te, tr, ap);
      all.insert(all.end(), obs.begin(), obs.end());
      all.insert(all.end(), reward.begin(), reward.end());
    }
    return all;
  };
  const std::vector<double> one = run(1);
  EXPECT_EQ(one, run(2));
  EXPECT_EQ(one, run(3));
  // And each environment of the vector is the single environment of its seed.
  Env single(s, EnvWorld::quasi_static);
  single.reset(5 + 3);
  const std::vector<int> a = random_actions(7, static_cast<size_t>(n * steps));
  double o[7];
  for (int k = 0; k < 10; ++k) {
    single.step(a[static_cast<size_t>(k * n + 3)]);
    single.observation(o);
    for (int j = 0; j < 7; ++j) EXPECT_EQ(o[j], one[static_cast<size_t>(k) * (n * 7 + n) + 3 * 7 + j]) << k;
  }
}

TEST(VectorEnv, AStrictBatchWithAnActionAtALimitIsRefusedBeforeAnyEnvironmentMoves) {
  VectorEnv v(grasp("pinch"), EnvWorld::quasi_static, 3, 1, /*strict_actions=*/true);
  std::vector<double> obs(21), reward(3);
  bool te[3], tr[3], ap[3];
  v.reset(uint64_t{1}, obs.data());
  const int at_limit[3] = {T_up, P1_down, T_up};  // P1 is 0: P1- would leave the limits
  try {
    v.step(at_limit, obs.data(), reward.data(), te, tr, ap);
    ADD_FAILURE() << "accepted P1- at P1 = 0 under strict_actions";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("actions[1]"), std::string::npos) << e.what();
  }
  for (int i = 0; i < 3; ++i) EXPECT_EQ(v.env(i).steps(), 0) << i;
  const int fine[3] = {T_up, T_up, T_up};
  v.step(fine, obs.data(), reward.data(), te, tr, ap);  // still usable: nothing moved
  for (int i = 0; i < 3; ++i) EXPECT_EQ(v.env(i).steps(), 1) << i;
}

TEST(VectorEnv, ABadActionNamesItsEnvironment) {
  VectorEnv v(grasp("pinch"), EnvWorld::quasi_static, 3, 1);
  std::vector<double> obs(21), reward(3);
  bool te[3], tr[3], ap[3];
  v.reset(uint64_t{1}, obs.data());
  const int bad[3] = {0, 9, 0};
  try {
    v.step(bad, obs.data(), reward.data(), te, tr, ap);
    ADD_FAILURE() << "accepted action 9";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("actions[1]"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace knuckle::test
