#include "bench.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <sstream>
#include <vector>

#include "knuckle/sim/model_file.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/io/child_process.h"
#include "knuckle/io/cleanup.h"
#include "knuckle/episodes/env.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"
#include "knuckle/estimators/estimator.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/io/files.h"
#include "knuckle/io/json.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/sim/plant.h"
#include "knuckle/io/progress.h"
#include "knuckle/render/renderer.h"
#include "knuckle/sim/replay.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/records/trace.h"
#include "knuckle/loop/plan.h"

namespace knuckle {
namespace {

struct Stat {
  double mean = 0, sd = 0, median = 0;
};
Stat stat(std::vector<double> v) {
  Stat s;
  if (v.empty()) return s;
  for (double x : v) s.mean += x;
  s.mean /= v.size();
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / (v.size() - 1)) : 0;
  std::sort(v.begin(), v.end());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  return s;
}

struct Variant {
  std::string name;
  double sigma;
  CostMode cost;
  void (*tweak)(Scenario&);
};

struct Row {
  std::string grasp, variant, cost;
  double sigma;
  int runs = 0, reached = 0;
  Stat pw, eq2, steps, reversals, pressure_reversals, free_reversals, plan_s;
  double iters_per_s = 0, ratio = 0;
};

// Start-up: the whole `knuckle plan` process against the planning it reports, and the
// bare start of the front and of knuckle-sim (which loads MuJoCo, OSMesa and Mesa's LLVM); medians
// of 7 runs of the executables beside this one.
Json bench_start_up(const BenchOptions& o) {
  const std::string exe = executable_folder();
  const std::string front = exe + "/knuckle", sim = exe + "/knuckle-sim";
  const std::string summary = temporary_name(exe + "/bench-start-up.json");
  TemporaryGuard guard(summary);
  auto wall = [](const std::vector<std::string>& argv) {
    const auto t0 = std::chrono::steady_clock::now();
    const ChildStatus st = run_child(argv);
    if (!st.ok()) throw std::runtime_error(argv[0] + " " + argv[1] + ": " + st.describe());
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::vector<double> process, planning, overhead, help_front, help_sim;
  for (int k = 0; k < 7; ++k) {
    const double w = wall({front, "plan", o.models_dir + "/pinch.yaml", "--summary-json", summary});
    const double p = Json::parse(read_text_file(summary, 1 << 20, "a summary JSON"))["planning_s"].get<double>();
    process.push_back(w);
    planning.push_back(p);
    overhead.push_back(w - p);
    help_front.push_back(wall({front, "--help"}));
    help_sim.push_back(wall({sim, "--help"}));
  }
  const double ov = stat(overhead).median;
  std::printf("start-up (median of 7 processes; target: plan's whole process <= its planning + 20 ms)\n");
  std::printf("%-40s %10.1f ms\n", "knuckle plan models/pinch.yaml, process", 1e3 * stat(process).median);
  std::printf("%-40s %10.1f ms\n", "  of which planning (its summary)", 1e3 * stat(planning).median);
  std::printf("%-40s %10.1f ms  %s\n", "  the rest (start, load, print)", 1e3 * ov, ov <= 0.020 ? "(met)" : "(NOT met)");
  std::printf("%-40s %10.1f ms\n", "knuckle --help (the front)", 1e3 * stat(help_front).median);
  std::printf("%-40s %10.1f ms\n\n", "knuckle-sim --help (loads MuJoCo, OSMesa)", 1e3 * stat(help_sim).median);
  return {{"plan_process_s", stat(process).median}, {"plan_planning_s", stat(planning).median},
          {"plan_overhead_s", ov}, {"help_front_s", stat(help_front).median}, {"help_sim_s", stat(help_sim).median}};
}

// One run with a per-episode stiffness error, and the oracle of its draw.
struct OracleRun {
  RunSummary run;
  double cost = 0;  // positive work, N·mm
  int steps = 0;
  PlanResult oracle;
};

// Rows of runs against their oracles: both grasps, σ = 0.05, 0.10, 0.20, the stiffness estimate off
// and on, o.seeds each; `run` gets the scenario with those set (plant.noise per_episode). ratio:
// the mean cost / the oracle's mean, over the seeds both reached. Prints the table, returns it.
// The estimators a per-episode row compares (belief.estimator): the offset filter alone (off:
// offset), the stiffness fit (fit), the stiffness posterior planning at once (post: posterior with
// planner.probe_sd 0), and the posterior with the probe (probe: T+ before any pressure while the
// belief is unsure of the stiffness) — what auto picks under per-episode error.
// `root` (Eq. 1 block only): the posterior with the probe, each search root-sampled over
// kBenchRootParticles particles (experimental.root_particles) instead of planning on the mean.
enum class Est { off, fit, posterior, probe, root };
const char* est_name(Est e) {
  return e == Est::off ? "off" : e == Est::fit ? "fit" : e == Est::posterior ? "post" : e == Est::probe ? "probe" : "root16";
}
constexpr int kBenchRootParticles = 16;

// The estimator an episode of these settings runs (resolve_estimator, as the episode picks it).
const char* estimator_name(const Scenario& base, double sigma, PlantNoise noise, bool adapt) {
  Scenario s = base;
  s.finger.sigma = sigma;
  s.plant.noise = noise;
  if (adapt) s.belief.estimator = EstimatorKind::fit;
  const EstimatorKind e = resolve_estimator(s.belief.estimator, EstimatorLoop::episode, noise,
                                            planner_belief(s, noise == PlantNoise::per_action).finger.sigma, sigma);
  if (e == EstimatorKind::posterior) return s.planner.probe_sd > 0 ? "post+probe" : "posterior";
  return e == EstimatorKind::none ? "nominal" : to_string(e);
}

Json oracle_rows(const BenchOptions& o, const char* what, bool plan_time, const std::function<OracleRun(Scenario)>& run,
                 const std::vector<double>& sigmas = {0.05, 0.10, 0.20}, double sensor_deg = 0, bool root_sampled = false) {
  std::printf("%-6s %5s %-6s %8s %8s %17s %17s %7s %7s %8s %5s %6s%s\n", "grasp", "sigma", "belief", "reached", "oracle",
              "pos. work N·mm", "oracle N·mm", "ratio", "steps", "revers.", "free", "probe", plan_time ? "    plan s" : "");
  Json rows = Json::array();
  for (const char* grasp : {"pinch", "wrap"}) {
    const Scenario base = load_scenario(o.models_dir + "/" + grasp + ".yaml");
    for (const double sigma : sigmas)
      for (const Est est : {Est::off, Est::fit, Est::posterior, Est::probe, Est::root}) {
        if (est == Est::root && !root_sampled) continue;
        const bool adapt = est == Est::fit;
        char caption[112];
        std::snprintf(caption, sizeof caption, "%s %s sigma=%.2f %s", what, grasp, sigma, est_name(est));
        Progress progress(caption, static_cast<size_t>(o.seeds));
        int reached = 0, oracle_reached = 0;
        std::vector<double> cost, oracle_cost, both_cost, both_oracle, steps, rev, free, plan, probe;
        for (int seed = 1; seed <= o.seeds; ++seed) {
          Scenario s = base;
          s.finger.sigma = sigma;
          s.plant.noise = PlantNoise::per_episode;
          s.belief.estimator = est == Est::off ? EstimatorKind::offset : adapt ? EstimatorKind::fit : EstimatorKind::posterior;
          if (est != Est::probe && est != Est::root) s.planner.probe_sd = 0;
          s.planner.experimental.root_particles = est == Est::root ? kBenchRootParticles : 0;
          s.plant.sensor_noise_deg = sensor_deg;
          if (sensor_deg > 0) s.belief.aim_inside_sd = o.aim_inside_sd;
          s.planner.seed = static_cast<uint64_t>(seed);
          const OracleRun r = run(s);
          const bool ok = r.run.status == PlanStatus::reached, ref_ok = r.oracle.status == PlanStatus::reached;
          const double ref = r.oracle.total().positive_work;
          reached += ok;
          oracle_reached += ref_ok;
          if (ok) cost.push_back(r.cost);
          if (ref_ok) oracle_cost.push_back(ref);
          if (ok && ref_ok) both_cost.push_back(r.cost), both_oracle.push_back(ref);
          steps.push_back(r.steps);
          rev.push_back(r.run.reversals);
          free.push_back(r.run.free_reversals);
          plan.push_back(r.run.planning_s);
          probe.push_back(r.run.probe_steps);
          progress.advance();
        }
        const double ratio = both_cost.empty() ? NAN : stat(both_cost).mean / stat(both_oracle).mean;
        char rr[16], orr[16], pt[16] = "";
        std::snprintf(rr, sizeof rr, "%d/%d", reached, o.seeds);
        std::snprintf(orr, sizeof orr, "%d/%d", oracle_reached, o.seeds);
        if (plan_time) std::snprintf(pt, sizeof pt, " %9.4f", stat(plan).mean);
        const Stat sc = stat(cost), so = stat(oracle_cost);
        std::printf("%-6s %5.2f %-6s %8s %8s %8.2f ± %6.2f %8.2f ± %6.2f %7.3f %7.1f %8.1f %5.1f %6.1f%s\n", grasp, sigma,
                    est_name(est), rr, orr, sc.mean, sc.sd, so.mean, so.sd, ratio, stat(steps).mean,
                    stat(rev).mean, stat(free).mean, stat(probe).mean, pt);
        rows.push_back({{"grasp", grasp}, {"sigma", sigma}, {"estimator", est_name(est)},
                        {"sensor_noise_deg", sensor_deg}, {"runs", o.seeds},
                        {"aim_inside_sd", sensor_deg > 0 && o.aim_inside_sd ? Json(*o.aim_inside_sd) : Json(nullptr)},
                        {"reached", reached}, {"oracle_reached", oracle_reached}, {"positive_work_mean", sc.mean},
                        {"positive_work_sd", sc.sd}, {"oracle_mean", so.mean}, {"oracle_sd", so.sd},
                        {"ratio_to_oracle", std::isnan(ratio) ? Json(nullptr) : Json(ratio)},
                        {"steps_mean", stat(steps).mean}, {"reversals_mean", stat(rev).mean},
                        {"free_reversals_mean", stat(free).mean}, {"plan_s_mean", stat(plan).mean},
                        {"probe_steps_mean", stat(probe).mean}});
      }
  }
  return rows;
}

struct PerActionVariant {
  const char* name;
  void (*tweak)(Scenario&);
};

// knuckle: the default (expected step costs); noise-free: the planner charged the noise-free
// step's cost (planner.expected_step_costs false); noise-tgt: the rollouts head for the point
// cheapest with its expected redraws (experimental.noise_aware_target); at σ = 0.10 the paper's.
std::vector<PerActionVariant> per_action_variants(double sigma) {
  std::vector<PerActionVariant> variants = {{"knuckle", nullptr},
                                            {"noise-free", [](Scenario& s) { s.planner.expected_step_costs = false; }},
                                            {"noise-tgt", [](Scenario& s) { s.planner.experimental.noise_aware_target = true; }}};
  if (sigma == 0.10)
    variants.push_back({"paper", [](Scenario& s) {
      s.planner.mcts.backup = Backup::mean;
      s.planner.mcts.noise = NoiseModel::sampled;
      s.planner.expected_step_costs = false;  // the paper charges the sampled step
      s.planner.experimental.noise_aware_target = false;
    }});
  return variants;
}

// The reference of one grasp and σ: the lattice MDP solved once, its policy run with each seed's draws.
struct PerActionReference {
  PerActionReference(const Scenario& at, int seeds)
      : t0(std::chrono::steady_clock::now()), problem(nominal_belief(at)), mdp{problem},
        solve_s(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()) {
    for (int seed = 1; seed <= seeds; ++seed) {
      Scenario s = at;
      s.planner.seed = static_cast<uint64_t>(seed);
      runs.push_back(plan_lattice_mdp(s, mdp));
    }
  }
  std::chrono::steady_clock::time_point t0;
  const FingerProblem problem;
  const LatticeMdp mdp;
  double solve_s;
  std::vector<PlanResult> runs;  // seed k's at k − 1
};

// One row of the per-action block: variant `v` at `at` (σ set, per-action noise), `runs` seeds
// against `ref`. Prints it, returns it.
Json per_action_row(const Scenario& at, const char* grasp, double sigma, int runs, const PerActionVariant& v,
                    const PerActionReference& ref) {
  const LatticeMdp& mdp = ref.mdp;
  char caption[112];
  std::snprintf(caption, sizeof caption, "bench per-action %s sigma=%.2f %s", grasp, sigma, v.name);
  Progress progress(caption, static_cast<size_t>(runs));
  int reached = 0, ref_reached = 0;
  std::vector<double> cost, ref_cost, both, both_ref, steps, free, step_ms, excess;
  for (int seed = 1; seed <= runs; ++seed) {
    Scenario s = at;
    s.planner.seed = static_cast<uint64_t>(seed);
    if (v.tweak) v.tweak(s);
    const PlanResult r = plan_mcts(s);
    const PlanResult& rr = ref.runs[static_cast<size_t>(seed - 1)];
    const bool ok = r.status == PlanStatus::reached, ref_ok = rr.status == PlanStatus::reached;
    reached += ok;
    ref_reached += ref_ok;
    if (ok) cost.push_back(r.total().positive_work), excess.push_back(advantage_excess(ref.problem, mdp, r));
    if (ref_ok) ref_cost.push_back(rr.total().positive_work);
    if (ok && ref_ok) both.push_back(r.total().positive_work), both_ref.push_back(rr.total().positive_work);
    steps.push_back(r.steps());
    free.push_back(r.free_reversals);
    for (size_t i = 1; i < r.trace.size(); ++i) step_ms.push_back(1e3 * r.trace[i].plan_s);
    progress.advance();
  }
  const double ratio = both.empty() ? NAN : stat(both).mean / stat(both_ref).mean;
  const Stat sc = stat(cost), sr = stat(ref_cost), se = stat(excess);
  // The same ratio from the advantages (lattice_mdp.h advantage_excess): E[cost] = the MDP's
  // expected cost + E[Σ advantages], so the run length's spread (most of a run's ±100 N·mm)
  // leaves it. Over the runs that reached; "—" if a step left the MDP's box.
  const double adv_ratio = excess.size() > 1 && std::isfinite(se.mean) ? 1.0 + se.mean / mdp.start_value() : NAN;
  const double adv_se = excess.size() > 1 ? se.sd / std::sqrt(static_cast<double>(excess.size())) / mdp.start_value() : NAN;
  char adv[32] = "—";
  if (!std::isnan(adv_ratio)) std::snprintf(adv, sizeof adv, "%.3f ± %.3f", adv_ratio, adv_se);
  char rr[16], ref_rr[16];
  std::snprintf(rr, sizeof rr, "%d/%d", reached, runs);
  std::snprintf(ref_rr, sizeof ref_rr, "%d/%d", ref_reached, runs);
  std::printf("%-6s %5.2f %-10s %8s %8s %8.2f ± %6.2f %8.2f ± %6.2f %9.2f %7.3f %15s %7.1f %5.1f %8.3f\n", grasp,
              sigma, v.name, rr, ref_rr, sc.mean, sc.sd, sr.mean, sr.sd, mdp.start_value(), ratio, adv,
              stat(steps).mean, stat(free).mean, stat(step_ms).median);
  return {{"grasp", grasp}, {"sigma", sigma}, {"variant", v.name}, {"runs", runs},
          {"reached", reached}, {"reference_reached", ref_reached}, {"positive_work_mean", sc.mean},
          {"positive_work_sd", sc.sd}, {"reference_mean", sr.mean}, {"reference_sd", sr.sd},
          {"reference_expected", mdp.start_value()}, {"reference_solve_s", ref.solve_s},
          {"ratio_to_reference", std::isnan(ratio) ? Json(nullptr) : Json(ratio)},
          {"ratio_by_advantage", std::isnan(adv_ratio) ? Json(nullptr) : Json(adv_ratio)},
          {"ratio_by_advantage_se", std::isnan(adv_se) ? Json(nullptr) : Json(adv_se)},
          {"steps_mean", stat(steps).mean}, {"free_reversals_mean", stat(free).mean},
          {"plan_ms_per_step_median", stat(step_ms).median}};
}

// Per-action noise (the paper's model) against its exact reference: the lattice MDP's
// optimal policy (lattice_mdp.h), solved once per grasp and σ and executed with each seed's draws,
// the same draws the planner meets while their actions agree. ratio: the planner's mean cost / the
// reference's, over the seeds both reached. ms/step: the median over every step of every run.
// At σ = 0.10 the paper's own variant (mean backup, sampled noise) is a row too.
Json per_action_rows(const BenchOptions& o) {
  std::printf("%-6s %5s %-10s %8s %8s %17s %17s %9s %7s %15s %7s %5s %8s\n", "grasp", "sigma", "variant", "reached",
              "ref.", "pos. work N·mm", "reference N·mm", "expected", "ratio", "adv. ratio ± se", "steps", "free",
              "ms/step");
  Json rows = Json::array();
  for (const char* grasp : {"pinch", "wrap"}) {
    const Scenario base = load_scenario(o.models_dir + "/" + grasp + ".yaml");
    for (const double sigma : {0.05, 0.10, 0.20}) {
      Scenario at = base;
      at.finger.sigma = sigma;
      at.plant.noise = PlantNoise::per_action;
      const int seeds = sigma < 0.15 ? o.per_action_seeds : o.seeds;
      const PerActionReference ref(at, seeds);
      for (const PerActionVariant& v : per_action_variants(sigma)) {
        const bool paper = std::string(v.name) == "paper";
        const int runs = paper ? std::min(seeds, o.seeds) : seeds;  // the paper's variant stalls to the cap
        rows.push_back(per_action_row(at, grasp, sigma, runs, v, ref));
      }
    }
  }
  return rows;
}

// The MCTS variants of the first table: the default at σ = 0 and 0.10 and with the eq2 cost; with
// --ablation the paper-faithful and other-rollout ones too.
std::vector<Variant> mcts_variants(bool ablation) {
  std::vector<Variant> variants = {
      {"knuckle", 0.0, CostMode::positive_work, nullptr},
      {"knuckle", 0.10, CostMode::positive_work, nullptr},
      {"knuckle", 0.0, CostMode::eq2, nullptr},
  };
  if (ablation) {
    variants.push_back({"mean-backup", 0.0, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.backup = Backup::mean; }});
    variants.push_back({"mean-backup", 0.10, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.backup = Backup::mean; }});
    variants.push_back({"eps-greedy", 0.0, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.rollout = RolloutPolicy::epsilon_greedy; s.planner.mcts.epsilon = 0.2; }});
    variants.push_back({"eps-greedy", 0.10, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.rollout = RolloutPolicy::epsilon_greedy; s.planner.mcts.epsilon = 0.2; }});
    variants.push_back({"random-rollout", 0.0, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.rollout = RolloutPolicy::random; }});
    variants.push_back({"sampled-noise", 0.10, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.noise = NoiseModel::sampled; }});
    variants.push_back({"greedy-only", 0.0, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.iterations = 1; }});
    variants.push_back({"greedy-only", 0.10, CostMode::positive_work, [](Scenario& s) { s.planner.mcts.iterations = 1; }});
  }
  return variants;
}

