// Fingers of other knuckle counts (the shipped 2-, 4- and 5-knuckle fingers) against their exact
// optima: Dijkstra, A* where Dijkstra's arrays do not fit, and the lattice MDP under noise.
#include <gtest/gtest.h>

#include "fixture.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/records/trace.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

TEST(KnuckleCount, ActionsAreNumberedPerKnuckleThenTheTendon) {
  EXPECT_EQ(num_actions(4), 10);
  EXPECT_EQ(action_name(6, 4), "P4+");
  EXPECT_EQ(action_name(7, 4), "P4-");
  EXPECT_EQ(action_name(8, 4), "T+");
  EXPECT_EQ(action_name(9, 4), "T-");
  EXPECT_EQ(action_name(6, 3), "T+");  // the paper's finger keeps its numbers
  EXPECT_EQ(action_name(2, 1), "T+");
  const FingerProblem prob(nominal_belief(shipped("finger4.yaml")));
  EXPECT_EQ(prob.num_actions(), 10);
  EXPECT_FALSE(prob.available(prob.start(), 10));
  EXPECT_TRUE(prob.available(prob.start(), prob.t_up()));
}

// Each shipped finger's MCTS at σ = 0 against the exact optimum: reached, within 1 %. The
// 4-knuckle finger's optimum by A*, which settles its 2.9e7 states' goal in a fraction of
// Dijkstra's time (the next test holds A* to Dijkstra on the other fingers).
TEST(KnuckleCount, MctsPlansWithinOnePercentOfTheOptimum) {
  for (const char* f : {"finger2.yaml", "finger4.yaml"}) {
    const Scenario s = shipped(f);
    const bool four = s.finger.knuckles() == 4;
    const PlanResult opt = plan_optimal(s, four ? ExactSearch::astar : ExactSearch::automatic);
    ASSERT_EQ(opt.status, PlanStatus::reached) << f << ": " << opt.reason;
    EXPECT_EQ(opt.method, four ? "optimal-astar" : "optimal") << f;
    const PlanResult r = plan_mcts(s);
    ASSERT_EQ(r.status, PlanStatus::reached) << f << ": " << r.reason;
    EXPECT_LE(r.total().positive_work, 1.01 * opt.total().positive_work) << f;
    EXPECT_GE(r.total().positive_work, opt.total().positive_work - 1e-9) << f;
    // The trace has a column per knuckle.
    const std::string csv = trace_csv(r);
    const int n = s.finger.knuckles();
    EXPECT_NE(csv.find("p" + std::to_string(n) + "_psi,t_n"), std::string::npos) << csv.substr(0, 200);
    EXPECT_EQ(csv.find("p" + std::to_string(n + 1) + "_psi"), std::string::npos);
  }
}

// A* (lattice_search.h) finds Dijkstra's optimum, settling fewer states, and its bound never
// exceeds the optimum's cost from the start.
TEST(KnuckleCount, AStarFindsDijkstrasOptimum) {
  std::vector<Scenario> fingers = {grasp("pinch"), grasp("wrap"), shipped("finger2.yaml")};
  Scenario five = shipped("finger5.yaml");  // coarser steps, so that Dijkstra's arrays hold its lattice
  five.problem.pressure_step_psi = 0.5;
  five.problem.tension_step_n = 2;
  fingers.push_back(five);
  for (const Scenario& s : fingers) {
    const PlanResult d = plan_optimal(s, ExactSearch::dijkstra), a = plan_optimal(s, ExactSearch::astar);
    ASSERT_EQ(d.status, PlanStatus::reached) << s.source << ": " << d.reason;
    ASSERT_EQ(a.status, PlanStatus::reached) << s.source;
    EXPECT_NEAR(a.total().positive_work, d.total().positive_work, 1e-9 * d.total().positive_work) << s.source;
    EXPECT_LE(a.iterations, d.iterations) << s.source;
    const FingerProblem prob(nominal_belief(s));
    EXPECT_LE(remaining_work_bound(prob, prob.start()), d.total().positive_work + 1e-9) << s.source;
    EXPECT_GT(remaining_work_bound(prob, prob.start()), 0) << s.source;
  }
}

// Dijkstra refuses the five-knuckle finger's 6.2e8 states by name; automatic takes A* there.
TEST(KnuckleCount, BeyondDijkstrasArraysTheOptimumIsAStars) {
  const Scenario s = shipped("finger5.yaml");
  EXPECT_GT(lattice_states(s), kMaxLatticeStates);
  try {
    plan_optimal(s, ExactSearch::dijkstra);
    FAIL() << "Dijkstra took a lattice beyond its arrays";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "problem.pressure_step_psi");
    EXPECT_NE(std::string(e.what()).find("5 knuckles"), std::string::npos) << e.what();
  }
}

// Under per-action noise the 2-knuckle finger's planner against the lattice MDP's policy.
TEST(KnuckleCount, UnderNoiseTheTwoKnuckleFingerMeetsTheLatticeMdp) {
  Scenario s = shipped("finger2.yaml");
  s.finger.sigma = 0.10;
  const PlanResult mdp = plan_lattice_mdp(s);
  ASSERT_TRUE(std::isfinite(mdp.expected_nmm));
  double sum = 0;
  int reached = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    s.planner.seed = seed;
    const PlanResult r = plan_mcts(s);
    if (r.status == PlanStatus::reached) ++reached, sum += r.total().positive_work;
  }
  EXPECT_EQ(reached, 10);
  EXPECT_LE(sum / reached, 1.25 * mdp.expected_nmm);  // ten runs' spread; the bench measures the ratio
}

}  // namespace
