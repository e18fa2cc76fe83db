// `knuckle design STUDY.yaml --out DIR` (docs/design.md): which finger to build. A study names a
// base scenario, the design variables (scenario keys, or one knuckle's entry of a per-knuckle key),
// the goals every design must serve with their weights, how the designs are chosen (a full grid or
// a Latin hypercube) and the σ at which robustness is judged. Each design is judged on Eq. 1 by
// exact references only: per goal the lattice optimum's positive work and reachability, and the
// per-episode oracle's mean and spread over seeded draws of the stiffness error (the same draws for
// every design: common random numbers, so two designs differ by their design, not by their luck).
//
// Designs are keyed by a hash of their description (the scenario as it is evaluated, and the study's
// robustness settings): a study interrupted and started again takes what its journal (DIR.journal,
// beside the output) holds and evaluates the rest; the same study gives the same designs.csv.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "knuckle/scenario/design_study_file.h"

namespace knuckle {

// One goal's figures for a design. Numbers are as designs.csv prints them (rounded), so a resumed
// study and an uninterrupted one agree exactly.
struct GoalFigures {
  bool reached = false;
  // The optimum's positive work. Unreached: the closed-form cost of the monotone path to the
  // lattice point nearest the goal, the optimiser's stand-in (designs.csv leaves it blank).
  double energy_nmm = 0;
  double miss_deg = 0;          // FingerProblem::goal_miss_rad in degrees: ≤ 0 iff the goal is reachable
  int steps = 0;
  int oracle_reached = 0;       // of the draws
  double oracle_mean_nmm = 0, oracle_sd_nmm = 0;  // over the draws that reached
};
struct DesignFigures {
  std::string hash;             // 16 hex digits
  std::string invalid;          // why the design is not a valid finger ("" if it is)
  std::vector<GoalFigures> goals;
  bool feasible() const;        // valid, and every goal reached (at σ = 0)
  // The totals over the goals, derived from the above (run_design_study and evaluate_design set them).
  double energy_nmm = 0;        // Σ weight × optimum energy (feasible designs)
  double worst_energy_nmm = 0;  // the largest goal's optimum energy
  double robust_nmm = 0;        // Σ weight × the oracle's mean over the draws that reach
  double draws_reached = 0;     // the least share of draws reaching, over the goals
};

// `jobs` threads share the design's goals and draws (0: the machine's cores).
DesignFigures evaluate_design(const DesignStudy& st, const Design& d, int jobs = 1);

struct DesignOptions {
  std::string out_dir;
  int jobs = 0;
  bool quiet = false;
  int shard = 0, shards = 1;    // evaluate the designs with index % shards == shard (grid, lhs)
  std::vector<std::string> merge;  // shard folders whose designs make the study (nothing evaluated)
  // The pictures (a whole study's only): the plot script (tools/plot_design.py; "" draws no plots)
  // run by `python`, and the still of the best and the base finger (OSMesa).
  std::string plot_script, python = "/usr/bin/python3";
  bool still = false;
};
// One pass of the optimiser (method nlopt): NLopt's algorithm, its distinct designs evaluated
// (a design asked for again is not evaluated again), how it ended, and its best feasible design.
struct OptimiserPass {
  std::string name, algorithm;  // "global" | "local"; NLopt's name of the algorithm
  int evaluations = 0;
  std::string result;           // NLopt's result code, as NLopt names it
  long best = -1;               // index into the designs (-1: no feasible design in the pass)
};
// One of the best designs looked at closer (confirm:), per goal: closed loop in MuJoCo at σ = 0
// with the base's planner (confirm.mujoco), and the lattice MDP under per-action noise
// (confirm.mdp_sigma). design: its index, or -1 for the base.
struct DesignConfirmation {
  long design = 0;
  std::vector<std::string> status;     // the episode's status ("" without MuJoCo)
  std::vector<double> energy_nmm;      // the closed loop's positive work
  std::vector<double> optimum_nmm;     // the exact optimum's at the full tolerance (the loop's goal)
  std::vector<double> ratio;           // the closed loop's over that optimum's
  std::vector<double> mdp_nmm;         // the lattice MDP's expected cost at confirm.mdp_sigma (NaN: not solved)
};
struct DesignStudyResult {
  std::vector<Design> designs;
  std::vector<size_t> number;      // per design: its number in the study (a shard holds every N-th)
  std::vector<std::string> phase;  // per design: grid, lhs, global or local
  std::vector<DesignFigures> figures;
  DesignFigures baseline;       // the base scenario as it is
  int evaluated = 0, resumed = 0;
  std::vector<size_t> pareto;   // feasible designs on the front of energy against robustness
  long best = -1;               // the feasible design of least energy (-1: none)
  std::vector<OptimiserPass> passes;
  std::vector<DesignConfirmation> confirmed;  // the best designs', then the base's (with an MDP σ)
  std::string shard;            // "i/N" for a shard's folder, "" for a whole study
};
// Evaluates the study (in parallel, resuming from the journal) and writes OUT: designs.csv,
// report.md, study.yaml (the study as read), base.yaml, figures.journal (every design's figures,
// what --merge reads), best_plan.csv (the best and the base finger's optimal control sequences per
// goal) and, as the options ask, the plots and best_vs_base.png. A plot or still that fails is
// reported (runtime_error) after the folder is in place. Returns what it wrote.
DesignStudyResult run_design_study(const DesignStudy& st, const DesignOptions& o);

std::string designs_csv(const DesignStudy& st, const DesignStudyResult& r);
// A design's line in the journal (without its newline), as run_design_study appends it, and the
// journal's first line.
std::string design_journal_line(const DesignFigures& f);
std::string design_journal_header();
std::string design_report_md(const DesignStudy& st, const DesignStudyResult& r);

}  // namespace knuckle