// The exact lattice optimum of each grasp, the median time of 3 runs. Prints the table, returns
// its rows; `positive_work` gets each grasp's optimal cost (pinch, wrap).
Json optimum_block(const BenchOptions& o, std::vector<double>& positive_work) {
  std::printf("exact lattice optimum (Dijkstra, positive_work; time is the median of 3 runs)\n");
  std::printf("%-6s %10s %10s %6s %12s %10s\n", "grasp", "pw N·mm", "eq2 N·mm", "steps", "settled", "time s");
  Json opt_json = Json::array();
  for (const char* grasp : {"pinch", "wrap"}) {
    const Scenario base = load_scenario(o.models_dir + "/" + grasp + ".yaml");
    std::vector<double> times;
    PlanResult opt;
    for (int k = 0; k < 3; ++k) {
      opt = plan_optimal(base);
      times.push_back(opt.planning_s);
    }
    const double t_opt = stat(times).median;
    std::printf("%-6s %10.3f %10.3f %6d %12ld %10.3f\n", grasp, opt.total().positive_work, opt.total().eq2,
                opt.steps(), opt.iterations, t_opt);
    opt_json.push_back({{"grasp", grasp}, {"positive_work_nmm", opt.total().positive_work}, {"eq2_nmm", opt.total().eq2},
                        {"steps", opt.steps()}, {"time_s", t_opt}});
    positive_work.push_back(opt.total().positive_work);
  }
  return opt_json;
}

