// Scenario files and the command line: every bad input names file, key and expectation, exit 2.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>

#include "fixture.h"
#include "knuckle/scenario/scenario.h"

using namespace knuckle;
using namespace knuckle::test;

namespace {

class ScenarioFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("knuckle_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    base_ = read_file(KNUCKLE_MODELS "/pinch.yaml");
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The shipped pinch scenario with one line replaced (by its leading text).
  std::string variant(const std::string& starts_with, const std::string& line) {
    std::string out, l;
    std::istringstream in(base_);
    bool replaced = false;
    while (std::getline(in, l)) {
      if (!replaced && l.find(starts_with) == 0) {
        out.append(line).append("\n");
        replaced = true;
      } else {
        out.append(l).append("\n");
      }
    }
    EXPECT_TRUE(replaced) << starts_with;
    char name[32];  // (std::string + to_string trips GCC 12's false -Wrestrict, PR 105651)
    std::snprintf(name, sizeof name, "s%d.yaml", count_++);
    const std::string path = (dir_ / name).string();
    std::ofstream(path) << out;
    return path;
  }

  fs::path dir_;
  std::string base_;
  int count_ = 0;
};

void expect_bad(const CliRun& r, const std::string& file, const std::string& key, const std::string& expected) {
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(key), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
}

}  // namespace

TEST(Scenario, ShippedFilesLoadWithTheirGoals) {
  const Scenario p = shipped("pinch.yaml");
  EXPECT_EQ(p.goal.name, "pinch");
  EXPECT_NEAR(rad2deg(p.goal.angles_rad[0]), 85.0, 1e-12);
  EXPECT_NEAR(rad2deg(p.finger.neutral_rad[0]), 50.0, 1e-12);
  EXPECT_EQ(p.problem.cost, CostMode::positive_work);
  const Scenario w = shipped("wrap.yaml");
  EXPECT_NEAR(rad2deg(w.goal.angles_rad[1]), 40.0, 1e-12);
  EXPECT_EQ(p.render.width, 1280);
  EXPECT_EQ(p.render.fps, 30);
  EXPECT_FALSE(p.render.camera.has_value());
  const Scenario g = shipped("gripper_wrap.yaml");
  EXPECT_TRUE(g.gripper.enabled);
  EXPECT_EQ(g.gripper.object, "can");
  EXPECT_EQ(parse_scenario(to_yaml(g), "round trip").gripper.object_radius_mm, 45);
  // What to_yaml writes reads back to the same scenario.
  const Scenario again = parse_scenario(to_yaml(w), "round trip");
  EXPECT_EQ(to_yaml(again), to_yaml(w));
}

TEST_F(ScenarioFiles, UnknownKey) {
  const std::string f = variant("  sigma:", "  sigmaa: 0.1");
  expect_bad(cli("plan " + f), f, "finger.sigmaa", "unknown key");
}

TEST_F(ScenarioFiles, WrongType) {
  const std::string f = variant("  tension_max_n:", "  tension_max_n: lots");
  expect_bad(cli("plan " + f), f, "finger.tension_max_n", "expected a number, got 'lots'");
  const std::string g = variant("  neutral_deg:", "  neutral_deg: [50, 0]");
  expect_bad(cli("plan " + g), g, "finger.neutral_deg", "expected a list of 3 numbers");
}

TEST_F(ScenarioFiles, PressureLimitAboveFivePsi) {
  const std::string f = variant("  pressure_max_psi:", "  pressure_max_psi: 6");
  expect_bad(cli("plan " + f), f, "finger.pressure_max_psi", "expected a limit in (0, 5] psi");
}

TEST_F(ScenarioFiles, NegativeStiffness) {
  const std::string f = variant("  k0_nmm_per_rad:", "  k0_nmm_per_rad: [100, -5, 100]");
  expect_bad(cli("plan " + f), f, "finger.k0_nmm_per_rad[1]", "expected a stiffness > 0");
}

TEST_F(ScenarioFiles, NegativeSigma) {
  const std::string f = variant("  sigma:", "  sigma: -0.1");
  expect_bad(cli("plan " + f), f, "finger.sigma", "expected a fraction of the ideal stiffness in [0, 0.5]");
}

TEST_F(ScenarioFiles, ZeroStep) {
  const std::string f = variant("  tension_step_n:", "  tension_step_n: 0");
  expect_bad(cli("plan " + f), f, "problem.tension_step_n", "expected a step in (0, tension_max_n] N");
  const std::string g = variant("  pressure_step_psi:", "  pressure_step_psi: 0");
  expect_bad(cli("optimal " + g), g, "problem.pressure_step_psi", "expected a step in (0, pressure_max_psi]");
}

