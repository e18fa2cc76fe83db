// The one plan–act–observe loop (docs/DESIGN.md §6): `plan` (the quasi-static world), `episode`
// (the MuJoCo world) and the gripper (two fingers and an object) all run here. Stopping rules,
// the reachability verdicts, reversal counts, costs on what was observed and the trace rows live
// in it once; what differs between them is the World, the Estimator and the Planner.
#pragma once

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "knuckle/estimators/estimator.h"
#include "knuckle/io/deadline.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/planners/planner.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/worlds/world.h"

namespace knuckle {

// When a run ends short of its goal. The cut-off is a deadline: checked between steps and by the
// planner's search itself (Deadline), so a long search ends there too; a run it ends is cut off, and
// a run it does not end is what it would be on any machine.
struct Stop {
  int step_cap = 600;
  double cutoff_s = 100;  // wall seconds since `started`
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  bool at_goal = true;    // false: run until the planner has no action (an open-loop plan)
  Deadline deadline() const { return Deadline::after(cutoff_s, started); }
};
// The reason a run the cut-off ended gives.
std::string cutoff_reason(double cutoff_s);

struct LoopResult : RunSummary {
  std::vector<TraceRow> steps;  // row 0 is the start
};

// Called after the start and after every step, while the world still shows that step (so a
// caller can record what only its world knows: the MuJoCo state, contacts).
using Recorder = std::function<void(const TraceRow&)>;

// Where a run stands between steps: the controls applied and what the world showed after them.
struct LoopState {
  Controls controls;
  Sensed seen;
};

// The loop's own steps, which run_loop is made of and a driver outside it uses too (the Python
// environment, python/knuckle/env.py, executes one action per call with them).
// Starts the world at P = 0, T = 0: the start row.
TraceRow start_world(World& world, const FingerProblem& nominal, LoopState& st);
// The exact control change of `action` (it must be available at st.controls), executed in the world
// until settled; the row records it, Eq. 2 on the observed angles (deflections from the world's
// calibrated neutral pose), the prediction of `predicted_by`'s Eq. 1. Leaves plan_s to the caller.
TraceRow execute_action(World& world, const FingerProblem& nominal, const FingerParams& predicted_by,
                        const TraceRow& prev, int action, LoopState& st);
// The planner's root at controls (p, t) from the world's deflection (the reading less the world's
// calibrated neutral pose, rad): in the corrected model's frame or the world's, as the estimator asks
// (Estimator::root_in_model_frame); `believed_neutral_rad` is the neutral pose of the belief `prob`
// was built from (θ0 + the estimated offset), `nominal_neutral_rad` the uncorrected one.
FingerState planner_root(const FingerProblem& prob, const Estimator& estimator, const JointIndices& p, int t,
                         const Joints& deflection_rad, const Joints& nominal_neutral_rad,
                         const Joints& believed_neutral_rad);
// The goal test of the nominal model on what the world shows, `margin_rad` inside the tolerance.
bool at_goal(const FingerProblem& nominal, const LoopState& st, double margin_rad = 0);

// What a world tells the planning half of the loop about itself (World::name, noisy, finger).
struct WorldFacts {
  const char* name = "Eq. 1";  // for messages
  bool noisy = false;          // its readings are noisy: no "unreachable in the plant" verdict
  FingerParams calibrated;     // costs and roots are deflections from its neutral pose
  static WorldFacts of(const World& w) { return {w.name(), w.noisy(), w.finger()}; }
};

// The planning half of run_loop, a step at a time: from what the world shows, the action to take
// (or why the run ends). run_loop drives it, and so does an agent outside the loop (agent.h), so
// both plan with the same estimator, the same planner and the same verdicts.
class LoopPolicy {
 public:
  // One step's decision.
  struct Choice {
    SearchStats search;
    bool stop = false;                      // the run ends here, for `reason`
    PlanStatus status = PlanStatus::reached;
    std::string reason;
    FingerParams predicted_by;              // the belief whose Eq. 1 predicts the step
  };
  // `estimator` and `planner` are used by reference and must outlive the policy.
  LoopPolicy(const Belief& nominal, Estimator& estimator, Planner& planner, const WorldFacts& world);
  const FingerProblem& nominal() const { return nominal_; }
  // The start pose, as the world showed it; returns the nominal model's unreachable verdict ("" if
  // none: then the run goes on).
  std::string start(const LoopState& ls);
  // The action for step `step` (from 0) at `ls`, or the end of the run: first `rules` (the goal,
  // the step cap, the cut-off, whose deadline is `deadline`), then the search and its verdicts.
  Choice choose(const LoopState& ls, int step, const Stop& rules, const Deadline& deadline);
  // After the chosen step was executed: the estimator and the planner see what the world showed.
  void observed(const LoopState& ls, const Joints& predicted_rad);

 private:
  Belief nominal_belief_;
  FingerProblem nominal_;
  Estimator& estimator_;
  Planner& planner_;
  WorldFacts world_;
  int without_goal_ = 0;
};

// Plans on `nominal` corrected by `estimator`, executes in `world`, observes, replans, until the
// goal (judged on the nominal model), the step cap, the cut-off or an unreachable verdict.
LoopResult run_loop(World& world, const Belief& nominal, Estimator& estimator, Planner& planner, const Stop& stop,
                    const Recorder& record = nullptr);

}  // namespace knuckle
