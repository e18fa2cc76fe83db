// `knuckle design` (design_study.h): the shipped Fig. 7 study against the paper's Fig. 7 as docs/sweep
// has it, the designs a grid and a Latin hypercube give, a study resumed from its journal, and bad
// studies named by their key.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>

#include "fixture.h"
#include "knuckle/experiments/design_study.h"
#include "knuckle/io/csv.h"
#include "knuckle/io/errors.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/scenario/belief.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

class DesignStudies : public ScratchTest {
 protected:
  // The shipped Fig. 7 study with `draws` robustness draws.
  DesignStudy fig7(int draws) {
    DesignStudy st = load_design_study(model("studies/fig7_neutral.yaml"));
    st.draws = draws;
    return st;
  }
  DesignOptions out(const std::string& name, int jobs = 2) {
    DesignOptions o;
    o.out_dir = (dir_ / name).string();
    o.jobs = jobs;
    o.quiet = true;
    return o;
  }
  std::string study_file(const std::string& body) {
    const fs::path p = dir_ / "study.yaml";
    write_file(p, "base: " + model("pinch.yaml") + "\n" + body);
    return p.string();
  }
  // Each study body is refused with a message naming its key.
  void expect_refused(const std::vector<std::pair<std::string, std::string>>& cases) {
    for (const auto& [body, key] : cases) {
      try {
        load_design_study(study_file(body));
        ADD_FAILURE() << "accepted: " << body;
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("'" + key + "'"), std::string::npos) << key << ": " << e.what();
      }
    }
  }
};

// Fig. 7's limits as docs/sweep/fig7.csv has them (pinch unreachable below 35°, wrap above 45°), and
// each design's energy the exact optimum of that finger and goal.
TEST_F(DesignStudies, TheFig7StudyReproducesFig7sLimitsAndItsOptima) {
  const DesignStudy st = fig7(0);
  const DesignStudyResult r = run_design_study(st, out("fig7"));
  ASSERT_EQ(r.designs.size(), 8u);
  const CsvTable docs(read_file(KNUCKLE_MODELS "/../docs/sweep/fig7.csv"), "docs/sweep/fig7.csv", LastLine::must_end);
  std::map<std::pair<std::string, int>, bool> reached;
  for (size_t i = 0; i < docs.rows(); ++i)
    reached[{docs.text(i, docs.column("grasp", "")), static_cast<int>(docs.number(i, docs.column("neutral1_deg", "")))}] =
        docs.number(i, docs.column("reached", "")) > 0;
  for (size_t i = 0; i < r.designs.size(); ++i) {
    const int neutral = static_cast<int>(r.designs[i].values[0]);
    for (size_t g = 0; g < st.goals.size(); ++g) {
      const bool want = reached.at({st.goals[g].name, neutral});
      EXPECT_EQ(r.figures[i].goals[g].reached, want) << st.goals[g].name << " at " << neutral << "°";
      Scenario s = shipped(st.goals[g].name + ".yaml");
      s.finger.neutral_rad[0] = deg2rad(neutral);
      const PlanResult opt = plan_optimal(s, ExactSearch::dijkstra);
      EXPECT_EQ(opt.status == PlanStatus::reached, want);
      if (want) {
        EXPECT_NEAR(r.figures[i].goals[g].energy_nmm, opt.total().positive_work, 1e-4) << neutral;
      }
    }
    EXPECT_EQ(r.figures[i].feasible(), neutral >= 35 && neutral <= 45) << neutral;
  }
  // The best design is the feasible one of least energy, and on the front.
  ASSERT_GE(r.best, 0);
  EXPECT_EQ(r.designs[static_cast<size_t>(r.best)].values[0], 40);
  EXPECT_NE(std::find(r.pareto.begin(), r.pareto.end(), static_cast<size_t>(r.best)), r.pareto.end());
  EXPECT_TRUE(fs::exists(dir_ / "fig7" / "report.md"));
  EXPECT_FALSE(fs::exists(dir_ / "fig7.journal"));
}