// One row of the MCTS table: variant `v` on `base`, o.seeds runs; ratio against `optimum_pw`.
Row mcts_row(const BenchOptions& o, const Scenario& base, const char* grasp, const Variant& v, double optimum_pw) {
  Row row;
  row.grasp = grasp;
  row.variant = v.name;
  row.sigma = v.sigma;
  row.cost = to_string(v.cost);
  std::vector<double> pw, eq2, steps, rev, prev, free, ps, pw_reached;
  long iters = 0;
  double plan_total = 0;
  char what[128];
  std::snprintf(what, sizeof what, "bench %s %s sigma=%.2f %s", grasp, v.name.c_str(), v.sigma, row.cost.c_str());
  Progress progress(what, static_cast<size_t>(o.seeds));
  for (int seed = 1; seed <= o.seeds; ++seed) {
    Scenario s = base;
    s.finger.sigma = v.sigma;
    s.problem.cost = v.cost;
    s.planner.seed = static_cast<uint64_t>(seed);
    if (v.tweak) v.tweak(s);
    const PlanResult r = plan_mcts(s);
    ++row.runs;
    row.reached += r.status == PlanStatus::reached;
    pw.push_back(r.total().positive_work);
    if (r.status == PlanStatus::reached) pw_reached.push_back(r.total().positive_work);
    eq2.push_back(r.total().eq2);
    steps.push_back(r.steps());
    rev.push_back(r.reversals);
    prev.push_back(r.pressure_reversals);
    free.push_back(r.free_reversals);
    ps.push_back(r.planning_s);
    iters += r.iterations;
    plan_total += r.planning_s;
    progress.advance();
  }
  row.pw = stat(pw);
  row.eq2 = stat(eq2);
  row.steps = stat(steps);
  row.reversals = stat(rev);
  row.pressure_reversals = stat(prev);
  row.free_reversals = stat(free);
  row.plan_s = stat(ps);
  row.iters_per_s = plan_total > 0 ? iters / plan_total : 0;
  // Only runs that reached the goal are compared with the optimum (a run that farms or
  // wanders until the cap spends little and would look "cheap").
  row.ratio = pw_reached.empty() ? NAN : stat(pw_reached).mean / optimum_pw;
  return row;
}

