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
  double energy_nmm = 0;        // the optimum's positive work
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

DesignFigures evaluate_design(const DesignStudy& st, const Design& d);

struct DesignOptions {
  std::string out_dir;
  int jobs = 0;
  bool quiet = false;
};
struct DesignStudyResult {
  std::vector<Design> designs;
  std::vector<DesignFigures> figures;
  DesignFigures baseline;       // the base scenario as it is
  int evaluated = 0, resumed = 0;
  std::vector<size_t> pareto;   // feasible designs on the front of energy against robustness
  long best = -1;               // the feasible design of least energy (-1: none)
};
// Evaluates the study (in parallel, resuming from the journal) and writes OUT: designs.csv,
// report.md, study.yaml (the study as read). Returns what it wrote.
DesignStudyResult run_design_study(const DesignStudy& st, const DesignOptions& o);

std::string designs_csv(const DesignStudy& st, const DesignStudyResult& r);
// A design's line in the journal (without its newline), as run_design_study appends it.
std::string design_journal_line(const DesignFigures& f);
std::string design_report_md(const DesignStudy& st, const DesignStudyResult& r);

}  // namespace knuckle
