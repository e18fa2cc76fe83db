#include "knuckle/scenario.h"

#include "knuckle/files.h"

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace knuckle {

ScenarioError::ScenarioError(const std::string& file, const std::string& key,
                             const std::string& what)
    : InputError(file, key.empty() ? "" : "key '" + key + "'", what), key_(key) {}

const char* to_string(CostMode m) { return m == CostMode::eq2 ? "eq2" : "positive_work"; }
const char* to_string(RolloutPolicy p) {
  switch (p) {
    case RolloutPolicy::greedy: return "greedy";
    case RolloutPolicy::random: return "random";
    case RolloutPolicy::epsilon_greedy: return "epsilon_greedy";
  }
  return "?";
}
const char* to_string(Backup b) { return b == Backup::min ? "min" : "mean"; }
const char* to_string(NoiseModel m) { return m == NoiseModel::expected ? "expected" : "sampled"; }
const char* to_string(PlantNoise m) { return m == PlantNoise::per_action ? "per_action" : "per_episode"; }

CostMode parse_cost_mode(const std::string& text, const std::string& file, const std::string& key) {
  if (text == "eq2") return CostMode::eq2;
  if (text == "positive_work") return CostMode::positive_work;
  throw ScenarioError(file, key, "expected 'eq2' or 'positive_work', got '" + text + "'");
}

namespace {

// Reads typed values out of one YAML document, naming the file and the dotted key on error.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw ScenarioError(file_, key, what);
  }

  std::string where(const YAML::Node& n) const {
    const YAML::Mark m = n.Mark();
    return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
  }

  // A mapping whose keys must all be in `known`.
  // A key given twice (YAML keeps both; the first would silently win) and a key that is not a
  // plain name (`? [a, b]`) are errors too.
  void check_map(const YAML::Node& n, const std::string& key, const std::set<std::string>& known) const {
    if (!n.IsMap()) fail(key, "expected a mapping" + where(n));
    std::set<std::string> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar())
        fail(key.empty() ? "(a key)" : key, "expected a plain name as a key, got a list or mapping" + where(kv.first));
      const std::string k = kv.first.Scalar();
      if (!seen.insert(k).second)
        fail(key.empty() ? k : key + "." + k, "given twice" + where(kv.first) + "; expected each key once");
      if (!known.count(k)) {
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        fail(key.empty() ? k : key + "." + k, "unknown key" + where(kv.first) + "; expected one of: " + list);
      }
    }
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a number" + where(n));
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(key, "expected a finite number, got '" + n.Scalar() + "'" + where(n));
      return v;
    } catch (const YAML::BadConversion&) {
      fail(key, "expected a number, got '" + n.Scalar() + "'" + where(n));
    }
  }

  long long integer(const YAML::Node& n, const std::string& key) const {
    const double v = number(n, key);
    if (v != std::floor(v) || std::fabs(v) > 9e15)
      fail(key, "expected a whole number, got '" + n.Scalar() + "'" + where(n));
    return static_cast<long long>(v);
  }

  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a string" + where(n));
    return n.Scalar();
  }

  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(key, "expected a list of 3 numbers" + where(n));
    Eigen::Vector3d v;
    for (int j = 0; j < 3; ++j) v[j] = number(n[j], key + "[" + std::to_string(j) + "]");
    return v;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

void read_finger(const Reader& r, const YAML::Node& n, FingerParams& f) {
  r.check_map(n, "finger", {"neutral_deg", "k0_nmm_per_rad", "alpha_per_psi", "moment_arm_mm",
                            "pressure_max_psi", "tension_max_n", "sigma"});
  if (n["neutral_deg"]) f.neutral_rad = r.vec3(n["neutral_deg"], "finger.neutral_deg") * (M_PI / 180.0);
  else r.fail("finger.neutral_deg", "missing; expected a list of 3 angles in degrees");
  if (n["k0_nmm_per_rad"]) f.k0_nmm_per_rad = r.vec3(n["k0_nmm_per_rad"], "finger.k0_nmm_per_rad");
  if (n["alpha_per_psi"]) f.alpha_per_psi = r.number(n["alpha_per_psi"], "finger.alpha_per_psi");
  if (n["moment_arm_mm"]) f.moment_arm_mm = r.vec3(n["moment_arm_mm"], "finger.moment_arm_mm");
  if (n["pressure_max_psi"]) f.pressure_max_psi = r.number(n["pressure_max_psi"], "finger.pressure_max_psi");
  if (n["tension_max_n"]) f.tension_max_n = r.number(n["tension_max_n"], "finger.tension_max_n");
  if (n["sigma"]) f.sigma = r.number(n["sigma"], "finger.sigma");
}

