#include "knuckle/sweep.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "knuckle/child_process.h"
#include "knuckle/errors.h"
#include "knuckle/files.h"
#include "knuckle/grasp.h"
#include "knuckle/lattice_mdp.h"
#include "knuckle/lattice_search.h"
#include "knuckle/progress.h"
#include "knuckle/render_episode.h"
#include "knuckle/stiffness.h"

namespace knuckle {
namespace fs = std::filesystem;

namespace {

std::string fig6_csv(const std::vector<TraceRow>& path) {
  std::ostringstream o;
  o << "step,action,p1_psi,p2_psi,p3_psi,t_n,theta1_deg,theta2_deg,theta3_deg\n";
  char b[256];
  for (const TraceRow& w : path) {
    std::snprintf(b, sizeof b, "%d,%s,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n", w.step, action_name(w.action), w.p_psi[0],
                  w.p_psi[1], w.p_psi[2], w.t_n, w.theta_rad[0] * 180 / M_PI, w.theta_rad[1] * 180 / M_PI,
                  w.theta_rad[2] * 180 / M_PI);
    o << b;
  }
  return o.str();
}

// The lattice MDPs of the per-action noise rows, one per grasp and σ (of the nominal belief, which
// gravity does not change), solved before the trials and shared by them (read only).
using Mdps = std::map<std::pair<std::string, double>, std::unique_ptr<LatticeMdp>>;

Scenario trial_scenario(const Trial& t, const SweepOptions& o) {
  Scenario s = load_scenario(o.models_dir + "/" + t.grasp + ".yaml");
  s.finger.neutral_rad[0] = t.neutral1_deg * M_PI / 180;
  s.finger.neutral_rad[1] = s.finger.neutral_rad[2] = 0;
  s.finger.sigma = t.sigma;
  s.planner.seed = t.seed;
  if (t.experiment == "noise") {
    s.plant.noise = t.noise == "per_episode" ? PlantNoise::per_episode : PlantNoise::per_action;
    s.plant.gravity = t.gravity == "on";
  }
  validate(s);
  return s;
}

Mdps solve_mdps(const std::vector<Trial>& trials, const SweepOptions& o) {
  Mdps mdps;
  std::vector<const Trial*> todo;
  for (const Trial& t : trials)
    if (t.experiment == "noise" && t.noise == "per_action" && !mdps.count({t.grasp, t.sigma}))
      mdps[{t.grasp, t.sigma}] = nullptr, todo.push_back(&t);
  if (todo.empty()) return mdps;
  Progress progress("noise references (lattice MDPs)", todo.size(), !o.quiet);
  for (const Trial* t : todo) {  // one at a time: each solve uses every core
    const FingerProblem prob(nominal_belief(trial_scenario(*t, o)));
    LatticeMdpOptions mo;
    mo.threads = o.jobs;  // --jobs (0: the machine's cores); the result does not depend on it
    mdps[{t->grasp, t->sigma}] = std::make_unique<LatticeMdp>(prob, mo);
    progress.advance();
  }
  return mdps;
}

void set_reference(TrialReference& ref, const RunSummary& run, double cost_pw) {
  ref.status = to_string(run.status);
  ref.cost_pw = run.status == PlanStatus::reached ? cost_pw : 0;
}

TrialResult run_trial(const Trial& t, const SweepOptions& o, const Mdps& mdps) {
  const Scenario s = trial_scenario(t, o);
  TrialResult r;
  r.trial = t;
  const bool keep_path = t.experiment == "table1" && t.trial == 0;
  auto fill = [&](const RunSummary& run, int steps, const StepCost& total, double wall_s) {
    r.status = to_string(run.status);
    r.reason = run.reason;
    r.steps = steps;
    r.cost_pw = total.positive_work;
    r.cost_eq2 = total.eq2;
    r.planning_s = run.planning_s;
    r.wall_s = wall_s;
    r.free_reversals = run.free_reversals;
  };
  // The noise rows' reference (TrialReference); an unsolved MDP (no goal on the lattice) is the
  // verdict "unreachable".
  const bool noise = t.experiment == "noise", per_action = noise && t.noise == "per_action";
  const LatticeMdp* mdp = per_action ? mdps.at({t.grasp, t.sigma}).get() : nullptr;
  if (mdp) r.reference.expected_pw = mdp->solved() ? mdp->start_value() : NAN;
  if (o.world == SweepWorld::quasi_static) {
    const auto t0 = std::chrono::steady_clock::now();
    const PlanResult p = plan_mcts(s);
    fill(p, p.steps(), p.total(), std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    if (keep_path) r.path = p.trace;
    if (noise) {
      const PlanResult ref = per_action ? plan_lattice_mdp(s, *mdp) : plan_oracle(s);
      set_reference(r.reference, ref, ref.total().positive_work);
    }
    return r;
  }
  const EpisodeResult e = run_episode(s);
  fill(e, e.steps(), e.total(), e.wall_s);
  if (keep_path) r.path.assign(e.rows.begin(), e.rows.end());
  if (per_action && !mdp->solved()) {
    r.reference.status = "unreachable";
  } else if (per_action) {
    // The MDP's policy in the same plant, seeded alike: both meet the same draws while they agree.
    LatticeMdpPolicy policy(*mdp);
    const EpisodeResult ref = run_episode(s, &policy);
    set_reference(r.reference, ref, ref.total().positive_work);
  } else if (noise) {
    const PlanResult ref = plan_optimal_for(s, e.plant_factor);  // the oracle of the plant's draw
    set_reference(r.reference, ref, ref.total().positive_work);
  }
  return r;
}

// Fig. 4: the ideal stiffness map of knuckle 1 and its Gaussian error band, K (1 ± k σ).
std::string fig4_csv(const FingerParams& f) {
  std::ostringstream o;
  o << "pressure_psi,k_ideal_nmm_per_rad,sigma,k_minus_2sd,k_minus_1sd,k_plus_1sd,k_plus_2sd\n";
  char b[256];
  for (double sigma : {0.05, 0.10})
    for (int i = 0; i * 0.25 <= f.pressure_max_psi + 1e-9; ++i) {
      const double p = i * 0.25, k = ideal_stiffness(f, Eigen::Vector3d(p, p, p))[0];
      std::snprintf(b, sizeof b, "%.2f,%.4f,%.2f,%.4f,%.4f,%.4f,%.4f\n", p, k, sigma, k * (1 - 2 * sigma),
                    k * (1 - sigma), k * (1 + sigma), k * (1 + 2 * sigma));
      o << b;
    }
  return o.str();
}

struct Agg {
  int n = 0, reached = 0, unreachable = 0;
  std::vector<double> cost, eq2, time, wall, steps;
};
double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? NAN : s / v.size();
}
double sd(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? NAN : 0.0;
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}
std::string f2(double v, int digits = 2) {
  if (std::isnan(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

// The noise rows (docs/uncertainty.md): per grasp, noise mode, gravity and σ, the planner against its reference
// (TrialReference). ratio: the mean cost over the trials both reached / the reference's mean over the
// same trials; ms/step: planning over all steps of all trials.
std::vector<std::pair<std::string, std::string>> noise_table(const std::vector<TrialResult>& rs) {
  struct N {
    int n = 0, reached = 0, ref_reached = 0;
    std::vector<double> cost, ref_cost, both, both_ref, excess, steps, free;
    double expected = NAN, plan_s = 0, all_steps = 0;
  };
  std::map<std::tuple<std::string, std::string, std::string, double>, N> groups;
  bool world_mujoco = true;
  for (const TrialResult& r : rs) {
    if (r.trial.experiment != "noise") continue;
    world_mujoco = r.trial.world == "mujoco";
    N& a = groups[{r.trial.grasp, r.trial.noise, r.trial.gravity, r.trial.sigma}];
    ++a.n;
    const bool ok = r.status == "reached", ref_ok = r.reference.status == "reached";
    a.reached += ok;
    a.ref_reached += ref_ok;
    if (ok) a.cost.push_back(r.cost_pw);
    if (ref_ok) a.ref_cost.push_back(r.reference.cost_pw);
    if (ok && ref_ok)
      a.both.push_back(r.cost_pw), a.both_ref.push_back(r.reference.cost_pw), a.excess.push_back(r.cost_pw - r.reference.cost_pw);
    a.steps.push_back(r.steps);
    a.free.push_back(r.free_reversals);
    a.expected = r.reference.expected_pw;
    a.plan_s += r.planning_s;
    a.all_steps += r.steps;
  }
  if (groups.empty()) return {};
  std::ostringstream csv, md;
  csv << "grasp,noise,gravity,sigma,trials,reached,reference_reached,cost_positive_work_mean,cost_positive_work_sd,"
         "reference_mean,reference_sd,ratio_to_reference,excess_nmm_mean,excess_nmm_se,reference_expected_nmm,"
         "steps_mean,free_reversals_mean,planning_s_mean,planning_ms_per_step\n";
  md << "| grasp | stiffness error | gravity | σ | reached | reference reached | cost, positive work (N·mm) | "
        "reference (N·mm) | ratio | excess, paired (N·mm) | MDP expected (N·mm) | steps | free reversals | "
        "planning (s) | ms / step |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [key, a] : groups) {
    const auto& [g, noise, gravity, sigma] = key;
    const double ratio = a.both.empty() ? NAN : mean(a.both) / mean(a.both_ref);
    const double ms = a.all_steps > 0 ? 1e3 * a.plan_s / a.all_steps : NAN;
    // The paired excess (each trial's cost − its own reference's): its standard error, unlike the
    // ratio's, is free of the spread the two share (a run's length, the draws while they agree).
    const double ex = mean(a.excess), ex_se = a.excess.size() > 1 ? sd(a.excess) / std::sqrt(a.excess.size()) : NAN;
    csv << g << ',' << noise << ',' << gravity << ',' << sigma << ',' << a.n << ',' << a.reached << ',' << a.ref_reached
        << ',' << f2(mean(a.cost), 4) << ',' << f2(sd(a.cost), 4) << ',' << f2(mean(a.ref_cost), 4) << ','
        << f2(sd(a.ref_cost), 4) << ',' << f2(ratio, 4) << ',' << f2(ex, 4) << ',' << f2(ex_se, 4) << ','
        << f2(a.expected, 4) << ',' << f2(mean(a.steps), 1) << ',' << f2(mean(a.free), 2) << ','
        << f2(a.plan_s / a.n, 6) << ',' << f2(ms, 4) << "\n";
    md << "| " << g << " | " << (noise == "per_action" ? "per action" : "per episode") << " | " << gravity << " | "
       << sigma << " | " << a.reached << "/" << a.n << " | " << a.ref_reached << "/" << a.n << " | "
       << f2(mean(a.cost), 1) << " ± " << f2(sd(a.cost), 1) << " | " << f2(mean(a.ref_cost), 1) << " ± "
       << f2(sd(a.ref_cost), 1) << " | " << f2(ratio, 3) << " | " << f2(ex, 1) << " ± " << f2(ex_se, 1) << " | "
       << f2(a.expected, 1) << " | " << f2(mean(a.steps), 1)
       << " | " << f2(mean(a.free), 1) << " | " << f2(a.plan_s / a.n, 3) << " | " << f2(ms, 2) << " |\n";
  }
  md << "\nWorld: " << (world_mujoco ? "MuJoCo closed loop (the scenario's plant)" : "quasi-static Eq. 1")
     << ". Reference, per trial: per episode the oracle's Eq. 1 cost, the exact Eq. 1 optimum knowing the stiffness "
        "drawn for the run (in MuJoCo the plant's draw; not executed there), a lower bound on Eq. 1 only; per action "
        "the lattice MDP's optimal angle-blind policy executed in the trial's own world on its seed (its expected "
        "cost over the noise beside it), which an angle-aware planner can beat, on Eq. 1 too. Ratio and paired "
        "excess (mean ± standard error of cost − reference): over the trials both reached. The rows of one grasp "
        "and σ share their seeds. Planner and estimator: the scenario's (with the shipped settings, per episode "
        "the stiffness posterior with its probe, per action no offset followed).\n";
  return {{"noise.csv", csv.str()}, {"noise.md", md.str()}};
}

}  // namespace

// Runs fn(i) for i in [0, n) on `jobs` threads (results go to slot i, so the thread count cannot
// change them), with progress on stderr; rethrows the first failure.
void parallel_for(size_t n, const SweepOptions& o, const char* what, const std::function<void(size_t)>& fn) {
  const int jobs = std::max(1, o.jobs > 0 ? o.jobs : static_cast<int>(std::thread::hardware_concurrency()));
  std::atomic<size_t> next{0};
  std::mutex mu;
  std::string first_error;
  bool first_is_input = false;  // bad input stays bad input (exit 2), whichever thread met it
  {
    Progress progress(what, n, !o.quiet);
    auto worker = [&] {
      for (size_t i; (i = next.fetch_add(1)) < n;) {
        try {
          fn(i);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mu);
          if (first_error.empty()) {
            first_error = std::string(what) + " " + std::to_string(i) + ": " + e.what();
            first_is_input = dynamic_cast<const InputError*>(&e) != nullptr;
          }
        }
        progress.advance();
      }
    };
    std::vector<std::thread> pool;
    for (int k = 0; k < jobs; ++k) pool.emplace_back(worker);
    for (auto& th : pool) th.join();
  }
  if (!first_error.empty()) {
    if (first_is_input) throw InputError(first_error);
    throw std::runtime_error(first_error);
  }
}

namespace {

// What each folder's marker says it is (files.h): one kind never replaces another.
constexpr const char* kSweepKind = "knuckle sweep";
constexpr const char* kGraspTestKind = "knuckle sweep --grasp-test";
const char* sweep_kind(const SweepOptions& o) { return o.shards > 1 ? "shard of knuckle sweep" : kSweepKind; }

// Draws the plots into the folder being built, so they appear with it or not at all.
// Returns "" or why the plots were not drawn.
std::string draw_plots(const OutputFolder& out, const SweepOptions& o, bool goal_poses) {
  if (o.plot_script.empty()) return "";
  std::string error;
  try {
    // Paths that python3 or the script could read as options ("-x") are given as "./-x".
    const ChildStatus st = run_child({o.python, path_argument(o.plot_script), path_argument(out.path())});
    if (!st.ok()) error = o.python + " " + o.plot_script + ": " + st.describe();
  } catch (const std::exception& e) {
    error = e.what();
  }
  // Fig. 5 is a rendering of the MJCF model in the two goal poses (OSMesa), whatever the world; a
  // failed render does not cost the plots.
  if (goal_poses) try {
      render_goal_poses({load_scenario(o.models_dir + "/pinch.yaml"), load_scenario(o.models_dir + "/wrap.yaml")},
                        out.path() + "/fig5.png", 640, 480);
    } catch (const std::exception& e) {
      error += (error.empty() ? "" : "; ") + std::string("Fig. 5: ") + e.what();
    }
  return error;
}

// Commits the folder (the tables are complete either way), then reports a plot that failed.
void finish_folder(OutputFolder& out, const SweepOptions& o, bool goal_poses = false) {
  const std::string plot_error = draw_plots(out, o, goal_poses);
  out.commit();
  if (!plot_error.empty())
    throw std::runtime_error("the plots were not drawn (" + plot_error + "); the CSV and Markdown are complete in " +
                             out.target() + " (--no-plot skips the plots)");
}

// How far Eq. 1 is from each plant variant (docs/physics.md): both grasps from Table I's neutral pose at
// σ = 0, the closed loop in MuJoCo against the quasi-static plan of the same scenario.
std::vector<std::pair<std::string, std::string>> plant_variants(const SweepOptions& o) {
  struct V {
    const char* name;
    std::function<void(PlantParams&)> set;
  };
  const std::vector<V> variants = {
      {"water (default)", [](PlantParams&) {}},
      {"air", [](PlantParams& p) { p.medium = Medium::air; }},
      {"no gravity", [](PlantParams& p) { p.gravity = false; }},
      {"stiffening: K +50 % at 90 deg", [](PlantParams& p) { p.stiffening_at_90deg = 0.5; }},
      {"sealed knuckle: 0.02 psi/deg", [](PlantParams& p) { p.sealed_psi_per_deg = 0.02; }},
  };
  struct Row {
    std::string grasp, variant, status;
    double cost = NAN, eq2 = NAN, worst_deg = 0;
    int steps = 0;
  };
  std::vector<Row> rows;
  for (const char* g : {"pinch", "wrap"})
    for (const V& v : variants) rows.push_back({g, v.name, ""});
  parallel_for(rows.size(), o, "plant variants", [&](size_t i) {
    Row& r = rows[i];
    Scenario s = load_scenario(o.models_dir + "/" + r.grasp + ".yaml");
    variants[i % variants.size()].set(s.plant);
    validate(s);
    const EpisodeResult e = run_episode(s);
    r.status = to_string(e.status);
    r.steps = e.steps();
    r.cost = e.total().positive_work;
    r.eq2 = e.total().eq2;
    for (const EpisodeRow& w : e.rows)  // the settled angles against plain Eq. 1 at the same controls
      r.worst_deg = std::max(r.worst_deg, (w.theta_rad - w.theta_eq1_rad).cwiseAbs().maxCoeff() * 180 / M_PI);
  });
  // The Eq. 1 plan does not depend on the plant: once per grasp.
  std::map<std::string, PlanResult> plans;
  for (const char* g : {"pinch", "wrap"}) plans[g] = plan_mcts(load_scenario(o.models_dir + "/" + g + ".yaml"));
  std::ostringstream csv, md;
  csv << "grasp,variant,status,steps,cost_positive_work_nmm,cost_eq2_nmm,quasi_static_plan_nmm,ratio,"
         "max_angle_error_deg\n";
  md << "| grasp | plant | closed loop | steps | cost, positive work (N·mm) | cost, Eq. 2 (N·mm) | Eq. 1 plan (N·mm) | "
        "ratio | largest settled angle − Eq. 1's (deg) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const PlanResult& plan = plans.at(r.grasp);
    const double plan_cost = plan.total().positive_work;
    const double ratio = r.status == "reached" && plan.status == PlanStatus::reached ? r.cost / plan_cost : NAN;
    csv << r.grasp << ',' << r.variant << ',' << r.status << ',' << r.steps << ',' << f2(r.cost, 4) << ','
        << f2(r.eq2, 4) << ',' << f2(plan_cost, 4) << ',' << f2(ratio, 4) << ',' << f2(r.worst_deg, 3) << "\n";
    md << "| " << r.grasp << " | " << r.variant << " | " << r.status << " | " << r.steps << " | " << f2(r.cost, 1)
       << " | " << f2(r.eq2, 1) << " | " << f2(plan_cost, 1) << " | " << f2(ratio, 3) << " | " << f2(r.worst_deg, 2)
       << " |\n";
  }
  return {{"plant_variants.csv", csv.str()}, {"plant_variants.md", md.str()}};
}

void write_sweep_folder(const SweepOptions& o, const std::vector<TrialResult>& rs,
                        const std::vector<std::pair<std::string, std::string>>& fig6) {
  OutputFolder out(o.out_dir, sweep_kind(o));
  const std::string trials = trials_csv(rs);
  out.write("trials.csv", trials);
  for (const auto& [name, text] : fig6) out.write(name, text);
  if (o.shards == 1) {
    // From trials.csv as written (rounded), so a merge of shards, which reads it, aggregates the same
    // numbers as the one process.
    for (const auto& [name, text] : aggregate_sweep(parse_trials(trials, out.target() + "/trials.csv"))) out.write(name, text);
    out.write("fig4.csv", fig4_csv(load_scenario(o.models_dir + "/pinch.yaml").finger));
    if (o.world == SweepWorld::mujoco && o.plant_variants)
      for (const auto& [name, text] : plant_variants(o)) out.write(name, text);
    finish_folder(out, o, true);
  } else {
    out.commit();
  }
}

}  // namespace

std::vector<TrialResult> run_sweep(const SweepOptions& o) {
  check_output_folder(o.out_dir, sweep_kind(o));  // before the work
  const std::vector<Trial> all = sweep_trials(o);
  std::vector<Trial> mine;
  for (const Trial& t : all)
    if (t.index % o.shards == o.shard) mine.push_back(t);
  std::vector<TrialResult> results(mine.size());
  const Mdps mdps = solve_mdps(mine, o);
  parallel_for(mine.size(), o, "sweep trials", [&](size_t i) { results[i] = run_trial(mine[i], o, mdps); });
  std::vector<std::pair<std::string, std::string>> fig6;
  for (const TrialResult& r : results)
    if (!r.path.empty()) fig6.push_back({"fig6_" + r.trial.grasp + ".csv", fig6_csv(r.path)});
  write_sweep_folder(o, results, fig6);
  return results;
}

void merge_sweep(const std::vector<std::string>& dirs, const SweepOptions& o) {
  check_output_folder(o.out_dir, kSweepKind);
  std::vector<std::vector<TrialResult>> shards;
  std::vector<std::string> sources;
  std::vector<std::pair<std::string, std::string>> fig6;
  for (const std::string& d : dirs) {
    const std::string path = d + "/trials.csv";
    shards.push_back(parse_trials(read_text_file(path, kMaxTableBytes, "a trials.csv of knuckle sweep --shard"), path));
    sources.push_back(path);
    for (const char* g : {"pinch", "wrap"}) {
      const std::string name = std::string("fig6_") + g + ".csv", f = d + "/" + name;
      if (fs::exists(f)) fig6.push_back({name, read_text_file(f, kMaxTableBytes, "a Fig. 6 path of knuckle sweep")});
    }
  }
  SweepOptions whole = o;
  whole.shard = 0, whole.shards = 1;
  write_sweep_folder(whole, merge_trials(shards, sources, sweep_trials(o)), fig6);
}

std::vector<std::pair<std::string, std::string>> aggregate_sweep(const std::vector<TrialResult>& rs) {
  std::vector<std::pair<std::string, std::string>> files;

  std::map<std::tuple<std::string, std::string, double, double>, Agg> groups;
  for (const TrialResult& r : rs) {
    Agg& a = groups[{r.trial.experiment, r.trial.grasp, r.trial.neutral1_deg, r.trial.sigma}];
    ++a.n;
    if (r.status == "unreachable") ++a.unreachable;
    if (r.status != "reached") continue;
    ++a.reached;
    a.cost.push_back(r.cost_pw);
    a.eq2.push_back(r.cost_eq2);
    a.time.push_back(r.planning_s);
    a.wall.push_back(r.wall_s);
    a.steps.push_back(r.steps);
  }
  auto reached = [](const Agg& a) {
    return a.unreachable == a.n ? std::string("unreachable") : std::to_string(a.reached) + "/" + std::to_string(a.n);
  };
  // Table I, beside the paper's numbers.
  std::ostringstream csv1, md1;
  csv1 << "grasp,trials,reached,planning_s_mean,planning_s_sd,cost_positive_work_mean,cost_positive_work_sd,"
          "cost_eq2_mean,cost_eq2_sd,steps_mean,wall_s_mean,paper_time_s,paper_time_sd,paper_cost_nmm,paper_cost_sd\n";
  md1 << "| grasp | reached | planning time (s) | cost, positive work (N·mm) | cost, Eq. 2 (N·mm) | steps | "
         "paper: time (s) | paper: cost (N·mm) |\n|---|---|---|---|---|---|---|---|\n";
  const std::map<std::string, std::array<double, 4>> paper = {{"wrap", {21.0, 1.1, 135.3, 7.3}},
                                                              {"pinch", {17.4, 1.6, 153.4, 6.6}}};
  for (const char* g : {"wrap", "pinch"}) {
    const Agg& a = groups[{"table1", g, g[0] == 'p' ? 50.0 : 30.0, 0.0}];
    const auto& p = paper.at(g);
    csv1 << g << ',' << a.n << ',' << a.reached << ',' << f2(mean(a.time), 6) << ',' << f2(sd(a.time), 6) << ','
         << f2(mean(a.cost), 4) << ',' << f2(sd(a.cost), 4) << ',' << f2(mean(a.eq2), 4) << ',' << f2(sd(a.eq2), 4) << ','
         << f2(mean(a.steps), 1) << ',' << f2(mean(a.wall), 4) << ',' << p[0] << ',' << p[1] << ',' << p[2] << ','
         << p[3] << "\n";
    md1 << "| " << g << " | " << reached(a) << " | " << f2(mean(a.time), 3) << " (σ " << f2(sd(a.time), 3) << ") | "
        << f2(mean(a.cost), 1) << " (σ " << f2(sd(a.cost), 1) << ") | " << f2(mean(a.eq2), 1) << " (σ "
        << f2(sd(a.eq2), 1) << ") | " << f2(mean(a.steps), 1) << " | " << p[0] << " (σ " << p[1] << ") | " << p[2]
        << " (σ " << p[3] << ") |\n";
  }
  if (!rs.empty())
    md1 << "\nWorld: " << (rs[0].trial.world == "mujoco" ? "MuJoCo closed loop (the scenario's plant)" : "quasi-static Eq. 1")
        << "; the paper's cost is Eq. 2 as printed.\n";
  files.push_back({"table1.csv", csv1.str()});
  files.push_back({"table1.md", md1.str()});

  // Figs. 7 and 8: one row per grasp and swept value.
  auto figure = [&](const std::string& exp, const std::string& var) {
    std::ostringstream csv, md;
    csv << "grasp," << var << ",trials,reached,unreachable,cost_positive_work_mean,cost_positive_work_sd,"
        << "cost_eq2_mean,planning_s_mean,planning_s_sd,steps_mean,cost_eq2_sd\n";
    md << "| grasp | " << var << " | reached | cost, positive work (N·mm) | cost, Eq. 2 (N·mm) | planning time (s) | steps |\n"
       << "|---|---|---|---|---|---|---|\n";
    for (const auto& [key, a] : groups) {
      const auto& [e, g, n1, sigma] = key;
      if (e != exp) continue;
      const double x = exp == "fig7" ? n1 : sigma;
      csv << g << ',' << x << ',' << a.n << ',' << a.reached << ',' << a.unreachable << ',' << f2(mean(a.cost), 4) << ','
          << f2(sd(a.cost), 4) << ',' << f2(mean(a.eq2), 4) << ',' << f2(mean(a.time), 6) << ',' << f2(sd(a.time), 6)
          << ',' << f2(mean(a.steps), 1) << ',' << f2(sd(a.eq2), 4) << "\n";
      md << "| " << g << " | " << x << " | " << reached(a) << " | " << f2(mean(a.cost), 1) << " ± " << f2(sd(a.cost), 1)
         << " | " << f2(mean(a.eq2), 1) << " ± " << f2(sd(a.eq2), 1) << " | " << f2(mean(a.time), 3) << " ± " << f2(sd(a.time), 3) << " | " << f2(mean(a.steps), 1) << " |\n";
    }
    files.push_back({exp + ".csv", csv.str()});
    files.push_back({exp + ".md", md.str()});
  };
  figure("fig7", "neutral1_deg");
  figure("fig8", "sigma");
  if (auto noise = noise_table(rs); !noise.empty()) files.insert(files.end(), noise.begin(), noise.end());
  return files;
}

void run_grasp_test(const SweepOptions& o) {
  check_output_folder(o.out_dir, kGraspTestKind);  // before the work
  // Three objects (the ball and a box pinched, the can wrapped), the closed loop against
  // the open-loop baseline over σ per episode; then, closed loop at σ = 0.05, sizes and positions off
  // the centre line.
  struct G {
    std::string grasp, object, control;
    double sigma, radius_mm, offset_mm;
    std::string varied;
    int trial;
    uint64_t seed;
    bool held = false, refused = false;
    double slip_mm = 0, energy_nmm = 0, grasp_time_s = 0;
  };
  struct Obj {
    const char* grasp;
    const char* object;
    double radius_mm;
    std::vector<double> sizes;
  };
  const Obj objects[] = {{"pinch", "ball", 10, {6, 8, 10, 12, 14}},
                         {"wrap", "can", 45, {35, 40, 45, 50, 55}},
                         {"pinch", "box", 10, {6, 8, 10, 12, 14}}};
  std::vector<G> trials;
  // closed_loop_offset_filter: the closed loop with the episodes' offset filter (offset_drift_deg
  // 0.2) instead of the gripper scenarios' nominal belief.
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
  parallel_for(trials.size(), o, "grasp test", [&](size_t i) {
    G& t = trials[i];
    Scenario s = load_scenario(o.models_dir + "/gripper_" + t.grasp + ".yaml");
    s.finger.sigma = t.sigma;
    s.gripper.object = t.object;
    s.gripper.object_radius_mm = t.radius_mm;
    s.gripper.object_offset_mm = t.offset_mm;
    s.gripper.control = t.control == "open_loop" ? "open_loop" : "closed_loop";
    if (t.control == "closed_loop_offset_filter") s.planner.offset_drift_deg = 0.2;
    s.planner.seed = t.seed;
    validate(s);
    const GraspResult r = run_grasp(s);
    t.held = r.held;
    t.refused = r.plan_status == PlanStatus::unreachable;
    t.slip_mm = r.slip_m * 1e3;
    t.energy_nmm = r.energy_pw_mean();
    t.grasp_time_s = r.grasp_time_s;
  });
  OutputFolder out(o.out_dir, kGraspTestKind);
  std::ostringstream raw;
  raw << "index,grasp,object,control,varied,sigma,object_radius_mm,object_offset_mm,trial,seed,held,refused,slip_mm,"
         "energy_positive_work_nmm,grasp_time_s\n";
  for (size_t i = 0; i < trials.size(); ++i) {
    const G& t = trials[i];
    raw << i << ',' << t.grasp << ',' << t.object << ',' << t.control << ',' << t.varied << ',' << t.sigma << ','
        << t.radius_mm << ',' << t.offset_mm << ',' << t.trial << ',' << t.seed << ',' << (t.held ? 1 : 0) << ','
        << (t.refused ? 1 : 0) << ',' << f2(t.slip_mm, 3) << ',' << f2(t.energy_nmm, 3) << ',' << f2(t.grasp_time_s, 3)
        << "\n";
  }
  out.write("grasp_trials.csv", raw.str());
  std::ostringstream csv, md;
  csv << "grasp,object,control,varied,sigma,object_radius_mm,object_offset_mm,trials,held,refused,hold_rate,slip_mm_mean,"
         "energy_positive_work_nmm_mean,grasp_time_s_mean\n";
  md << "| object | control | varied | σ | radius (mm) | offset (mm) | held | refused before execution | mean slip (mm) | "
        "energy per finger, positive work (N·mm) | time to grasp (s, simulated) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::map<std::tuple<std::string, std::string, std::string, double, double, double>, std::vector<const G*>> groups;
  for (const G& t : trials) groups[{t.object, t.control, t.varied, t.sigma, t.radius_mm, t.offset_mm}].push_back(&t);
  for (const auto& [key, v] : groups) {
    const auto& [object, control, varied, sigma, r, off] = key;
    int held = 0, refused = 0;
    std::vector<double> slip, energy, time;
    for (const G* t : v) {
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
  finish_folder(out, o);
}

}  // namespace knuckle
