#include "knuckle/experiments/sweep.h"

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

#include "knuckle/io/child_process.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/episodes/grasp.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/io/parallel.h"
#include "knuckle/experiments/plots.h"
#include "knuckle/experiments/tables.h"
#include "knuckle/io/progress.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/model/stiffness.h"
#include "knuckle/loop/plan.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/planners/replay_planner.h"
#include "knuckle/model/quasi_static.h"
#include "knuckle/scenario/belief.h"

namespace knuckle {
namespace fs = std::filesystem;

namespace {

std::string fig6_csv(const std::vector<TraceRow>& path) {
  std::ostringstream o;
  const int n = path.empty() ? 3 : static_cast<int>(path.front().p_psi.size());
  o << "step,action," << knuckle_columns("p", "_psi", n) << ",t_n," << knuckle_columns("theta", "_deg", n) << "\n";
  char b[64];
  for (const TraceRow& w : path) {
    o << w.step << ',' << action_name(w.action, n) << ',' << joined(w.p_psi, "%.4f", 1, ",");
    std::snprintf(b, sizeof b, ",%.4f,", w.t_n);
    o << b << joined_deg(w.theta_rad, "%.4f", ",") << '\n';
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
    require_eq1_for_lattice_mdp(trial_scenario(*t, o));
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
  if (keep_path) r.path.assign(e.trace.begin(), e.trace.end());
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
    for (int i = 0; i * 0.25 <= f.pressure_max_psi[0] + 1e-9; ++i) {
      const double p = i * 0.25, k = knuckle_stiffness(f, 0, p);
      std::snprintf(b, sizeof b, "%.2f,%.4f,%.2f,%.4f,%.4f,%.4f,%.4f\n", p, k, sigma, k * (1 - 2 * sigma),
                    k * (1 - sigma), k * (1 + sigma), k * (1 + 2 * sigma));
      o << b;
    }
  return o.str();
}

}  // namespace

namespace {

// What each folder's marker says it is (files.h): one kind never replaces another.
constexpr const char* kSweepKind = "knuckle sweep";
const char* sweep_kind(const SweepOptions& o) { return o.shards > 1 ? "shard of knuckle sweep" : kSweepKind; }

// How far each planner model is from each plant variant (docs/physics.md): both grasps from Table
// I's neutral pose at σ = 0, with the planner thinking in Eq. 1 and, where the plant has terms Eq. 1
// lacks, in the plant's quasi-static balance (belief.model: plant). Per row: the closed loop in
// MuJoCo, the exact optimum of the planner's model (the lattice search on that model) and that
// optimum's actions executed open loop in MuJoCo.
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
    std::string grasp;
    size_t variant = 0;
    BeliefModel model = BeliefModel::eq1;
    std::string status{}, open_status{};
    double cost = NAN, eq2 = NAN, optimum = NAN, open_cost = NAN, worst_deg = 0;
    int steps = 0;
  };
  auto scenario_of = [&](const Row& r) {
    Scenario s = load_scenario(o.models_dir + "/" + r.grasp + ".yaml");
    variants[r.variant].set(s.plant);
    s.belief.model = r.model;
    validate(s);
    return s;
  };
  std::vector<Row> rows;
  for (const char* g : {"pinch", "wrap"})
    for (size_t v = 0; v < variants.size(); ++v) {
      rows.push_back({g, v, BeliefModel::eq1});
      Row plant{g, v, BeliefModel::plant};
      if (plant_static_terms(scenario_of(plant)).any()) rows.push_back(plant);  // else the same model as Eq. 1
    }
  parallel_for(rows.size(), o.jobs, !o.quiet, "plant variants", [&](size_t i) {
    Row& r = rows[i];
    const Scenario s = scenario_of(r);
    const EpisodeResult e = run_episode(s);
    r.status = to_string(e.status);
    r.steps = e.steps();
    r.cost = e.total().positive_work;
    r.eq2 = e.total().eq2;
    const FingerParams model = nominal_belief(s).finger;
    for (const EpisodeRow& w : e.trace)  // the settled angles against the planner's model at the same controls
      r.worst_deg = std::max(r.worst_deg, (w.theta_rad - joint_angles(model, w.p_psi, w.t_n)).cwiseAbs().maxCoeff() * 180 / M_PI);
    const PlanResult optimum = plan_optimal(s);
    if (optimum.status != PlanStatus::reached) return;
    r.optimum = optimum.total().positive_work;
    std::vector<int> actions;
    for (size_t k = 1; k < optimum.trace.size(); ++k) actions.push_back(optimum.trace[k].action);
    ReplayPlanner replay(actions);
    const EpisodeResult open = run_episode(s, &replay);
    // The loop stops at the goal; a plan whose actions run out short of it missed.
    r.open_status = open.status == PlanStatus::reached ? "reached" : "missed";
    r.open_cost = open.total().positive_work;
  });
  std::ostringstream csv, md;
  csv << "grasp,variant,planner_model,status,steps,cost_positive_work_nmm,cost_eq2_nmm,model_optimum_nmm,ratio,"
         "open_loop_status,open_loop_nmm,open_loop_ratio,max_angle_error_deg\n";
  md << "| grasp | plant | planner's model | closed loop | steps | cost, positive work (N·mm) | cost, Eq. 2 (N·mm) | "
        "model's optimum (N·mm) | ratio | optimum open loop | open-loop cost (N·mm) | ratio | largest settled angle − "
        "the model's (deg) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Row& r : rows) {
    const bool reached = r.status == "reached" && std::isfinite(r.optimum);
    const double ratio = reached ? r.cost / r.optimum : NAN;
    const double open_ratio = r.open_status == "reached" ? r.open_cost / r.optimum : NAN;
    const char* model = r.model == BeliefModel::plant ? "plant" : "eq1";
    csv << r.grasp << ',' << variants[r.variant].name << ',' << model << ',' << r.status << ',' << r.steps << ','
        << f2(r.cost, 4) << ',' << f2(r.eq2, 4) << ',' << f2(r.optimum, 4) << ',' << f2(ratio, 4) << ','
        << (r.open_status.empty() ? "-" : r.open_status) << ',' << f2(r.open_cost, 4) << ',' << f2(open_ratio, 4)
        << ',' << f2(r.worst_deg, 3) << "\n";
    md << "| " << r.grasp << " | " << variants[r.variant].name << " | "
       << (r.model == BeliefModel::plant ? "the plant's balance" : "Eq. 1") << " | " << r.status << " | " << r.steps
       << " | " << f2(r.cost, 1) << " | " << f2(r.eq2, 1) << " | " << f2(r.optimum, 1) << " | " << f2(ratio, 3) << " | "
       << (r.open_status.empty() ? "-" : r.open_status) << " | " << f2(r.open_cost, 1) << " | " << f2(open_ratio, 3)
       << " | " << f2(r.worst_deg, 2) << " |\n";
  }
  return {{"plant_variants.csv", csv.str()}, {"plant_variants.md", md.str()}};
}

