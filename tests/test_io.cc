// Inputs and outputs (docs/DESIGN.md §5): what knuckle writes never costs a user's data, what it
// reads is checked like a scenario. Each reproducer of data loss or a crash found by probing the
// CLI is a test here or in test_safety.cc.
#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <set>

#include "fixture.h"
#include "knuckle/io/csv.h"
#include "knuckle/io/files.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/records/run_folder.h"
#include "knuckle/records/trace.h"
#include "knuckle/records/trials.h"
#include "knuckle/loop/plan.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

class OutputFolders : public ScratchTest {};

// Guards against: the target held a user's files; it was deleted.
TEST_F(OutputFolders, AFolderKnuckleDidNotWriteIsRefusedAndKeptWhole) {
  const fs::path d = dir_ / "d";
  fs::create_directories(d / "chapter");
  write_file(d / "thesis.tex", "x");
  write_file(d / "chapter" / "one.tex", "y");
  for (const std::string& target : std::vector<std::string>{d.string(), d.string() + "/", d.string() + "//"}) {
    try {
      write_folder_atomic(target, {{"trace.csv", "a\n"}}, "test");
      ADD_FAILURE() << target << " was replaced";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("thesis.tex"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("did not write"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(read_file(d / "thesis.tex"), "x");
  EXPECT_EQ(read_file(d / "chapter" / "one.tex"), "y");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(OutputFolders, ItsOwnEarlierOutputIsReplacedWholeButNotOnceAUserAddedAFile) {
  const fs::path d = dir_ / "run";
  write_folder_atomic(d.string(), {{"trace.csv", "one\n"}, {"summary.json", "{}\n"}}, "test");
  EXPECT_EQ(read_file(d / "trace.csv"), "one\n");
  EXPECT_NE(read_file(d / kOutputMarker).find("trace.csv"), std::string::npos);
  write_folder_atomic(d.string() + "/", {{"trace.csv", "two\n"}}, "test");  // a trailing slash is the same folder
  EXPECT_EQ(read_file(d / "trace.csv"), "two\n");
  EXPECT_FALSE(fs::exists(d / "summary.json"));  // replaced whole, not merged
  write_file(d / "notes.txt", "mine");
  EXPECT_THROW(write_folder_atomic(d.string(), {{"trace.csv", "three\n"}}, "test"), InputError);
  EXPECT_EQ(read_file(d / "trace.csv"), "two\n");
  EXPECT_EQ(read_file(d / "notes.txt"), "mine");
  // An empty folder may be used; a file where the folder should be is refused.
  fs::create_directories(dir_ / "empty");
  write_folder_atomic((dir_ / "empty").string(), {{"a", "b"}}, "test");
  EXPECT_EQ(read_file(dir_ / "empty" / "a"), "b");
  write_file(dir_ / "plain", "data");
  EXPECT_THROW(write_folder_atomic((dir_ / "plain").string(), {{"a", "b"}}, "test"), InputError);
  EXPECT_EQ(read_file(dir_ / "plain"), "data");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

TEST_F(OutputFolders, TheCurrentFolderAndTheFoldersAboveItAreRefused) {
  const fs::path here = fs::current_path();
  fs::create_directories(dir_ / "a" / "b");
  write_file(dir_ / "a" / "keep", "k");
  fs::current_path(dir_ / "a" / "b");
  for (const std::string& target : std::vector<std::string>{".", "./", "..", "../", "../b", "/", (dir_ / "a").string()})
    EXPECT_THROW(check_output_folder(target), InputError) << target;
  fs::current_path(here);
  EXPECT_EQ(read_file(dir_ / "a" / "keep"), "k");
}

TEST_F(OutputFolders, AnUncommittedFolderLeavesNothing) {
  {
    OutputFolder out((dir_ / "x").string(), "test");
    out.write("a", "b");
    EXPECT_TRUE(fs::exists(out.path()));
  }
  EXPECT_FALSE(fs::exists(dir_ / "x"));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(OutputFolders, AFileOutputNeverReplacesAFolderADeviceOrALink) {
  fs::create_directories(dir_ / "folder");
  write_file(dir_ / "folder" / "inside", "i");
  EXPECT_THROW(write_file_atomic((dir_ / "folder").string(), "x"), InputError);
  EXPECT_THROW(write_file_atomic((dir_ / "name/").string(), "x"), InputError);
  EXPECT_THROW(write_file_atomic("/dev/null", "x"), InputError);
  fs::create_symlink(dir_ / "folder" / "inside", dir_ / "link");
  EXPECT_THROW(write_file_atomic((dir_ / "link").string(), "x"), InputError);
  EXPECT_EQ(read_file(dir_ / "folder" / "inside"), "i");
  write_file_atomic((dir_ / "plain.csv").string(), "one");
  write_file_atomic((dir_ / "plain.csv").string(), "two");  // a regular file is replaced
  EXPECT_EQ(read_file(dir_ / "plain.csv"), "two");
  EXPECT_TRUE(temporaries_in(dir_).empty());
}

// Guards against: /dev/zero read without end.
TEST(InputLimits, AFileLargerThanItsLimitIsRefusedWithoutReadingItWhole) {
  try {
    read_text_file("/dev/zero", kMaxScenarioBytes, "a scenario YAML file");
    FAIL() << "read /dev/zero";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/dev/zero");
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
  // A sparse file over the limit is refused from its size: nothing of it is read.
  const std::string sparse = testing::TempDir() + "knuckle_sparse.yaml";
  std::ofstream(sparse).close();
  ASSERT_EQ(::truncate(sparse.c_str(), 300 << 20), 0);
  try {
    read_text_file(sparse, kMaxScenarioBytes, "a scenario YAML file");
    FAIL() << "read a 300 MiB file";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("is 300 MiB, larger than 1 MiB"), std::string::npos) << e.what();
  }
  std::remove(sparse.c_str());
  EXPECT_THROW(load_scenario("/dev/zero"), InputError);
  EXPECT_THROW(load_scenario("/tmp"), InputError);
}

TEST(InputLimits, ALatticeBeyondTheLimitIsRefusedWithItsSize) {
  Scenario s = shipped("pinch.yaml");
  s.problem.pressure_step_psi = 5.0 / 400;  // 401 pressure values
  s.finger.tension_max_n = 20000;           // 20 001 tension values: 1.3e12 states
  try {
    validate(s);
    FAIL() << "a 1.3e12-state lattice was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "problem.pressure_step_psi");
    EXPECT_NE(std::string(e.what()).find("1.28969e+12 states"), std::string::npos) << e.what();
  }
}

// Complex keys, duplicate keys and a second document.
TEST(ScenarioYaml, DuplicateKeysComplexKeysAndASecondDocumentAreRefused) {
  const std::string base = "finger:\n  neutral_deg: [50, 0, 0]\n";
  const std::string goal = "goal:\n  angles_deg: [85, 25, 20]\n";
  auto key_of = [&](const std::string& text) {
    try {
      parse_scenario(text, "x.yaml");
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.file(), "x.yaml");
      return e.key() + " | " + e.detail();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(key_of(base + "  sigma: 0\n  sigma: 0.2\n" + goal).rfind("finger.sigma | given twice", 0), 0u);
  EXPECT_EQ(key_of(base + goal + "goal:\n  angles_deg: [1, 2, 3]\n").rfind("goal | given twice", 0), 0u);
  EXPECT_NE(key_of(base + "  ? [a, b]\n  : 1\n" + goal).find("plain name as a key"), std::string::npos);
  EXPECT_NE(key_of(base + goal + "---\nfinger: {}\n").find("more than one YAML document"), std::string::npos);
  EXPECT_EQ(key_of(base + goal), "accepted");
  // Found by tests/fuzz/: NUL bytes (yaml-cpp took minutes) and a malformed second document
  // (YAML::LoadAll never returned) are refused at once.
  EXPECT_NE(key_of(std::string("\0\0\0, 100]\n", 11) + base + goal).find("control character 0x00"), std::string::npos);
  EXPECT_NE(key_of(",20]\n---\nx: ine ?: andeg: [825---\nx: 1\n ! ef25,20]\n---\nx: ine ?: andeg: [825---\n").find(
                "more than one YAML document"),
            std::string::npos);
  EXPECT_NE(key_of(base + goal + "  name: wr\xff\xfe" + "ap\n").find("not UTF-8 text"), std::string::npos);
}

// A goal named "a: b" or "#x", a model in "dir #1", a quote in a summary.
TEST(ScenarioYaml, HostileNamesRoundTripThroughTheScenarioAndTheSummary) {
  Scenario s = shipped("pinch.yaml");
  const PlanResult r = plan_optimal(s);
  for (const std::string& name : {std::string("a: b"), std::string("#x"), std::string("say \"hi\""), std::string("back\\slash"),
                                  std::string("tab\there"), std::string("~"), std::string("- x"),
                                  std::string("[x]"), std::string("ünïcödé")}) {
    s.goal.name = name;
    s.plant.model_path = "/tmp/dir #1/it's: here/finger.xml";
    const Scenario back = parse_scenario(to_yaml(s), "/tmp/run/scenario.yaml");
    EXPECT_EQ(back.goal.name, name);
    EXPECT_EQ(back.plant.model_path, s.plant.model_path);
    EXPECT_EQ(back.finger.neutral_rad, s.finger.neutral_rad);  // numbers exactly, too
    EXPECT_EQ(back.goal.angles_rad, s.goal.angles_rad);
    const nlohmann::json j = nlohmann::json::parse(summary_json(s, r));
    EXPECT_EQ(j["goal"], name);
    EXPECT_EQ(j["status"], "reached");
  }
  // Control characters are refused in a name as they are in a file's bytes, however they came.
  for (const std::string& name : {std::string("line\nbreak"), std::string("\x01\x1f")}) {
    s.goal.name = name;
    try {
      validate(s);
      ADD_FAILURE() << "accepted a name with a control character";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find("goal.name': holds the control character 0x"), std::string::npos) << e.what();
    }
  }
}

// What a run folder's scenario.yaml holds reads back as what was run: angles given in degrees
// with four decimals come back to the last bit.
TEST(ScenarioYaml, AnglesInDegreesRoundTripExactly) {
  Scenario s = shipped("pinch.yaml");
  int differ = 0;
  for (int k = -1800000; k <= 1800000; k += 7919) {
    const double deg = k / 10000.0;
    s.finger.neutral_rad = Eigen::Vector3d(deg, std::round(deg * 5000) / 10000, -deg) * (M_PI / 180);
    const Scenario back = parse_scenario(to_yaml(s), "run/scenario.yaml");
    differ += back.finger.neutral_rad != s.finger.neutral_rad;
  }
  EXPECT_EQ(differ, 0);
}

// The scenario says the world and the belief apart: `belief.sigma` is the noise the planner
// assumes, the world keeps drawing finger.sigma.
TEST(Belief, TheFileSaysWhatThePlannerAssumesApartFromTheWorld) {
  const std::string base = read_file(model("pinch.yaml"));
  Scenario told = parse_scenario(base, "pinch.yaml");
  EXPECT_FALSE(told.belief.sigma.has_value());
  EXPECT_EQ(planner_belief(told, true).finger.sigma, 0.0);
  told.finger.sigma = 0.1;
  EXPECT_EQ(planner_belief(told, true).finger.sigma, 0.1);   // the world redraws per action: the truth
  EXPECT_EQ(planner_belief(told, false).finger.sigma, 0.0);  // per episode: a bias, not noise
  Scenario blind = parse_scenario(base + "belief:\n  sigma: 0\n", "pinch.yaml");
  blind.finger.sigma = 0.1;
  ASSERT_TRUE(blind.belief.sigma.has_value());
  EXPECT_EQ(planner_belief(blind, true).finger.sigma, 0.0);
  EXPECT_EQ(nominal_belief(blind).finger.sigma, 0.1);  // the world still draws its noise
  const Scenario back = parse_scenario(to_yaml(blind), "run/scenario.yaml");
  EXPECT_EQ(back.belief.sigma, std::optional<double>(0.0));
  // Planned on a belief without noise in a noisy world, the run differs from the one told the truth.
  told.planner.seed = blind.planner.seed = 4;
  EXPECT_NE(plan_mcts(told).trace.size() * 1000 + plan_mcts(told).reversals,
            plan_mcts(blind).trace.size() * 1000 + plan_mcts(blind).reversals);
  try {
    parse_scenario(base + "belief:\n  sigma: -1\n", "pinch.yaml");
    FAIL() << "accepted a negative belief.sigma";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.key(), "belief.sigma");
  }
  EXPECT_THROW(parse_scenario(base + "belief:\n  sigmaa: 0\n", "pinch.yaml"), ScenarioError);
}

// Guards against: a repeated column crashed `render`.
TEST(CsvReader, ARepeatedColumnAShortRowAndANonNumberAreInputErrorsNamingLineAndColumn) {
  auto message = [](const std::string& text) {
    try {
      const CsvTable t(text, "trace.csv");
      for (size_t i = 0; i < t.rows(); ++i) t.number(i, t.column("b", "b"));
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "trace.csv");
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("a,b,a\n1,2,3\n").find("line 1, column 'a': named twice in the header (columns 1 and 3)"),
            std::string::npos);
  EXPECT_NE(message("a,b\n1\n").find("line 2: expected 2 fields as in the header, got 1"), std::string::npos);
  EXPECT_NE(message("a,b\n1,2\n3,x\n").find("line 3, column 'b': expected a finite number, got 'x'"), std::string::npos);
  EXPECT_NE(message("a,b\n1,nan\n").find("expected a finite number"), std::string::npos);
  EXPECT_NE(message("a,b\n1,2.5e999\n").find("expected a finite number"), std::string::npos);
  EXPECT_NE(message("a,c\n1,2\n").find("column 'b': missing"), std::string::npos);
  EXPECT_NE(message("").find("no header"), std::string::npos);
  EXPECT_EQ(message("a,b\r\n1,2\r\n"), "accepted");
}

const char* kTraceHeader =
    "step,action,p1_psi,p2_psi,p3_psi,t_n,pred1_deg,pred2_deg,pred3_deg,cum_eq2_nmm,cum_positive_work_nmm,sim_time_s,"
    "mj_state";

TEST(RunFolderTrace, ControlsOutsideTheFingersLimitsAndNonNumbersAreRefused) {
  const Scenario s = shipped("pinch.yaml");
  auto where = [&](const std::string& row) {
    try {
      parse_recorded_trace(std::string(kTraceHeader) + "\n" + row + "\n", "run/trace.csv", s);
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("accepted");
  };
  EXPECT_EQ(where("0,start,0,0,0,0,50,0,0,0,0,0,0 0.87 0 0"), "accepted");
  EXPECT_EQ(where("0,start,-1,0,0,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'p1_psi'");
  EXPECT_EQ(where("0,start,0,nan,0,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'p2_psi'");
  EXPECT_EQ(where("0,start,0,0,9,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'p3_psi'");
  EXPECT_EQ(where("0,start,0,0,0,inf,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 't_n'");
  EXPECT_EQ(where("0,start,0,0,0,0,fifty,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'pred1_deg'");
  EXPECT_EQ(where("0,start,0,0,0,0,50,0,0,0,0,0,0 0.87 x 0"), "line 2, column 'mj_state'");
  EXPECT_EQ(where("0,start,0,0,0,0,50,0,0,0,0,0,0 0.87"), "line 2, column 'mj_state'");
  EXPECT_EQ(where("zero,start,0,0,0,0,50,0,0,0,0,0,0 0.87 0 0"), "line 2, column 'step'");
}

// Guards against: `--merge` died of "stoi".
TEST(Trials, ANonNumericFieldAndAForeignTrialAreInputErrorsNamingTheShard) {
  TrialPlan o;
  o.table1_trials = 1, o.fig7_trials = 1, o.fig8_trials = 1, o.noise_trials = 1;
  const std::vector<Trial> all = sweep_trials(o);
  std::vector<TrialResult> rs;
  for (const Trial& t : all) {
    TrialResult r;
    r.trial = t;
    r.status = "reached";
    r.steps = 74;
    if (t.experiment == "noise") {
      r.free_reversals = 2;
      r.reference.status = "cut_off";
      r.reference.cost_pw = 12.5;
      if (t.noise == "per_action") r.reference.expected_pw = 189.25;
    }
    rs.push_back(r);
  }
  const std::string text = trials_csv(rs);
  const std::vector<TrialResult> back = parse_trials(text, "s0/trials.csv");
  ASSERT_EQ(back.size(), rs.size());
  EXPECT_EQ(merge_trials({back}, {"s0/trials.csv"}, all).size(), all.size());
  // The noise rows after the paper's experiments (their numbers and seeds unchanged): both grasps,
  // both modes, gravity on and off, three σ; their references survive the round trip (NaN as empty).
  ASSERT_EQ(all.size(), 30u + 24u);
  EXPECT_EQ(all[29].experiment, "fig8");
  for (size_t i = 30; i < all.size(); ++i) {
    EXPECT_EQ(back[i].trial.experiment, "noise");
    EXPECT_EQ(back[i].trial.noise, all[i].noise);
    EXPECT_EQ(back[i].trial.gravity, all[i].gravity);
    EXPECT_EQ(back[i].free_reversals, 2);
    EXPECT_EQ(back[i].reference.status, "cut_off");
    EXPECT_DOUBLE_EQ(back[i].reference.cost_pw, 12.5);
    if (all[i].noise == "per_action") EXPECT_DOUBLE_EQ(back[i].reference.expected_pw, 189.25);
    else EXPECT_TRUE(std::isnan(back[i].reference.expected_pw));
  }
  EXPECT_EQ(back[0].reference.status, "none");
  EXPECT_EQ(back[0].trial.gravity, "scenario");
  EXPECT_EQ(back[0].trial.noise, "scenario");
  // A noise row's seed depends on its grasp, σ and trial only: every mode and gravity of one grasp
  // and σ meets the same draws; different σ or grasps do not.
  std::map<std::pair<std::string, double>, std::set<uint64_t>> seeds;
  for (size_t i = 30; i < all.size(); ++i) seeds[{all[i].grasp, all[i].sigma}].insert(all[i].seed);
  ASSERT_EQ(seeds.size(), 6u);
  std::set<uint64_t> distinct;
  for (const auto& [key, s] : seeds) {
    EXPECT_EQ(s.size(), 1u) << key.first << " " << key.second;
    distinct.insert(*s.begin());
  }
  EXPECT_EQ(distinct.size(), 6u);
  std::string bad_noise = text;
  bad_noise.replace(bad_noise.find(",per_episode,"), 13, ",per_step,");
  try {
    parse_trials(bad_noise, "s0/trials.csv");
    FAIL() << "accepted an unknown noise mode";
  } catch (const InputError& e) {
    EXPECT_NE(e.where().find("column 'noise'"), std::string::npos) << e.where();
  }

  std::string bad = text;
  bad.replace(bad.find(",74,"), 4, ",lots,");
  try {
    parse_trials(bad, "s0/trials.csv");
    FAIL() << "accepted a non-numeric steps field";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "s0/trials.csv");
    EXPECT_EQ(e.where(), "line 2, column 'steps'");
  }
  std::vector<TrialResult> other = back;
  other[3].trial.seed += 1;  // a shard of a sweep with another --seed
  EXPECT_THROW(merge_trials({other}, {"s1/trials.csv"}, all), InputError);
  EXPECT_THROW(merge_trials({back, {back[0]}}, {"a", "b"}, all), InputError);  // twice
  EXPECT_THROW(merge_trials({{back.begin(), back.end() - 1}}, {"a"}, all), InputError);  // one missing
}

}  // namespace