// The same study gives the same designs.csv whatever the threads, and a study stopped part-way (its
// journal holding some designs and a torn last line) continues from what it has to the same file.
TEST_F(DesignStudies, AStudyResumedFromItsJournalWritesTheSameDesigns) {
  const DesignStudy st = fig7(1);
  const DesignStudyResult whole = run_design_study(st, out("one", 1));
  const std::string csv = read_file(dir_ / "one" / "designs.csv");
  EXPECT_EQ(whole.resumed, 0);
  run_design_study(st, out("two", 2));
  EXPECT_EQ(read_file(dir_ / "two" / "designs.csv"), csv);
  std::string journal = design_journal_header() + "\n";
  for (size_t i : {1, 4, 6}) journal += design_journal_line(whole.figures[i]) + "\n";
  journal += design_journal_line(whole.figures[7]).substr(0, 20);  // torn: no newline
  write_file(dir_ / "three.journal", journal);
  const DesignStudyResult resumed = run_design_study(st, out("three", 2));
  EXPECT_EQ(resumed.resumed, 3);
  EXPECT_EQ(resumed.evaluated, 5);
  EXPECT_EQ(read_file(dir_ / "three" / "designs.csv"), csv);
  EXPECT_FALSE(fs::exists(dir_ / "three.journal"));
  // A file there that is not a journal is refused, and kept.
  write_file(dir_ / "four.journal", "my notes\n");
  EXPECT_THROW(run_design_study(st, out("four", 2)), InputError);
  EXPECT_EQ(read_file(dir_ / "four.journal"), "my notes\n");
}

// A Latin hypercube: seeded (the same designs for the same seed), each variable's range cut into as
// many strata as samples and each stratum used once.
TEST_F(DesignStudies, ALatinHypercubeUsesEveryStratumOnce) {
  const std::string path = study_file(
      "goals: [{name: pinch, angles_deg: [85, 25, 20]}]\n"
      "variables:\n  - {key: finger.alpha_per_psi, knuckle: 2, range: [0.2, 0.4]}\n"
      "  - {key: finger.moment_arm_mm, knuckle: 1, range: [0.8, 1.2]}\n"
      "search: {method: lhs, samples: 50, seed: 7}\n");
  const DesignStudy st = load_design_study(path);
  const std::vector<Design> a = study_designs(st), b = study_designs(st);
  ASSERT_EQ(a.size(), 50u);
  for (size_t v = 0; v < 2; ++v) {
    const double lo = st.variables[v].lo, hi = st.variables[v].hi;
    std::set<int> strata;
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].values[v], b[k].values[v]);
      strata.insert(static_cast<int>((a[k].values[v] - lo) / (hi - lo) * 50));
    }
    EXPECT_EQ(strata.size(), 50u) << st.variables[v].name();
  }
  // The design's entry replaces that knuckle's alone.
  const Scenario s = design_scenario(st, a[0], 0);
  EXPECT_DOUBLE_EQ(s.finger.alpha_per_psi[1], a[0].values[0]);
  EXPECT_DOUBLE_EQ(s.finger.alpha_per_psi[0], 0.3);
  EXPECT_DOUBLE_EQ(s.finger.moment_arm_mm[0], a[0].values[1]);
  EXPECT_DOUBLE_EQ(s.finger.moment_arm_mm[2], 1.0);
}

