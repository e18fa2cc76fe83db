// The exact reference for per-action noise (lattice_mdp.h): its expected step costs against Monte
// Carlo, its value against Dijkstra at σ = 0 and against the mean of its own executed runs.
#include <gtest/gtest.h>

#include <cmath>

#include "fixture.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/records/trace.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {
Scenario grasp(const std::string& name, double sigma) {
  Scenario s = shipped(name + ".yaml");
  s.finger.sigma = sigma;
  return s;
}

// The lattice point near the noise-free target where the goal test passes most often.
FingerState likeliest_goal_point(const FingerProblem& prob) {
  const FingerProblem::Target& t = prob.target();
  FingerState best{t.p, t.t, Eigen::Vector3d::Zero()};
  for (int a = 0; a <= t.p[0] + 3; ++a)
    for (int b = std::max(0, t.p[1] - 3); b <= t.p[1] + 3; ++b)
      for (int c = std::max(0, t.p[2] - 3); c <= t.p[2] + 3; ++c)
        for (int k = std::max(1, t.t - 15); k <= t.t + 15; ++k) {
          const FingerState x{{a, b, c}, k, Eigen::Vector3d::Zero()};
          if (prob.goal_probability(x) > prob.goal_probability(best)) best = x;
        }
  return best;
}

struct Sample {
  double mean, se;
};

// E[positive work of x → x' · 1{goal test failed at x}] (or unconditioned) by drawing both
// stiffness factors as the quasi-static world does.
Sample monte_carlo(const FingerProblem& prob, const FingerState& at, int a, bool unconditioned, int n, uint64_t seed) {
  Rng rng(seed);
  const FingerParams& f = prob.finger();
  const FingerState y = prob.apply(at, a);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d k0 = prob.stiffness(at), k1 = prob.stiffness(y);
    for (int j = 0; j < 3; ++j) k0[j] *= stiffness_factor(f.sigma, rng);
    for (int j = 0; j < 3; ++j) k1[j] *= stiffness_factor(f.sigma, rng);
    FingerState x = at;
    x.dtheta = deflection(k0, f.moment_arm_mm, prob.tension_n(at));
    const Eigen::Vector3d d1 = deflection(k1, f.moment_arm_mm, prob.tension_n(y));
    double c = step_cost(x.dtheta, d1, k1, prob.pressures_psi(at), prob.pressures_psi(y), prob.gamma()).positive_work;
    if (!unconditioned && prob.is_goal(x)) c = 0;
    sum += c;
    sum2 += c * c;
  }
  const double m = sum / n;
  return {m, std::sqrt(std::max(0.0, sum2 / n - m * m) / n)};
}
}  // namespace

TEST(LatticeMdp, ExpectedStepCostsMatchMonteCarlo) {
  // Where the goal test passes most often near the pinch's target (so the conditioning matters),
  // at half its tension, at σ = 0.20 and at 0.02, where that point passes most of the time and the
  // failed-test part is the small remainder of a band wide in ε (4 nodes a joint missed it).
  for (const double sigma : {0.02, 0.10, 0.20}) {
    const FingerProblem prob(nominal_belief(grasp("pinch", sigma)));
    const FingerState target = likeliest_goal_point(prob);
    FingerState half = target;
    half.t /= 2;
    ASSERT_GT(prob.goal_probability(target), 0.003);
    int checked = 0;
    for (const FingerState& at : {target, half})
      for (int a = 0; a < FingerProblem::kNumActions; ++a) {
        if (!prob.available(at, a)) continue;
        for (const bool unconditioned : {false, true}) {
          const double exact = expected_step_cost(prob, at, a, unconditioned);
          const Sample mc = monte_carlo(prob, at, a, unconditioned, 200000, 7 + a);
          EXPECT_NEAR(exact, mc.mean, 4 * mc.se + 1e-3 * std::fabs(mc.mean))
              << "sigma " << sigma << " T " << at.t << " " << action_name(a) << (unconditioned ? "" : " | not goal");
          ++checked;
        }
      }
    EXPECT_GE(checked, 2 * 2 * 7);  // P1− is unavailable at P1 = 0
  }
}