TEST_F(ScenarioFiles, BadEnumAndNotYaml) {
  const std::string f = variant("  cost:", "  cost: energy");
  expect_bad(cli("plan " + f), f, "problem.cost", "expected 'eq2' or 'positive_work'");
  const std::string g = (dir_ / "broken.yaml").string();
  std::ofstream(g) << "finger: [1, 2\n";
  expect_bad(cli("plan " + g), g, "", "not valid YAML");
}

TEST_F(ScenarioFiles, BadMediumAndKnuckleSettingsNameTheKey) {
  struct Bad { const char *line, *replaced, *key, *expected; };
  for (const Bad& c : {
           Bad{"  medium:", "  medium: oil", "plant.medium", "expected 'water' or 'air', got 'oil'"},
           Bad{"  stiffening_at_90deg:", "  stiffening_at_90deg: -0.5", "plant.stiffening_at_90deg",
               "expected a fractional stiffness rise in [0, 2]"},
           Bad{"  sealed_psi_per_deg:", "  sealed_psi_per_deg: 1", "plant.sealed_psi_per_deg",
               "expected a pressure rise in [0, 0.1] psi/deg"},
           Bad{"  sensor_noise_deg:", "  sensor_noise_deg: -0.5", "plant.sensor_noise_deg",
               "expected an encoder noise (standard deviation) in [0, 10] deg"},
           // Planner keys the shipped files leave at their defaults, added under the section.
           Bad{"planner:", "planner:\n  probe_sd: -0.1", "planner.probe_sd",
               "expected a standard deviation of the stiffness factor in [0, 1]"},
           Bad{"planner:", "planner:\n  probe_tension_n: -1", "planner.probe_tension_n", "expected a tension"},
           Bad{"planner:", "planner:\n  undo_surprise_deg: -0.1", "planner.undo_surprise_deg",
               "expected an angle in [0, 90] deg"},
           Bad{"planner:", "planner:\n  release_margin: -1", "planner.release_margin",
               "expected a multiple of a re-raise's cost in [0, 100], got -1"},
           Bad{"planner:", "planner:\n  expected_step_costs: maybe", "planner.expected_step_costs",
               "expected true or false, got 'maybe'"},
           Bad{"planner:", "planner:\n  offset_drift_deg: -1", "planner.offset_drift_deg",
               "expected a drift in [0, 90] deg per step"},
           Bad{"planner:", "planner:\n  offset_drift_deg: 0", "planner.offset_drift_deg",
               "0 no longer turns the offset filter off: use belief.estimator: none"},
           Bad{"render:", "belief:\n  estimator: kalman\nrender:", "belief.estimator",
               "expected 'auto', 'none', 'offset', 'fit' or 'posterior', got 'kalman'"},
           Bad{"  sensor_noise_deg:", "  sensor_noise_deg: 0\n  sensors: pressures", "plant.sensors",
               "a knuckle's pressure tells its angle only when it is sealed (plant.sealed_psi_per_deg > 0), got pressures"},
           Bad{"  sensor_noise_deg:", "  sensor_noise_deg: 0\n  pressure_sensor_noise_psi: -0.1",
               "plant.pressure_sensor_noise_psi", "expected a pressure reading's noise (standard deviation) in [0, 1] psi"},
           Bad{"  sensor_noise_deg:", "  sensor_noise_deg: 0\n  sensors: sonar", "plant.sensors",
               "expected 'angles', 'pressures' or 'both', got 'sonar'"},
           Bad{"render:", "belief:\n  model: newton\nrender:", "belief.model",
               "expected 'auto', 'eq1' or 'plant', got 'newton'"},
           Bad{"render:", "belief:\n  aim_inside_sd: -0.5\nrender:", "belief.aim_inside_sd",
               "expected a number of the angle estimate's standard deviations in [0, 5], got -0.5"},
           Bad{"render:", "experimental:\n  noise_aware_target: 2\nrender:", "experimental.noise_aware_target",
               "expected true or false, got '2'"},
           Bad{"render:", "experimental:\n  root_particles: -1\nrender:", "experimental.root_particles",
               "expected a whole number in [0, 1024], got -1"}}) {
    const std::string f = variant(c.line, c.replaced);
    expect_bad(cli("plan " + f), f, c.key, c.expected);
  }
}

