#include "knuckle/experiments/tables.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <tuple>

namespace knuckle {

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
std::string f2(double v, int digits) {
  if (std::isnan(v)) return "—";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

namespace {

struct Agg {
  int n = 0, reached = 0, unreachable = 0;
  std::vector<double> cost, eq2, time, wall, steps;
};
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

}  // namespace knuckle