// The constraint the optimiser is given: a goal's miss (FingerProblem::goal_miss_rad) is ≤ 0 exactly
// when the exact search reaches the goal, and it is the least, over every lattice point (p, t), of
// the largest joint error beyond the tolerance, computed here from Eq. 1 point by point.
TEST_F(DesignStudies, TheGoalsMissIsTheLatticesDistanceFromTheGoalAndZeroWhereItTurnsReachable) {
  const DesignStudy st = load_design_study(study_file(
      "goals: [{name: pinch, angles_deg: [85, 25, 20]}, {name: wrap, angles_deg: [60, 40, 25]}]\n"
      "variables:\n  - {key: finger.neutral_deg, knuckle: 1, range: [25, 60]}\n"
      "  - {key: finger.alpha_per_psi, knuckle: 2, range: [0.15, 0.45]}\n"
      "  - {key: finger.k0_nmm_per_rad, knuckle: 3, range: [70, 130]}\n"
      "search: {method: lhs, samples: 12, seed: 3}\n"));
  int reached = 0, unreached = 0;
  for (const Design& d : study_designs(st))
    for (size_t g = 0; g < st.goals.size(); ++g) {
      const Scenario s = design_scenario(st, d, g);
      const FingerParams& f = s.finger;
      int np[3];
      for (int j = 0; j < 3; ++j) np[j] = static_cast<int>(std::lround(f.pressure_max_psi[j] / s.problem.pressure_step_psi));
      const int nt = static_cast<int>(std::lround(f.tension_max_n / s.problem.tension_step_n));
      double least = INFINITY;
      for (int a = 0; a <= np[0]; ++a)
        for (int b = 0; b <= np[1]; ++b)
          for (int c = 0; c <= np[2]; ++c)
            for (int t = 0; t <= nt; ++t) {
              const int idx[3] = {a, b, c};
              double worst = -INFINITY;
              for (int j = 0; j < 3; ++j) {
                const double k = f.k0_nmm_per_rad[j] * (1 + f.alpha_per_psi[j] * idx[j] * s.problem.pressure_step_psi);
                const double theta = f.neutral_rad[j] + f.moment_arm_mm[j] * t * s.problem.tension_step_n / k;
                worst = std::max(worst, std::fabs(theta - s.goal.angles_rad[j]) - s.goal.tolerance_rad);
              }
              least = std::min(least, worst);
            }
      const double miss = FingerProblem(nominal_belief(s)).goal_miss_rad();
      EXPECT_NEAR(miss, least, 1e-12);
      const bool ok = plan_optimal(s, ExactSearch::dijkstra).status == PlanStatus::reached;
      EXPECT_EQ(ok, miss <= 0) << st.goals[g].name << " miss " << rad2deg(miss) << " deg";
      (ok ? reached : unreached)++;
    }
  EXPECT_GT(reached, 0);
  EXPECT_GT(unreached, 0);  // the study crosses Fig. 7's limits
}

