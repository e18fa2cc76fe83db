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
  bool held = false, refused = false;
  double slip_mm = 0, energy_nmm = 0, grasp_time_s = 0;
};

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
  validate(s);
  const GraspResult r = run_grasp(s);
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
  for (const GraspTrial& t : trials) groups[{t.object, t.control, t.varied, t.sigma, t.radius_mm, t.offset_mm}].push_back(&t);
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

}  // namespace

void run_grasp_test(const SweepOptions& o) {
  check_output_folder(o.out_dir, kGraspTestKind);  // before the work
  std::vector<GraspTrial> trials = grasp_trials(o);
  parallel_for(trials.size(), o.jobs, !o.quiet, "grasp test", [&](size_t i) { run_trial(o, trials[i]); });
  OutputFolder out(o.out_dir, kGraspTestKind);
  out.write("grasp_trials.csv", trials_csv(trials));
  write_tables(out, trials);
  finish_folder(out, o);
}

}  // namespace knuckle
