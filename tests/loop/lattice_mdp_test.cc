// The exact reference for per-action noise (lattice_mdp.h) in runs of the loop (plan.h
// plan_lattice_mdp, plan_mcts): its value against Dijkstra at σ = 0 and against the mean of its own
// executed runs, its advantages against another planner's, and the planner charged its step costs.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"
#include "planners/lattice_mdp_fixture.h"

using namespace knuckle;
using namespace knuckle::test;

TEST(LatticeMdp, AdvantagesPredictAnotherPlannersMeanCost) {
  // The performance-difference identity behind bench's "adv. ratio": for any policy, angle-aware or
  // not, E[cost] = the MDP's expected cost + E[Σ advantages]. A weak MCTS (2 iterations a step,
  // which looks at the root's angles) in 300 seeds: its sample mean against the identity's
  // estimate, which must also have the smaller spread (the run length's is gone from it).
  Scenario base = grasp("wrap", 0.05);
  base.planner.mcts.iterations = 2;
  const FingerProblem prob(nominal_belief(base));
  const LatticeMdp mdp(prob);
  const int n = 300;
  double c = 0, c2 = 0, e = 0, e2 = 0, d = 0, d2 = 0;
  for (int seed = 1; seed <= n; ++seed) {
    Scenario s = base;
    s.planner.seed = static_cast<uint64_t>(seed);
    const PlanResult r = plan_mcts(s);
    ASSERT_EQ(r.status, PlanStatus::reached) << seed;
    const double cost = r.total().positive_work, excess = advantage_excess(prob, mdp, r);
    c += cost, c2 += cost * cost, e += excess, e2 += excess * excess;
    d += cost - excess, d2 += (cost - excess) * (cost - excess);
  }
  auto sd = [n](double s, double s2) { return std::sqrt(std::max(0.0, s2 / n - (s / n) * (s / n))); };
  // cost − excess has the MDP's expected cost for its mean, whatever the planner did.
  EXPECT_NEAR(d / n, mdp.start_value(), 4 * sd(d, d2) / std::sqrt(n)) << "mean cost " << c / n;
  EXPECT_GT(e / n, 1.0);  // the weak planner does cost more than the reference
  EXPECT_LT(sd(e, e2), 0.5 * sd(c, c2));
  // A run of the reference's own policy has no advantage anywhere.
  EXPECT_EQ(advantage_excess(prob, mdp, plan_lattice_mdp(base, mdp)), 0.0);
}

TEST(LatticeMdp, AtSigmaZeroItIsTheDijkstraOptimum) {
  for (const char* g : {"pinch", "wrap"}) {
    const Scenario s = grasp(g, 0.0);
    const PlanResult opt = plan_optimal(s);
    const LatticeMdp mdp(FingerProblem(nominal_belief(s)));
    ASSERT_TRUE(mdp.solved());
    // The MDP adds 1e-6 N·mm a step to break ties.
    EXPECT_NEAR(mdp.start_value(), opt.total().positive_work, 1e-6 * opt.steps() + 1e-9) << g;
    const PlanResult run = plan_lattice_mdp(s, mdp);
    ASSERT_EQ(run.status, PlanStatus::reached) << g;
    EXPECT_NEAR(run.total().positive_work, opt.total().positive_work, 1e-9) << g;
    EXPECT_EQ(run.steps(), opt.steps()) << g;
  }
}

TEST(LatticeMdp, ItsExecutedRunsAverageItsExpectedCost) {
  // The whole model at once (costs, conditioning, goal probabilities): 300 runs of the policy in
  // the quasi-static world, whose mean must agree with the MDP's value.
  const Scenario base = grasp("pinch", 0.05);
  const LatticeMdp mdp(FingerProblem(nominal_belief(base)));
  double sum = 0, sum2 = 0;
  const int n = 300;
  for (int seed = 1; seed <= n; ++seed) {
    Scenario s = base;
    s.planner.seed = static_cast<uint64_t>(seed);
    const PlanResult r = plan_lattice_mdp(s, mdp);
    ASSERT_EQ(r.status, PlanStatus::reached) << seed;
    EXPECT_EQ(r.free_reversals, 0);
    sum += r.total().positive_work;
    sum2 += r.total().positive_work * r.total().positive_work;
  }
  const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
  EXPECT_NEAR(mean, mdp.start_value(), 4 * se) << "mean " << mean << " ± " << se;
}