TEST_F(ScenarioFiles, BadGripperSettingsNameTheKey) {
  base_ = read_file(KNUCKLE_MODELS "/gripper_pinch.yaml");
  // A ball twice as wide as the gap (r 75 mm, 80 mm under the palm): the open fingers are in it.
  const std::string big_path = variant("  object_radius_mm:", "  object_radius_mm: 75");
  base_ = read_file(big_path);
  const std::string big = variant("  object_depth_mm:", "  object_depth_mm: 80");
  base_ = read_file(KNUCKLE_MODELS "/gripper_pinch.yaml");
  expect_bad(cli("episode " + big + " --dir " + (dir_ / "run").string()), big, "gripper.object_radius_mm",
             "expected an object that fits between the open fingers");
  const std::string shape = variant("  object:", "  object: cone");
  expect_bad(cli("episode " + shape + " --dir " + (dir_ / "run").string()), shape, "gripper.object", "got 'cone'");
  const std::string mu = variant("  friction:", "  friction: -0.2");
  expect_bad(cli("episode " + mu + " --dir " + (dir_ / "run").string()), mu, "gripper.friction",
             "expected a friction coefficient in [0, 5]");
  const std::string ctl = variant("  control:", "  control: sometimes");
  expect_bad(cli("episode " + ctl + " --dir " + (dir_ / "run").string()), ctl, "gripper.control",
             "expected 'closed_loop' or 'open_loop'");
  const std::string palm = variant("  object_depth_mm:", "  object_depth_mm: 5");
  expect_bad(cli("episode " + palm + " --dir " + (dir_ / "run").string()), palm, "gripper.object_depth_mm", "it would be in the palm");
  // The gripper's contact model and hold plan are Eq. 1's, and its fingers read encoders and touch.
  const std::string balance = variant("  medium:", "  medium: air\n  stiffening_at_90deg: 0.5");
  base_ = read_file(balance);
  const std::string plant_model = variant("  estimator:", "  estimator: none\n  model: plant");
  expect_bad(cli("episode " + plant_model + " --dir " + (dir_ / "run").string()), plant_model, "belief.model",
             "expected auto or eq1 for the gripper");
  base_ = read_file(KNUCKLE_MODELS "/gripper_pinch.yaml");
  const std::string pressures = variant("  medium:", "  medium: air\n  sealed_psi_per_deg: 0.02\n  sensors: pressures");
  expect_bad(cli("episode " + pressures + " --dir " + (dir_ / "run").string()), pressures, "plant.sensors",
             "expected angles for the gripper");
  const std::string aim = variant("  estimator:", "  estimator: none\n  aim_inside_sd: 1");
  expect_bad(cli("episode " + aim + " --dir " + (dir_ / "run").string()), aim, "belief.aim_inside_sd",
             "expected no belief.aim_inside_sd with a gripper section");
  EXPECT_FALSE(fs::exists(dir_ / "run"));
}

TEST_F(ScenarioFiles, TheLatticeMdpRefusesThePlantsBalanceNamingTheKey) {
  // `optimal` under per-action noise solves the lattice MDP, whose costs are Eq. 1's closed forms.
  base_ = read_file(KNUCKLE_MODELS "/pinch.yaml");
  const std::string f = variant("  stiffening_at_90deg:", "  stiffening_at_90deg: 0.5");
  expect_bad(cli("optimal " + f + " --sigma 0.1"), f, "belief.model", "expected eq1 for the lattice MDP");
  EXPECT_EQ(cli("optimal " + f + " --sigma 0.1 --set belief.model=eq1").status, 0);
}

TEST_F(ScenarioFiles, RenderAndGripperSectionsAreCheckedToo) {
  const std::string f = variant("  width: 1280", "  width: 0");
  expect_bad(cli("plan " + f), f, "render.width", "expected a whole number in [16, 8192], got 0");
  const std::string g = variant("  frames_per_step: 3", "  frames_per_step: 3\n  camera_distance_m: -1");
  expect_bad(cli("plan " + g), g, "render.camera_distance_m", "expected a distance > 0 m");
}

TEST_F(ScenarioFiles, MissingFile) {
  const std::string f = (dir_ / "nope.yaml").string();
  expect_bad(cli("plan " + f), f, "", "cannot open the file");
}

TEST_F(ScenarioFiles, BadFlagsNameTheFlag) {
  expect_bad(cli(std::string("plan ") + KNUCKLE_MODELS "/pinch.yaml --sigma -1"), "--sigma", "finger.sigma",
             "expected a fraction");
  expect_bad(cli(std::string("plan ") + KNUCKLE_MODELS "/pinch.yaml --neutral 50,0"), "command line", "--neutral",
             "expected three numbers");
  const CliRun r = cli(std::string("plan ") + KNUCKLE_MODELS "/pinch.yaml --iters many");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--iters"), std::string::npos) << r.output;
}