void read_goal(const Reader& r, const YAML::Node& n, GoalParams& g) {
  r.check_map(n, "goal", {"name", "angles_deg", "tolerance_deg"});
  if (n["name"]) g.name = r.text(n["name"], "goal.name");
  if (n["angles_deg"]) g.angles_rad = r.vec3(n["angles_deg"], "goal.angles_deg") * (M_PI / 180.0);
  else r.fail("goal.angles_deg", "missing; expected a list of 3 angles in degrees");
  if (n["tolerance_deg"]) g.tolerance_rad = deg2rad(r.number(n["tolerance_deg"], "goal.tolerance_deg"));
}

void read_problem(const Reader& r, const YAML::Node& n, ProblemParams& p) {
  r.check_map(n, "problem", {"pressure_step_psi", "tension_step_n", "cost", "gamma"});
  if (n["pressure_step_psi"]) p.pressure_step_psi = r.number(n["pressure_step_psi"], "problem.pressure_step_psi");
  if (n["tension_step_n"]) p.tension_step_n = r.number(n["tension_step_n"], "problem.tension_step_n");
  if (n["cost"]) p.cost = parse_cost_mode(r.text(n["cost"], "problem.cost"), r.file(), "problem.cost");
  if (n["gamma"]) p.gamma = r.number(n["gamma"], "problem.gamma");
}

void read_planner(const Reader& r, const YAML::Node& n, PlannerParams& p) {
  r.check_map(n, "planner", {"iterations", "time_per_step_s", "exploration", "tree_depth", "rollout",
                             "epsilon", "rollout_depth", "noise", "terminal_penalty_per_deg", "step_penalty_nmm", "backup",
                             "step_cap", "cutoff_s", "seed", "offset_drift_deg", "adapt_stiffness"});
  auto int_key = [&](const char* k, int& out) {
    if (!n[k]) return;
    const long long v = r.integer(n[k], std::string("planner.") + k);
    if (v < 0 || v > 100000000) r.fail(std::string("planner.") + k, "expected a whole number in [0, 1e8], got " + std::to_string(v));
    out = static_cast<int>(v);
  };
  int_key("iterations", p.iterations);
  int_key("tree_depth", p.tree_depth);
  int_key("rollout_depth", p.rollout_depth);
  int_key("step_cap", p.step_cap);
  if (n["time_per_step_s"]) p.time_per_step_s = r.number(n["time_per_step_s"], "planner.time_per_step_s");
  if (n["exploration"]) p.exploration = r.number(n["exploration"], "planner.exploration");
  if (n["epsilon"]) p.epsilon = r.number(n["epsilon"], "planner.epsilon");
  if (n["terminal_penalty_per_deg"]) p.terminal_penalty_per_deg = r.number(n["terminal_penalty_per_deg"], "planner.terminal_penalty_per_deg");
  if (n["step_penalty_nmm"]) p.step_penalty_nmm = r.number(n["step_penalty_nmm"], "planner.step_penalty_nmm");
  if (n["offset_drift_deg"]) p.offset_drift_deg = r.number(n["offset_drift_deg"], "planner.offset_drift_deg");
  if (n["adapt_stiffness"]) {
    const std::string v = r.text(n["adapt_stiffness"], "planner.adapt_stiffness");
    if (v == "true") p.adapt_stiffness = true;
    else if (v == "false") p.adapt_stiffness = false;
    else r.fail("planner.adapt_stiffness", "expected true or false, got '" + v + "'");
  }
  if (n["cutoff_s"]) p.cutoff_s = r.number(n["cutoff_s"], "planner.cutoff_s");
  if (n["rollout"]) {
    const std::string v = r.text(n["rollout"], "planner.rollout");
    if (v == "greedy") p.rollout = RolloutPolicy::greedy;
    else if (v == "random") p.rollout = RolloutPolicy::random;
    else if (v == "epsilon_greedy") p.rollout = RolloutPolicy::epsilon_greedy;
    else r.fail("planner.rollout", "expected 'greedy', 'random' or 'epsilon_greedy', got '" + v + "'");
  }
  if (n["noise"]) {
    const std::string v = r.text(n["noise"], "planner.noise");
    if (v == "expected") p.noise = NoiseModel::expected;
    else if (v == "sampled") p.noise = NoiseModel::sampled;
    else r.fail("planner.noise", "expected 'expected' or 'sampled', got '" + v + "'");
  }
  if (n["backup"]) {
    const std::string v = r.text(n["backup"], "planner.backup");
    if (v == "min") p.backup = Backup::min;
    else if (v == "mean") p.backup = Backup::mean;
    else r.fail("planner.backup", "expected 'min' or 'mean', got '" + v + "'");
  }
  if (n["seed"]) {
    const long long v = r.integer(n["seed"], "planner.seed");
    if (v < 0) r.fail("planner.seed", "expected a whole number ≥ 0, got " + std::to_string(v));
    p.seed = static_cast<uint64_t>(v);
  }
}