TEST(LatticeMdp, TheSameSeedGivesTheSameRunAndAnyThreadCountTheSamePolicy) {
  const Scenario s = grasp("wrap", 0.10);
  const FingerProblem prob(nominal_belief(s));
  LatticeMdpOptions one, two;
  one.nodes = two.nodes = 3;
  one.threads = 1;
  two.threads = 2;
  const LatticeMdp a(prob, one), b(prob, two);
  EXPECT_EQ(a.start_value(), b.start_value());
  const PlanResult r1 = plan_lattice_mdp(s, a), r2 = plan_lattice_mdp(s, b);
  ASSERT_EQ(r1.trace.size(), r2.trace.size());
  for (size_t i = 0; i < r1.trace.size(); ++i) EXPECT_EQ(r1.trace[i].action, r2.trace[i].action);
  EXPECT_EQ(r1.total().positive_work, r2.total().positive_work);
}

TEST(ExpectedStepCosts, ThePlannerIsChargedTheMdpsCostAndNothingWithoutNoise) {
  // step_mean's cost with planner.expected_step_costs: the MDP's expected step cost, conditioned on
  // the goal test having failed where the step starts, plus the step penalty; the angles of the
  // state are not looked at. Without noise, or under eq2, the noise-free step's as before.
  Scenario s = grasp("pinch", 0.10);
  s.planner.expected_step_costs = true;
  const FingerProblem prob(nominal_belief(s));
  FingerState x = likeliest_goal_point(prob);
  ASSERT_GT(prob.goal_probability(x), 0.003);
  for (int a = 0; a < FingerProblem(nominal_belief(s)).num_actions(); ++a) {
    if (!prob.available(x, a)) continue;
    double cost = 0;
    x.dtheta = Eigen::Vector3d(0.1, 0.2, 0.3);
    prob.step_mean(x, a, cost);
    const double want = expected_step_cost(prob, x, a) / (1 - prob.goal_probability(x)) + s.planner.step_penalty_nmm;
    EXPECT_NEAR(cost, want, 1e-12) << action_name(a, 3);
    double again = 0;
    prob.step_mean(x, a, again);  // from the cache
    EXPECT_EQ(again, cost);
  }
  for (const bool eq2 : {false, true}) {
    Scenario q = s;
    if (eq2) q.problem.cost = CostMode::eq2;
    else q.finger.sigma = 0;
    Scenario off = q;
    off.planner.expected_step_costs = false;
    const PlanResult a = plan_mcts(q), b = plan_mcts(off);
    ASSERT_EQ(a.trace.size(), b.trace.size()) << eq2;
    for (size_t i = 0; i < a.trace.size(); ++i) EXPECT_EQ(a.trace[i].action, b.trace[i].action) << eq2;
  }
}

TEST(ExpectedStepCosts, BringThePlannerCloserToTheMdpPerAction) {
  // σ = 0.10 per action, 10 seeds a grasp: the advantage the planner gives away against the MDP's
  // policy (its expected excess cost, advantage_excess) with and without the expected costs.
  // bench measured 100 seeds: pinch 16.7 -> 7.1 N·mm a run, wrap 31 -> 3.0.
  for (const char* g : {"pinch", "wrap"}) {
    const Scenario base = grasp(g, 0.10);
    const FingerProblem prob(nominal_belief(base));
    const LatticeMdp mdp(prob);
    double with = 0, without = 0;
    for (int seed = 1; seed <= 10; ++seed) {
      Scenario s = base;
      s.planner.seed = static_cast<uint64_t>(seed);
      s.planner.expected_step_costs = false;
      const PlanResult off = plan_mcts(s);
      s.planner.expected_step_costs = true;  // the scenarios' default
      const PlanResult on = plan_mcts(s);
      ASSERT_EQ(on.status, PlanStatus::reached) << g << " " << seed;
      EXPECT_EQ(on.free_reversals, 0);
      if (off.status == PlanStatus::reached) without += advantage_excess(prob, mdp, off);
      with += advantage_excess(prob, mdp, on);
    }
    ASSERT_TRUE(std::isfinite(without)) << g;  // no run left the box (else the comparison is moot)
    EXPECT_LT(with, 0.6 * without) << g;
    EXPECT_LT(with / 10, 0.05 * mdp.start_value()) << g;  // within 5 % of the MDP, on these seeds
  }
}