// The MCTS table: every variant on both grasps against the exact optimum (`optimum_pw`: pinch,
// wrap). Prints it, returns its rows.
Json mcts_block(const BenchOptions& o, const std::vector<Variant>& variants, const std::vector<double>& optimum_pw) {
  std::vector<Row> rows;
  size_t g = 0;
  for (const char* grasp : {"pinch", "wrap"}) {
    const Scenario base = load_scenario(o.models_dir + "/" + grasp + ".yaml");
    for (const Variant& v : variants) rows.push_back(mcts_row(o, base, grasp, v, optimum_pw[g]));
    ++g;
  }
  std::printf("\nMCTS, %d seeds per row (cost columns: mean ± sd of the executed path over all runs; ratio: "
              "mean positive-work cost of the runs that reached / exact optimum; time per whole trajectory)\n",
              o.seeds);
  std::printf("%-6s %-14s %5s %-13s %7s %17s %17s %6s %6s %8s %8s %5s %9s %9s %10s\n", "grasp", "variant", "sigma",
              "planner cost", "reached", "pos. work N·mm", "eq2 N·mm", "ratio", "steps", "revers.", "p-revers.",
              "free", "mean s", "median s", "iter/s");
  Json js = Json::array();
  for (const Row& r : rows) {
    char reached[16];
    std::snprintf(reached, sizeof reached, "%d/%d", r.reached, r.runs);
    std::printf("%-6s %-14s %5.2f %-13s %7s %8.2f ± %6.2f %8.2f ± %6.2f %6.3f %6.1f %8.1f %9.1f %5.1f %9.4f %9.4f %10.0f\n",
                r.grasp.c_str(), r.variant.c_str(), r.sigma, r.cost.c_str(), reached, r.pw.mean, r.pw.sd, r.eq2.mean,
                r.eq2.sd, r.ratio, r.steps.mean, r.reversals.mean, r.pressure_reversals.mean, r.free_reversals.mean, r.plan_s.mean,
                r.plan_s.median, r.iters_per_s);
    js.push_back({{"grasp", r.grasp}, {"variant", r.variant}, {"sigma", r.sigma}, {"planner_cost", r.cost},
                  {"runs", r.runs}, {"reached", r.reached}, {"positive_work_mean", r.pw.mean},
                  {"positive_work_sd", r.pw.sd}, {"eq2_mean", r.eq2.mean}, {"eq2_sd", r.eq2.sd},
                  {"ratio_to_optimum", std::isnan(r.ratio) ? Json(nullptr) : Json(r.ratio)},
                  {"steps_mean", r.steps.mean}, {"reversals_mean", r.reversals.mean},
                  {"pressure_reversals_mean", r.pressure_reversals.mean},
                  {"free_reversals_mean", r.free_reversals.mean}, {"plan_s_mean", r.plan_s.mean},
                  {"plan_s_median", r.plan_s.median}, {"iterations_per_s", r.iters_per_s}});
  }
  return js;
}

