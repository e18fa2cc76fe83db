#include "knuckle/records/trials.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "knuckle/io/csv.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"

namespace knuckle {

const char* to_string(SweepWorld w) { return w == SweepWorld::mujoco ? "mujoco" : "quasi_static"; }

std::vector<Trial> sweep_trials(const TrialPlan& o) {
  std::vector<Trial> v;
  auto add = [&](const char* exp, const char* grasp, double n1, double sigma, int k) {
    Trial t;
    t.index = static_cast<int>(v.size());
    t.experiment = exp;
    t.grasp = grasp;
    t.neutral1_deg = n1;
    t.sigma = sigma;
    t.trial = k;
    t.seed = Rng::derive(o.seed, static_cast<uint64_t>(t.index)) >> 33;  // small enough to print
    t.world = to_string(o.world);
    v.push_back(t);
  };
  for (const char* g : {"pinch", "wrap"})
    for (int k = 0; k < o.table1_trials; ++k) add("table1", g, g[0] == 'p' ? 50 : 30, 0.0, k);
  for (const char* g : {"pinch", "wrap"})
    for (int n = 25; n <= 60; n += 5)
      for (int k = 0; k < o.fig7_trials; ++k) add("fig7", g, n, 0.0, k);
  for (const char* g : {"pinch", "wrap"})
    for (int si = 0; si <= 5; ++si)
      for (int k = 0; k < o.fig8_trials; ++k) add("fig8", g, 45, 0.02 * si, k);
  // After the paper's experiments, so their trials keep their numbers (and seeds) whatever the count.
  const std::vector<const char*> gravities =
      o.world == SweepWorld::mujoco ? std::vector<const char*>{"on", "off"} : std::vector<const char*>{"off"};
  // Their seeds depend on the grasp, σ and trial only: the rows of one grasp and σ (per action or per
  // episode, gravity on or off, MuJoCo or Eq. 1) meet the same seeds, so their differences are not the draws'.
  const double sigmas[] = {0.05, 0.10, 0.20};
  for (int gi = 0; gi < 2; ++gi)
    for (const char* noise : {"per_action", "per_episode"})
      for (const char* gravity : gravities)
        for (int si = 0; si < 3; ++si)
          for (int k = 0; k < o.noise_trials; ++k) {
            const char* g = gi == 0 ? "pinch" : "wrap";
            add("noise", g, g[0] == 'p' ? 50 : 30, sigmas[si], k);
            v.back().noise = noise;
            v.back().gravity = gravity;
            v.back().seed = Rng::derive(o.seed ^ streams::kNoiseRowSeedSalt,
                                        static_cast<uint64_t>((gi * 3 + si) * 100000 + k)) >> 33;
          }
  return v;
}

bool TrialPlan::runs(const std::string& part) const {
  return only.empty() || std::find(only.begin(), only.end(), part) != only.end();
}

std::vector<Trial> selected_trials(const TrialPlan& o) {
  std::vector<Trial> v;
  for (const Trial& t : sweep_trials(o))
    if (o.runs(t.experiment) || (o.runs("fig6") && t.experiment == "table1" && t.trial == 0)) v.push_back(t);
  return v;
}

namespace {
const char* kTrialHeader =
    "index,experiment,grasp,neutral1_deg,sigma,trial,seed,status,steps,cost_positive_work_nmm,cost_eq2_nmm,"
    "planning_s,wall_s,world,noise,gravity,free_reversals,reference_status,reference_cost_nmm,"
    "reference_expected_nmm";
}  // namespace

std::string trials_csv(const std::vector<TrialResult>& rs) {
  std::string text = std::string(kTrialHeader) + "\n";
  char b[512];
  for (const TrialResult& r : rs) {
    char expected[32] = "";  // empty: none
    if (std::isfinite(r.reference.expected_pw)) std::snprintf(expected, sizeof expected, "%.6f", r.reference.expected_pw);
    const int n = std::snprintf(b, sizeof b, "%d,%s,%s,%.1f,%.2f,%d,%llu,%s,%d,%.6f,%.6f,%.6f,%.6f,%s,%s,%s,%d,%s,%.6f,%s\n",
                  r.trial.index, r.trial.experiment.c_str(), r.trial.grasp.c_str(), r.trial.neutral1_deg, r.trial.sigma,
                  r.trial.trial, static_cast<unsigned long long>(r.trial.seed), r.status.c_str(), r.steps, r.cost_pw,
                  r.cost_eq2, r.planning_s, r.wall_s, r.trial.world.c_str(), r.trial.noise.c_str(),
                  r.trial.gravity.c_str(), r.free_reversals, r.reference.status.c_str(), r.reference.cost_pw, expected);
    if (n < 0 || static_cast<size_t>(n) >= sizeof b) throw std::logic_error("trials.csv: a row does not fit its buffer");
    text += b;
  }
  return text;
}

namespace {
constexpr double kMaxCostNmm = 1e9;
}  // namespace

std::vector<TrialResult> parse_trials(const std::string& text, const std::string& source) {
  const CsvTable t(text, source);
  const std::string expected = "a trials.csv of knuckle sweep";
  if (text.compare(0, std::string(kTrialHeader).size(), kTrialHeader) != 0 ||
      (text.size() > std::string(kTrialHeader).size() && text[std::string(kTrialHeader).size()] != '\n' &&
       text[std::string(kTrialHeader).size()] != '\r'))
    throw InputError(source, "line 1", std::string("unexpected header; expected ") + expected + ": " + kTrialHeader);
  std::vector<TrialResult> v;
  for (size_t i = 0; i < t.rows(); ++i) {
    TrialResult r;
    r.trial.index = static_cast<int>(t.integer(i, 0, 0, 100000000));
    r.trial.experiment = t.text(i, 1);
    r.trial.grasp = t.text(i, 2);
    r.trial.neutral1_deg = t.number_in(i, 3, -180, 180, "deg");
    r.trial.sigma = t.number_in(i, 4, 0, 0.5, "(a fraction of the ideal stiffness)");
    r.trial.trial = static_cast<int>(t.integer(i, 5, 0, 100000000));
    r.trial.seed = static_cast<uint64_t>(t.integer(i, 6, 0, (1ll << 53)));
    r.status = t.text(i, 7);
    if (r.status != "reached" && r.status != "unreachable" && r.status != "cut_off")
      t.fail(i, 7, "expected reached, unreachable or cut_off, got '" + r.status + "'");
    r.steps = static_cast<int>(t.integer(i, 8, 0, 100000000));
    // Bounds far above any run's cost (a step costs at most a few hundred N·mm), so that a
    // tampered value is named here rather than overflowing a sum or a printed line later.
    r.cost_pw = t.number_in(i, 9, 0, kMaxCostNmm, "N·mm");
    r.cost_eq2 = t.number_in(i, 10, -kMaxCostNmm, kMaxCostNmm, "N·mm");
    r.planning_s = t.number_in(i, 11, 0, 1e9, "s");
    r.wall_s = t.number_in(i, 12, 0, 1e9, "s");
    r.trial.world = t.text(i, 13);
    if (r.trial.world != "mujoco" && r.trial.world != "quasi_static")
      t.fail(i, 13, "expected mujoco or quasi_static, got '" + r.trial.world + "'");
    r.trial.noise = t.text(i, 14);
    if (r.trial.noise != "per_action" && r.trial.noise != "per_episode" && r.trial.noise != "scenario")
      t.fail(i, 14, "expected per_action, per_episode or scenario, got '" + r.trial.noise + "'");
    r.trial.gravity = t.text(i, 15);
    if (r.trial.gravity != "on" && r.trial.gravity != "off" && r.trial.gravity != "scenario")
      t.fail(i, 15, "expected on, off or scenario, got '" + r.trial.gravity + "'");
    r.free_reversals = static_cast<int>(t.integer(i, 16, 0, 100000000));
    r.reference.status = t.text(i, 17);
    if (r.reference.status != "none" && r.reference.status != "reached" && r.reference.status != "unreachable" &&
        r.reference.status != "cut_off")
      t.fail(i, 17, "expected none, reached, unreachable or cut_off, got '" + r.reference.status + "'");
    r.reference.cost_pw = t.number_in(i, 18, 0, kMaxCostNmm, "N·mm");
    r.reference.expected_pw = t.text(i, 19).empty() ? NAN : t.number_in(i, 19, 0, kMaxCostNmm, "N·mm");
    v.push_back(r);
  }
  return v;
}

std::vector<TrialResult> merge_trials(const std::vector<std::vector<TrialResult>>& shards,
                                      const std::vector<std::string>& sources, const std::vector<Trial>& all) {
  std::map<int, TrialResult> by_index;
  for (size_t k = 0; k < shards.size(); ++k) {
    const std::string& src = k < sources.size() ? sources[k] : "merge";
    for (const TrialResult& r : shards[k]) {
      const std::string where = "trial " + std::to_string(r.trial.index);
      if (r.trial.index < 0 || r.trial.index >= static_cast<int>(all.size()))
        throw InputError(src, where, "is not a trial of this sweep, which has " + std::to_string(all.size()) +
                                         " (different trial counts or --seed?)");
      const Trial& want = all[static_cast<size_t>(r.trial.index)];
      // The printed values are rounded (%.1f, %.2f): compare as printed.
      if (r.trial.world != want.world)
        throw InputError(src, where, "ran in the " + r.trial.world + " world, this sweep's is " + want.world + " (--world?)");
      if (r.trial.experiment != want.experiment || r.trial.grasp != want.grasp || r.trial.trial != want.trial ||
          r.trial.noise != want.noise || r.trial.gravity != want.gravity ||
          r.trial.seed != want.seed || std::fabs(r.trial.neutral1_deg - want.neutral1_deg) > 0.051 ||
          std::fabs(r.trial.sigma - want.sigma) > 0.0051)
        throw InputError(src, where, "differs from this sweep's trial of that number (different trial counts or --seed?)");
      if (!by_index.emplace(r.trial.index, r).second) throw InputError(src, where, "appears in two shards (or twice)");
    }
  }
  std::vector<TrialResult> rs;
  for (const Trial& t : all) {
    auto it = by_index.find(t.index);
    if (it == by_index.end())
      throw InputError(sources.empty() ? "merge" : sources[0], "trial " + std::to_string(t.index),
                       "missing from every shard; expected all " + std::to_string(all.size()) + " trials");
    rs.push_back(it->second);
  }
  return rs;
}

}  // namespace knuckle