// Method nlopt: ISRES then COBYLA over three stiffness slopes for the pinch and the wrap together,
// with a margin inside the tolerance. Seeded: the same designs.csv when resumed from a journal of its
// first designs on two threads. An unreachable design is infeasible to it (the miss is its
// constraint), never a result; the local pass starts from the global pass's best and keeps or
// improves it. (Whether it beats a hypercube is the shipped study's question, docs/design.md: on
// this coarse lattice of three variables a hypercube of 100 does as well.)
TEST_F(DesignStudies, TheOptimiserIsSeededResumableAndTreatsUnreachableDesignsAsInfeasible) {
  const std::string common =
      "goals: [{name: pinch, angles_deg: [85, 25, 20]}, {name: wrap, angles_deg: [60, 40, 25]}]\n"
      "margin_deg: 0.25\n"
      "variables:\n  - {key: finger.neutral_deg, knuckle: 1, values: [40]}\n"
      "  - {key: problem.pressure_step_psi, values: [0.5]}\n"  // a coarser lattice: a quicker test
      "  - {key: problem.tension_step_n, values: [2]}\n"
      "  - {key: finger.alpha_per_psi, knuckle: 1, range: [0.15, 0.45]}\n"
      "  - {key: finger.alpha_per_psi, knuckle: 2, range: [0.15, 0.45]}\n"
      "  - {key: finger.alpha_per_psi, knuckle: 3, range: [0.15, 0.45]}\n"
      "robustness: {draws: 0}\n";
  const DesignStudy opt = load_design_study(study_file(common + "search: {method: nlopt, seed: 1, global_evaluations: 30, population: 10, local_evaluations: 20}\n"));
  const DesignStudyResult a = run_design_study(opt, out("opt1", 1));
  ASSERT_EQ(a.passes.size(), 2u);
  EXPECT_EQ(a.passes[0].algorithm.rfind("ISRES", 0), 0u) << a.passes[0].algorithm;
  EXPECT_EQ(a.passes[1].algorithm.rfind("COBYLA", 0), 0u) << a.passes[1].algorithm;
  EXPECT_LE(a.designs.size(), 50u);
  const std::string csv = read_file(dir_ / "opt1" / "designs.csv");
  // Resumed on two threads: the designs evaluated again (with the goals and draws shared among the
  // threads) give the same file.
  std::string journal = design_journal_header() + "\n";
  for (size_t i = 0; i < 20; ++i) journal += design_journal_line(a.figures[i]) + "\n";
  write_file(dir_ / "opt3.journal", journal);
  const DesignStudyResult resumed = run_design_study(opt, out("opt3", 2));
  EXPECT_EQ(resumed.resumed, 20);
  EXPECT_EQ(read_file(dir_ / "opt3" / "designs.csv"), csv);
  int infeasible = 0;
  for (const DesignFigures& f : a.figures) {
    bool all_within = true;
    for (const GoalFigures& g : f.goals) {
      // The miss is rounded to four decimals: a goal missed by less than 5e-5° shows 0.
      EXPECT_TRUE(g.reached ? g.miss_deg <= 0 : g.miss_deg >= 0) << g.miss_deg;
      all_within = all_within && g.reached;
    }
    EXPECT_EQ(f.feasible(), all_within);
    infeasible += !f.feasible();
  }
  EXPECT_GT(infeasible, 0);  // the box holds unreachable designs, and the optimiser met some
  ASSERT_GE(a.best, 0);
  ASSERT_GE(a.passes[0].best, 0);
  ASSERT_GE(a.passes[1].best, 0);
  const double global = a.figures[static_cast<size_t>(a.passes[0].best)].energy_nmm;
  EXPECT_LT(a.figures[static_cast<size_t>(a.passes[1].best)].energy_nmm, global);  // COBYLA improves on ISRES here
  EXPECT_EQ(a.figures[static_cast<size_t>(a.best)].energy_nmm, a.figures[static_cast<size_t>(a.passes[1].best)].energy_nmm);
  for (const DesignFigures& f : a.figures)
    if (f.feasible()) EXPECT_GE(f.energy_nmm, a.figures[static_cast<size_t>(a.best)].energy_nmm);
  EXPECT_NE(read_file(dir_ / "opt1" / "report.md").find("## The optimiser (NLopt)"), std::string::npos);
  // One optimiser's sequence is neither split into shards nor merged.
  DesignOptions shard = out("optshard");
  shard.shard = 0, shard.shards = 2;
  EXPECT_THROW(run_design_study(opt, shard), InputError);
  DesignOptions merge = out("optmerge");
  merge.merge = {(dir_ / "opt1").string()};
  EXPECT_THROW(run_design_study(opt, merge), InputError);
}