TEST_F(ScenarioFiles, UnreachableGoalIsReportedBeforePlanningWithTheReason) {
  const CliRun r = cli(std::string("plan ") + KNUCKLE_MODELS "/pinch.yaml --neutral 25,0,0");
  EXPECT_EQ(r.status, 3) << r.output;  // 3: the goal is unreachable
  EXPECT_NE(r.output.find("unreachable"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("joint 1 (proximal)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("K_max/K_min = 2.50"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("steps            0"), std::string::npos) << r.output;
}

TEST_F(ScenarioFiles, TraceIsWrittenWholeAndUnwritablePathFailsCleanly) {
  const std::string csv = (dir_ / "t.csv").string(), json = (dir_ / "t.json").string();
  CliRun r = cli(std::string("plan ") + KNUCKLE_MODELS "/pinch.yaml --out " + csv);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string text = read_file(csv);
  EXPECT_EQ(text.rfind("step,action,p1_psi", 0), 0u);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 76);  // header, start row, 74 steps
  r = cli(std::string("optimal ") + KNUCKLE_MODELS "/wrap.yaml --out " + json);
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json rows = nlohmann::json::parse(read_file(json));
  ASSERT_TRUE(rows.is_array());
  EXPECT_EQ(rows.size(), 81u);  // start row, 80 steps
  EXPECT_EQ(rows[0]["step"], 0);
  EXPECT_EQ(rows[0]["action"], "start");
  const std::string bad = (dir_ / "no_such_dir" / "t.csv").string();
  r = cli(std::string("plan ") + KNUCKLE_MODELS "/pinch.yaml --out " + bad);
  EXPECT_EQ(r.status, 2) << r.output;  // refused before planning: the folder does not exist
  EXPECT_NE(r.output.find(bad), std::string::npos) << r.output;
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos);
}

// --set and the Python bindings' overrides: any key over what the file says, checked by the same
// schema, an error naming the setting.
TEST(Scenario, SettingsOverrideAnyKeyAndNameThemselvesInErrors) {
  const Scenario s = load_scenario(model("pinch.yaml"), {{"planner.iterations", "37"},
                                                         {"finger.neutral_deg", "[45, 1, 2]"},
                                                         {"belief.sigma", "0.05"},
                                                         {"planner.iterations", "38"}});  // the last one wins
  EXPECT_EQ(s.planner.mcts.iterations, 38);
  EXPECT_NEAR(rad2deg(s.finger.neutral_rad[1]), 1.0, 1e-12);
  ASSERT_TRUE(s.belief.sigma.has_value());
  EXPECT_EQ(*s.belief.sigma, 0.05);
  EXPECT_EQ(s.source, model("pinch.yaml"));  // the model path stays relative to the file
  EXPECT_EQ(s.plant.model_path, shipped("pinch.yaml").plant.model_path);
  auto message = [](const std::vector<Setting>& set) {
    try {
      load_scenario(model("pinch.yaml"), set);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"planner.iters", "5"}}).find("planner.iters': unknown key; expected section.name, one of: planner.iterations"),
            std::string::npos);
  EXPECT_NE(message({{"planner.iterations", "-5"}}).find("with the setting planner.iterations=-5: key 'planner.iterations': expected a whole number"),
            std::string::npos);
  EXPECT_NE(message({{"finger.tension_max_n", "lots"}}).find("with the setting finger.tension_max_n=lots: key 'finger.tension_max_n': expected a number"),
            std::string::npos);
  EXPECT_NE(message({{"goal.angles_deg", "[1, 2"}}).find("not valid YAML"), std::string::npos);
  EXPECT_NE(message({{"planner.iterations", "5\n---\n7"}}).find("more than one YAML document"), std::string::npos);
  EXPECT_NE(message({{"goal.name", "a\x01" "b"}}).find("control character 0x01"), std::string::npos);
  // The last setting of a key is the one read, and the one an error names.
  EXPECT_NE(message({{"planner.iterations", "5"}, {"planner.iterations", "0"}}).find("with the setting planner.iterations=0:"),
            std::string::npos);
  // A range another key sets: every setting is named.
  EXPECT_NE(message({{"finger.pressure_max_psi", "0.01"}}).find("with the settings finger.pressure_max_psi=0.01: key 'problem.pressure_step_psi'"),
            std::string::npos);
  EXPECT_NE(message({{"nosection", "1"}}).find("expected section.name, one of: finger.…"), std::string::npos);
}

