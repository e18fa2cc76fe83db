// The closed loop's planner as an agent: asked for one action at a time from what the world shows,
// as a learned policy is (the Python knuckle.Planner). It plans as `knuckle plan` (the quasi-static
// world) or `knuckle episode` (MuJoCo) does: the same belief, estimator, MCTS and verdicts
// (LoopPolicy), so a driver that steps a world with its actions reproduces their runs exactly.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>

#include "knuckle/estimators/estimator.h"
#include "knuckle/loop/loop.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/scenario/scenario.h"

namespace knuckle {

// Which closed loop the agent plans for: the estimator and the messages follow it.
enum class AgentWorld { quasi_static, mujoco };

class Agent {
 public:
  Agent(const Scenario& s, AgentWorld world);
  // A new run. `seed` is planner.seed (the MCTS's draws); without one, the first run takes the
  // scenario's planner.seed and every further run the next one, as the environment's reset does.
  void reset(std::optional<uint64_t> seed = std::nullopt);
  // The action at what the world shows now: the controls applied (psi, N: a lattice point) and the
  // joint-angle reading (rad). The first call after reset (or construction: the scenario's seed) is
  // the start pose. When the loop would end
  // the run instead (goal, step cap, cut-off, unreachable, no action), returns −1 and says why
  // (status, reason).
  int act(const Joints& p_psi, double t_n, const Joints& theta_rad);

  bool stopped() const { return stopped_; }
  PlanStatus status() const { return status_; }
  const std::string& reason() const { return reason_; }
  uint64_t seed() const { return s_.planner.seed; }
  const Scenario& scenario() const { return s_; }
  int steps() const { return step_; }              // actions chosen since reset
  const SearchStats& last_search() const { return last_; }
  const Estimator& estimator() const { return *estimator_; }

 private:
  int stop(PlanStatus status, std::string reason);
  void build();  // a fresh run at s_.planner.seed

  Scenario s_;
  AgentWorld world_;
  Belief belief_;
  bool started_ = false;   // a run was started (reset)
  bool first_ = true;      // the next act() is the start pose
  int step_ = 0;
  Stop stop_;
  std::unique_ptr<Estimator> estimator_;
  std::unique_ptr<MctsPlanner> planner_;
  std::unique_ptr<LoopPolicy> policy_;
  Joints predicted_rad_;  // Eq. 1's prediction of the last action
  bool stopped_ = false;
  PlanStatus status_ = PlanStatus::reached;
  std::string reason_;
  SearchStats last_;
};

}  // namespace knuckle