Json per_action_block(const BenchOptions& o) {
  std::printf("\nPer-action stiffness noise, Eq. 1 world (plan), %d seeds per row at sigma 0.05 and 0.10, %d at 0.20 "
              "and for the paper's variant, against the lattice MDP's optimal policy run on the same draws (expected: "
              "its value over the noise)\n", o.per_action_seeds, o.seeds);
  return per_action_rows(o);
}

// A run in the quasi-static world against the oracle of its draw.
OracleRun eq1_run(const Scenario& s) {
  const PlanResult r = plan_mcts(s);
  return OracleRun{r, r.total().positive_work, r.steps(), plan_oracle(s)};
}

// Per-episode stiffness error in the quasi-static world (plant.noise: per_episode): each
// run's knuckles are stiffer or softer than calibrated by one draw, unknown to the planner, which
// follows it with its estimator. The reference is the oracle: the exact optimum for that draw.
Json per_episode_block(const BenchOptions& o) {
  std::printf("\nPer-episode stiffness error, Eq. 1 world (plan --plant-noise per_episode), %d seeds per row; "
              "oracle: the exact optimum knowing the draw\n", o.seeds);
  return oracle_rows(o, "bench per-episode", true, eq1_run, {0.05, 0.10, 0.20}, 0, /*root_sampled=*/true);
}

// The same with a noisy joint-angle sensor: costs on the true angles, the goal test on the readings
// (on the posterior's estimate with --aim-inside-sd); belief: off = the offset filter, fit =
// StiffnessFit, post = StiffnessPosterior.
Json sensor_noise_block(const BenchOptions& o) {
  char aim[80] = "";
  if (o.aim_inside_sd) std::snprintf(aim, sizeof aim, ", post and probe: the goal on the estimate (aim_inside_sd %g)", *o.aim_inside_sd);
  std::printf("\nPer-episode stiffness error with joint-angle sensor noise 0.5 deg, Eq. 1 world, %d seeds per row%s\n",
              o.seeds, aim);
  return oracle_rows(o, "bench sensor noise", true, eq1_run, {0.05, 0.10}, 0.5);
}

// The MuJoCo ground truth: each grasp's optimal plan executed open loop (every action run to
// settled), 3 repetitions; medians of simulated seconds per wall second and wall time per action.
Json plant_block(const BenchOptions& o) {
  std::printf("\nMuJoCo plant (models/finger.xml, gravity on, 1 ms steps; median of 3 replays of the optimal plan)\n");
  std::printf("%-6s %8s %12s %12s %16s %18s\n", "grasp", "actions", "sim s", "wall s", "sim s / wall s",
              "wall ms / action");
  Json plant_json = Json::array();
  for (const char* grasp : {"pinch", "wrap"}) {
    const Scenario s = load_scenario(o.models_dir + "/" + grasp + ".yaml");
    const PlanResult opt = plan_optimal(s);
    std::vector<ControlRow> controls;
    for (const TraceRow& w : opt.trace) controls.push_back({w.step, action_name(w.action, s.finger.knuckles()), w.p_psi, w.t_n});
    std::vector<double> ratio, per_action;
    double sim = 0;
    for (int k = 0; k < 3; ++k) {
      Plant plant(plant_world(s));
      const ReplayResult rr = replay(plant, controls);
      ratio.push_back(rr.sim_s / rr.wall_s);
      per_action.push_back(1e3 * rr.wall_s / opt.steps());
      sim = rr.sim_s;
    }
    const double rt = stat(ratio).median, pa = stat(per_action).median;
    std::printf("%-6s %8d %12.2f %12.4f %16.0f %18.3f\n", grasp, opt.steps(), sim, sim / rt, rt, pa);
    plant_json.push_back({{"grasp", grasp}, {"actions", opt.steps()}, {"sim_s", sim}, {"sim_per_wall", rt},
                          {"wall_ms_per_action", pa}});
  }
  return plant_json;
}

struct EpisodeCfg {
  double sigma;
  PlantNoise noise;
  bool adapt;
};

// One row of the closed-loop episodes: `c` on `base`, o.seeds episodes. Prints it, returns it.
Json episode_row(const BenchOptions& o, const Scenario& base, const char* grasp, const EpisodeCfg& c) {
  std::vector<double> cost, steps, free, plan, wall;
  int reached = 0;
  char what[128];
  std::snprintf(what, sizeof what, "bench episodes %s sigma=%.2f %s adapt=%d", grasp, c.sigma, to_string(c.noise), c.adapt);
  Progress progress(what, static_cast<size_t>(o.seeds));
  for (int seed = 1; seed <= o.seeds; ++seed) {
    Scenario s = base;
    s.finger.sigma = c.sigma;
    s.plant.noise = c.noise;
    if (c.adapt) s.belief.estimator = EstimatorKind::fit;
    s.planner.seed = static_cast<uint64_t>(seed);
    const EpisodeResult e = run_episode(s);
    reached += e.status == PlanStatus::reached;
    cost.push_back(e.total().positive_work);
    steps.push_back(e.steps());
    free.push_back(e.free_reversals);
    plan.push_back(e.planning_s);
    wall.push_back(e.wall_s);
    progress.advance();
  }
  const Stat sc = stat(cost), ss = stat(steps), sp = stat(plan), sw = stat(wall);
  char rr[16];
  std::snprintf(rr, sizeof rr, "%d/%d", reached, o.seeds);
  std::printf("%-6s %5.2f %-12s %-10s %8s %12.2f ± %7.2f %8.1f %5.1f %10.4f %10.4f\n", grasp, c.sigma, to_string(c.noise),
              estimator_name(base, c.sigma, c.noise, c.adapt), rr, sc.mean, sc.sd, ss.mean, stat(free).mean, sp.mean, sw.mean);
  return {{"grasp", grasp}, {"sigma", c.sigma}, {"plant_noise", to_string(c.noise)},
          {"estimator", estimator_name(base, c.sigma, c.noise, c.adapt)},
          {"reached", reached}, {"runs", o.seeds}, {"positive_work_mean", sc.mean}, {"positive_work_sd", sc.sd},
          {"steps_mean", ss.mean}, {"free_reversals_mean", stat(free).mean}, {"plan_s_mean", sp.mean},
          {"wall_s_mean", sw.mean}};
}

