#include "knuckle/episodes/grasp.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "knuckle/model/contact_model.h"
#include "knuckle/model/hold_model.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/loop/loop.h"
#include "knuckle/sim/model_file.h"
#include "knuckle/sim/plant.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/io/files.h"
#include "knuckle/io/json.h"
#include "knuckle/records/trace.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/mcts_planner.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {
namespace {
const char* kFingers[2] = {"left", "right"};
// Link j of finger k (k * n + j in the rows' and the result's per-link arrays): "left_distal".
std::string link_name(int k, int j, int n) { return std::string(kFingers[k]) + "_" + knuckle_name(j, n); }
// The lone finger: the generated single finger of the same description, or finger.xml beside a
// gripper model of the user's.
std::string free_model_path(const Scenario& s) {
  if (s.plant.model == "generated") return scenario_model_file(s.finger, s.plant, false);
  const std::filesystem::path p(s.plant.model_path);
  return (p.parent_path() / "finger.xml").string();
}
}  // namespace

HoldPrediction predict_hold(const Scenario& s, const std::array<Joints, 2>& k_nmm_per_rad, const std::array<double, 2>& t_n,
                            double max_load, const std::array<ContactEquilibrium, 2>* squeeze) {
  const Joints weights = s.plant.gravity ? plant_static_terms(s).link_weight_n : Joints();
  return predict_hold(s.finger, s.gripper, k_nmm_per_rad, t_n, object_weight_n(s.gripper), weights,
                      s.gripper.max_slip_mm, max_load, squeeze);
}