TEST_F(ScenarioFiles, SetFlagReachesThePlanAndNamesItselfInErrors) {
  const CliRun ok = cli("plan " + model("pinch.yaml") + " --set planner.iterations=20 --set planner.seed=3");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("seed 3"), std::string::npos) << ok.output;
  expect_bad(cli("plan " + model("pinch.yaml") + " --set planner.iterations"), "command line", "--set",
             "expected section.key=value");
  expect_bad(cli("plan " + model("pinch.yaml") + " --set finger.sigma=2"), "with the setting finger.sigma=2",
             "finger.sigma", "expected");
}

// Keys renamed or removed (scenario.cc kRetiredKeys): in a file or a setting, exit 2 naming the key
// that replaces each, whatever the value.
TEST(Scenario, RetiredKeysNameTheirReplacement) {
  const std::string base = read_file(model("pinch.yaml"));
  struct Retired { const char *key, *yaml, *replacement; };
  for (const Retired& r : {Retired{"planner.adapt_stiffness", "true", "removed; use belief.estimator: fit"},
                           Retired{"planner.stiffness_posterior", "false", "removed; use belief.estimator: posterior"},
                           Retired{"planner.posterior_under_episode_noise", "true", "removed; use belief.estimator: auto"},
                           Retired{"planner.offset_under_action_noise", "true", "removed; use belief.estimator: offset"},
                           Retired{"planner.noise_aware_target", "false", "moved; use experimental.noise_aware_target"},
                           Retired{"planner.root_particles", "16", "moved; use experimental.root_particles"}}) {
    const std::string name = std::string(r.key).substr(std::string("planner.").size());
    std::string text = base;
    text.replace(text.find("planner:\n"), 9, "planner:\n  " + name + ": " + r.yaml + "\n");
    try {
      parse_scenario(text, "old.yaml");
      ADD_FAILURE() << r.key << " was read";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key(), r.key);
      const std::string what = e.what();
      EXPECT_NE(what.find(std::string("old.yaml: key '") + r.key + "': " +
                          std::string(r.replacement).substr(0, std::string(r.replacement).find(';')) + " (line 25);"),
                std::string::npos) << what;
      EXPECT_NE(what.find(std::string(r.replacement).substr(std::string(r.replacement).find(';'))), std::string::npos) << what;
    }
    try {
      load_scenario(model("pinch.yaml"), {{r.key, r.yaml}});
      ADD_FAILURE() << r.key << " was set";
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.key(), r.key);
      EXPECT_NE(std::string(e.what()).find(std::string("key '") + r.key + "': " + r.replacement), std::string::npos) << e.what();
    }
  }
}

// belief.estimator reads and writes back by name; the experimental section is written only when set.
TEST(Scenario, TheEstimatorAndTheExperimentalSectionRoundTrip) {
  for (const char* v : {"auto", "none", "offset", "fit", "posterior"}) {
    const Scenario s = load_scenario(model("pinch.yaml"), {{"belief.estimator", v}});
    EXPECT_STREQ(to_string(s.belief.estimator), v);
    EXPECT_EQ(parse_scenario(to_yaml(s), "round trip").belief.estimator, s.belief.estimator);
  }
  const Scenario plain = shipped("pinch.yaml");
  EXPECT_EQ(plain.belief.estimator, EstimatorKind::automatic);
  EXPECT_FALSE(plain.belief.sigma.has_value());
  EXPECT_FALSE(parse_scenario(to_yaml(plain), "round trip").belief.sigma.has_value());  // unset stays unset
  EXPECT_EQ(to_yaml(plain).find("experimental"), std::string::npos);
  const Scenario e = load_scenario(model("pinch.yaml"), {{"experimental.root_particles", "16"}});
  EXPECT_EQ(e.planner.experimental.root_particles, 16);
  EXPECT_EQ(parse_scenario(to_yaml(e), "round trip").planner.experimental.root_particles, 16);
  EXPECT_EQ(shipped("gripper_pinch.yaml").belief.estimator, EstimatorKind::none);
  // belief.model likewise; written only when it is not auto.
  for (const char* v : {"eq1", "plant"}) {
    const Scenario m = load_scenario(model("pinch.yaml"), {{"belief.model", v}});
    EXPECT_STREQ(to_string(m.belief.model), v);
    EXPECT_EQ(parse_scenario(to_yaml(m), "round trip").belief.model, m.belief.model);
  }
  EXPECT_EQ(plain.belief.model, BeliefModel::automatic);
  EXPECT_EQ(to_yaml(plain).find("model: auto"), std::string::npos);
}