// What the knuckle's pressure reading is worth (docs/uncertainty.md, "Reading the knuckle's
// pressure"): per-episode stiffness error σ 0.10 on a sealed knuckle (0.02 psi/deg, the planner on
// the plant's balance), both grasps, the closed loop reading exact encoders, encoders of 1°, and
// pressure sensors of 0.01 psi (plant.pressure_sensor_noise_psi's default: 0.5° through the seal) or
// 0.002 psi (0.1°) with those encoders and alone; against the oracle of the plant's draw. A noisy
// reading can pass the goal test off the goal: "at the goal" counts the runs whose true angles end
// within the tolerance. Each noisy sensor twice: the goal judged on the reading (the default) and
// on the stiffness posterior's estimate of the angles (belief.aim_inside_sd 1). The noise rows'
// per-episode σ 0.10 seeds, o.noise_trials each.
std::vector<std::pair<std::string, std::string>> sensing_rows(const SweepOptions& o) {
  struct Mode {
    std::string name;
    PlantSensors sensors;
    double encoder_deg, pressure_psi;
    bool on_estimate = false;  // the goal judged on the posterior's estimate (belief.aim_inside_sd 1)
  };
  std::vector<Mode> modes = {{"exact encoders", PlantSensors::angles, 0.0, 0.01},
                             {"encoders of 1 deg", PlantSensors::angles, 1.0, 0.01},
                             {"encoders of 1 deg and pressures of 0.01 psi", PlantSensors::angles_and_pressures, 1.0, 0.01},
                             {"pressures of 0.01 psi only", PlantSensors::pressures, 0.0, 0.01},
                             {"encoders of 1 deg and pressures of 0.002 psi", PlantSensors::angles_and_pressures, 1.0, 0.002},
                             {"pressures of 0.002 psi only", PlantSensors::pressures, 0.0, 0.002}};
  // Each noisy sensor again with the goal judged on the estimate, aiming one deviation inside.
  for (size_t m = 1, n = modes.size(); m < n; ++m) {
    Mode e = modes[m];
    e.name += " (goal on the estimate)";
    e.on_estimate = true;
    modes.push_back(e);
  }
  struct Run {
    size_t grasp = 0, mode = 0;
    int trial = 0;
    bool reached = false, oracle_reached = false, at_goal = false;
    double cost = 0, oracle = 0;
  };
  const char* grasps[] = {"pinch", "wrap"};
  std::vector<Run> runs;
  for (size_t g = 0; g < 2; ++g)
    for (size_t m = 0; m < modes.size(); ++m)
      for (int k = 0; k < o.noise_trials; ++k) runs.push_back({g, m, k});
  parallel_for(runs.size(), o.jobs, !o.quiet, "sensing rows", [&](size_t i) {
    Run& r = runs[i];
    Scenario s = load_scenario(o.models_dir + "/" + grasps[r.grasp] + ".yaml");
    s.finger.sigma = 0.10;
    s.plant.noise = PlantNoise::per_episode;
    s.plant.sealed_psi_per_deg = 0.02;
    s.plant.sensors = modes[r.mode].sensors;
    s.plant.sensor_noise_deg = modes[r.mode].encoder_deg;
    s.plant.pressure_sensor_noise_psi = modes[r.mode].pressure_psi;
    if (modes[r.mode].on_estimate) s.belief.aim_inside_sd = 1.0;
    s.planner.seed = Rng::derive(o.seed ^ streams::kNoiseRowSeedSalt, static_cast<uint64_t>((r.grasp * 3 + 1) * 100000 + r.trial)) >> 33;
    validate(s);
    const EpisodeResult e = run_episode(s);
    r.reached = e.status == PlanStatus::reached;
    r.at_goal = (e.trace.back().theta_true_rad - s.goal.angles_rad).cwiseAbs().maxCoeff() <= s.goal.tolerance_rad;
    r.cost = e.total().positive_work;
    const PlanResult ref = plan_optimal_for(s, e.plant_factor);
    r.oracle_reached = ref.status == PlanStatus::reached;
    r.oracle = ref.total().positive_work;
  });
  std::ostringstream csv, md;
  csv << "grasp,sensors,reading_sd_deg,trials,reached,at_goal,oracle_reached,cost_positive_work_nmm,oracle_nmm,ratio,"
         "excess_nmm,excess_se_nmm\n";
  md << "| grasp | what the loop reads | its angle's noise (deg) | reached | at the goal | oracle reached | cost, positive "
        "work (N·mm) | oracle (N·mm) | ratio | excess, paired (N·mm) |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (size_t g = 0; g < 2; ++g)
    for (size_t m = 0; m < modes.size(); ++m) {
      int reached = 0, at_goal = 0, oracle_reached = 0, both = 0;
      double cost = 0, oracle = 0, d = 0, d2 = 0;
      for (const Run& r : runs) {
        if (r.grasp != g || r.mode != m) continue;
        reached += r.reached, at_goal += r.at_goal, oracle_reached += r.oracle_reached;
        if (!r.reached || !r.oracle_reached) continue;
        ++both, cost += r.cost, oracle += r.oracle, d += r.cost - r.oracle, d2 += (r.cost - r.oracle) * (r.cost - r.oracle);
      }
      Scenario probe;
      probe.plant.sealed_psi_per_deg = 0.02;
      probe.plant.sensors = modes[m].sensors;
      probe.plant.sensor_noise_deg = modes[m].encoder_deg;
      probe.plant.pressure_sensor_noise_psi = modes[m].pressure_psi;
      const double sd = plant_sensing(probe.plant).reading_sd_deg();
      const double mean_d = both ? d / both : NAN;
      const double se = both > 1 ? std::sqrt(std::max(0.0, (d2 - both * mean_d * mean_d) / (both - 1)) / both) : NAN;
      const double ratio = both ? cost / oracle : NAN;
      const std::string n = std::to_string(o.noise_trials);
      csv << grasps[g] << ',' << modes[m].name << ',' << f2(sd, 3) << ',' << o.noise_trials << ',' << reached << ','
          << at_goal << ',' << oracle_reached << ',' << f2(both ? cost / both : NAN, 4) << ',' << f2(both ? oracle / both : NAN, 4) << ','
          << f2(ratio, 4) << ',' << f2(mean_d, 4) << ',' << f2(se, 4) << "\n";
      md << "| " << grasps[g] << " | " << modes[m].name << " | " << f2(sd, 2) << " | " << reached << "/" << n << " | "
         << at_goal << "/" << n << " | " << oracle_reached << "/" << n << " | " << f2(both ? cost / both : NAN, 1) << " | " << f2(both ? oracle / both : NAN, 1)
         << " | " << f2(ratio, 3) << " | " << f2(mean_d, 1) << " ± " << f2(se, 1) << " |\n";
    }
  return {{"sensing.csv", csv.str()}, {"sensing.md", md.str()}};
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
    for (const auto& [name, text] : aggregate_sweep(parse_trials(trials, out.target() + "/trials.csv")))
      if (o.runs(name.substr(0, name.find('.')))) out.write(name, text);
    if (o.runs("fig4")) out.write("fig4.csv", fig4_csv(load_scenario(o.models_dir + "/pinch.yaml").finger));
    if (o.world == SweepWorld::mujoco && o.plant_variants && o.runs("variants"))
      for (const auto& [name, text] : plant_variants(o)) out.write(name, text);
    if (o.world == SweepWorld::mujoco && o.noise_trials > 0 && o.runs("sensing"))
      for (const auto& [name, text] : sensing_rows(o)) out.write(name, text);
    finish_folder(out, o, o.runs("fig5"));
  } else {
    out.commit();
  }
}

}  // namespace

std::vector<TrialResult> run_sweep(const SweepOptions& o) {
  check_output_folder(o.out_dir, sweep_kind(o));  // before the work
  const std::vector<Trial> all = selected_trials(o);
  std::vector<Trial> mine;
  for (const Trial& t : all)
    if (t.index % o.shards == o.shard) mine.push_back(t);
  std::vector<TrialResult> results(mine.size());
  const Mdps mdps = solve_mdps(mine, o);
  parallel_for(mine.size(), o.jobs, !o.quiet, "sweep trials", [&](size_t i) { results[i] = run_trial(mine[i], o, mdps); });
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
  write_sweep_folder(whole, merge_trials(shards, sources, selected_trials(o)), fig6);
}

}  // namespace knuckle