void read_plant(const Reader& r, const YAML::Node& n, PlantParams& p) {
  r.check_map(n, "plant", {"model", "gravity", "fill_time_s", "dwell_s", "settle_speed_rad_s", "settle_hold_s", "noise"});
  if (n["model"]) p.model = r.text(n["model"], "plant.model");
  if (n["gravity"]) {
    const std::string v = r.text(n["gravity"], "plant.gravity");
    if (v == "true" || v == "on") p.gravity = true;
    else if (v == "false" || v == "off") p.gravity = false;
    else r.fail("plant.gravity", "expected true or false, got '" + v + "'");
  }
  if (n["fill_time_s"]) p.fill_time_s = r.number(n["fill_time_s"], "plant.fill_time_s");
  if (n["dwell_s"]) p.dwell_s = r.number(n["dwell_s"], "plant.dwell_s");
  if (n["settle_speed_rad_s"]) p.settle_speed_rad_s = r.number(n["settle_speed_rad_s"], "plant.settle_speed_rad_s");
  if (n["settle_hold_s"]) p.settle_hold_s = r.number(n["settle_hold_s"], "plant.settle_hold_s");
  if (n["noise"]) {
    const std::string v = r.text(n["noise"], "plant.noise");
    if (v == "per_action") p.noise = PlantNoise::per_action;
    else if (v == "per_episode") p.noise = PlantNoise::per_episode;
    else r.fail("plant.noise", "expected 'per_action' or 'per_episode', got '" + v + "'");
  }
}

void read_gripper(const Reader& r, const YAML::Node& n, GripperParams& g) {
  r.check_map(n, "gripper", {"gap_mm", "object", "object_radius_mm", "object_length_mm", "object_depth_mm",
                             "object_density", "lift_mm", "lift_time_s", "hold_s", "max_slip_mm"});
  g.enabled = true;
  auto numk = [&](const char* k, double& out) {
    if (n[k]) out = r.number(n[k], std::string("gripper.") + k);
  };
  numk("gap_mm", g.gap_mm);
  numk("object_radius_mm", g.object_radius_mm);
  numk("object_length_mm", g.object_length_mm);
  numk("object_depth_mm", g.object_depth_mm);
  numk("object_density", g.object_density);
  numk("lift_mm", g.lift_mm);
  numk("lift_time_s", g.lift_time_s);
  numk("hold_s", g.hold_s);
  numk("max_slip_mm", g.max_slip_mm);
  if (n["object"]) {
    g.object = r.text(n["object"], "gripper.object");
    if (g.object != "ball" && g.object != "can" && g.object != "none")
      r.fail("gripper.object", "expected 'ball', 'can' or 'none', got '" + g.object + "'");
  }
}

