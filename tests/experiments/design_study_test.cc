// `knuckle design` (design_study.h): the shipped Fig. 7 study against the paper's Fig. 7 as docs/sweep
// has it, the designs a grid and a Latin hypercube give, a study resumed from its journal, and bad
// studies named by their key.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "fixture.h"
#include "knuckle/experiments/design_study.h"
#include "knuckle/io/csv.h"
#include "knuckle/io/errors.h"
#include "knuckle/planners/lattice_search.h"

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
  std::string journal = "# knuckle design journal: hash,goals,(reached,energy,steps,oracle_reached,mean,sd)...,invalid\n";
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
  };
  for (const auto& [body, key] : cases) {
    try {
      load_design_study(study_file(body));
      ADD_FAILURE() << "accepted: " << body;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + key), std::string::npos) << key << ": " << e.what();
    }
  }
}

}  // namespace