// Closed-loop episodes in MuJoCo (gravity on): σ = 0, and σ = 0.10 in both noise modes, with the
// default estimator (belief.estimator auto: the offset filter at σ = 0, none per action, the posterior
// per episode) and with the stiffness fit (belief.estimator: fit).
Json episodes_block(const BenchOptions& o) {
  std::printf("\nClosed-loop episodes in MuJoCo (gravity on), %d seeds per row; cost on the observed angles\n", o.seeds);
  std::printf("%-6s %5s %-12s %-10s %8s %22s %8s %5s %10s %10s\n", "grasp", "sigma", "plant noise", "estimator", "reached",
              "pos. work N·mm", "steps", "free", "plan s", "wall s");
  Json ej = Json::array();
  for (const char* grasp : {"pinch", "wrap"}) {
    const Scenario base = load_scenario(o.models_dir + "/" + grasp + ".yaml");
    for (const EpisodeCfg c : {EpisodeCfg{0.0, PlantNoise::per_action, false}, EpisodeCfg{0.0, PlantNoise::per_action, true},
                               EpisodeCfg{0.1, PlantNoise::per_action, false}, EpisodeCfg{0.1, PlantNoise::per_action, true},
                               EpisodeCfg{0.1, PlantNoise::per_episode, false}, EpisodeCfg{0.1, PlantNoise::per_episode, true}})
      ej.push_back(episode_row(o, base, grasp, c));
  }
  return ej;
}

// An episode in MuJoCo (gravity on or off) against the Eq. 1 oracle of the plant's own draw
// (EpisodeResult::plant_factor).
std::function<OracleRun(Scenario)> in_mujoco(bool gravity) {
  return [gravity](Scenario s) {
    s.plant.gravity = gravity;
    const EpisodeResult e = run_episode(s);
    return OracleRun{e, e.total().positive_work, e.steps(), plan_optimal_for(s, e.plant_factor)};
  };
}

// The same per-episode error in MuJoCo with gravity off (where the closed loop matches Eq. 1), each
// run against its oracle.
Json gravity_off_block(const BenchOptions& o) {
  std::printf("\nClosed-loop episodes in MuJoCo, gravity off, per-episode error, %d seeds per row, against the "
              "oracle of each run's draw (ratio over the seeds both reached)\n", o.seeds);
  return oracle_rows(o, "bench MuJoCo per-episode", false, in_mujoco(false));
}

// With gravity, under water (the scenarios' plant): the Eq. 1 oracle of the draw is the reference
// only as far as the closed loop meets Eq. 1 there; the σ = 0 episodes (`episodes`, of
// episodes_block) and the exact optimum (`optimum`, of optimum_block) measure that (their ratio is
// printed first).
Json gravity_on_block(const BenchOptions& o, const Json& episodes, const Json& optimum) {
  std::printf("\nClosed-loop episodes in MuJoCo, gravity on (under water), per-episode error, %d seeds per row, "
              "against the Eq. 1 oracle of each run's draw\n", o.seeds);
  Json gravity_on = Json::object();
  for (const char* grasp : {"pinch", "wrap"}) {
    double closed = NAN, exact = NAN;
    for (const Json& e : episodes)
      if (e["grasp"] == grasp && e["sigma"] == 0.0 && e["estimator"] != "fit") closed = e["positive_work_mean"];
    for (const Json& e : optimum)
      if (e["grasp"] == grasp) exact = e["positive_work_nmm"];
    std::printf("%-6s sigma 0: closed loop %.2f N·mm, Eq. 1 optimum %.2f N·mm, ratio %.3f (the reference's own error)\n",
                grasp, closed, exact, closed / exact);
    gravity_on[std::string(grasp) + "_sigma0_ratio"] = closed / exact;
  }
  gravity_on["rows"] = oracle_rows(o, "bench MuJoCo gravity per-episode", false, in_mujoco(true));
  return gravity_on;
}