// --shard i/N evaluates every N-th design; --merge of the shard folders writes the whole study's
// files (nothing evaluated again), and refuses shards that miss a design or come from another study.
TEST_F(DesignStudies, ShardsMergedEqualTheWholeStudy) {
  const DesignStudy st = fig7(1);
  run_design_study(st, out("whole"));
  std::vector<std::string> shards;
  for (int i = 0; i < 3; ++i) {
    DesignOptions o = out("shard" + std::to_string(i));
    o.shard = i, o.shards = 3;
    const DesignStudyResult r = run_design_study(st, o);
    EXPECT_EQ(r.designs.size(), i < 2 ? 3u : 2u);
    // A shard's designs keep their numbers in the study.
    const CsvTable csv(read_file(fs::path(o.out_dir) / "designs.csv"), "designs.csv", LastLine::must_end);
    for (size_t k = 0; k < csv.rows(); ++k) EXPECT_EQ(csv.number(k, 0), static_cast<double>(i + 3 * static_cast<int>(k)));
    shards.push_back(o.out_dir);
  }
  DesignOptions m = out("merged");
  m.merge = shards;
  const DesignStudyResult merged = run_design_study(st, m);
  EXPECT_EQ(merged.evaluated, 0);
  for (const char* f : {"designs.csv", "report.md", "best_plan.csv", "figures.journal"})
    EXPECT_EQ(read_file(dir_ / "merged" / f), read_file(dir_ / "whole" / f)) << f;
  m = out("partial");
  m.merge = {shards[0], shards[2]};
  try {
    run_design_study(st, m);
    ADD_FAILURE() << "merged without shard 1";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("5 of the study's 8 designs (design 1 is in none"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir_ / "partial"));
  write_file(fs::path(shards[1]) / "study.yaml", "base: other.yaml\n");
  m = out("foreign");
  m.merge = shards;
  EXPECT_THROW(run_design_study(st, m), InputError);
}

// confirm.mujoco: the best design's goals closed loop in MuJoCo at σ = 0 (the base's MCTS) cost what
// the exact optimum on Eq. 1 says, within 3 %: the Fig. 7 study's best, the neutral angle at 40°.
TEST_F(DesignStudies, TheBestDesignsEnergyIsConfirmedByTheMuJoCoClosedLoop) {
  DesignStudy st = fig7(0);
  st.confirm_designs = 1;
  const DesignStudyResult r = run_design_study(st, out("confirm"));
  ASSERT_EQ(r.confirmed.size(), 1u);
  EXPECT_EQ(r.confirmed[0].design, r.best);
  for (size_t g = 0; g < st.goals.size(); ++g) {
    EXPECT_EQ(r.confirmed[0].status[g], "reached");
    EXPECT_NEAR(r.confirmed[0].ratio[g], 1.0, 0.03) << st.goals[g].name;
  }
  EXPECT_NE(read_file(dir_ / "confirm" / "report.md").find("## The best designs looked at closer"), std::string::npos);
}

// confirm.mdp_sigma: the best designs' and the base's lattice MDP under per-action noise, as
// `knuckle optimal` solves it, above the noise-free optimum; without MuJoCo (confirm.mujoco false)
// no episode is run. On a coarser lattice, for time.
TEST_F(DesignStudies, TheBestDesignsLatticeMdpIsTheReferenceAtThatSigma) {
  DesignStudy st = fig7(0);
  DesignVariable coarse;
  coarse.key = "problem.tension_step_n";
  coarse.values = {2};
  st.variables.push_back(coarse);
  st.confirm_designs = 1;
  st.confirm_mujoco = false;
  st.confirm_mdp_sigma = 0.10;
  const DesignStudyResult r = run_design_study(st, out("mdp"));
  ASSERT_EQ(r.confirmed.size(), 2u);  // the best design, and the base for the MDP's figure
  EXPECT_EQ(r.confirmed[0].design, r.best);
  EXPECT_EQ(r.confirmed[1].design, -1);
  for (size_t g = 0; g < st.goals.size(); ++g) {
    Scenario s = design_scenario(st, r.designs[static_cast<size_t>(r.best)], g, true);
    s.finger.sigma = 0.10;
    s.plant.noise = PlantNoise::per_action;
    EXPECT_NEAR(r.confirmed[0].mdp_nmm[g], LatticeMdp(FingerProblem(nominal_belief(s))).start_value(), 1e-4) << st.goals[g].name;
    EXPECT_GT(r.confirmed[0].mdp_nmm[g], r.confirmed[0].optimum_nmm[g]);  // noise costs
    EXPECT_EQ(r.confirmed[0].status[g], "");
    EXPECT_TRUE(std::isnan(r.confirmed[0].energy_nmm[g]));
  }
  EXPECT_FALSE(std::isnan(r.confirmed[1].mdp_nmm[0]));
  EXPECT_TRUE(std::isnan(r.confirmed[1].mdp_nmm[1]));  // the base (50°) cannot wrap
  const std::string report = read_file(dir_ / "mdp" / "report.md");
  EXPECT_NE(report.find("lattice MDP at σ"), std::string::npos);
  EXPECT_EQ(report.find("MuJoCo closed loop"), std::string::npos);
}

