// The loop (loop.h run_loop): holding the course under a noisy belief, and where the planner's
// root stands in the frame the estimator asks for.
#include <gtest/gtest.h>

#include <vector>

#include "fixture.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/loop/loop.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/planners/planner.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/worlds/quasi_static_world.h"

using namespace knuckle;
using namespace knuckle::test;

// Holding the course acts only under a belief without transition noise: a belief that assumes
// per-action noise (belief.sigma 0.05) in a world that has none (every step exactly as predicted)
// reverses on purpose to redraw its goal test, hundreds of times here, with the rule on or off.
// (With the noise-free step costs: the expected ones end that dithering, next test.)
TEST(Loop, HoldingTheCourseLeavesANoisyBeliefAlone) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;  // finger.sigma 0: the world is Eq. 1 exactly
  s.belief.sigma = 0.05;
  s.planner.expected_step_costs = false;
  const PlanResult on = plan_mcts(s);
  s.planner.undo_surprise_deg = 0;
  const PlanResult off = plan_mcts(s);
  EXPECT_GT(on.reversals, 100);
  ASSERT_EQ(on.steps(), off.steps());
  for (int i = 1; i <= on.steps(); ++i) ASSERT_EQ(on.trace[i].action, off.trace[i].action) << i;
  for (int i = 1; i <= on.steps(); ++i)  // the world did what the belief's Eq. 1 said
    ASSERT_LT((on.trace[i].theta_rad - on.trace[i].theta_pred_rad).cwiseAbs().maxCoeff(), 1e-9) << i;
}

// The same noisy belief with the expected step costs (the default): a step off the target and back
// costs what the draws make it cost, so the planner no longer redraws a test that cannot change
// for ever (it went to the step cap, 521 reversals) but walks the optimum.
TEST(Loop, ANoisyBeliefWithExpectedStepCostsDoesNotDitherInANoiseFreeWorld) {
  Scenario s = grasp("wrap");
  s.plant.noise = PlantNoise::per_episode;
  s.belief.sigma = 0.05;
  ASSERT_TRUE(s.planner.expected_step_costs);
  const PlanResult r = plan_mcts(s);
  ASSERT_EQ(r.status, PlanStatus::reached) << r.reason;
  EXPECT_EQ(r.reversals, 0);
  EXPECT_NEAR(r.total().positive_work, plan_optimal(s).total().positive_work, 1e-9);
}

namespace {
// An estimate that says the finger sits `b` off Eq. 1 (a sag), and a planner that records its roots.
class FixedOffset final : public Estimator {
 public:
  FixedOffset(Joints b, bool model_frame) : Estimator(3), b_(std::move(b)), model_frame_(model_frame) {}
  void observe(const Joints&, double, const Joints&, bool) override {}
  Joints offset_rad() const override { return b_; }
  Joints stiffness_factor() const override { return Eigen::Vector3d::Ones(); }
  bool root_in_model_frame() const override { return model_frame_; }
  const char* name() const override { return "fixed offset"; }

 private:
  Joints b_;
  bool model_frame_;
};
class RootSpy final : public Planner {
 public:
  SearchStats choose(const FingerProblem& prob, const FingerState& root, int step, const Deadline&) override {
    seen.push_back(prob.angles_rad(root));
    deflection.push_back(root.dtheta);
    SearchStats st;
    st.action = step < 3 ? int(T_up) : -1;
    return st;
  }
  std::vector<Joints> seen, deflection;
};
}  // namespace

// Where the planner's root stands (Estimator::root_in_model_frame): in the model's frame its angles
// are what the world showed and its deflection is taken from the corrected neutral pose (θ0 + the
// offset), as the model's are; in the world's frame its deflection is the world's, the offset in it.
TEST(Loop, TheRootIsTheReadingInTheFrameTheEstimatorAsksFor) {
  const Scenario s = grasp("pinch");
  const Belief nominal = nominal_belief(s);
  const Joints b = Eigen::Vector3d(0.01, -0.02, 0.005);  // rad
  for (const bool model_frame : {true, false}) {
    QuasiStaticWorld world(nominal, 1, PlantNoise::per_episode);
    FixedOffset est(b, model_frame);
    RootSpy spy;
    Stop stop;
    stop.at_goal = false;
    const LoopResult r = run_loop(world, nominal, est, spy, stop);
    ASSERT_EQ(spy.seen.size(), 4u);
    for (size_t i = 0; i < spy.seen.size(); ++i) {
      const Joints reading = r.steps[i].theta_rad, world_deflection = reading - s.finger.neutral_rad;
      const Joints expected = model_frame ? Joints(world_deflection - b) : world_deflection;
      EXPECT_LT((spy.deflection[i] - expected).cwiseAbs().maxCoeff(), 1e-12) << i << " model frame " << model_frame;
      EXPECT_LT((spy.seen[i] - (model_frame ? reading : Joints(reading + b))).cwiseAbs().maxCoeff(), 1e-12) << i;
    }
  }
}