HoldPlan plan_hold(const Scenario& s, const Joints& p_psi, double t_pose_n) {
  const int n = s.finger.knuckles();
  HoldPlan h;
  h.p_psi = p_psi;
  h.theta_rad = {Joints::Zero(n), Joints::Zero(n)};
  h.force_n = h.theta_rad;
  h.t_pose_n = h.t_hold_n = t_pose_n;
  h.weight_n = object_weight_n(s.gripper);
  if (s.gripper.object == "none") {
    h.reason = "there is no object to hold";
    return h;
  }
  const GripperParams& g = s.gripper;
  const Joints k = ideal_stiffness(s.finger, p_psi);
  std::array<ContactEquilibrium, 2> eq;
  double t_prev = 0, best_t = t_pose_n;
  HoldPrediction best;
  best.capacity = -1;
  std::array<double, 2> least_gap{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  bool ever_both = false;
  // Up the tension from the pose plan's last controls, one tension step at a time (each squeeze
  // continues from the last): the first tension at which the hold model carries hold_margin × the
  // weight.
  for (double t = t_pose_n; t <= s.finger.tension_max_n + 1e-9; t += s.problem.tension_step_n) {
    bool both = true;
    for (int f = 0; f < 2; ++f) {
      eq[f] = contact_equilibrium(s.finger, k, t, FingerGeometry(s.finger), object_for_finger(g, f),
                                  t == t_pose_n ? nullptr : &eq[f], t_prev);
      bool touching = false;
      for (int j = 0; j < n; ++j) {
        touching |= eq[f].link[j].touching;
        least_gap[f] = std::min(least_gap[f], eq[f].link[j].gap_mm);
      }
      both &= touching;
    }
    t_prev = t;
    ever_both |= both;
    if (!both) continue;
    const HoldPrediction p = predict_hold(s, {k, k}, {t, t}, g.hold_margin, &eq);
    if (p.capacity > best.capacity + 1e-12) best = p, best_t = t;
    if (p.capacity >= g.hold_margin - 1e-12) break;
  }
  if (ever_both) {
    h.t_hold_n = best_t;
    h.capacity = best.capacity;
    h.support_n = best.capacity * h.weight_n;
    h.predicted_slip_mm = best.slip_mm;
    h.theta_rad = best.theta_rad;
    for (const HoldContact& c : best.contacts) h.force_n[c.finger][c.link] = c.normal_n;
    h.holds = best.capacity >= g.hold_margin - 1e-12;
    if (h.holds) return h;
  }
  char b[400];
  if (!ever_both)
    std::snprintf(b, sizeof b,
                  "cannot hold: at the plan's pressures no tension up to %.0f N brings both fingers onto the %s "
                  "(closest gap %.1f mm)",
                  s.finger.tension_max_n, g.object.c_str(), std::max(0.0, std::max(least_gap[0], least_gap[1])));
  else
    std::snprintf(b, sizeof b,
                  "cannot hold: at most %.2f x the %s's weight of %.3g N (at T %.0f N; friction %.2f), against the "
                  "margin of %.3g: %s",
                  best.capacity, g.object.c_str(), h.weight_n, best_t, g.friction, g.hold_margin, best.reason.c_str());
  h.reason = b;
  return h;
}

namespace {

constexpr double kTouchN = 1e-3;  // a link touches when its sensor reads more than this
constexpr double kSqueezeBeyondN = 10;  // the closed loop's squeeze: at most this beyond the plan's

// What a finger's touch readings carry by friction: each touching link's force times the support
// per newton, n_z + μ|t_z|, of the contact model's normal at the pose the finger reads. The squeeze
// asks this of the real finger's forces as well as the hold model's margin of its controls: a finger
// softer than its nominal map presses less than the model says, and its sensors tell.
double sensed_support_n(const Scenario& s, int finger, const Joints& theta_rad, const Joints& touch_n) {
  const PlanarObject obj = object_for_finger(s.gripper, finger);
  double support = 0;
  for (int j = 0; j < touch_n.size(); ++j) {
    if (touch_n[j] <= kTouchN) continue;
    Eigen::Vector2d point, normal;
    link_gap_mm(theta_rad, FingerGeometry(s.finger), obj, j, &point, &normal);
    support += touch_n[j] * (normal[1] + s.gripper.friction * std::fabs(normal[0]));
  }
  return support;
}

// One finger of the closed loop: its own estimator and planner, its own controls.
struct FingerRun {
  enum Phase { approach, squeeze, done } phase = approach;
  std::unique_ptr<Estimator> estimator;
  std::unique_ptr<MctsPlanner> planner;
  FingerState at;                 // lattice point of its controls
  Joints p_psi;  // sized by GripperRun (the finger's knuckles), as reading and truth
  double t_n = 0;
  Joints reading, truth;
  double t_contact_n = -1;        // tension at the first touch of a grasp link (−1: none yet)
  int reversals_in_a_row = 0;     // the approach's reversals of its own last step, in a row
  int last_action = -1;

  // The finger as the loop (loop.h) sees a run between steps: its controls and what it reads.
  LoopState loop_state() const {
    LoopState ls;
    ls.controls = {at.p, at.t, p_psi, t_n, last_action};
    ls.seen.theta_rad = reading;
    ls.seen.theta_true_rad = truth;
    ls.seen.noisy = true;
    return ls;
  }
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The pose plan: one finger, the quasi-static model, no noise (`noise_free`); and the squeeze it
// needs to hold, from the contact model: a grasp that cannot hold is said before anything executes.
PlanResult plan_pose(const Scenario& s, const Belief& noise_free, const Deadline& deadline,
                     std::chrono::steady_clock::time_point t0, GraspResult& r) {
  const PlanResult plan = plan_mcts(noise_free, noise_free, s.planner, PlantNoise::per_action, {}, EstimatorKind::none, t0);
  r.plan_status = plan.status;
  r.reason = plan.reason;
  r.cut_off = plan.status == PlanStatus::cut_off && deadline.passed();
  if (plan.status == PlanStatus::reached) {
    r.hold_plan = plan_hold(s, plan.trace.back().p_psi, plan.trace.back().t_n);
    // (The open loop is the baseline: it executes its plan whatever the model says.)
    if (!r.hold_plan.holds && s.gripper.object != "none" && s.gripper.control == "closed_loop" && !s.gripper.try_anyway) {
      r.plan_status = PlanStatus::unreachable;
      r.reason = r.hold_plan.reason;
    }
  }
  return plan;
}

// The closed loop needs the pose plan's end for its hold plan: without one it does not start.
bool refused(const Scenario& s, const GraspResult& r) {
  return r.cut_off || r.plan_status == PlanStatus::unreachable ||
         (s.gripper.control == "closed_loop" && r.plan_status != PlanStatus::reached);
}

// A lone finger (finger.xml) in the same world as the gripper, noise-free: it is given the left
// finger's drawn stiffness each step instead.
PlantWorld free_finger_world(const Scenario& s) {
  PlantWorld w = plant_world(s);
  w.gripper.enabled = false;
  w.finger.sigma = 0;
  w.plant.model_path = free_model_path(s);
  return w;
}

// The gripper's execution after the pose plan: the two fingers on the gripper, the free finger in
// lockstep with the left one, each finger's controls (the plan's, open loop, or its own closed
// loop), the rows, then the lift and the verdict. Writes into `r`.
class GripperRun {
 public:
  GripperRun(const Scenario& s, const Belief& noise_free, const Deadline& deadline, GraspResult& r)
      : s_(s), noise_free_(noise_free), deadline_(deadline), r_(r), gripper_(plant_world(s)),
        free_(free_finger_world(s)), sensor_(Rng::derive(s.planner.seed, streams::kSensor)),
        sensor_rad_(s.plant.sensor_noise_deg * M_PI / 180), nominal_(noise_free), n_(s.finger.knuckles()) {
    for (FingerRun& f : fr_) f.p_psi = Joints::Zero(n_);
    free_.set_stiffness_factor(gripper_.stiffness_factor());
    gripper_.set_deadline(deadline);
    free_.set_deadline(deadline);
    o_ = gripper_.observe();
    fo_ = free_.observe();
    read(o_);
    record(0, -1, -1);
  }

  // The steps of `plan` (open loop) or of each finger's own loop (closed), then the lift.
  void execute(const PlanResult& plan) {
    start_fingers();
    for (size_t i = 1; i < plan.trace.size(); ++i) open_loop_.push_back(plan.trace[i].action);
    closed_ = s_.gripper.control == "closed_loop";
    need_each_n_ = 0.5 * s_.gripper.hold_margin * object_weight_n(s_.gripper);
    squeeze_n_ = r_.hold_plan.t_hold_n - r_.hold_plan.t_pose_n;  // the model's, without touch
    approach_budget_ = 2 * static_cast<int>(open_loop_.size());
    const int cap = closed_ ? s_.planner.step_cap : static_cast<int>(open_loop_.size());
    for (int step = 0; step < cap && !r_.cut_off; ++step) {
      if (deadline_.passed()) {
        r_.cut_off = true;
        break;
      }
      const std::array<int, 2> act = closed_ ? closed_loop_actions(step) : open_loop_actions(step);
      if (r_.cut_off || (act[0] < 0 && act[1] < 0)) break;
      if (!execute_step(step, act)) break;
    }
    r_.grasp_time_s = o_.time_s;
    // Where the contact model says each finger rests at the controls it ended on: the plan error,
    // and the squeeze the hold model lifts from on the grasp as executed.
    const std::array<Joints, 2> k{ideal_stiffness(s_.finger, fr_[0].p_psi), ideal_stiffness(s_.finger, fr_[1].p_psi)};
    std::array<ContactEquilibrium, 2> squeeze;
    for (int f = 0; f < 2; ++f) {
      squeeze[f] = contact_equilibrium(s_.finger, k[f], fr_[f].t_n, FingerGeometry(s_.finger), object_for_finger(s_.gripper, f));
      r_.plan_error_rad[f] = fr_[f].truth - squeeze[f].theta_rad;
    }
    if (s_.gripper.object != "none")
      r_.executed_hold = predict_hold(s_, k, {fr_[0].t_n, fr_[1].t_n}, std::max(1.0, s_.gripper.hold_margin), &squeeze);
    // A run the cut-off ended ends there: no lift, nothing held.
    if (!r_.cut_off) lift_and_judge();
  }

 private:
  void read(const Observation& obs) {
    for (int k = 0; k < 2; ++k) {
      fr_[k].truth = obs.finger_theta_rad[k];
      fr_[k].reading = fr_[k].truth;
      if (sensor_rad_ > 0)
        for (int j = 0; j < n_; ++j) fr_[k].reading[j] += sensor_rad_ * sensor_.normal();
    }
  }

  void record(int step, int action, int right_action) {
    GraspRow row;
    row.step = step;
    row.action = action;
    row.right_action = right_action;
    row.p_psi = fr_[0].p_psi;
    row.t_n = fr_[0].t_n;
    row.p_right_psi = fr_[1].p_psi;
    row.t_right_n = fr_[1].t_n;
    row.theta_left_rad = o_.finger_theta_rad[0];
    row.theta_right_rad = o_.finger_theta_rad[1];
    row.theta_free_rad = fo_.theta_rad;
    row.theta_eq1_rad = joint_angles(s_.finger, fr_[0].p_psi, fr_[0].t_n);
    for (const Plant::Contact& c : gripper_.object_contacts()) {
      row.touching[c.finger * n_ + c.link] = true;
      int& first = r_.first_contact_step[c.finger * n_ + c.link];
      if (first < 0) first = step;
    }
    for (int k = 0; k < 2; ++k)
      for (int j = 0; j < n_; ++j) row.touch_n[k * n_ + j] = o_.finger_touch_n[k][j];
    row.fingers_touch = gripper_.fingers_touch();
    r_.fingers_ever_touch |= row.fingers_touch;
    row.sim_time_s = o_.time_s;
    row.mj_state = gripper_.state();
    r_.rows.push_back(row);
  }

  // Each finger its own estimator, and its own planner seeded apart.
  void start_fingers() {
    for (int k = 0; k < 2; ++k) {
      fr_[k].estimator = make_estimator(
          resolve_estimator(s_.belief.estimator, EstimatorLoop::gripper_finger, s_.plant.noise, 0.0, s_.finger.sigma),
          s_.planner.offset_drift_deg, nominal_belief(s_).finger, 0.0, s_.finger.sigma, s_.plant.sensor_noise_deg);
      fr_[k].estimator->observe(fr_[k].p_psi, 0, fr_[k].reading, true);
      fr_[k].planner = std::make_unique<MctsPlanner>(
          s_.planner.mcts, Rng::derive(s_.planner.seed, streams::kGripperFingerPlanner + static_cast<uint64_t>(k)),
          false);
    }
  }

  std::array<int, 2> open_loop_actions(int step) const {
    const int a = open_loop_[static_cast<size_t>(step)];
    return {a, a};
  }

  // Each finger's action this step (−1: none); sets r_.cut_off if a search was cut off, and then
  // the fingers after it do not decide.
  std::array<int, 2> closed_loop_actions(int step) {
    std::array<int, 2> act{-1, -1};
    // Touch on the links the hold plan grasps with (another link's contact, say a proximal link
    // grazing an off-centre can, is no grasp: the approach goes on).
    std::array<bool, 2> grasp_touch{false, false};
    for (int k = 0; k < 2 && s_.gripper.touch_sensors; ++k)
      for (int j = 0; j < n_; ++j) grasp_touch[k] |= r_.hold_plan.force_n[k][j] > 0 && o_.finger_touch_n[k][j] > kTouchN;
    for (int k = 0; k < 2; ++k) {
      act[k] = finger_action(k, step, grasp_touch);
      if (r_.cut_off) break;
    }
    return act;
  }

  // Finger k's phase change and action: approach, wait for the other finger, squeeze, done.
  int finger_action(int k, int step, const std::array<bool, 2>& grasp_touch) {
    FingerRun& f = fr_[k];
    const bool touched = grasp_touch[k], other_touched = grasp_touch[1 - k];
    if (f.phase == FingerRun::approach) {
      // The approach ends on touch, at the pose goal, or when it has taken twice the pose plan's
      // steps (a stiffness far off its calibration can keep the band out of reach): then the
      // squeeze closes the finger onto the object.
      // So does a limit cycle: four reversals in a row (the offset filter cannot represent a
      // stiffness error's slope, and the MCTS can end up cycling a pressure under tension).
      if (touched || at_goal(nominal_, f.loop_state()) || step >= approach_budget_ || f.reversals_in_a_row >= 4)
        f.phase = FingerRun::squeeze;
    }
    // The squeeze's cap counts from the first touch of any link (one that touches with another
    // link than planned presses on the object all the same).
    if (s_.gripper.touch_sensors && f.t_contact_n < 0 && o_.finger_touch_n[k].maxCoeff() > kTouchN) f.t_contact_n = f.t_n;
    // A finger that touches waits for the other: pressing alone would push the object away.
    if (f.phase == FingerRun::squeeze && touched && !other_touched && fr_[1 - k].phase != FingerRun::done) return -1;
    if (f.phase == FingerRun::squeeze && s_.gripper.object == "none") f.phase = FingerRun::done;  // nothing to hold
    if (f.phase == FingerRun::squeeze) return squeeze_action(k);
    if (f.phase != FingerRun::approach) return -1;
    const int a = approach_action(k, step);
    // A search with no action ends the approach: the finger's squeeze decides now.
    if (a < 0 && !r_.cut_off) return finger_action(k, step, grasp_touch);
    return a;
  }

  // T+ until the finger holds its share, or the squeeze is spent (then done: −1).
  int squeeze_action(int k) {
    FingerRun& f = fr_[k];
    // Without touch sensors the squeeze is the plan's, from where the approach ended.
    if (!s_.gripper.touch_sensors && f.t_contact_n < 0) f.t_contact_n = f.t_n;
    // With touch sensors: squeezed until the finger touches, its sensed forces carry its half of
    // the margin by friction and the hold model, at both fingers' controls now, carries the margin;
    // a plan that cannot hold it (tried anyway) squeezes to the tension that carries the most.
    // Without: the plan's squeeze.
    const bool touches = o_.finger_touch_n[k].maxCoeff() > kTouchN;
    const bool holds =
        !s_.gripper.touch_sensors ? f.t_n >= f.t_contact_n + squeeze_n_ - 1e-9
        : !r_.hold_plan.holds     ? touches && f.t_n >= f.t_contact_n + squeeze_n_ - 1e-9
                                  : touches && sensed_support_n(s_, k, f.reading, o_.finger_touch_n[k]) >= need_each_n_ &&
                                    model_carries_margin();
    // The squeeze closes the finger until it touches; then squeezing on where the force does
    // not grow only pushes the object away: at most the plan's squeeze and 10 N beyond the
    // first touch.
    const bool spent = f.t_contact_n >= 0 && f.t_n >= f.t_contact_n + squeeze_n_ + kSqueezeBeyondN - 1e-9;
    if (holds || spent || !nominal_.available(f.at, nominal_.t_up())) {
      f.phase = FingerRun::done;
      return -1;
    }
    return nominal_.t_up();
  }

  // The hold model at both fingers' controls now (their nominal stiffness): does it carry the margin?
  bool model_carries_margin() const {
    const std::array<Joints, 2> k{ideal_stiffness(s_.finger, fr_[0].p_psi), ideal_stiffness(s_.finger, fr_[1].p_psi)};
    return predict_hold(s_, k, {fr_[0].t_n, fr_[1].t_n}, s_.gripper.hold_margin).capacity >= s_.gripper.hold_margin - 1e-12;
  }

  // The approach: replan on this finger's belief, as an episode does. −1 with the phase set to
  // the squeeze if the search has no action, −1 with r_.cut_off if the cut-off ended it.
  int approach_action(int k, int step) {
    FingerRun& f = fr_[k];
    const Belief believed = f.estimator->corrected(noise_free_);
    const FingerProblem corrected(believed);
    const bool use_corrected = f.estimator->corrects() && corrected.target().exists;
    const FingerProblem& prob = use_corrected ? corrected : nominal_;
    const FingerParams& pf = use_corrected ? believed.finger : noise_free_.finger;
    const FingerState root = planner_root(prob, *f.estimator, f.at.p, f.at.t, f.reading - s_.finger.neutral_rad,
                                          noise_free_.finger.neutral_rad, pf.neutral_rad);
    const SearchStats st = f.planner->choose(prob, root, step, deadline_);
    if (st.cut_off) {  // nothing of this step executes: its choice depends on the machine
      r_.cut_off = true;
      return -1;
    }
    if (st.action < 0) {
      f.phase = FingerRun::squeeze;
      return -1;
    }
    f.reversals_in_a_row = is_reversal(f.last_action, st.action) ? f.reversals_in_a_row + 1 : 0;
    return st.action;
  }

  // Both fingers' controls in one step of the gripper, the free finger the left one's; the energy,
  // the estimators' observations, the row. False if the cut-off ended it inside the step.
  bool execute_step(int step, const std::array<int, 2>& act) {
    std::vector<Joints> p(2);
    std::vector<double> t(2);
    std::array<Joints, 2> before{fr_[0].truth, fr_[1].truth}, p_before{fr_[0].p_psi, fr_[1].p_psi};
    for (int k = 0; k < 2; ++k) {
      FingerRun& f = fr_[k];
      if (act[k] >= 0) {
        f.at = nominal_.apply(f.at, act[k]);
        f.p_psi = nominal_.pressures_psi(f.at);
        f.t_n = nominal_.tension_n(f.at);
        f.last_action = act[k];
      }
      p[k] = f.p_psi;
      t[k] = f.t_n;
    }
    try {
      o_ = gripper_.execute_fingers(p, t);
      free_.set_stiffness_factor(gripper_.stiffness_factor());
      fo_ = free_.execute(fr_[0].p_psi, fr_[0].t_n);
    } catch (const DeadlinePassed&) {  // inside the step: the run ends before it
      r_.cut_off = true;
      return false;
    }
    read(o_);
    for (int k = 0; k < 2; ++k) {
      FingerRun& f = fr_[k];
      // Charged to a waiting finger too: if the other finger's push moves its joints, its tendon
      // (held at its tension) does work as they flex. The map's K(P) times the finger's drawn error,
      // as an episode charges it (MujocoWorld).
      const StepCost c = step_cost(before[k] - s_.finger.neutral_rad, f.truth - s_.finger.neutral_rad,
                                   ideal_stiffness(s_.finger, f.p_psi).cwiseProduct(gripper_.stiffness_factor(k)),
                                   p_before[k], f.p_psi, s_.problem.gamma);
      r_.energy[k].eq2 += c.eq2;
      r_.energy[k].positive_work += c.positive_work;
      if (act[k] >= 0) f.estimator->observe(f.p_psi, f.t_n, f.reading, false);
    }
    record(step + 1, act[0], act[1]);
    return true;
  }

  // The lift: the palm rises by lift_mm; held if the object rose with it (slip below the limit).
  void lift_and_judge() {
    const double palm0 = gripper_.palm_z(), obj0 = gripper_.object_pos()[2];
    try {
      gripper_.lift(s_.gripper.lift_mm * 1e-3, s_.gripper.lift_time_s, s_.gripper.hold_s, &r_.lift_states);
    } catch (const DeadlinePassed&) {
      r_.cut_off = true;
      r_.lift_states.clear();
      return;
    }
    r_.palm_rise_m = gripper_.palm_z() - palm0;
    r_.object_rise_m = gripper_.object_pos()[2] - obj0;
    // An object pushed off the table falls without end: the slip it reports is the palm's rise.
    r_.object_lost = r_.object_rise_m < -0.01;
    r_.slip_m = r_.palm_rise_m - std::max(0.0, r_.object_rise_m);
    r_.held = s_.gripper.object != "none" && r_.slip_m < s_.gripper.max_slip_mm * 1e-3 &&
              r_.palm_rise_m > 0.5 * s_.gripper.lift_mm * 1e-3;
    r_.fingers_ever_touch |= gripper_.fingers_touch();
  }

  const Scenario& s_;
  const Belief& noise_free_;
  const Deadline deadline_;
  GraspResult& r_;
  Plant gripper_;
  Plant free_;
  Rng sensor_;
  const double sensor_rad_;
  const FingerProblem nominal_;
  std::array<FingerRun, 2> fr_;
  Observation o_, fo_;
  std::vector<int> open_loop_;
  bool closed_ = false;
  double need_each_n_ = 0, squeeze_n_ = 0;
  int approach_budget_ = 0;
  const int n_;  // knuckles per finger
};

}  // namespace

GraspResult run_grasp(const Scenario& s) {
  const auto t0 = std::chrono::steady_clock::now();
  // One cut-off for the whole run: the pose plan, the closed loop and each finger's searches.
  const Deadline deadline = Deadline::after(s.planner.cutoff_s, t0);
  GraspResult r;
  r.control = s.gripper.control;
  const int n = s.finger.knuckles();
  r.plan_error_rad = {Joints::Zero(n), Joints::Zero(n)};
  r.hold_plan.p_psi = Joints::Zero(n);
  r.hold_plan.theta_rad = r.hold_plan.force_n = r.plan_error_rad;
  Belief noise_free = nominal_belief(s);
  noise_free.finger.sigma = 0;
  const PlanResult plan = plan_pose(s, noise_free, deadline, t0, r);
  GripperRun run(s, noise_free, deadline, r);
  if (!refused(s, r)) run.execute(plan);
  r.wall_s = seconds_since(t0);
  return r;
}

std::string grasp_summary_text(const Scenario& s, const GraspResult& r) {
  const Joints ce = r.contact_error_rad(), me = r.max_contact_error_rad();
  std::ostringstream o;
  char b[512];
  const double d = 180 / M_PI;
  std::snprintf(b, sizeof b, "grasp            %s of a %s (radius %.1f mm) by two fingers in MuJoCo (sigma %.3g %s)\n",
                s.goal.name.c_str(), s.gripper.object.c_str(), s.gripper.object_radius_mm, s.finger.sigma,
                to_string(s.plant.noise));
  o << b;
  std::snprintf(b, sizeof b, "plan             %s%s%s, %d steps (one finger, quasi-static, no object)\n",
                to_string(r.plan_status), r.reason.empty() ? "" : ": ", r.reason.c_str(), r.steps());
  o << b;
  o << "first contact    ";
  bool any = false;
  const int n = r.knuckles();
  for (int k = 0; k < 2 * n; ++k)
    if (r.first_contact_step[k] >= 0) {
      std::snprintf(b, sizeof b, "%s%s %s at step %d", any ? ", " : "", kFingers[k / n], knuckle_name(k % n, n).c_str(),
                    r.first_contact_step[k]);
      o << b;
      any = true;
    }
  o << (any ? "\n" : "none\n");
  o << "contact error    " << joined(ce, "%.2f", d) << " deg at the end (left finger minus the free finger), max "
    << joined(me, "%.2f", d) << "\n";
  const HoldPlan& h = r.hold_plan;
  if (h.weight_n > 0 || !h.reason.empty()) {
    std::snprintf(b, sizeof b,
                  "hold plan        %s: T %.0f N after the pose plan's %.0f N, carries %.2f x a weight of %.3g N, "
                  "sinking %.2f mm (margin %.3g, friction %.2f)%s%s\n",
                  h.holds ? "holds" : "cannot hold", h.t_hold_n, h.t_pose_n, h.capacity, h.weight_n,
                  h.predicted_slip_mm, s.gripper.hold_margin, s.gripper.friction, h.holds ? "" : ": ",
                  h.holds ? "" : h.reason.c_str());
    o << b;
  }
  std::snprintf(b, sizeof b, "control          %s%s, %d steps, grasp done at %.2f s simulated\n", r.control.c_str(),
                r.control == "closed_loop" ? (s.gripper.touch_sensors ? " (angles and touch)" : " (angles only)") : "",
                r.steps(), r.grasp_time_s);
  o << b;
  std::snprintf(b, sizeof b, "energy           %.1f / %.1f N·mm positive work (left / right finger; Eq. 2 as printed %.1f / %.1f)\n",
                r.energy[0].positive_work, r.energy[1].positive_work, r.energy[0].eq2, r.energy[1].eq2);
  o << b;
  o << "plan error       " << joined(r.plan_error_rad[0], "%.2f", d) << " / " << joined(r.plan_error_rad[1], "%.2f", d)
    << " deg (each finger's rest pose minus the contact model's at its last controls)\n";
  if (r.steps() > 0 && s.gripper.object != "none") {
    std::snprintf(b, sizeof b, "hold model       %s: carries %.2f x the weight at the controls executed, sinking %.2f mm%s%s\n",
                  r.executed_hold.held() ? "held" : "dropped", r.executed_hold.capacity, r.executed_hold.slip_mm,
                  r.executed_hold.held() ? "" : ": ", r.executed_hold.held() ? "" : r.executed_hold.reason.c_str());
    o << b;
  }
  std::snprintf(b, sizeof b, "lift             palm +%.1f mm, object +%.1f mm, slip %.1f mm (limit %.1f)\n",
                r.palm_rise_m * 1e3, r.object_rise_m * 1e3, r.slip_m * 1e3, s.gripper.max_slip_mm);
  o << b;
  if (r.cut_off) {
    o << "verdict          cut off: " << cutoff_reason(s.planner.cutoff_s) << "\n";
    return o.str();
  }
  o << "verdict          " << (r.held ? "held" : "dropped") << (r.object_lost ? " (the object fell off the table)" : "")
    << (r.fingers_ever_touch ? " (the fingers touched each other)" : "")
    << "\n";
  return o.str();
}

std::string grasp_summary_json(const Scenario& s, const GraspResult& r) {
  const double d = 180 / M_PI;
  const int n = r.knuckles();
  const Joints ce = r.contact_error_rad() * d, me = r.max_contact_error_rad() * d;
  const Joints pe0 = r.plan_error_rad[0] * d, pe1 = r.plan_error_rad[1] * d;
  Json first = Json::object();
  for (int k = 0; k < 2 * n; ++k) first[link_name(k / n, k % n, n)] = r.first_contact_step[k];
  const Json j = {
      {"goal", s.goal.name}, {"object", s.gripper.object}, {"object_radius_mm", s.gripper.object_radius_mm},
      {"sigma", s.finger.sigma}, {"seed", s.planner.seed}, {"plan_status", to_string(r.plan_status)},
      {"steps", r.steps()}, {"held", r.held}, {"cut_off", r.cut_off}, {"palm_rise_mm", r.palm_rise_m * 1e3},
      {"object_rise_mm", r.object_rise_m * 1e3}, {"slip_mm", r.slip_m * 1e3}, {"fingers_touched", r.fingers_ever_touch}, {"object_lost", r.object_lost},
      {"first_contact_step", first}, {"contact_error_deg", json_vector(ce)},
      {"max_contact_error_deg", json_vector(me)}, {"wall_s", r.wall_s}, {"control", r.control},
      {"touch_sensors", s.gripper.touch_sensors}, {"object_offset_mm", s.gripper.object_offset_mm},
      {"energy_positive_work_nmm", {r.energy[0].positive_work, r.energy[1].positive_work}},
      {"energy_eq2_nmm", {r.energy[0].eq2, r.energy[1].eq2}}, {"grasp_time_s", r.grasp_time_s},
      {"plan_error_deg", {json_vector(pe0), json_vector(pe1)}},
      {"hold_plan", {{"holds", r.hold_plan.holds}, {"reason", r.hold_plan.reason}, {"t_pose_n", r.hold_plan.t_pose_n},
                     {"t_hold_n", r.hold_plan.t_hold_n}, {"support_n", r.hold_plan.support_n},
                     {"capacity", r.hold_plan.capacity}, {"predicted_slip_mm", r.hold_plan.predicted_slip_mm},
                     {"weight_n", r.hold_plan.weight_n}}},
      {"hold_model_executed", {{"capacity", r.executed_hold.capacity}, {"predicted_slip_mm", r.executed_hold.slip_mm},
                               {"reason", r.executed_hold.reason}}}};
  return json_text(j);
}

namespace {
// A row's action: "start" on row 0, "none" for a finger that did not act (waiting, or done).
std::string row_action(int step, int action, int n) {
  return step == 0 ? "start" : action < 0 ? "none" : action_name(action, n);
}
}  // namespace

std::string grasp_csv(const GraspResult& r) {
  const int n = r.knuckles();
  // The paper's finger's columns are p1_psi…p3_psi, left1_deg…, touch_left1_n…: per knuckle, in order.
  auto cols = [n](const char* prefix, const char* suffix) { return knuckle_columns(prefix, suffix, n); };
  std::ostringstream o;
  o << "step,action," << cols("p", "_psi") << ",t_n," << cols("left", "_deg") << ',' << cols("right", "_deg") << ','
    << cols("free", "_deg") << ',' << cols("eq1_", "_deg") << ",contacts,fingers_touch,sim_time_s,right_action,"
    << cols("right_p", "_psi") << ",right_t_n," << cols("touch_left", "_n") << ',' << cols("touch_right", "_n")
    << ",mj_state\n";
  char b[64];
  const double d = 180 / M_PI;
  for (const GraspRow& w : r.rows) {
    std::string contacts;
    for (int k = 0; k < 2 * n; ++k)
      if (w.touching[k]) contacts += (contacts.empty() ? "" : " ") + link_name(k / n, k % n, n);
    std::snprintf(b, sizeof b, "%.4f", w.t_n);
    o << w.step << ',' << row_action(w.step, w.action, n) << ',' << joined(w.p_psi, "%.4f", 1, ",") << ',' << b << ','
      << joined(w.theta_left_rad, "%.5f", d, ",") << ',' << joined(w.theta_right_rad, "%.5f", d, ",") << ','
      << joined(w.theta_free_rad, "%.5f", d, ",") << ',' << joined(w.theta_eq1_rad, "%.5f", d, ",") << ',' << contacts
      << ',' << (w.fingers_touch ? 1 : 0) << ',';
    std::snprintf(b, sizeof b, "%.4f", w.sim_time_s);
    o << b << ',' << row_action(w.step, w.right_action, n) << ',' << joined(w.p_right_psi, "%.4f", 1, ",") << ',';
    std::snprintf(b, sizeof b, "%.4f", w.t_right_n);
    o << b << ',';
    for (int k = 0; k < 2 * n; ++k) {
      std::snprintf(b, sizeof b, "%.5f,", w.touch_n[static_cast<size_t>(k)]);
      o << b;
    }
    o << mj_state_field(w.mj_state) << "\n";
  }
  return o.str();
}

void write_grasp_folder(const std::string& dir, const Scenario& s, const GraspResult& r) {
  write_run_folder_files(dir, s, grasp_csv(r), grasp_summary_json(s, r));
}

}  // namespace knuckle