// `knuckle design` as a user runs it: the report on stdout, the folder with its plots
// (tools/plot_design.py) and the still of the best and the base finger, one panel per finger and
// goal; --shard and --merge from the command line.
TEST_F(DesignStudies, TheCommandWritesTheFolderWithItsPlotsAndTheStill) {
  const std::string study = study_file(
      "goals: [{name: pinch, angles_deg: [85, 25, 20]}, {name: wrap, angles_deg: [60, 40, 25]}]\n"
      "variables: [{key: finger.neutral_deg, knuckle: 1, values: [30, 40, 50]}]\nrobustness: {draws: 0}\n");
  const fs::path o = dir_ / "cli";
  const CliRun r = run_cli({"design", study, "--out", o.string(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("## Best design"), std::string::npos) << r.output;
  for (const char* f : {"designs.csv", "report.md", "study.yaml", "base.yaml", "figures.journal", "best_plan.csv", "pareto.png",
                        "partial_dependence.png", "best_controls.png", "best_vs_base.png"})
    EXPECT_TRUE(fs::exists(o / f)) << f;
  // The still: 480 × 360 a panel, base and best for each of the two goals.
  const std::string png = read_file(o / "best_vs_base.png");
  ASSERT_GT(png.size(), 24u);
  auto be32 = [&](size_t at) {
    return (static_cast<uint32_t>(static_cast<unsigned char>(png[at])) << 24) | (static_cast<uint32_t>(static_cast<unsigned char>(png[at + 1])) << 16) |
           (static_cast<uint32_t>(static_cast<unsigned char>(png[at + 2])) << 8) | static_cast<uint32_t>(static_cast<unsigned char>(png[at + 3]));
  };
  EXPECT_EQ(be32(16), 4u * 480);
  EXPECT_EQ(be32(20), 360u);
  const CsvTable plan(read_file(o / "best_plan.csv"), "best_plan.csv", LastLine::must_end);
  std::set<std::string> plans;
  for (size_t i = 0; i < plan.rows(); ++i) plans.insert(plan.text(i, 0) + " " + plan.text(i, 1));
  EXPECT_EQ(plans, (std::set<std::string>{"best pinch", "best wrap", "base pinch"}));  // the base (50°) cannot wrap
  std::vector<std::string> merge = {"design", study, "--merge"};
  for (int i = 0; i < 2; ++i) {
    const std::string d = (dir_ / ("cs" + std::to_string(i))).string();
    const CliRun sr = run_cli({"design", study, "--out", d, "--quiet", "--shard", std::to_string(i) + "/2"});
    ASSERT_EQ(sr.status, 0) << sr.output;
    EXPECT_FALSE(fs::exists(fs::path(d) / "pareto.png"));
    merge.push_back(d);
  }
  merge.insert(merge.end(), {"--out", (dir_ / "cm").string(), "--quiet", "--no-plot"});
  const CliRun mr = run_cli(merge);
  ASSERT_EQ(mr.status, 0) << mr.output;
  EXPECT_EQ(read_file(dir_ / "cm" / "designs.csv"), read_file(o / "designs.csv"));
  EXPECT_EQ(run_cli({"design", study, "--out", (dir_ / "bad").string(), "--shard", "2/2"}).status, 2);
}

// The knuckle count as a variable: each count's finger is its own base (bases:), every goal has
// angles per count, and a per-knuckle variable applies to the knuckles a finger has. The shipped
// study's design of two knuckles with finger2.yaml's own values is finger2.yaml, its optimum that
// finger's.
TEST_F(DesignStudies, TheKnuckleCountPicksEachCountsFingerAndItsGoal) {
  DesignStudy st = load_design_study(model("studies/knuckle_count.yaml"));
  st.draws = 0;
  ASSERT_EQ(st.count_variable, 0);
  const std::vector<Design> designs = study_designs(st);
  ASSERT_EQ(designs.size(), 27u);
  for (const Design& d : designs) {
    const Scenario s = design_scenario(st, d, 0);
    const int n = static_cast<int>(d.values[0]);
    ASSERT_EQ(s.finger.knuckles(), n);
    EXPECT_EQ(s.goal.angles_rad.size(), n);
    EXPECT_DOUBLE_EQ(s.finger.alpha_per_psi[1], d.values[1]);
    EXPECT_DOUBLE_EQ(s.finger.moment_arm_mm[0], d.values[2]);
  }
  const Design own{{2, 0.3, 1.2}};  // finger2.yaml's α and r₁
  Scenario f2 = shipped("finger2.yaml");
  const Scenario s = design_scenario(st, own, 0);
  EXPECT_EQ(to_yaml(s).substr(to_yaml(s).find("problem:")), to_yaml(f2).substr(to_yaml(f2).find("problem:")));
  EXPECT_EQ(s.finger.link_length_mm, f2.finger.link_length_mm);
  EXPECT_NEAR(evaluate_design(st, own).goals[0].energy_nmm, plan_optimal(f2, ExactSearch::dijkstra).total().positive_work, 1e-4);
  const Scenario s4 = design_scenario(st, Design{{4, 0.3, 1}}, 0);
  EXPECT_EQ(s4.finger.link_length_mm, shipped("finger4.yaml").finger.link_length_mm);
  EXPECT_NEAR(rad2deg(s4.goal.angles_rad[3]), 20, 1e-12);
  // A study over two counts run as a user runs it, with its pictures: the two-knuckle finger is the
  // best, its plan's third-knuckle columns are empty, and each count's base is in the folder.
  const std::string mixed = study_file("bases: {2: " + model("finger2.yaml") + "}\n"
                                       "goals: [{name: curl, angles_deg: {2: [80, 30], 3: [85, 25, 20]}}]\n"
                                       "variables:\n  - {key: finger.knuckles, values: [2, 3]}\n"
                                       "  - {key: finger.alpha_per_psi, knuckle: 3, values: [0.3, 0.4]}\n"
                                       "robustness: {draws: 0}\nconfirm: {designs: 3, mujoco: false, mdp_sigma: 0.1}\n");
  const fs::path o = dir_ / "mixed";
  const CliRun run = run_cli({"design", mixed, "--out", o.string(), "--quiet"});
  ASSERT_EQ(run.status, 0) << run.output;
  for (const char* f : {"best_controls.png", "best_vs_base.png", "pareto.png", "base.yaml", "base_2_knuckles.yaml"}) EXPECT_TRUE(fs::exists(o / f)) << f;
  const CsvTable table(read_file(o / "designs.csv"), "designs.csv", LastLine::must_end);
  ASSERT_EQ(table.rows(), 4u);
  EXPECT_EQ(table.text(0, table.column("finger.alpha_per_psi[3]", "")), "");  // two knuckles: no third to vary
  EXPECT_EQ(table.text(2, table.column("finger.alpha_per_psi[3]", "")), "0.3");
  const CsvTable plan(read_file(o / "best_plan.csv"), "best_plan.csv", LastLine::must_end);
  EXPECT_EQ(plan.text(0, 0), "best");
  EXPECT_EQ(plan.text(0, plan.column("p3_psi", "")), "");
  EXPECT_NE(plan.text(plan.rows() - 1, plan.column("p3_psi", "")), "");  // the base: three knuckles
  // The two designs of two knuckles are one finger (the third knuckle's α does not apply): looked at once.
  const std::string report = read_file(o / "report.md");
  EXPECT_EQ(report.find("| 1 | curl |"), std::string::npos) << report;
  // Bad studies over counts name their key.
  const std::string bases = "bases: {2: " + model("finger2.yaml") + "}\n";
  const std::string goal2 = "goals: [{name: curl, angles_deg: {2: [80, 30], 3: [85, 25, 20]}}]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {bases + goal2 + "variables: [{key: finger.knuckles, values: [2, 4]}]\n", "variables[0].values"},
      {bases + "goals: [{name: curl, angles_deg: [85, 25, 20]}]\nvariables: [{key: finger.knuckles, values: [2, 3]}]\n", "goals[0].angles_deg"},
      {bases + "goals: [{name: curl, angles_deg: {3: [85, 25, 20]}}]\nvariables: [{key: finger.knuckles, values: [2, 3]}]\n", "goals[0].angles_deg.2"},
      {bases + "goals: [{name: curl, angles_deg: {2: [80], 3: [85, 25, 20]}}]\nvariables: [{key: finger.knuckles, values: [2, 3]}]\n", "goals[0].angles_deg.2"},
      {"bases: {4: " + model("finger2.yaml") + "}\ngoals: [{name: curl, angles_deg: {4: [1, 2, 3, 4], 3: [85, 25, 20]}}]\n"
       "variables: [{key: finger.knuckles, values: [3, 4]}]\n", "bases.4"},
      {bases + goal2 + "variables: [{key: finger.tension_max_n, values: [150]}]\n", "bases"},
      {bases + goal2 + "variables: [{key: finger.knuckles, range: [2, 3]}]\n", "variables[0]"},
  };
  expect_refused(cases);
}

// Bad studies: the message names the study's key.
TEST_F(DesignStudies, BadStudiesNameTheKey) {
  const std::string goal = "goals: [{name: pinch, angles_deg: [85, 25, 20]}]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {goal + "variables: [{key: finger.bogus, values: [1, 2]}]\n", "variables[0]"},
      {goal + "variables: [{key: finger.k0_nmm_per_rad, knuckle: 1, range: [120, 80], steps: 3}]\n", "variables[0].range"},
      {goal + "variables: [{key: finger.k0_nmm_per_rad, knuckle: 1, range: [80, 80], steps: 3}]\n", "variables[0].range"},
      {goal + "variables: [{key: finger.k0_nmm_per_rad, knuckle: 4, values: [80]}]\n", "variables[0].knuckle"},
      {goal + "variables: [{key: finger.moment_arm_mm, knuckle: 1, values: [1, 0]}]\n", "variables[0]"},
      {"goals: [{name: pinch, angles_deg: [85, 25]}]\nvariables: [{key: finger.tension_max_n, values: [150]}]\n",
       "goals[0].angles_deg"},
      {goal + "variables: [{key: finger.tension_max_n, range: [100, 150]}]\n", "variables[0].steps"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nsearch: {method: annealing}\n", "search.method"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nrobustnes: {sigma: 0.1}\n", "robustnes"},
      {goal + "variables: [{key: finger.tension_max_n, values: [140, 150]}]\nsearch: {method: nlopt}\n", "variables[0].values"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nsearch: {method: nlopt}\n", "variables"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nsearch: {method: lhs, population: 10}\n", "search.population"},
      {goal + "variables: [{key: finger.tension_max_n, range: [100, 150]}]\nsearch: {method: nlopt, global: none, local: none}\n", "search"},
      {goal + "variables: [{key: finger.tension_max_n, range: [100, 150]}]\nsearch: {method: nlopt, local: bobyqa}\n", "search.local"},
      {goal + "margin_deg: 1\nvariables: [{key: finger.tension_max_n, values: [150]}]\n", "margin_deg"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nconfirm: {designs: -1}\n", "confirm.designs"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nconfirm: {mujoco: 3}\n", "confirm.mujoco"},
      {goal + "variables: [{key: finger.tension_max_n, values: [150]}]\nconfirm: {mdp_sigma: 0.3}\n", "confirm.mdp_sigma"},
  };
  expect_refused(cases);
}

}  // namespace