TEST(LatticeMdp, TheCostOfAStepFromSeenAnglesMatchesMonteCarlo) {
  // Given the angles observed at x only the factor drawn at x' is unknown: the closed form against
  // draws of it, from angles a drawn factor of 0.85 (soft) and 1.2 (stiff) put there.
  const FingerProblem prob(nominal_belief(grasp("pinch", 0.10)));
  const FingerParams& f = prob.finger();
  FingerState x = likeliest_goal_point(prob);
  int checked = 0;
  for (const double g : {0.85, 1.2}) {
    x.dtheta = deflection(prob.stiffness(x) * g, f.moment_arm_mm, prob.tension_n(x));
    for (int a = 0; a < FingerProblem::kNumActions; ++a) {
      if (!prob.available(x, a)) continue;
      const FingerState y = prob.apply(x, a);
      Rng rng(11 + a);
      double sum = 0, sum2 = 0;
      const int n = 200000;
      for (int i = 0; i < n; ++i) {
        Eigen::Vector3d k1 = prob.stiffness(y);
        for (int j = 0; j < 3; ++j) k1[j] *= stiffness_factor(f.sigma, rng);
        const Eigen::Vector3d d1 = deflection(k1, f.moment_arm_mm, prob.tension_n(y));
        const double c = step_cost(x.dtheta, d1, k1, prob.pressures_psi(x), prob.pressures_psi(y), prob.gamma()).positive_work;
        sum += c;
        sum2 += c * c;
      }
      const double m = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - m * m) / n);
      EXPECT_NEAR(expected_step_cost_seen(prob, x, a), m, 4 * se + 1e-3 * std::fabs(m)) << g << " " << action_name(a);
      ++checked;
    }
  }
  EXPECT_GE(checked, 2 * 7);
}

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

TEST(LatticeMdp, ALargerBoxGivesTheSameValue) {
  for (const char* g : {"pinch", "wrap"}) {
    const FingerProblem prob(nominal_belief(grasp(g, 0.10)));
    LatticeMdpOptions small, large;
    small.nodes = large.nodes = 3;  // the box is what is compared, not the quadrature
    large.pressure_margin = 2 * small.pressure_margin;
    large.tension_margin = 2 * small.tension_margin;
    const LatticeMdp a(prob, small), b(prob, large);
    EXPECT_GT(b.states(), 2 * a.states());
    EXPECT_NEAR(a.start_value(), b.start_value(), 1e-9) << g;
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

TEST(LatticeMdp, OptimalPrintsTheReferenceOfEachNoiseModel) {
  const CliRun per_action = cli("optimal " + model("pinch.yaml") + " --sigma 0.05 --seed 3");
  EXPECT_EQ(per_action.status, 0) << per_action.output;
  EXPECT_NE(per_action.output.find("method           lattice-mdp"), std::string::npos) << per_action.output;
  EXPECT_NE(per_action.output.find("expected cost"), std::string::npos) << per_action.output;
  const CliRun exact = cli("optimal " + model("pinch.yaml"));
  EXPECT_NE(exact.output.find("method           optimal"), std::string::npos) << exact.output;
  EXPECT_EQ(exact.output.find("expected cost"), std::string::npos) << exact.output;
}

TEST(LatticeMdp, RefusesWhatItCannotAnswer) {
  // Above σ = 0.2 its quadrature's model (no floor on the next factor) does not hold; a box above
  // 2·10⁶ states would take minutes and gigabytes; both exit 2 naming the key. An unavailable
  // action has no expected cost.
  const CliRun wide = cli("optimal " + model("pinch.yaml") + " --sigma 0.3");
  EXPECT_EQ(wide.status, 2) << wide.output;
  EXPECT_NE(wide.output.find("finger.sigma"), std::string::npos) << wide.output;
  const CliRun fine = cli("optimal " + model("pinch.yaml") + " --sigma 0.1 --set problem.tension_step_n=0.01");
  EXPECT_EQ(fine.status, 2) << fine.output;
  EXPECT_NE(fine.output.find("problem.tension_step_n"), std::string::npos) << fine.output;
  const FingerProblem prob(nominal_belief(grasp("pinch", 0.1)));
  EXPECT_THROW(expected_step_cost(prob, FingerState{}, P1_down), std::invalid_argument);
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
  for (int a = 0; a < FingerProblem::kNumActions; ++a) {
    if (!prob.available(x, a)) continue;
    double cost = 0;
    x.dtheta = Eigen::Vector3d(0.1, 0.2, 0.3);
    prob.step_mean(x, a, cost);
    const double want = expected_step_cost(prob, x, a) / (1 - prob.goal_probability(x)) + s.planner.step_penalty_nmm;
    EXPECT_NEAR(cost, want, 1e-12) << action_name(a);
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
