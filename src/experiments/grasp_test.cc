#include "knuckle/experiments/grasp_test.h"

#include <cmath>
#include <map>
#include <tuple>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "knuckle/episodes/grasp.h"
#include "knuckle/experiments/plots.h"
#include "knuckle/experiments/tables.h"
#include "knuckle/io/files.h"
#include "knuckle/io/parallel.h"

namespace knuckle {
namespace {

// What the grasp test's folder's marker says it is (files.h): one kind never replaces another.
constexpr const char* kGraspTestKind = "knuckle sweep --grasp-test";

// One trial of the grasp test: what it varies, and what it gave.
struct GraspTrial {
  std::string grasp, object, control;
  double sigma, radius_mm, offset_mm;
  std::string varied;
  int trial;
  uint64_t seed;
  double density = 100, friction = 1;
  bool limit = false;  // a case of the limits' ladders (σ 0, executed whatever the hold plan says)
  bool held = false, refused = false;
  double slip_mm = 0, energy_nmm = 0, grasp_time_s = 0;
  // The hold plan's verdict, capacity (× the weight) and predicted sink (mm); the hold model's
  // capacity at the controls executed.
  bool plan_holds = false;
  double plan_capacity = 0, capacity = 0, predicted_slip_mm = 0;
};

// The limits' ladders (docs/gripper.md, "Where held turns to dropped"): each object at σ = 0 with one
// property stepped across the range where the plant's hold turns to a drop, the rest at the base
// case (friction 1, the nominal size, centred, and a density the base case holds with its margin:
// 2000 kg/m³ for the ball and the box, 200 for the can, whose 45 mm radius makes it 20 times heavier).
double limit_base_density(const std::string& object) { return object == "can" ? 200 : 2000; }
struct Ladder {
  const char* axis;
  std::vector<double> values;
};
std::vector<Ladder> limit_ladders(const std::string& object) {
  const bool can = object == "can";
  return {{"density", can ? std::vector<double>{100, 200, 400, 600, 800, 1000, 1200, 1400, 1600, 1800, 2000}
                          : std::vector<double>{1000, 2000, 4000, 6000, 8000, 10000, 12000, 14000, 16000, 18000, 20000}},
          {"friction", {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0}},
          {"size", can ? std::vector<double>{25, 30, 35, 40, 45, 50, 55, 60, 65} : std::vector<double>{4, 6, 8, 10, 12, 14, 16, 18, 20}},
          {"offset", {-15, -12, -9, -6, -3, 3, 6, 9, 12, 15}}};
}

// Three objects (the ball and a box pinched, the can wrapped), the closed loop against
// the open-loop baseline over σ per episode; then, closed loop at σ = 0.05, sizes and positions off
// the centre line. Each trial's seed derives from the base seed and its number.
std::vector<GraspTrial> grasp_trials(const SweepOptions& o) {
  struct Obj {
    const char* grasp;
    const char* object;
    double radius_mm;
    std::vector<double> sizes;
  };
  const Obj objects[] = {{"pinch", "ball", 10, {6, 8, 10, 12, 14}},
                         {"wrap", "can", 45, {35, 40, 45, 50, 55}},
                         {"pinch", "box", 10, {6, 8, 10, 12, 14}}};
  std::vector<GraspTrial> trials;
  // closed_loop_offset_filter: the closed loop with the episodes' offset filter (belief.estimator:
  // offset, offset_drift_deg 0.2) instead of the gripper scenarios' nominal belief (none).
  for (const Obj& ob : objects) {
    for (const char* control : {"closed_loop", "closed_loop_offset_filter", "open_loop"})
      for (double sigma : {0.0, 0.05, 0.10, 0.20})
        for (int k = 0; k < o.grasp_sigma_trials; ++k)
          trials.push_back({ob.grasp, ob.object, control, sigma, ob.radius_mm, 0, "sigma", k, 0});
    for (double r : ob.sizes)
      for (int k = 0; k < o.grasp_size_trials; ++k)
        trials.push_back({ob.grasp, ob.object, "closed_loop", 0.05, r, 0, "size", k, 0});
    for (double off : {-6.0, -3.0, 3.0, 6.0})
      for (int k = 0; k < o.grasp_size_trials; ++k)
        trials.push_back({ob.grasp, ob.object, "closed_loop", 0.05, ob.radius_mm, off, "offset", k, 0});
  }
  // The ladders after every other trial, so that the others keep their numbers (and seeds).
  for (const Obj& ob : objects) {
    if (!o.grasp_limits) continue;
    for (const Ladder& l : limit_ladders(ob.object))
      for (double v : l.values) {
        GraspTrial t{ob.grasp, ob.object, "closed_loop", 0.0, ob.radius_mm, 0, l.axis, 0, 0};
        t.limit = true;
        t.density = limit_base_density(ob.object);
        const std::string axis = l.axis;
        if (axis == "density") t.density = v;
        if (axis == "friction") t.friction = v;
        if (axis == "size") t.radius_mm = v;
        if (axis == "offset") t.offset_mm = v;
        trials.push_back(t);
      }
  }
  for (size_t i = 0; i < trials.size(); ++i) trials[i].seed = Rng::derive(o.seed ^ streams::kGraspTestSeedSalt, i) >> 33;
  return trials;
}

// Runs trial `t` on its gripper scenario and keeps what the tables need.
void run_trial(const SweepOptions& o, GraspTrial& t) {
  Scenario s = load_scenario(o.models_dir + "/gripper_" + t.grasp + ".yaml");
  s.finger.sigma = t.sigma;
  s.gripper.object = t.object;
  s.gripper.object_radius_mm = t.radius_mm;
  s.gripper.object_offset_mm = t.offset_mm;
  s.gripper.control = t.control == "open_loop" ? "open_loop" : "closed_loop";
  if (t.control == "closed_loop_offset_filter") {
    s.belief.estimator = EstimatorKind::offset;
    s.planner.offset_drift_deg = 0.2;
  }
  s.planner.seed = t.seed;
  if (t.limit) {
    s.gripper.object_density = t.density;
    s.gripper.friction = t.friction;
    s.gripper.try_anyway = true;
  }
  validate(s);
  const GraspResult r = run_grasp(s);
  t.plan_holds = r.hold_plan.holds;
  t.plan_capacity = r.hold_plan.capacity;
  t.capacity = r.executed_hold.capacity;
  t.predicted_slip_mm = r.hold_plan.predicted_slip_mm;
  t.held = r.held;
  t.refused = r.plan_status == PlanStatus::unreachable;
  t.slip_mm = r.slip_m * 1e3;
  t.energy_nmm = r.energy_pw_mean();
  t.grasp_time_s = r.grasp_time_s;
}

// grasp_trials.csv: a row per trial.
std::string trials_csv(const std::vector<GraspTrial>& trials) {
  std::ostringstream raw;
  raw << "index,grasp,object,control,varied,sigma,object_radius_mm,object_offset_mm,trial,seed,held,refused,slip_mm,"
         "energy_positive_work_nmm,grasp_time_s\n";
  for (size_t i = 0; i < trials.size(); ++i) {
    const GraspTrial& t = trials[i];
    if (t.limit) continue;  // in grasp_limits.csv
    raw << i << ',' << t.grasp << ',' << t.object << ',' << t.control << ',' << t.varied << ',' << t.sigma << ','
        << t.radius_mm << ',' << t.offset_mm << ',' << t.trial << ',' << t.seed << ',' << (t.held ? 1 : 0) << ','
        << (t.refused ? 1 : 0) << ',' << f2(t.slip_mm, 3) << ',' << f2(t.energy_nmm, 3) << ',' << f2(t.grasp_time_s, 3)
        << "\n";
  }
  return raw.str();
}

// grasp_test.csv and grasp_test.md: a row per object, control, what is varied and its value; the
// means over the trials that were not refused.
void write_tables(OutputFolder& out, const std::vector<GraspTrial>& trials) {
  std::ostringstream csv, md;
  csv << "grasp,object,control,varied,sigma,object_radius_mm,object_offset_mm,trials,held,refused,hold_rate,slip_mm_mean,"
         "energy_positive_work_nmm_mean,grasp_time_s_mean\n";
  md << "| object | control | varied | σ | radius (mm) | offset (mm) | held | refused before execution | mean slip (mm) | "
        "energy per finger, positive work (N·mm) | time to grasp (s, simulated) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::tuple<std::string, std::string, std::string, double, double, double>, std::vector<const GraspTrial*>> groups;
  for (const GraspTrial& t : trials)
    if (!t.limit) groups[{t.object, t.control, t.varied, t.sigma, t.radius_mm, t.offset_mm}].push_back(&t);
  for (const auto& [key, v] : groups) {
    const auto& [object, control, varied, sigma, r, off] = key;
    int held = 0, refused = 0;
    std::vector<double> slip, energy, time;
    for (const GraspTrial* t : v) {
      held += t->held, refused += t->refused;
      if (t->refused) continue;
      slip.push_back(t->slip_mm), energy.push_back(t->energy_nmm), time.push_back(t->grasp_time_s);
    }
    csv << v.front()->grasp << ',' << object << ',' << control << ',' << varied << ',' << sigma << ',' << r << ',' << off
        << ',' << v.size() << ',' << held << ',' << refused << ',' << f2(static_cast<double>(held) / v.size(), 3) << ','
        << f2(mean(slip), 3) << ',' << f2(mean(energy), 3) << ',' << f2(mean(time), 3) << "\n";
    md << "| " << object << " | " << control << " | " << varied << " | " << sigma << " | " << r << " | " << off << " | "
       << held << "/" << v.size() << " | " << refused << " | " << f2(mean(slip), 1) << " | " << f2(mean(energy), 1)
       << " | " << f2(mean(time), 1) << " |\n";
  }
  out.write("grasp_test.csv", csv.str());
  out.write("grasp_test.md", md.str());
}

// grasp_limits.csv and grasp_limits.md: each ladder's cases, the hold plan's verdict (held: its
// capacity is at least the weight's, whatever the margin) beside the plant's, the hold model at the
// controls the fingers executed, and the count the docs quote. A disagreement is near
// a limit if it lies within 10 % of the ladder's span of a value where the plant's verdict changes
// (the midpoint between two neighbouring cases that differ).
void write_limits(OutputFolder& out, const std::vector<GraspTrial>& trials) {
  std::map<std::pair<std::string, std::string>, std::vector<const GraspTrial*>> ladders;
  std::vector<std::pair<std::string, std::string>> order;
  for (const GraspTrial& t : trials) {
    if (!t.limit) continue;
    const auto key = std::make_pair(t.object, t.varied);
    if (!ladders.count(key)) order.push_back(key);
    ladders[key].push_back(&t);
  }
  if (order.empty()) return;
  auto value = [](const GraspTrial& t) {
    return t.varied == "density" ? t.density : t.varied == "friction" ? t.friction : t.varied == "size" ? t.radius_mm : t.offset_mm;
  };
  std::ostringstream csv, md;
  csv << "grasp,object,axis,value,plan_holds,plan_capacity,capacity,predicted_held,predicted_slip_mm,held,slip_mm,agree,"
         "near_limit\n";
  md << "| object | axis | value | hold plan (capacity) | plan: held | plan: sink (mm) | model as executed: capacity | "
        "plant | plant slip (mm) | agree |\n|---|---|---|---|---|---|---|---|---|---|\n";
  int cases = 0, agree = 0, near = 0, far_holds_dropped = 0;
  for (const auto& key : order) {
    const std::vector<const GraspTrial*>& v = ladders[key];
    const double span = value(*v.back()) - value(*v.front());
    std::vector<double> limits;
    for (size_t i = 0; i + 1 < v.size(); ++i)
      if (v[i]->held != v[i + 1]->held) limits.push_back(0.5 * (value(*v[i]) + value(*v[i + 1])));
    for (const GraspTrial* t : v) {
      const bool predicted = t->plan_capacity >= 1 && !t->refused;
      const bool same = predicted == t->held;
      bool close = false;
      for (double l : limits) close |= std::fabs(value(*t) - l) <= 0.1 * span + 1e-12;
      ++cases;
      agree += same;
      near += !same && close;
      far_holds_dropped += t->plan_holds && !t->held && t->slip_mm > 10 && !close;
      csv << t->grasp << ',' << t->object << ',' << t->varied << ',' << value(*t) << ',' << t->plan_holds << ','
          << f2(t->plan_capacity, 3) << ',' << f2(t->capacity, 3) << ',' << predicted << ',' << f2(t->predicted_slip_mm, 3) << ',' << t->held << ','
          << f2(t->slip_mm, 3) << ',' << same << ',' << close << "\n";
      md << "| " << t->object << " | " << t->varied << " | " << value(*t) << " | "
         << (t->refused ? "refused" : t->plan_holds ? "holds" : "cannot hold") << " (" << f2(t->plan_capacity, 2) << ") | "
         << (predicted ? "held" : "dropped") << " | " << f2(t->predicted_slip_mm, 2) << " | " << f2(t->capacity, 2) << " | "
         << (t->held ? "held" : "dropped") << " | " << f2(t->slip_mm, 1) << " | "
         << (same ? "yes" : close ? "no (near a limit)" : "**no**") << " |\n";
    }
  }
  md << "\nThe hold plan's verdict agrees with the plant's in " << agree << " of " << cases << " cases; of the "
     << cases - agree << " disagreements " << near << " lie within 10 % of a limit; " << far_holds_dropped
     << " hold plans said \"holds\" where the plant dropped the object by more than the slip limit away from a limit.\n";
  out.write("grasp_limits.csv", csv.str());
  out.write("grasp_limits.md", md.str());
}

}  // namespace

void run_grasp_test(const SweepOptions& o) {
  check_output_folder(o.out_dir, kGraspTestKind);  // before the work
  std::vector<GraspTrial> trials = grasp_trials(o);
  parallel_for(trials.size(), o.jobs, !o.quiet, "grasp test", [&](size_t i) { run_trial(o, trials[i]); });
  OutputFolder out(o.out_dir, kGraspTestKind);
  out.write("grasp_trials.csv", trials_csv(trials));
  write_tables(out, trials);
  write_limits(out, trials);
  finish_folder(out, o);
}

}  // namespace knuckle