void read_render(const Reader& r, const YAML::Node& n, RenderParams& p) {
  r.check_map(n, "render", {"width", "height", "fps", "frames_per_step", "camera_lookat_m", "camera_distance_m",
                            "camera_azimuth_deg", "camera_elevation_deg"});
  auto whole = [&](const char* k, int& out, int lo, int hi) {
    if (!n[k]) return;
    const long long v = r.integer(n[k], std::string("render.") + k);
    if (v < lo || v > hi)
      r.fail(std::string("render.") + k, "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                             "], got " + std::to_string(v));
    out = static_cast<int>(v);
  };
  whole("width", p.width, 16, 8192);
  whole("height", p.height, 16, 8192);
  whole("frames_per_step", p.frames_per_step, 1, 100);
  if (n["fps"]) p.fps = r.number(n["fps"], "render.fps");
  if (n["camera_lookat_m"]) p.camera_lookat_m = r.vec3(n["camera_lookat_m"], "render.camera_lookat_m"), p.camera_set = true;
  if (n["camera_distance_m"]) p.camera_distance_m = r.number(n["camera_distance_m"], "render.camera_distance_m"), p.camera_set = true;
  if (n["camera_azimuth_deg"]) p.camera_azimuth_deg = r.number(n["camera_azimuth_deg"], "render.camera_azimuth_deg"), p.camera_set = true;
  if (n["camera_elevation_deg"])
    p.camera_elevation_deg = r.number(n["camera_elevation_deg"], "render.camera_elevation_deg"), p.camera_set = true;
  if (p.fps <= 0 || p.fps > 240) r.fail("render.fps", "expected a frame rate in (0, 240], got " + std::to_string(p.fps));
  if (p.camera_distance_m <= 0) r.fail("render.camera_distance_m", "expected a distance > 0 m");
}