// Rendering (OSMesa, software): frames per second, rendering and reading back only (no encoding),
// 60 frames sweeping the pinch's pose with both ghosts; median of 3 runs.
Json render_block(const BenchOptions& o) {
  std::printf("\nHeadless rendering (OSMesa, models/finger.xml, both ghosts and the overlay; median of 3 x 60 frames)\n");
  std::printf("%-12s %12s\n", "resolution", "frames/s");
  Json rj = Json::array();
  const Scenario pinch = load_scenario(o.models_dir + "/pinch.yaml");
  for (const auto& [w, h] : {std::pair{1280, 720}, std::pair{640, 480}}) {
    Renderer r(scenario_model_file(pinch), w, h);
    std::vector<unsigned char> rgb;
    std::vector<double> fps;
    for (int k = 0; k < 3; ++k) {
      const auto t0 = std::chrono::steady_clock::now();
      for (int i = 0; i < 60; ++i) {
        const double a = i / 59.0;
        Frame f;
        f.qpos = {pinch.finger.neutral_rad[0] + a * 0.6, a * 0.44, a * 0.35};
        f.goal_rad = pinch.goal.angles_rad;
        f.predicted_rad = Eigen::Vector3d(f.qpos[0] + 0.02, f.qpos[1], f.qpos[2]);
        f.overlay_labels = "step\nT";
        f.overlay_values = std::to_string(i) + "\n0";
        r.render(f, rgb);
      }
      fps.push_back(60.0 / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("%-12s %12.1f\n", (std::to_string(w) + "x" + std::to_string(h)).c_str(), stat(fps).median);
    rj.push_back({{"width", w}, {"height", h}, {"fps", stat(fps).median}});
  }
  return rj;
}

// The vectorised environment (episodes/env.h): environment steps per second of VectorEnv in C++
// (no Python) at n = 1, 8, 64 in both worlds, on the machine's cores, uniformly random actions from
// a seeded stream (a generic agent's; the share that are no-ops at a limit is printed), median of
// 3 runs; then the same actions from Python beside a Python loop and Gymnasium-style synchronous
// vectorisation (tools/bench_vector_env.py), when the Python module is beside this executable.
Json vector_block(const BenchOptions& o) {
  std::printf("\nVectorised environment (episodes/env.h, models/pinch.yaml, random actions; median of 3 runs)\n");
  std::printf("%-13s %4s %8s %8s %8s %16s\n", "world", "n", "threads", "on pool", "no-ops", "C++ steps/s");
  const Scenario pinch = load_scenario(o.models_dir + "/pinch.yaml");
  Json rows = Json::array();
  for (const EnvWorld world : {EnvWorld::quasi_static, EnvWorld::mujoco}) {
    // Environment steps per run, as tools/bench_vector_env.py takes them (the same actions).
    const int budget = world == EnvWorld::quasi_static ? 200000 : 2000;
    for (const int n : {1, 8, 64}) {
      const int batches = std::max(budget / n, 20);
      Rng rng(1);
      std::vector<int> actions(static_cast<size_t>(batches) * n);
      for (int& a : actions) a = static_cast<int>(rng.uniform() * 8) % 8;
      std::vector<double> rates;
      int threads = 0;
      bool pooled = false;
      long long noops = 0;
      for (int k = 0; k < 3; ++k) {
        VectorEnv v(pinch, world, n);
        threads = v.threads();
        std::vector<double> obs(static_cast<size_t>(n) * v.env(0).observation_size()), reward(static_cast<size_t>(n));
        std::unique_ptr<bool[]> te(new bool[n]), tr(new bool[n]), ap(new bool[n]);
        v.reset(uint64_t{0}, obs.data());
        const auto t0 = std::chrono::steady_clock::now();
        noops = 0;
        for (int b = 0; b < batches; ++b) {
          v.step(actions.data() + static_cast<size_t>(b) * n, obs.data(), reward.data(), te.get(), tr.get(), ap.get());
          for (int i = 0; i < n; ++i) noops += !ap[i];  // an autoreset counts too: it moves nothing
        }
        pooled = v.on_pool();
        rates.push_back(static_cast<double>(batches) * n /
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      }
      const double noop_share = static_cast<double>(noops) / (static_cast<double>(batches) * n);
      std::printf("%-13s %4d %8d %8s %7.1f%% %16.0f\n", to_string(world), n, threads, pooled ? "yes" : "no",
                  100 * noop_share, stat(rates).median);
      std::fflush(stdout);
      rows.push_back({{"world", to_string(world)}, {"n", n}, {"threads", threads}, {"on_pool", pooled},
                      {"no_op_share", noop_share}, {"cpp_steps_per_s", stat(rates).median}});
    }
  }
  Json out = {{"cpp", rows}};
  // From Python: the module the build put beside this executable (build/python), with Debian's python3.
  const std::string exe = executable_folder();
  const std::string module = exe + "/python", script = std::string(KNUCKLE_SOURCE_DIR) + "/tools/bench_vector_env.py";
  if (exe.empty() || ::access((module + "/knuckle/__init__.py").c_str(), R_OK) != 0 || ::access(script.c_str(), R_OK) != 0) {
    std::printf("From Python: not measured (no Python module beside this executable: a build with KNUCKLE_PYTHON)\n");
    return out;
  }
  // The script writes its figures to a temporary of ours (its stdout is not shown: run_child).
  const std::string json = temporary_name((std::filesystem::temp_directory_path() / "knuckle-bench-vector.json").string());
  TemporaryGuard guard(json);
  const ChildStatus st = run_child({"/usr/bin/env", "PYTHONPATH=" + module, "/usr/bin/python3", script,
                                    o.models_dir + "/pinch.yaml", "--json", json});
  if (!st.ok()) {
    std::printf("From Python: the script failed (%s)\n", st.describe().c_str());
    return out;
  }
  out["python"] = Json::parse(read_text_file(json, 1 << 20, "the Python figures"));
  std::remove(json.c_str());
  std::printf("From Python (tools/bench_vector_env.py; median of 3 runs, steps/s):\n");
  std::printf("%-13s %4s %16s %14s %14s\n", "world", "n", "VectorFingerEnv", "Python loop", "sync vector");
  for (const Json& r : out["python"])
    std::printf("%-13s %4d %16.0f %14.0f %14.0f\n", r["world"].get<std::string>().c_str(), r["n"].get<int>(),
                r["vector_steps_per_s"].get<double>(), r["python_loop_steps_per_s"].get<double>(),
                r["sync_vector_steps_per_s"].get<double>());
  return out;
}

}  // namespace

// The process's peak resident memory so far, MB (Linux: ru_maxrss in kB).
double peak_rss_mb() {
  struct rusage u {};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

// Scaling with the knuckle count: the shipped fingers of 2, 3 (pinch), 4 and 5 knuckles on the same
// lattice steps. Per finger at σ = 0: the exact optimum (Dijkstra where its arrays fit, A* beyond:
// lattice_search.h), its time (median of 3) and the process's peak memory after it (the fingers
// run in growing order, so each peak is its own), MCTS's cost ratio to it and its planning time
// per step (median over the steps). Under per-action σ = 0.10: MCTS's mean cost over o.seeds
// seeds against the lattice MDP's expected cost, where its box is solvable.
Json scaling_block(const BenchOptions& o) {
  std::printf("\nscaling with the knuckle count (same steps: 0.25 psi, 1 N; time the median of 3)\n");
  std::printf("%-8s %3s %10s %-9s %10s %9s %9s %8s %8s | %9s %8s %10s %10s %7s %9s\n", "finger", "N", "states", "exact",
              "pw N·mm", "settled", "time s", "peak MB", "mcts/ex", "mdp E", "solve s", "mdp runs", "mcts runs", "ratio",
              "ms/step");
  Json rows = Json::array();
  for (const char* name : {"finger2", "pinch", "finger4", "finger5"}) {
    const Scenario base = load_scenario(o.models_dir + "/" + name + ".yaml");
    const int n = base.finger.knuckles();
    std::vector<double> times;
    PlanResult opt;
    try {
      for (int k = 0; k < 3; ++k) {
        opt = plan_optimal(base);
        times.push_back(opt.planning_s);
      }
    } catch (const InputError& e) {  // beyond what the exact search holds: said, and the row goes on
      std::printf("%-8s %3d %10.3g  no exact reference: %s\n", name, n, lattice_states(base), e.detail().c_str());
      opt = PlanResult{};
      times = {NAN};
    }
    const bool exact = opt.status == PlanStatus::reached;
    const double peak = peak_rss_mb();
    Progress progress((std::string("bench scaling ") + name).c_str(), static_cast<size_t>(1 + o.per_action_seeds));
    const PlanResult m0 = plan_mcts(base);
    progress.advance();
    std::vector<double> step_ms;
    for (size_t i = 1; i < m0.trace.size(); ++i) step_ms.push_back(1e3 * m0.trace[i].plan_s);
    // Per-action σ = 0.10: the lattice MDP's policy where its box is solvable (solved once, run on
    // each seed's draws), and the planner on the same seeds: the ratio of their means over the
    // seeds both reached (o.per_action_seeds: one run's cost spreads by about its own mean).
    Scenario noisy = base;
    noisy.finger.sigma = 0.10;
    double mdp_value = NAN, mdp_solve_s = NAN;
    std::unique_ptr<LatticeMdp> mdp;
    {
      require_eq1_for_lattice_mdp(noisy);
      const FingerProblem prob(nominal_belief(noisy));
      const LatticeMdpOptions mo;
      if (LatticeMdp::box_states(prob, mo) <= kMaxBoxStates) {
        const auto t0 = std::chrono::steady_clock::now();
        mdp = std::make_unique<LatticeMdp>(prob, mo);
        mdp_solve_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        mdp_value = mdp->start_value();
      }
    }
    std::vector<double> cost, both, both_ref;
    int reached = 0;
    for (int seed = 1; seed <= o.per_action_seeds; ++seed) {
      Scenario s = noisy;
      s.planner.seed = static_cast<uint64_t>(seed);
      const PlanResult r = plan_mcts(s);
      const bool ok = r.status == PlanStatus::reached;
      if (ok) ++reached, cost.push_back(r.total().positive_work);
      for (size_t i = 1; i < r.trace.size(); ++i) step_ms.push_back(1e3 * r.trace[i].plan_s);
      if (mdp) {
        const PlanResult rr = plan_lattice_mdp(s, *mdp);
        if (ok && rr.status == PlanStatus::reached) both.push_back(r.total().positive_work), both_ref.push_back(rr.total().positive_work);
      }
      progress.advance();
    }
    const double mean = cost.empty() ? NAN : stat(cost).mean;
    const double ratio = both.empty() ? NAN : stat(both).mean / stat(both_ref).mean;
    const double ref_mean = both_ref.empty() ? NAN : stat(both_ref).mean;
    const double opt_pw = exact ? opt.total().positive_work : NAN;
    const double ratio0 = m0.status == PlanStatus::reached ? m0.total().positive_work / opt_pw : NAN;
    std::printf("%-8s %3d %10.3g %-9s %10.3f %9ld %9.3f %8.0f %8.3f | %9.2f %8.2f %10.2f %10.2f %7.3f %9.3f\n", name, n,
                lattice_states(base), !exact ? "—" : opt.method == "optimal" ? "dijkstra" : "a-star", opt_pw,
                opt.iterations, stat(times).median, peak, ratio0, mdp_value, mdp_solve_s, ref_mean, mean, ratio,
                stat(step_ms).median);
    auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
    rows.push_back({{"finger", name}, {"knuckles", n}, {"lattice_states", lattice_states(base)},
                    {"exact", !exact ? "none" : opt.method == "optimal" ? "dijkstra" : "astar"}, {"optimum_pw_nmm", num(opt_pw)},
                    {"settled", opt.iterations}, {"exact_time_s", stat(times).median}, {"peak_rss_mb", peak},
                    {"mcts_ratio_sigma0", num(ratio0)}, {"mdp_expected_nmm_sigma010", num(mdp_value)},
                    {"mdp_solve_s", num(mdp_solve_s)}, {"mdp_policy_mean_nmm_sigma010", num(ref_mean)},
                    {"mcts_mean_nmm_sigma010", num(mean)}, {"mcts_reached_sigma010", reached}, {"runs", o.per_action_seeds},
                    {"ratio_sigma010", num(ratio)}, {"plan_ms_per_step_median", stat(step_ms).median}});
  }
  return rows;
}

// Each block prints its table and gives its part of the JSON, in the order printed.
int run_bench(const BenchOptions& o) {
  if (!o.json_path.empty()) check_output_file(o.json_path);  // before the minutes of work
  // Bad input before the work, as bad input (exit 2): every block reads these two.
  for (const char* g : {"pinch", "wrap"}) load_scenario(o.models_dir + "/" + g + ".yaml");
  for (const std::string& b : o.only)
    if (std::find(kBenchBlocks.begin(), kBenchBlocks.end(), b) == kBenchBlocks.end()) {
      std::string all;
      for (const std::string& k : kBenchBlocks) all += (all.empty() ? "" : ", ") + k;
      throw InputError("bench", "--only", "expected a list of " + all + ", got '" + b + "'");
    }
  auto wanted = [&](const char* b) { return o.only.empty() || std::find(o.only.begin(), o.only.end(), b) != o.only.end(); };
  Json js = {{"seeds", o.seeds}};
  if (wanted("start_up")) js["start_up"] = bench_start_up(o);
  // The MCTS rows and the gravity-on ratios are measured against the exact optimum.
  std::vector<double> optimum_pw;
  Json optimum;
  if (wanted("optimum") || wanted("mcts") || wanted("gravity_on")) js["optimum"] = optimum = optimum_block(o, optimum_pw);
  if (wanted("mcts")) js["rows"] = mcts_block(o, mcts_variants(o.ablation), optimum_pw);
  if (wanted("per_action")) js["per_action"] = per_action_block(o);
  if (wanted("per_episode")) js["per_episode"] = per_episode_block(o);
  if (wanted("sensor_noise")) js["per_episode_sensor_noise"] = sensor_noise_block(o);
  if (wanted("plant")) js["plant"] = plant_block(o);
  Json episodes;
  if (wanted("episodes") || wanted("gravity_on")) js["episodes"] = episodes = episodes_block(o);
  if (wanted("gravity_off")) js["episodes_per_episode_gravity_off"] = gravity_off_block(o);
  if (wanted("gravity_on")) js["episodes_per_episode_gravity_on"] = gravity_on_block(o, episodes, optimum);
  if (wanted("render")) js["render"] = render_block(o);
  if (wanted("vector")) js["vector"] = vector_block(o);
  if (wanted("scaling")) js["scaling"] = scaling_block(o);
  if (!o.json_path.empty()) write_file_atomic(o.json_path, json_text(js));
  return 0;
}

}  // namespace knuckle