// The length of the UTF-8 character at `i` (1 to 4 bytes), 0 if none starts there.
size_t utf8_length(const std::string& s, size_t i) {
  const unsigned char c = static_cast<unsigned char>(s[i]);
  if (c < 0x80) return 1;
  const size_t n = (c & 0xE0) == 0xC0 ? 2 : (c & 0xF0) == 0xE0 ? 3 : (c & 0xF8) == 0xF0 ? 4 : 0;
  if (n == 0 || i + n > s.size()) return 0;
  uint32_t cp = c & (0x7F >> n);
  for (size_t k = 1; k < n; ++k) {
    const unsigned char d = static_cast<unsigned char>(s[i + k]);
    if ((d & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (d & 0x3F);
  }
  // Overlong forms, surrogates and values past U+10FFFF are not UTF-8.
  if ((n == 2 && cp < 0x80) || (n == 3 && cp < 0x800) || (n == 4 && cp < 0x10000) || cp > 0x10FFFF ||
      (cp >= 0xD800 && cp <= 0xDFFF))
    return 0;
  return n;
}

// Sees a document's events and keeps nothing: for counting documents.
struct DocumentCounter : YAML::EventHandler {
  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The folder a scenario file lives in, so that `plant.model` can be written relative to it.
std::string folder_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  Reader r(source);
  // YAML is UTF-8 text: control characters other than tab and line breaks are not allowed in it,
  // yaml-cpp takes minutes and gigabytes over some binary inputs, and its emitter cannot write
  // back a name that is not UTF-8 as it was read (both found by tests/fuzz/).
  for (size_t i = 0, line = 1; i < yaml_text.size();) {
    const unsigned char c = static_cast<unsigned char>(yaml_text[i]);
    const std::string at = "byte " + std::to_string(i + 1) + " (line " + std::to_string(line) + ")";
    if (c == '\n') ++line;
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char b[16];
      std::snprintf(b, sizeof b, "0x%02x", c);
      r.fail("", "not a text file: " + at + " is the control character " + b + "; expected a scenario YAML file");
    }
    const size_t n = utf8_length(yaml_text, i);
    if (n == 0) r.fail("", "not UTF-8 text: " + at + " starts no valid UTF-8 character; expected a scenario YAML file");
    i += n;
  }
  YAML::Node root;
  try {
    // Count the documents without building them, and stop at two: YAML::LoadAll loops forever
    // on some malformed input (found by tests/fuzz/).
    std::istringstream in(yaml_text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    int docs = 0;
    while (docs < 2 && parser.HandleNextDocument(counter)) ++docs;
    if (docs > 1) r.fail("", "holds more than one YAML document (separated by '---'); expected one");
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    r.fail("", "not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")");
  }
  Scenario s;
  s.source = source;
  if (!root || root.IsNull()) r.fail("", "empty file; expected a mapping with finger, goal, problem, planner");
  r.check_map(root, "", {"finger", "goal", "problem", "planner", "plant", "gripper", "render"});
  if (!root["finger"]) r.fail("finger", "missing section; expected the finger's parameters");
  if (!root["goal"]) r.fail("goal", "missing section; expected the goal pose");
  read_finger(r, root["finger"], s.finger);
  read_goal(r, root["goal"], s.goal);
  if (root["problem"]) read_problem(r, root["problem"], s.problem);
  if (root["planner"]) read_planner(r, root["planner"], s.planner);
  if (root["plant"]) read_plant(r, root["plant"], s.plant);
  if (root["gripper"]) read_gripper(r, root["gripper"], s.gripper);
  if (root["render"]) read_render(r, root["render"], s.render);
  s.plant.model_path = s.plant.model.rfind('/', 0) == 0 ? s.plant.model : folder_of(source) + s.plant.model;
  validate(s);
  return s;
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(read_text_file(path, kMaxScenarioBytes, "a scenario YAML file"), path);
}

void validate(const Scenario& s) {
  const std::string& f = s.source;
  auto need = [&](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw ScenarioError(f, key, what);
  };
  auto num = [](double v) {
    std::ostringstream o;
    o << v;
    return o.str();
  };
  const FingerParams& fp = s.finger;
  for (int j = 0; j < 3; ++j) {
    const std::string i = "[" + std::to_string(j) + "]";
    const double nd = rad2deg(fp.neutral_rad[j]);
    need(nd >= -180 && nd <= 180, "finger.neutral_deg" + i, "expected an angle in [-180, 180] deg, got " + num(nd));
    need(fp.k0_nmm_per_rad[j] > 0, "finger.k0_nmm_per_rad" + i,
         "expected a stiffness > 0 N·mm/rad, got " + num(fp.k0_nmm_per_rad[j]));
    need(fp.moment_arm_mm[j] > 0, "finger.moment_arm_mm" + i, "expected a moment arm > 0 mm, got " + num(fp.moment_arm_mm[j]));
    const double gd = rad2deg(s.goal.angles_rad[j]);
    need(gd >= -180 && gd <= 180, "goal.angles_deg" + i, "expected an angle in [-180, 180] deg, got " + num(gd));
  }
  need(fp.alpha_per_psi >= 0, "finger.alpha_per_psi", "expected a gain ≥ 0 1/psi, got " + num(fp.alpha_per_psi));
  need(fp.pressure_max_psi > 0 && fp.pressure_max_psi <= 5.0, "finger.pressure_max_psi",
       "expected a limit in (0, 5] psi (5 psi is the knuckle's hard limit), got " + num(fp.pressure_max_psi));
  need(fp.tension_max_n > 0, "finger.tension_max_n", "expected a tension > 0 N, got " + num(fp.tension_max_n));
  need(fp.sigma >= 0 && fp.sigma <= 0.5, "finger.sigma",
       "expected a fraction of the ideal stiffness in [0, 0.5], got " + num(fp.sigma));
  const double tol = rad2deg(s.goal.tolerance_rad);
  need(tol > 0 && tol <= 45, "goal.tolerance_deg", "expected a tolerance in (0, 45] deg, got " + num(tol));

  const ProblemParams& pp = s.problem;
  need(pp.pressure_step_psi > 0 && pp.pressure_step_psi <= fp.pressure_max_psi, "problem.pressure_step_psi",
       "expected a step in (0, pressure_max_psi] psi, got " + num(pp.pressure_step_psi));
  need(pp.tension_step_n > 0 && pp.tension_step_n <= fp.tension_max_n, "problem.tension_step_n",
       "expected a step in (0, tension_max_n] N, got " + num(pp.tension_step_n));
  need(fp.pressure_max_psi / pp.pressure_step_psi <= 400, "problem.pressure_step_psi",
       "expected at most 400 pressure steps per knuckle, got " + num(fp.pressure_max_psi / pp.pressure_step_psi));
  need(fp.tension_max_n / pp.tension_step_n <= 20000, "problem.tension_step_n",
       "expected at most 20000 tension steps, got " + num(fp.tension_max_n / pp.tension_step_n));
  // The whole lattice must fit the exact search (and a per-step scan must stay quick): refuse a
  // lattice the machine cannot hold before anything allocates it.
  const double states = std::pow(std::floor(fp.pressure_max_psi / pp.pressure_step_psi + 1e-9) + 1, 3) *
                        (std::floor(fp.tension_max_n / pp.tension_step_n + 1e-9) + 1);
  need(states <= kMaxLatticeStates, "problem.pressure_step_psi",
       "the control lattice would have " + num(states) + " states (with problem.tension_step_n); expected at most " +
           num(kMaxLatticeStates) + ": take larger steps");
  need(pp.gamma >= 0, "problem.gamma", "expected γ ≥ 0 N·mm/psi², got " + num(pp.gamma));

  const PlannerParams& pl = s.planner;
  need(pl.iterations > 0 || pl.time_per_step_s > 0, "planner.iterations",
       "expected iterations ≥ 1 (or a time_per_step_s > 0), got " + std::to_string(pl.iterations));
  need(pl.time_per_step_s >= 0, "planner.time_per_step_s", "expected seconds ≥ 0, got " + num(pl.time_per_step_s));
  need(pl.exploration >= 0, "planner.exploration", "expected C ≥ 0 N·mm, got " + num(pl.exploration));
  need(pl.tree_depth >= 1, "planner.tree_depth", "expected a depth ≥ 1, got " + std::to_string(pl.tree_depth));
  need(pl.epsilon >= 0 && pl.epsilon <= 1, "planner.epsilon", "expected a probability in [0, 1], got " + num(pl.epsilon));
  need(pl.terminal_penalty_per_deg >= 0, "planner.terminal_penalty_per_deg",
       "expected a penalty ≥ 0 N·mm/deg, got " + num(pl.terminal_penalty_per_deg));
  need(pl.step_penalty_nmm >= 0, "planner.step_penalty_nmm", "expected a penalty ≥ 0 N·mm, got " + num(pl.step_penalty_nmm));
  need(pl.step_cap >= 1, "planner.step_cap", "expected a step cap ≥ 1, got " + std::to_string(pl.step_cap));
  need(pl.cutoff_s > 0, "planner.cutoff_s", "expected a cut-off > 0 s, got " + num(pl.cutoff_s));
  need(pl.offset_drift_deg >= 0 && pl.offset_drift_deg <= 90, "planner.offset_drift_deg",
       "expected a drift in [0, 90] deg per step, got " + num(pl.offset_drift_deg));

  const PlantParams& pt = s.plant;
  need(!pt.model.empty(), "plant.model", "expected the path of an MJCF file");
  // The filter's activation is integrated by explicit Euler: its time constant must stay well
  // above the model's 1 ms step (docs/DESIGN.md §3).
  need(pt.fill_time_s >= 0.005 && pt.fill_time_s <= 10, "plant.fill_time_s",
       "expected a time constant in [0.005, 10] s (well above the 1 ms step), got " + num(pt.fill_time_s));
  need(pt.dwell_s > 0 && pt.dwell_s <= 60, "plant.dwell_s", "expected a dwell cap in (0, 60] s, got " + num(pt.dwell_s));
  need(pt.settle_speed_rad_s > 0, "plant.settle_speed_rad_s", "expected a speed > 0 rad/s, got " + num(pt.settle_speed_rad_s));
  need(pt.settle_hold_s >= 0 && pt.settle_hold_s < pt.dwell_s, "plant.settle_hold_s",
       "expected a hold time in [0, dwell_s) s, got " + num(pt.settle_hold_s));
  if (s.gripper.enabled) {
    const GripperParams& g = s.gripper;
    need(g.gap_mm >= 20 && g.gap_mm <= 200, "gripper.gap_mm", "expected a gap in [20, 200] mm, got " + num(g.gap_mm));
    need(g.object_radius_mm >= 2 && g.object_radius_mm <= 80, "gripper.object_radius_mm",
         "expected a radius in [2, 80] mm, got " + num(g.object_radius_mm));
    need(g.object_length_mm >= 5 && g.object_length_mm <= 200, "gripper.object_length_mm",
         "expected a length in [5, 200] mm, got " + num(g.object_length_mm));
    need(g.object_depth_mm >= 0 && g.object_depth_mm <= 200, "gripper.object_depth_mm",
         "expected a depth in [0, 200] mm, got " + num(g.object_depth_mm));
    need(g.object_density > 0 && g.object_density <= 20000, "gripper.object_density",
         "expected a density in (0, 20000] kg/m³, got " + num(g.object_density));
    need(g.lift_mm >= 0 && g.lift_mm <= 140, "gripper.lift_mm", "expected a lift in [0, 140] mm, got " + num(g.lift_mm));
    need(g.lift_time_s > 0 && g.lift_time_s <= 30, "gripper.lift_time_s", "expected (0, 30] s, got " + num(g.lift_time_s));
    need(g.hold_s >= 0 && g.hold_s <= 30, "gripper.hold_s", "expected [0, 30] s, got " + num(g.hold_s));
    need(g.max_slip_mm > 0, "gripper.max_slip_mm", "expected a slip > 0 mm, got " + num(g.max_slip_mm));
  }
}

void apply_overrides(Scenario& s, const Overrides& o) {
  if (o.seed) s.planner.seed = *o.seed;
  if (o.sigma) s.finger.sigma = *o.sigma;
  if (o.neutral_deg) s.finger.neutral_rad = *o.neutral_deg * (M_PI / 180.0);
  if (o.iterations) s.planner.iterations = *o.iterations;
  if (o.cost) s.problem.cost = parse_cost_mode(*o.cost, "command line", "--cost");
  try {
    validate(s);
  } catch (const ScenarioError& e) {
    // Name the flag that set the bad value, not only the file it was meant to override.
    static const std::pair<const char*, const char*> flags[] = {
        {"finger.sigma", "--sigma"}, {"finger.neutral_deg", "--neutral"}, {"planner.iterations", "--iters"}};
    for (const auto& [key, flag] : flags)
      if (e.key().rfind(key, 0) == 0)
        throw ScenarioError(s.source + " with " + flag, e.key(), e.detail());
    throw;
  }
}

namespace {

// The shortest decimal that reads back as the same double (so a run folder's scenario.yaml
// holds exactly what was run, and 0.1 stays "0.1").
std::string shortest(double v) {
  char b[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

// yaml-cpp's emitter writes the structure and quotes the strings (a goal named "a: b" or "#x",
// a model in a folder named "dir #1", a name with control characters all read back as written).
class YamlOut {
 public:
  void section(const char* name) {
    if (open_) e_ << YAML::EndMap;
    e_ << YAML::Key << name << YAML::Value << YAML::BeginMap;
    open_ = true;
  }
  void num(const char* key, double v) { e_ << YAML::Key << key << YAML::Value << shortest(v); }
  void whole(const char* key, long long v) { e_ << YAML::Key << key << YAML::Value << std::to_string(v); }
  void whole(const char* key, uint64_t v) { e_ << YAML::Key << key << YAML::Value << std::to_string(v); }
  void flag(const char* key, bool v) { e_ << YAML::Key << key << YAML::Value << (v ? "true" : "false"); }
  void word(const char* key, const char* v) { e_ << YAML::Key << key << YAML::Value << v; }
  void text(const char* key, const std::string& v) { e_ << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << v; }
  void vec(const char* key, const Eigen::Vector3d& v, double scale) {
    e_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (int j = 0; j < 3; ++j) e_ << shortest(v[j] * scale);
    e_ << YAML::EndSeq;
  }
  std::string finish() {
    if (open_) e_ << YAML::EndMap;
    e_ << YAML::EndMap;
    return std::string(e_.c_str()) + "\n";
  }
  YamlOut() { e_ << YAML::BeginMap; }

 private:
  YAML::Emitter e_;
  bool open_ = false;
};

}  // namespace

std::string to_yaml(const Scenario& s) {
  YamlOut y;
  const double d = 180.0 / M_PI;
  y.section("finger");
  y.vec("neutral_deg", s.finger.neutral_rad, d);
  y.vec("k0_nmm_per_rad", s.finger.k0_nmm_per_rad, 1);
  y.num("alpha_per_psi", s.finger.alpha_per_psi);
  y.vec("moment_arm_mm", s.finger.moment_arm_mm, 1);
  y.num("pressure_max_psi", s.finger.pressure_max_psi);
  y.num("tension_max_n", s.finger.tension_max_n);
  y.num("sigma", s.finger.sigma);
  y.section("goal");
  y.text("name", s.goal.name.empty() ? "goal" : s.goal.name);
  y.vec("angles_deg", s.goal.angles_rad, d);
  y.num("tolerance_deg", s.goal.tolerance_rad * d);
  y.section("problem");
  y.num("pressure_step_psi", s.problem.pressure_step_psi);
  y.num("tension_step_n", s.problem.tension_step_n);
  y.word("cost", to_string(s.problem.cost));
  y.num("gamma", s.problem.gamma);
  const PlannerParams& p = s.planner;
  y.section("planner");
  y.whole("iterations", static_cast<long long>(p.iterations));
  y.num("time_per_step_s", p.time_per_step_s);
  y.num("exploration", p.exploration);
  y.whole("tree_depth", static_cast<long long>(p.tree_depth));
  y.word("rollout", to_string(p.rollout));
  y.num("epsilon", p.epsilon);
  y.whole("rollout_depth", static_cast<long long>(p.rollout_depth));
  y.word("noise", to_string(p.noise));
  y.num("terminal_penalty_per_deg", p.terminal_penalty_per_deg);
  y.num("step_penalty_nmm", p.step_penalty_nmm);
  y.word("backup", to_string(p.backup));
  y.whole("step_cap", static_cast<long long>(p.step_cap));
  y.num("cutoff_s", p.cutoff_s);
  y.whole("seed", p.seed);
  y.num("offset_drift_deg", p.offset_drift_deg);
  y.flag("adapt_stiffness", p.adapt_stiffness);
  y.section("plant");
  // Absolute, so that the scenario as run loads from wherever it is written (a run folder).
  y.text("model", std::filesystem::absolute(s.plant.model_path).lexically_normal().string());
  y.flag("gravity", s.plant.gravity);
  y.num("fill_time_s", s.plant.fill_time_s);
  y.num("dwell_s", s.plant.dwell_s);
  y.num("settle_speed_rad_s", s.plant.settle_speed_rad_s);
  y.num("settle_hold_s", s.plant.settle_hold_s);
  y.word("noise", to_string(s.plant.noise));
  const RenderParams& rp = s.render;
  y.section("render");
  y.whole("width", static_cast<long long>(rp.width));
  y.whole("height", static_cast<long long>(rp.height));
  y.num("fps", rp.fps);
  y.whole("frames_per_step", static_cast<long long>(rp.frames_per_step));
  if (rp.camera_set) {
    y.vec("camera_lookat_m", rp.camera_lookat_m, 1);
    y.num("camera_distance_m", rp.camera_distance_m);
    y.num("camera_azimuth_deg", rp.camera_azimuth_deg);
    y.num("camera_elevation_deg", rp.camera_elevation_deg);
  }
  if (s.gripper.enabled) {
    const GripperParams& g = s.gripper;
    y.section("gripper");
    y.num("gap_mm", g.gap_mm);
    y.text("object", g.object);
    y.num("object_radius_mm", g.object_radius_mm);
    y.num("object_length_mm", g.object_length_mm);
    y.num("object_depth_mm", g.object_depth_mm);
    y.num("object_density", g.object_density);
    y.num("lift_mm", g.lift_mm);
    y.num("lift_time_s", g.lift_time_s);
    y.num("hold_s", g.hold_s);
    y.num("max_slip_mm", g.max_slip_mm);
  }
  return y.finish();
}

}  // namespace knuckle
