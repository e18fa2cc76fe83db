#include "knuckle/scenario/scenario.h"

#include "knuckle/scenario/geometry.h"


#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

#include "knuckle/io/csv.h"
#include "knuckle/io/files.h"

namespace knuckle {

ScenarioError::ScenarioError(const std::string& file, const std::string& key,
                             const std::string& what)
    : InputError(file, key.empty() ? "" : "key '" + key + "'", what), key_(key) {}

// ---- Enums: one name table each, for reading, writing and messages. ----

namespace {

template <class E>
using Names = std::vector<std::pair<E, const char*>>;

const Names<CostMode> kCostModes = {{CostMode::eq2, "eq2"}, {CostMode::positive_work, "positive_work"}};
const Names<RolloutPolicy> kRollouts = {
    {RolloutPolicy::greedy, "greedy"}, {RolloutPolicy::random, "random"}, {RolloutPolicy::epsilon_greedy, "epsilon_greedy"}};
const Names<Backup> kBackups = {{Backup::min, "min"}, {Backup::mean, "mean"}};
const Names<NoiseModel> kNoiseModels = {{NoiseModel::expected, "expected"}, {NoiseModel::sampled, "sampled"}};
const Names<PlantNoise> kPlantNoises = {{PlantNoise::per_action, "per_action"}, {PlantNoise::per_episode, "per_episode"}};
const Names<Medium> kMedia = {{Medium::water, "water"}, {Medium::air, "air"}};
const Names<EstimatorKind> kEstimators = {{EstimatorKind::automatic, "auto"}, {EstimatorKind::none, "none"},
                                          {EstimatorKind::offset, "offset"}, {EstimatorKind::fit, "fit"},
                                          {EstimatorKind::posterior, "posterior"}};
const Names<PlantSensors> kPlantSensors = {{PlantSensors::angles, "angles"},
                                           {PlantSensors::pressures, "pressures"},
                                           {PlantSensors::angles_and_pressures, "both"}};
const Names<BeliefModel> kBeliefModels = {
    {BeliefModel::automatic, "auto"}, {BeliefModel::eq1, "eq1"}, {BeliefModel::plant, "plant"}};
const Names<std::string> kGraspControls = {{"closed_loop", "closed_loop"}, {"open_loop", "open_loop"}};
const Names<std::string> kObjects = {{"ball", "ball"}, {"can", "can"}, {"box", "box"}, {"none", "none"}};

template <class E>
const char* name_of(const Names<E>& names, const E& e) {
  for (const auto& [v, n] : names)
    if (v == e) return n;
  return "?";
}

// "'a', 'b' or 'c'"
template <class E>
std::string choices(const Names<E>& names) {
  std::string t;
  for (size_t i = 0; i < names.size(); ++i)
    t += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + std::string("'") + names[i].second + "'";
  return t;
}

template <class E>
E parse_name(const Names<E>& names, const std::string& text, const std::string& file, const std::string& key) {
  for (const auto& [v, n] : names)
    if (text == n) return v;
  throw ScenarioError(file, key, "expected " + choices(names) + ", got '" + text + "'");
}

}  // namespace

const char* to_string(CostMode m) { return name_of(kCostModes, m); }
const char* to_string(RolloutPolicy p) { return name_of(kRollouts, p); }
const char* to_string(Backup b) { return name_of(kBackups, b); }
const char* to_string(NoiseModel m) { return name_of(kNoiseModels, m); }
const char* to_string(PlantNoise m) { return name_of(kPlantNoises, m); }
const char* to_string(Medium m) { return name_of(kMedia, m); }
const char* to_string(EstimatorKind k) { return name_of(kEstimators, k); }
const char* to_string(BeliefModel m) { return name_of(kBeliefModels, m); }
const char* to_string(PlantSensors s) { return name_of(kPlantSensors, s); }

Sensing plant_sensing(const PlantParams& p) {
  return Sensing{p.sensor_noise_deg, p.sensors, p.pressure_sensor_noise_psi, p.sealed_psi_per_deg};
}

double Sensing::reading_sd_deg() const {
  if (sensors == PlantSensors::angles || sealed_psi_per_deg <= 0) return angle_sd_deg;
  const double via_pressure = pressure_sd_psi / sealed_psi_per_deg;  // deg
  if (sensors == PlantSensors::pressures) return via_pressure;
  if (angle_sd_deg == 0 || via_pressure == 0) return 0;
  return 1 / std::sqrt(1 / (angle_sd_deg * angle_sd_deg) + 1 / (via_pressure * via_pressure));
}

CostMode parse_cost_mode(const std::string& text, const std::string& file, const std::string& key) {
  return parse_name(kCostModes, text, file, key);
}

std::string shortest_decimal(double v) {
  char b[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(b, sizeof b, "%.*g", digits, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return b;
}

namespace {

// Reads typed values out of one YAML document, naming the file and the dotted key on error.
// The first control character of a text value (tab excepted) as "0x01", or "" if it has none.
// Refused in every string the scenario holds, as they are in the file's bytes, whether they come
// from an escape ("\x01" in a double-quoted string), --set or the API.
// C1 controls (U+0080 to U+009F, UTF-8 0xc2 0x80 to 0x9f) too: a terminal may read U+009B as the
// start of an escape sequence.
std::string control_character(const std::string& v) {
  for (size_t i = 0; i < v.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(v[i]);
    char b[16] = "";
    if ((c < 0x20 && c != '\t') || c == 0x7f) std::snprintf(b, sizeof b, "0x%02x", c);
    else if (c == 0xc2 && i + 1 < v.size() && static_cast<unsigned char>(v[i + 1]) >= 0x80 &&
             static_cast<unsigned char>(v[i + 1]) <= 0x9f)
      std::snprintf(b, sizeof b, "U+%04X", static_cast<unsigned char>(v[i + 1]));
    if (b[0]) return b;
  }
  return "";
}

// Keys a scenario no longer takes, and what replaces each: a file or a --set that gives one is
// refused with this (docs/cli.md, "Retired keys").
const std::vector<std::pair<std::string, std::string>> kRetiredKeys = {
    {"planner.adapt_stiffness", "removed; use belief.estimator: fit"},
    {"planner.stiffness_posterior", "removed; use belief.estimator: posterior"},
    {"planner.posterior_under_episode_noise",
     "removed; use belief.estimator: auto (the posterior under per-episode error) or offset (the offset filter)"},
    {"planner.offset_under_action_noise", "removed; use belief.estimator: offset (followed under per-action noise too)"},
    {"planner.noise_aware_target", "moved; use experimental.noise_aware_target"},
    {"planner.root_particles", "moved; use experimental.root_particles"},
};

// What replaces a retired key ("section.name"), or nullptr if it was never retired.
const std::string* retired(const std::string& key) {
  for (const auto& [k, message] : kRetiredKeys)
    if (k == key) return &message;
  return nullptr;
}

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
        const std::string full = key.empty() ? k : key + "." + k;
        if (const std::string* message = retired(full)) {
          const size_t semicolon = message->find(';');  // "removed (line 35); use …"
          fail(full, message->substr(0, semicolon) + where(kv.first) + message->substr(semicolon));
        }
        std::string list;
        for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
        fail(key.empty() ? k : key + "." + k, "unknown key" + where(kv.first) + "; expected one of: " + list);
      }
    }
  }

  // A number or a flag is a plain scalar, as YAML types it: "150" (quoted) and !!str 150 are
  // strings, and taking them as numbers would hide a mistake in the file.
  static bool plain(const YAML::Node& n, const char* core_tag) {
    const std::string& t = n.Tag();
    return t == "?" || t == std::string("tag:yaml.org,2002:") + core_tag;
  }

  double number(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a number" + where(n));
    if (!plain(n, "float") && !plain(n, "int"))
      fail(key, "expected a number, got the string '" + n.Scalar() + "'" + where(n) +
                    " (quoted or tagged as a string; write the number bare)");
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(key, "expected a finite number, got '" + n.Scalar() + "'" + where(n));
      return v;
    } catch (const YAML::BadConversion&) {
      fail(key, "expected a number, got '" + n.Scalar() + "'" + where(n));
    }
  }

  // A whole number in [lo, hi] (|lo|, |hi| at most 9e15, where a double still holds every whole number).
  long long integer(const YAML::Node& n, const std::string& key, long long lo, long long hi, const std::string& range) const {
    const double v = number(n, key);
    if (v != std::floor(v) || v < static_cast<double>(lo) || v > static_cast<double>(hi))
      fail(key, "expected a whole number in " + range + ", got " + n.Scalar() + where(n));
    return static_cast<long long>(v);
  }

  // A string as YAML reads it, escapes decoded: control characters are refused here as they are
  // in the file's bytes ("\x01" in a double-quoted string is one), tab excepted.
  std::string text(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) fail(key, "expected a string" + where(n));
    const std::string& v = n.Scalar();
    if (const std::string c = control_character(v); !c.empty())
      fail(key, "holds the control character " + c + where(n) +
                    " (an escape in a quoted string?); expected text without control characters");
    return v;
  }

  // true/on or false/off, plain (a quoted "true" is a string).
  bool boolean(const YAML::Node& n, const std::string& key) const {
    const std::string v = text(n, key);
    if (plain(n, "bool")) {
      if (v == "true" || v == "on") return true;
      if (v == "false" || v == "off") return false;
    }
    fail(key, "expected true or false, got '" + v + "'" + where(n));
  }

  // A point in space (x, y, z).
  Eigen::Vector3d vec3(const YAML::Node& n, const std::string& key) const {
    if (!n.IsSequence() || n.size() != 3) fail(key, "expected a list of 3 numbers" + where(n));
    Eigen::Vector3d v;
    for (int j = 0; j < 3; ++j) v[j] = number(n[j], key + "[" + std::to_string(j) + "]");
    return v;
  }

  // One number per knuckle: a list of `count`, or with `one_for_all` a single number for every knuckle.
  Joints joints(const YAML::Node& n, const std::string& key, int count, bool one_for_all) const {
    if (one_for_all && n.IsScalar()) return Joints::Constant(count, number(n, key));
    if (!n.IsSequence() || static_cast<int>(n.size()) != count)
      fail(key, "expected a list of " + std::to_string(count) + " numbers, one per knuckle (finger.knuckles: " +
                    std::to_string(count) + ")" + (one_for_all ? ", or one number for every knuckle" : "") +
                    (n.IsSequence() ? ", got " + std::to_string(n.size()) : "") + where(n));
    Joints v(count);
    for (int j = 0; j < count; ++j) v[j] = number(n[j], key + "[" + std::to_string(j) + "]");
    return v;
  }

  // A list of numbers (a stiffness table's column), at least `min_size` of them.
  std::vector<double> numbers(const YAML::Node& n, const std::string& key, size_t min_size) const {
    if (!n.IsSequence() || n.size() < min_size)
      fail(key, "expected a list of at least " + std::to_string(min_size) + " numbers" + where(n));
    std::vector<double> v;
    for (size_t i = 0; i < n.size(); ++i) v.push_back(number(n[i], key + "[" + std::to_string(i) + "]"));
    return v;
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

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


std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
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
  void num(const char* key, double v) { e_ << YAML::Key << key << YAML::Value << shortest_decimal(v); }
  void whole(const char* key, long long v) { e_ << YAML::Key << key << YAML::Value << std::to_string(v); }
  void whole(const char* key, uint64_t v) { e_ << YAML::Key << key << YAML::Value << std::to_string(v); }
  void flag(const char* key, bool v) { e_ << YAML::Key << key << YAML::Value << (v ? "true" : "false"); }
  void word(const char* key, const char* v) { e_ << YAML::Key << key << YAML::Value << v; }
  void text(const char* key, const std::string& v) { e_ << YAML::Key << key << YAML::Value << YAML::DoubleQuoted << v; }
  template <class V>
  void vec(const char* key, const V& v, double scale) {
    e_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (Eigen::Index j = 0; j < v.size(); ++j) e_ << shortest_decimal(v[j] * scale);
    e_ << YAML::EndSeq;
  }
  void list(const char* key, const std::vector<double>& v) {
    e_ << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (double x : v) e_ << shortest_decimal(x);
    e_ << YAML::EndSeq;
  }
  YAML::Emitter& emitter() { return e_; }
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


// ---- The schema: every key of the file, declared once. ----
//
// A Key says where a setting lives, its type, its range (what it is and its unit, for the
// message) and whether it is written back. Reading, validation, the error messages and to_yaml
// all walk this one table, in its order; a new setting is one entry here plus its use.

struct Range {
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;
  std::string what = "a value", unit, note;  // "a stiffness", "N·mm/rad", " (a remark)"

  bool ok(double v) const { return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi); }
  std::string expected() const {
    std::string r = "expected " + what;
    if (std::isinf(hi)) r += std::string(lo_open ? " > " : " ≥ ") + num(lo);
    else if (!std::isinf(lo)) r += std::string(" in ") + (lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
    if (!unit.empty()) r += " " + unit;
    return r + note;
  }
};
constexpr double kInf = std::numeric_limits<double>::infinity();
Range above(double lo, std::string what, std::string unit = "") { return {lo, kInf, true, false, std::move(what), std::move(unit), ""}; }
Range at_least(double lo, std::string what, std::string unit = "") { return {lo, kInf, false, false, std::move(what), std::move(unit), ""}; }
Range within(double lo, double hi, std::string what, std::string unit = "") { return {lo, hi, false, false, std::move(what), std::move(unit), ""}; }
Range left_open(double lo, double hi, std::string what, std::string unit = "") {  // (lo, hi]
  return {lo, hi, true, false, std::move(what), std::move(unit), ""};
}
Range any() { return {}; }

template <class T>
using Ref = T& (*)(Scenario&);

struct Key {
  std::string section, name;
  std::function<void(const Reader&, const YAML::Node&, Scenario&, const std::string& key)> read;
  std::function<void(const Scenario&, const std::string& file, const std::string& key)> check;  // the range
  std::function<void(YamlOut&, const Scenario&)> write;
  // Called when the file leaves the key out (its section given): what the default needs then.
  std::function<void(Scenario&, const std::string& file, const std::string& key)> absent;
  bool required = false;
};

Key key_at(const char* section, const char* name) {
  Key k;
  k.section = section;
  k.name = name;
  return k;
}

void need(bool ok, const std::string& file, const std::string& key, const std::string& what) {
  if (!ok) throw ScenarioError(file, key, what);
}

// A number; `scale` converts the file's unit to the member's (degrees → radians).
Key number(const char* sec, const char* name, Ref<double> ref, Range range, double scale = 1) {
  Key k = key_at(sec, name);
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) { ref(s) = r.number(n, key) * scale; };
  k.check = [=](const Scenario& s, const std::string& file, const std::string& key) {
    const double v = ref(const_cast<Scenario&>(s)) / scale;
    need(range.ok(v), file, key, range.expected() + ", got " + num(v));
  };
  k.write = [=](YamlOut& y, const Scenario& s) { y.num(name, ref(const_cast<Scenario&>(s)) / scale); };
  return k;
}

// A number the scenario may leave unset: `ref` sets it (to its value when unset) before it is read,
// and it is checked and written only when set (`is_set`).
Key optional_number(const char* sec, const char* name, Ref<double> ref, bool (*is_set)(const Scenario&), Range range) {
  Key k = number(sec, name, ref, std::move(range));
  auto check = k.check;
  k.check = [check, is_set](const Scenario& s, const std::string& file, const std::string& key) {
    if (is_set(s)) check(s, file, key);
  };
  auto write = k.write;
  k.write = [write, is_set](YamlOut& y, const Scenario& s) {
    if (is_set(s)) write(y, s);
  };
  return k;
}

// Three coordinates of a point, each checked on its own (the key names the element).
Key point3(const char* sec, const char* name, Ref<Eigen::Vector3d> ref, Range range) {
  Key k = key_at(sec, name);
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) { ref(s) = r.vec3(n, key); };
  k.check = [=](const Scenario& s, const std::string& file, const std::string& key) {
    for (int j = 0; j < 3; ++j) {
      const double v = ref(const_cast<Scenario&>(s))[j];
      need(range.ok(v), file, key + "[" + std::to_string(j) + "]", range.expected() + ", got " + num(v));
    }
  };
  k.write = [=](YamlOut& y, const Scenario& s) { y.vec(name, ref(const_cast<Scenario&>(s)), 1); };
  return k;
}

// One number per knuckle, each checked on its own (the key names the element:
// finger.k0_nmm_per_rad[1]). The count is the finger's (finger.knuckles, read first). Left out of
// a file, the default stands if it has that count or is the same for every knuckle (then it is
// taken for each); otherwise the key is needed (the defaults describe the paper's 3 knuckles).
Key per_knuckle(const char* sec, const char* name, Ref<Joints> ref, Range range, double scale = 1,
                bool one_for_all = false) {
  Key k = key_at(sec, name);
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) {
    ref(s) = r.joints(n, key, s.finger.knuckles(), one_for_all) * scale;
  };
  k.absent = [=](Scenario& s, const std::string& file, const std::string& key) {
    Joints& v = ref(s);
    const int n = s.finger.knuckles();
    if (v.size() == n) return;
    if (v.size() > 0 && (v.array() == v[0]).all()) {
      v = Joints::Constant(n, v[0]);
      return;
    }
    throw ScenarioError(file, key, "missing; expected a list of " + std::to_string(n) + " numbers, one per knuckle " +
                                       "(finger.knuckles: " + std::to_string(n) + "; the default is the paper's 3)");
  };
  k.check = [=](const Scenario& s, const std::string& file, const std::string& key) {
    const Joints& v = ref(const_cast<Scenario&>(s));
    need(v.size() == s.finger.knuckles(), file, key,
         "expected " + std::to_string(s.finger.knuckles()) + " numbers, one per knuckle (finger.knuckles), got " +
             std::to_string(v.size()));
    for (int j = 0; j < v.size(); ++j)
      need(range.ok(v[j] / scale), file, key + "[" + std::to_string(j) + "]", range.expected() + ", got " + num(v[j] / scale));
  };
  // Divided, as read values were multiplied: deg → rad → deg is then exact more often.
  k.write = [=](YamlOut& y, const Scenario& s) { y.vec(name, ref(const_cast<Scenario&>(s)) / scale, 1); };
  return k;
}

// A measured stiffness table from a CSV file: columns p_psi and k_nmm_per_rad, optionally sigma.
StiffnessTable read_table_csv(const std::string& path, const std::string& written, const std::string& key) {
  const CsvTable t(read_text_file(path, kMaxScenarioBytes, "a stiffness table (CSV: p_psi,k_nmm_per_rad[,sigma])"), path);
  const std::string expected = "the columns p_psi and k_nmm_per_rad (and optionally sigma), one row per bench pressure";
  const size_t cp = t.column("p_psi", expected), ck = t.column("k_nmm_per_rad", expected);
  const bool with_sigma = t.has("sigma");
  StiffnessTable m;
  m.csv = written;
  for (size_t i = 0; i < t.rows(); ++i) {
    m.p_psi.push_back(t.number(i, cp));
    m.k_nmm_per_rad.push_back(t.number(i, ck));
    if (with_sigma) m.sigma.push_back(t.number(i, t.column("sigma", expected)));
  }
  if (m.p_psi.size() < 2) throw ScenarioError(path, key, "expected at least 2 rows of a stiffness table, got " + std::to_string(m.p_psi.size()));
  return m;
}

// finger.stiffness_maps: one entry per knuckle, "linear" (K0 (1 + α P) from the keys above) or a
// measured table, inline ({p_psi: […], k_nmm_per_rad: […], sigma: …, interp: linear | monotone})
// or from a CSV file ({csv: file, interp: …, sigma: …}, relative to the scenario's folder).
Key stiffness_maps() {
  Key k = key_at("finger", "stiffness_maps");
  k.read = [](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) {
    const int count = s.finger.knuckles();
    if (!n.IsSequence() || static_cast<int>(n.size()) != count)
      r.fail(key, "expected a list of " + std::to_string(count) + " maps, one per knuckle (finger.knuckles: " +
                      std::to_string(count) + "), each 'linear' or a table" + r.where(n));
    s.finger.tables.assign(count, StiffnessTable{});
    for (int j = 0; j < count; ++j) {
      const std::string kj = key + "[" + std::to_string(j) + "]";
      const YAML::Node e = n[j];
      if (e.IsScalar()) {
        if (r.text(e, kj) != "linear") r.fail(kj, "expected 'linear' or a table mapping, got '" + e.Scalar() + "'" + r.where(e));
        continue;
      }
      r.check_map(e, kj, {"p_psi", "k_nmm_per_rad", "sigma", "interp", "csv"});
      StiffnessTable& m = s.finger.tables[j];
      if (e["csv"]) {
        if (e["p_psi"] || e["k_nmm_per_rad"]) r.fail(kj, "gives both csv and the table's columns; expected one of them");
        const std::string written = r.text(e["csv"], kj + ".csv");
        const std::string path = written.rfind('/', 0) == 0 ? written : folder_of(s.source) + written;
        m = read_table_csv(path, written, kj + ".csv");
      } else {
        if (!e["p_psi"] || !e["k_nmm_per_rad"]) r.fail(kj, "expected p_psi and k_nmm_per_rad (or csv: a file)" + r.where(e));
        m.p_psi = r.numbers(e["p_psi"], kj + ".p_psi", 2);
        m.k_nmm_per_rad = r.numbers(e["k_nmm_per_rad"], kj + ".k_nmm_per_rad", 2);
      }
      if (e["sigma"]) {
        if (!m.sigma.empty()) r.fail(kj + ".sigma", "given in the CSV and here; expected one of them");
        m.sigma = e["sigma"].IsScalar() ? std::vector<double>{r.number(e["sigma"], kj + ".sigma")}
                                        : r.numbers(e["sigma"], kj + ".sigma", 1);
      }
      if (e["interp"]) {
        const std::string how = r.text(e["interp"], kj + ".interp");
        if (how != "linear" && how != "monotone") r.fail(kj + ".interp", "expected 'linear' or 'monotone', got '" + how + "'");
        m.monotone_spline = how == "monotone";
      }
    }
  };
  k.absent = [](Scenario& s, const std::string&, const std::string&) { s.finger.tables.assign(s.finger.knuckles(), StiffnessTable{}); };
  k.check = [](const Scenario& s, const std::string& file, const std::string& key) {
    const FingerParams& f = s.finger;
    need(static_cast<int>(f.tables.size()) == f.knuckles(), file, key,
         "expected " + std::to_string(f.knuckles()) + " maps, one per knuckle, got " + std::to_string(f.tables.size()));
    for (int j = 0; j < f.knuckles(); ++j) {
      const StiffnessTable& m = f.tables[j];
      if (m.empty()) continue;
      const std::string kj = key + "[" + std::to_string(j) + "]";
      const size_t n = m.p_psi.size();
      need(n >= 2 && m.k_nmm_per_rad.size() == n, file, kj + ".k_nmm_per_rad",
           "expected as many stiffnesses as pressures (" + std::to_string(n) + ", at least 2), got " + std::to_string(m.k_nmm_per_rad.size()));
      need(m.p_psi[0] == 0, file, kj + ".p_psi", "expected the table to start at 0 psi, got " + num(m.p_psi[0]));
      for (size_t i = 1; i < n; ++i)
        need(m.p_psi[i] > m.p_psi[i - 1], file, kj + ".p_psi[" + std::to_string(i) + "]",
             "expected pressures strictly increasing, got " + num(m.p_psi[i]) + " after " + num(m.p_psi[i - 1]));
      need(m.p_psi[n - 1] >= f.pressure_max_psi[j] - 1e-12, file, kj + ".p_psi",
           "expected the table to reach finger.pressure_max_psi (" + num(f.pressure_max_psi[j]) + " psi), got " +
               num(m.p_psi[n - 1]) + " psi at most (knuckle does not extrapolate a measured map)");
      for (size_t i = 0; i < n; ++i) {
        need(m.k_nmm_per_rad[i] > 0, file, kj + ".k_nmm_per_rad[" + std::to_string(i) + "]",
             "expected a stiffness > 0 N·mm/rad, got " + num(m.k_nmm_per_rad[i]));
        if (i > 0)
          need(m.k_nmm_per_rad[i] >= m.k_nmm_per_rad[i - 1], file, kj + ".k_nmm_per_rad[" + std::to_string(i) + "]",
               "expected a stiffness that does not fall as the pressure rises (monotone), got " + num(m.k_nmm_per_rad[i]) +
                   " after " + num(m.k_nmm_per_rad[i - 1]) + " N·mm/rad");
      }
      need(m.sigma.empty() || m.sigma.size() == 1 || m.sigma.size() == n, file, kj + ".sigma",
           "expected one σ for the knuckle or one per point (" + std::to_string(n) + "), got " + std::to_string(m.sigma.size()));
      for (size_t i = 0; i < m.sigma.size(); ++i)
        need(m.sigma[i] >= 0 && m.sigma[i] <= 0.5, file, kj + ".sigma", "expected σ in [0, 0.5] (a fraction of K), got " + num(m.sigma[i]));
    }
  };
  k.write = [](YamlOut& y, const Scenario& s) {
    bool any = false;
    for (const StiffnessTable& m : s.finger.tables) any = any || !m.empty();
    if (!any) return;
    YAML::Emitter& e = y.emitter();
    e << YAML::Key << "stiffness_maps" << YAML::Value << YAML::BeginSeq;
    for (const StiffnessTable& m : s.finger.tables) {
      if (m.empty()) {
        e << "linear";
        continue;
      }
      // Inline, whatever it was read from: a run folder's scenario must load wherever it is.
      e << YAML::Flow << YAML::BeginMap;
      auto list = [&](const char* name, const std::vector<double>& v) {
        e << YAML::Key << name << YAML::Value << YAML::Flow << YAML::BeginSeq;
        for (double x : v) e << shortest_decimal(x);
        e << YAML::EndSeq;
      };
      list("p_psi", m.p_psi);
      list("k_nmm_per_rad", m.k_nmm_per_rad);
      if (!m.sigma.empty()) list("sigma", m.sigma);
      e << YAML::Key << "interp" << YAML::Value << (m.monotone_spline ? "monotone" : "linear") << YAML::EndMap;
    }
    e << YAML::EndSeq;
  };
  return k;
}

// The knuckle count. Read before every per-knuckle key, so it sizes them; the neutral pose's
// vector carries it until finger.neutral_deg is read (which must have as many angles).
Key knuckle_count() {
  Key k = key_at("finger", "knuckles");
  const std::string range = "[1, " + std::to_string(kMaxKnuckles) + "]";
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) {
    const int count = static_cast<int>(r.integer(n, key, 1, kMaxKnuckles, range));
    if (count != s.finger.knuckles()) s.finger.neutral_rad = Joints::Zero(count);
  };
  k.check = [=](const Scenario& s, const std::string& file, const std::string& key) {
    const int c = s.finger.knuckles();
    need(c >= 1 && c <= kMaxKnuckles, file, key, "expected a whole number in " + range + ", got " + std::to_string(c));
  };
  k.write = [](YamlOut& y, const Scenario& s) { y.whole("knuckles", static_cast<long long>(s.finger.knuckles())); };
  return k;
}

// A whole number, its range checked as it is read (it must fit its type).
template <class T>
Key whole(const char* sec, const char* name, Ref<T> ref, long long lo, long long hi) {
  Key k = key_at(sec, name);
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) {
    ref(s) = static_cast<T>(
        r.integer(n, key, lo, hi, "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]"));
  };
  k.check = [=](const Scenario& s, const std::string& file, const std::string& key) {
    const long long v = static_cast<long long>(ref(const_cast<Scenario&>(s)));
    need(v >= lo && v <= hi, file, key,
         "expected a whole number in [" + num(static_cast<double>(lo)) + ", " + num(static_cast<double>(hi)) + "], got " +
             std::to_string(v));
  };
  k.write = [=](YamlOut& y, const Scenario& s) {
    y.whole(name, static_cast<long long>(ref(const_cast<Scenario&>(s))));
  };
  return k;
}

Key flag(const char* sec, const char* name, Ref<bool> ref) {
  Key k = key_at(sec, name);
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) {
    ref(s) = r.boolean(n, key);
  };
  k.write = [=](YamlOut& y, const Scenario& s) { y.flag(name, ref(const_cast<Scenario&>(s))); };
  return k;
}

Key text(const char* sec, const char* name, Ref<std::string> ref) {
  Key k = key_at(sec, name);
  k.read = [=](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) { ref(s) = r.text(n, key); };
  k.check = [=](const Scenario& s, const std::string& file, const std::string& key) {
    const std::string c = control_character(ref(const_cast<Scenario&>(s)));
    need(c.empty(), file, key, "holds the control character " + c + "; expected text without control characters");
  };
  k.write = [=](YamlOut& y, const Scenario& s) { y.text(name, ref(const_cast<Scenario&>(s))); };
  return k;
}

template <class E>
Key choice(const char* sec, const char* name, std::type_identity_t<Ref<E>> ref, const Names<E>& names) {
  Key k = key_at(sec, name);
  k.read = [=, &names](const Reader& r, const YAML::Node& n, Scenario& s, const std::string& key) {
    ref(s) = parse_name(names, r.text(n, key), r.file(), key);
  };
  k.write = [=, &names](YamlOut& y, const Scenario& s) { y.text(name, name_of(names, ref(const_cast<Scenario&>(s)))); };
  return k;
}

Key required(Key k) {
  k.required = true;
  return k;
}

#define KREF(T, member) [](Scenario& s) -> T& { return s.member; }
constexpr double kDeg = M_PI / 180.0;

// The sections in the file's order.
const std::vector<std::string> kSections = {"finger",  "goal",    "problem", "planner",     "plant",
                                            "render", "gripper", "belief",  "experimental"};

const std::vector<Key>& schema() {
  static const std::vector<Key> keys = [] {
    std::vector<Key> v;
    // finger: docs/DESIGN.md §1
    v.push_back(knuckle_count());
    v.push_back(required(per_knuckle("finger", "neutral_deg", KREF(Joints, finger.neutral_rad), within(-180, 180, "an angle", "deg"), kDeg)));
    v.push_back(per_knuckle("finger", "k0_nmm_per_rad", KREF(Joints, finger.k0_nmm_per_rad), above(0, "a stiffness", "N·mm/rad"), 1, true));
    v.push_back(per_knuckle("finger", "alpha_per_psi", KREF(Joints, finger.alpha_per_psi), at_least(0, "a gain", "1/psi"), 1, true));
    v.push_back(stiffness_maps());
    v.push_back(per_knuckle("finger", "moment_arm_mm", KREF(Joints, finger.moment_arm_mm), above(0, "a moment arm", "mm"), 1, true));
    v.push_back(per_knuckle("finger", "link_length_mm", KREF(Joints, finger.link_length_mm), within(1, 500, "a link length", "mm")));
    v.push_back(per_knuckle("finger", "link_radius_mm", KREF(Joints, finger.link_radius_mm), within(0.5, 50, "a link radius", "mm")));
    v.push_back(per_knuckle("finger", "range_min_deg", KREF(Joints, finger.range_min_rad), within(-90, 0, "a joint limit", "deg"), kDeg, true));
    v.push_back(per_knuckle("finger", "range_max_deg", KREF(Joints, finger.range_max_rad), within(10, 179, "a joint limit", "deg"), kDeg, true));
    Range pmax{0, 5, true, false, "a limit", "psi", " (5 psi is the knuckle's hard limit)"};
    v.push_back(per_knuckle("finger", "pressure_max_psi", KREF(Joints, finger.pressure_max_psi), pmax, 1, true));
    v.push_back(number("finger", "tension_max_n", KREF(double, finger.tension_max_n), above(0, "a tension", "N")));
    v.push_back(number("finger", "sigma", KREF(double, finger.sigma), within(0, 0.5, "a fraction of the ideal stiffness")));
    // goal: §2
    v.push_back(text("goal", "name", KREF(std::string, goal.name)));
    v.push_back(required(per_knuckle("goal", "angles_deg", KREF(Joints, goal.angles_rad), within(-180, 180, "an angle", "deg"), kDeg)));
    const Range tol = left_open(0, 45, "a tolerance", "deg");
    v.push_back(number("goal", "tolerance_deg", KREF(double, goal.tolerance_rad), tol, kDeg));
    // problem: §2 (the steps' ranges depend on the limits: validate())
    v.push_back(number("problem", "pressure_step_psi", KREF(double, problem.pressure_step_psi), any()));
    v.push_back(number("problem", "tension_step_n", KREF(double, problem.tension_step_n), any()));
    v.push_back(choice("problem", "cost", KREF(CostMode, problem.cost), kCostModes));
    v.push_back(number("problem", "gamma", KREF(double, problem.gamma), at_least(0, "γ", "N·mm/psi²")));
    // planner: the MCTS's settings (mcts_settings.h), then the loop's
    v.push_back(whole<int>("planner", "iterations", KREF(int, planner.mcts.iterations), 0, 100000000));
    v.push_back(number("planner", "time_per_step_s", KREF(double, planner.mcts.time_budget_s), at_least(0, "seconds")));
    v.push_back(number("planner", "exploration", KREF(double, planner.mcts.exploration), at_least(0, "C", "N·mm")));
    v.push_back(whole<int>("planner", "tree_depth", KREF(int, planner.mcts.tree_depth), 1, 100000000));
    v.push_back(choice("planner", "rollout", KREF(RolloutPolicy, planner.mcts.rollout), kRollouts));
    v.push_back(number("planner", "epsilon", KREF(double, planner.mcts.epsilon), within(0, 1, "a probability")));
    v.push_back(whole<int>("planner", "rollout_depth", KREF(int, planner.mcts.rollout_depth), 0, 100000000));
    v.push_back(choice("planner", "noise", KREF(NoiseModel, planner.mcts.noise), kNoiseModels));
    v.push_back(number("planner", "terminal_penalty_per_deg", KREF(double, planner.terminal_penalty_per_deg), at_least(0, "a penalty", "N·mm/deg")));
    v.push_back(number("planner", "step_penalty_nmm", KREF(double, planner.step_penalty_nmm), at_least(0, "a penalty", "N·mm")));
    v.push_back(flag("planner", "expected_step_costs", KREF(bool, planner.expected_step_costs)));
    v.push_back(choice("planner", "backup", KREF(Backup, planner.mcts.backup), kBackups));
    v.push_back(whole<int>("planner", "step_cap", KREF(int, planner.step_cap), 1, 100000000));
    v.push_back(number("planner", "cutoff_s", KREF(double, planner.cutoff_s), above(0, "a cut-off", "s")));
    v.push_back(whole<uint64_t>("planner", "seed", KREF(uint64_t, planner.seed), 0, kMaxSeed));
    v.push_back(number("planner", "offset_drift_deg", KREF(double, planner.offset_drift_deg), within(0, 90, "a drift", "deg per step")));
    v.push_back(number("planner", "probe_sd", KREF(double, planner.probe_sd), within(0, 1, "a standard deviation of the stiffness factor")));
    v.push_back(number("planner", "probe_tension_n", KREF(double, planner.probe_tension_n), at_least(0, "a tension", "N")));
    v.push_back(number("planner", "undo_surprise_deg", KREF(double, planner.undo_surprise_deg), within(0, 90, "an angle", "deg")));
    v.push_back(number("planner", "release_margin", KREF(double, planner.release_margin), within(0, 100, "a multiple of a re-raise's cost")));
    // plant: §3. The model is written back absolute, so that a run folder's scenario loads from
    // wherever it is.
    Key model = text("plant", "model", KREF(std::string, plant.model));
    model.write = [](YamlOut& y, const Scenario& s) {
      y.text("model", s.plant.model == "generated"
                          ? std::string("generated")
                          : std::filesystem::absolute(s.plant.model_path).lexically_normal().string());
    };
    v.push_back(model);
    v.push_back(flag("plant", "gravity", KREF(bool, plant.gravity)));
    // The filter's activation is integrated by explicit Euler: its time constant must stay well
    // above the model's 1 ms step (docs/DESIGN.md §3).
    Range fill{0.005, 10, false, false, "a time constant", "s", " (well above the 1 ms step)"};
    v.push_back(number("plant", "fill_time_s", KREF(double, plant.fill_time_s), fill));
    v.push_back(number("plant", "dwell_s", KREF(double, plant.dwell_s), left_open(0, 60, "a dwell cap", "s")));
    v.push_back(number("plant", "settle_speed_rad_s", KREF(double, plant.settle_speed_rad_s), above(0, "a speed", "rad/s")));
    v.push_back(number("plant", "settle_hold_s", KREF(double, plant.settle_hold_s), any()));  // < dwell_s: validate()
    v.push_back(choice("plant", "noise", KREF(PlantNoise, plant.noise), kPlantNoises));
    v.push_back(choice("plant", "medium", KREF(Medium, plant.medium), kMedia));
    // Beyond these the explicit 1 ms step would no longer be far inside stability (DESIGN §3).
    v.push_back(number("plant", "stiffening_at_90deg", KREF(double, plant.stiffening_at_90deg),
                       within(0, 2, "a fractional stiffness rise", "")));
    v.push_back(number("plant", "sealed_psi_per_deg", KREF(double, plant.sealed_psi_per_deg),
                       within(0, 0.1, "a pressure rise", "psi/deg")));
    v.push_back(number("plant", "sensor_noise_deg", KREF(double, plant.sensor_noise_deg),
                       within(0, 10, "an encoder noise (standard deviation)", "deg")));
    // Written only when not the default: a scenario that leaves them out is written as it was read.
    Key sensors = choice("plant", "sensors", KREF(PlantSensors, plant.sensors), kPlantSensors);
    auto write_sensors = sensors.write;
    sensors.write = [write_sensors](YamlOut& y, const Scenario& s) {
      if (s.plant.sensors != PlantSensors::angles) write_sensors(y, s);
    };
    v.push_back(sensors);
    Key pressure_noise = number("plant", "pressure_sensor_noise_psi", KREF(double, plant.pressure_sensor_noise_psi),
                                within(0, 1, "a pressure reading's noise (standard deviation)", "psi"));
    auto write_pressure_noise = pressure_noise.write;
    pressure_noise.write = [write_pressure_noise](YamlOut& y, const Scenario& s) {
      if (s.plant.sensors != PlantSensors::angles) write_pressure_noise(y, s);
    };
    v.push_back(pressure_noise);
    // render: how episodes are drawn; a camera key leaves the model's default view.
    v.push_back(whole<int>("render", "width", KREF(int, render.width), kMinPixels, kMaxPixels));
    v.push_back(whole<int>("render", "height", KREF(int, render.height), kMinPixels, kMaxPixels));
    v.push_back(number("render", "fps", KREF(double, render.fps), left_open(0, kMaxFps, "a frame rate", "")));
    v.push_back(whole<int>("render", "frames_per_step", KREF(int, render.frames_per_step), 1, kMaxFramesPerStep));
    // A camera key sets the camera, starting from the finger's default view; unset, it is the model's.
    auto cam = [](Scenario& s) -> CameraSettings& {
      if (!s.render.camera) s.render.camera = CameraSettings{};
      return *s.render.camera;
    };
    static Ref<CameraSettings> camera_ref = +cam;
    std::vector<Key> camera = {
        point3("render", "camera_lookat_m", [](Scenario& s) -> Eigen::Vector3d& { return camera_ref(s).lookat; }, any()),
        number("render", "camera_distance_m", [](Scenario& s) -> double& { return camera_ref(s).distance_m; },
               above(0, "a distance", "m")),
        number("render", "camera_azimuth_deg", [](Scenario& s) -> double& { return camera_ref(s).azimuth_deg; }, any()),
        number("render", "camera_elevation_deg", [](Scenario& s) -> double& { return camera_ref(s).elevation_deg; }, any())};
    for (Key& c : camera) {  // checked and written only when set
      auto check = c.check;
      c.check = [check](const Scenario& s, const std::string& file, const std::string& key) {
        if (s.render.camera) check(s, file, key);
      };
      auto write = c.write;
      c.write = [write](YamlOut& y, const Scenario& s) {
        if (s.render.camera) write(y, s);
      };
      v.push_back(c);
    }
    // gripper: the paper's two fingers; the section's presence turns it on.
    v.push_back(number("gripper", "gap_mm", KREF(double, gripper.gap_mm), within(20, 200, "a gap", "mm")));
    v.push_back(choice("gripper", "object", KREF(std::string, gripper.object), kObjects));
    v.push_back(number("gripper", "object_radius_mm", KREF(double, gripper.object_radius_mm), within(2, 80, "a radius", "mm")));
    v.push_back(number("gripper", "object_length_mm", KREF(double, gripper.object_length_mm), within(5, 200, "a length", "mm")));
    v.push_back(choice("gripper", "control", KREF(std::string, gripper.control), kGraspControls));
    v.push_back(flag("gripper", "touch_sensors", KREF(bool, gripper.touch_sensors)));
    Key try_anyway = flag("gripper", "try_anyway", KREF(bool, gripper.try_anyway));
    auto write_try = try_anyway.write;
    try_anyway.write = [write_try](YamlOut& y, const Scenario& s) {  // written when set
      if (s.gripper.try_anyway) write_try(y, s);
    };
    v.push_back(try_anyway);
    v.push_back(number("gripper", "hold_margin", KREF(double, gripper.hold_margin), within(1, 100, "a safety factor on the weight")));
    v.push_back(number("gripper", "object_offset_mm", KREF(double, gripper.object_offset_mm), within(-60, 60, "an offset", "mm")));
    v.push_back(number("gripper", "friction", KREF(double, gripper.friction), within(0, 5, "a friction coefficient", "")));
    v.push_back(number("gripper", "object_depth_mm", KREF(double, gripper.object_depth_mm), within(0, 200, "a depth", "mm")));
    v.push_back(number("gripper", "object_density", KREF(double, gripper.object_density), left_open(0, 20000, "a density", "kg/m³")));
    v.push_back(number("gripper", "lift_mm", KREF(double, gripper.lift_mm), within(0, 140, "a lift", "mm")));
    v.push_back(number("gripper", "lift_time_s", KREF(double, gripper.lift_time_s), left_open(0, 30, "a time", "s")));
    v.push_back(number("gripper", "hold_s", KREF(double, gripper.hold_s), within(0, 30, "a time", "s")));
    v.push_back(number("gripper", "max_slip_mm", KREF(double, gripper.max_slip_mm), above(0, "a slip", "mm")));
    // belief: what the planner assumes where it differs from the nominal model (scenario.h).
    v.push_back(optional_number("belief", "sigma", [](Scenario& s) -> double& {
      if (!s.belief.sigma) s.belief.sigma = s.finger.sigma;
      return *s.belief.sigma;
    }, [](const Scenario& s) { return s.belief.sigma.has_value(); }, within(0, 0.5, "a fraction of the ideal stiffness")));
    v.push_back(choice("belief", "estimator", KREF(EstimatorKind, belief.estimator), kEstimators));
    Key belief_model = choice("belief", "model", KREF(BeliefModel, belief.model), kBeliefModels);
    auto write_model = belief_model.write;
    belief_model.write = [write_model](YamlOut& y, const Scenario& s) {  // written when not the default
      if (s.belief.model != BeliefModel::automatic) write_model(y, s);
    };
    v.push_back(belief_model);
    v.push_back(optional_number("belief", "aim_inside_sd", [](Scenario& s) -> double& {
      if (!s.belief.aim_inside_sd) s.belief.aim_inside_sd = 1.0;
      return *s.belief.aim_inside_sd;
    }, [](const Scenario& s) { return s.belief.aim_inside_sd.has_value(); },
                                within(0, 5, "a number of the angle estimate's standard deviations", "")));
    // experimental: planner settings measured and not kept (docs/uncertainty.md); the shipped
    // scenarios omit the section.
    v.push_back(flag("experimental", "noise_aware_target", KREF(bool, planner.experimental.noise_aware_target)));
    v.push_back(whole<int>("experimental", "root_particles", KREF(int, planner.experimental.root_particles), 0,
                           kMaxRootParticles));
    return v;
  }();
  return keys;
}
#undef KREF

// Whether a section is checked and written: the gripper's when it is on, the experimental one when
// it sets anything.
bool section_applies(const Scenario& s, const std::string& section) {
  if (section == "experimental")
    return s.planner.experimental.noise_aware_target || s.planner.experimental.root_particles != 0;
  return section != "gripper" || s.gripper.enabled;
}

}  // namespace

namespace {

// YAML is UTF-8 text: control characters other than tab and line breaks are not allowed in it,
// yaml-cpp takes minutes and gigabytes over some binary inputs, and its emitter cannot write back
// a name that is not UTF-8 as it was read (both found by tests/fuzz/). One document only.
YAML::Node load_one_document(const Reader& r, const std::string& key, const std::string& text, const std::string& expected) {
  for (size_t i = 0, line = 1; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    const std::string at = "byte " + std::to_string(i + 1) + " (line " + std::to_string(line) + ")";
    if (c == '\n') ++line;
    if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f) {
      char b[16];
      std::snprintf(b, sizeof b, "0x%02x", c);
      r.fail(key, "not a text file: " + at + " is the control character " + b + "; expected " + expected);
    }
    const size_t n = utf8_length(text, i);
    if (n == 0) r.fail(key, "not UTF-8 text: " + at + " starts no valid UTF-8 character; expected " + expected);
    if (n == 2 && c == 0xc2 && static_cast<unsigned char>(text[i + 1]) <= 0x9f)
      r.fail(key, "not a text file: " + at + " is the control character " + control_character(text.substr(i, 2)) +
                      "; expected " + expected);
    i += n;
  }
  try {
    // Count the documents without building them, and stop at two: YAML::LoadAll loops forever
    // on some malformed input (found by tests/fuzz/).
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentCounter counter;
    int docs = 0;
    while (docs < 2 && parser.HandleNextDocument(counter)) ++docs;
    if (docs > 1) r.fail(key, "holds more than one YAML document (separated by '---'); expected one");
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    r.fail(key, "not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + "); expected " + expected);
  }
}

std::string settings_text(const std::vector<Setting>& settings) {
  std::string t;
  for (const Setting& set : settings) t += (t.empty() ? "" : ", ") + set.key + "=" + set.yaml;
  return t;
}

}  // namespace

Scenario parse_scenario(const std::string& yaml_text, const std::string& source, const std::vector<Setting>& settings) {
  Reader r(source);
  YAML::Node root = load_one_document(r, "", yaml_text, "a scenario YAML file");
  Scenario s;
  s.source = source;
  if (!root || root.IsNull()) r.fail("", "empty file; expected a mapping with finger, goal, problem, planner");
  r.check_map(root, "", std::set<std::string>(kSections.begin(), kSections.end()));
  // Settings replace (or add) keys of the file before anything is read, so each is checked by
  // the same schema; an error in one names it.
  for (const Setting& set : settings) {
    const Reader by(source + " with the setting " + set.key + "=" + set.yaml);
    const size_t dot = set.key.find('.');
    const std::string section = set.key.substr(0, dot), name = dot == std::string::npos ? "" : set.key.substr(dot + 1);
    bool known = false;
    for (const Key& k : schema()) known = known || (k.section == section && k.name == name);
    if (const std::string* message = retired(set.key); message && !known) by.fail(set.key, *message);
    if (!known) {  // the keys of its section, or the sections
      std::string list;
      for (const Key& k : schema())
        if (k.section == section) list += (list.empty() ? "" : ", ") + k.section + "." + k.name;
      if (list.empty())
        for (const std::string& sec : kSections) list += (list.empty() ? "" : ", ") + sec + ".…";
      by.fail(set.key, "unknown key; expected section.name, one of: " + list);
    }
    const YAML::Node value = load_one_document(by, set.key, set.yaml, "a YAML value");
    if (root[section] && !root[section].IsMap()) r.check_map(root[section], section, {});
    root[section][name] = value;
  }
  for (const std::string& section : kSections) {
    const YAML::Node n = root[section];
    std::set<std::string> known;
    for (const Key& k : schema())
      if (k.section == section) known.insert(k.name);
    if (!n) {
      for (const Key& k : schema())
        if (k.section == section && k.required) r.fail(section, "missing section; expected the " + section + " parameters");
      continue;
    }
    r.check_map(n, section, known);
    if (section == "gripper") s.gripper.enabled = true;
    for (const Key& k : schema()) {
      if (k.section != section) continue;
      const std::string key = section + "." + k.name;
      const Setting* set = nullptr;  // the last setting of this key wins, as on a command line
      for (const Setting& t : settings)
        if (t.key == key) set = &t;
      const Reader by(set ? source + " with the setting " + set->key + "=" + set->yaml : source);
      if (n[k.name]) k.read(by, n[k.name], s, key);
      else if (k.required)
        r.fail(key, "missing; expected a list of " + std::to_string(s.finger.knuckles()) + " angles in degrees");
      else if (k.absent) k.absent(s, source, key);
    }
  }
  derive_table_parameters(s.finger);
  s.plant.model_path = s.plant.model == "generated"           ? ""
                       : s.plant.model.rfind('/', 0) == 0 ? s.plant.model
                                                          : folder_of(source) + s.plant.model;
  try {
    validate(s);
  } catch (const ScenarioError& e) {
    // A bad value that a setting gave: name the setting (the last of a key is the one read); a
    // range that settings broke through another key: name them all.
    for (auto it = settings.rbegin(); it != settings.rend(); ++it)
      if (e.key().rfind(it->key, 0) == 0) throw ScenarioError(source + " with the setting " + it->key + "=" + it->yaml, e.key(), e.detail());
    if (!settings.empty()) throw ScenarioError(source + " with the settings " + settings_text(settings), e.key(), e.detail());
    throw;
  }
  return s;
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(read_text_file(path, kMaxScenarioBytes, "a scenario YAML file"), path);
}

Scenario load_scenario(const std::string& path, const std::vector<Setting>& settings) {
  return parse_scenario(read_text_file(path, kMaxScenarioBytes, "a scenario YAML file"), path, settings);
}

double lattice_states(const Scenario& s) {
  double states = std::floor(s.finger.tension_max_n / s.problem.tension_step_n + 1e-9) + 1;
  for (int j = 0; j < s.finger.pressure_max_psi.size(); ++j)
    states *= std::floor(s.finger.pressure_max_psi[j] / s.problem.pressure_step_psi + 1e-9) + 1;
  return states;
}

void derive_table_parameters(FingerParams& f) {
  for (int j = 0; j < static_cast<int>(f.tables.size()) && j < f.knuckles(); ++j) {
    const StiffnessTable& m = f.tables[j];
    if (m.empty() || m.k_nmm_per_rad.empty() || m.p_psi.back() <= 0) continue;
    f.k0_nmm_per_rad[j] = m.k_nmm_per_rad.front();
    f.alpha_per_psi[j] = (m.k_nmm_per_rad.back() / m.k_nmm_per_rad.front() - 1.0) / m.p_psi.back();
  }
}

void validate(const Scenario& s) {
  const std::string& f = s.source;
  // Every key's own range, from the schema.
  for (const Key& k : schema())
    if (k.check && section_applies(s, k.section)) k.check(s, f, k.section + "." + k.name);
  // The ranges that depend on other keys.
  const FingerParams& fp = s.finger;
  const ProblemParams& pp = s.problem;
  need(!s.plant.model.empty(), f, "plant.model", "expected the path of an MJCF file");
  need(!s.belief.aim_inside_sd || !s.gripper.enabled, f, "belief.aim_inside_sd",
       "the gripper's fingers judge their approach on their readings; expected no belief.aim_inside_sd with a gripper section");
  need(s.belief.model != BeliefModel::plant || !s.gripper.enabled, f, "belief.model",
       "expected auto or eq1 for the gripper: its contact model and hold plan are Eq. 1's");
  need(s.plant.sensors == PlantSensors::angles || !s.gripper.enabled, f, "plant.sensors",
       "expected angles for the gripper: its fingers read their encoders and touch sensors");
  need(s.plant.sensors == PlantSensors::angles || s.plant.sealed_psi_per_deg > 0, f, "plant.sensors",
       std::string("expected angles: a knuckle's pressure tells its angle only when it is sealed "
                   "(plant.sealed_psi_per_deg > 0), got ") + to_string(s.plant.sensors));
  const double p_max = fp.pressure_max_psi.size() > 0 ? fp.pressure_max_psi.minCoeff() : 0;
  need(pp.pressure_step_psi > 0 && pp.pressure_step_psi <= p_max, f, "problem.pressure_step_psi",
       "expected a step in (0, pressure_max_psi] psi (the lowest knuckle's limit), got " + num(pp.pressure_step_psi));
  need(pp.tension_step_n > 0 && pp.tension_step_n <= fp.tension_max_n, f, "problem.tension_step_n",
       "expected a step in (0, tension_max_n] N, got " + num(pp.tension_step_n));
  const double p_top = fp.pressure_max_psi.maxCoeff();
  need(p_top / pp.pressure_step_psi <= 400, f, "problem.pressure_step_psi",
       "expected at most 400 pressure steps per knuckle, got " + num(p_top / pp.pressure_step_psi));
  need(fp.tension_max_n / pp.tension_step_n <= 20000, f, "problem.tension_step_n",
       "expected at most 20000 tension steps, got " + num(fp.tension_max_n / pp.tension_step_n));
  // The lattice's states must be countable in a key (the exact searches hold themselves to a far
  // smaller limit, kMaxLatticeStates, and say so when asked of a larger lattice).
  const double states = lattice_states(s);
  need(states <= kMaxKeyedStates, f, "problem.pressure_step_psi",
       "the control lattice would have " + num(states) + " states (with problem.tension_step_n and " +
           std::to_string(fp.knuckles()) + " knuckles); expected at most " + num(kMaxKeyedStates) + ": take larger steps");
  const PlannerParams& pl = s.planner;
  // 0 turned the offset filter off before belief.estimator: refused where it would now build one.
  if (s.belief.estimator == EstimatorKind::automatic || s.belief.estimator == EstimatorKind::offset)
    need(pl.offset_drift_deg > 0, f, "planner.offset_drift_deg",
         "expected a drift in (0, 90] deg per step for belief.estimator: " + std::string(to_string(s.belief.estimator)) +
             ", got 0 (0 no longer turns the offset filter off: use belief.estimator: none)");
  need(pl.mcts.iterations > 0 || pl.mcts.time_budget_s > 0, f, "planner.iterations",
       "expected iterations ≥ 1 (or a time_per_step_s > 0), got " + std::to_string(pl.mcts.iterations));
  if (s.gripper.enabled && s.gripper.object != "none") {
    // The object must fit between the open fingers: clear of every link at the neutral pose, and
    // below the finger bases (the palm).
    const GripperParams& g = s.gripper;
    need(g.object_depth_mm > g.object_radius_mm, f, "gripper.object_depth_mm",
         "expected the object's centre deeper below the finger bases than its radius (" + num(g.object_radius_mm) +
             " mm): it would be in the palm, got " + num(g.object_depth_mm) + " mm");
    for (int finger = 0; finger < 2; ++finger)
      for (int j = 0; j < fp.knuckles(); ++j) {
        const double gap = link_gap_mm(fp.neutral_rad, FingerGeometry(fp), object_for_finger(g, finger), j);
        need(gap > 0, f, g.object_offset_mm != 0 ? "gripper.object_offset_mm" : "gripper.object_radius_mm",
             "expected an object that fits between the open fingers: the " + g.object + " (radius " +
                 num(g.object_radius_mm) + " mm, " + num(g.object_depth_mm) + " mm below the finger bases, " +
                 num(g.object_offset_mm) + " mm off the centre line) overlaps the " +
                 (finger ? "right" : "left") + " finger's link " + std::to_string(j + 1) + " (of " +
                 std::to_string(fp.knuckles()) + ") by " + num(-gap) + " mm at the neutral pose (gap_mm " + num(g.gap_mm) + ")");
      }
  }
  need(s.plant.settle_hold_s >= 0 && s.plant.settle_hold_s < s.plant.dwell_s, f, "plant.settle_hold_s",
       "expected a hold time in [0, dwell_s) s, got " + num(s.plant.settle_hold_s));
}

void apply_overrides(Scenario& s, const Overrides& o) {
  if (o.seed) s.planner.seed = *o.seed;
  if (o.sigma) s.finger.sigma = *o.sigma;
  if (o.neutral_deg) {
    // The knuckle count is the finger's (its neutral pose carries it): a pose of another size is refused here.
    if (o.neutral_deg->size() != s.finger.knuckles())
    {
      static const char* const words[] = {"no", "one", "two", "three", "four", "five", "six"};
      const int n = s.finger.knuckles();
      throw ScenarioError("command line", "--neutral",
                          std::string("expected ") + words[n] + (n == 1 ? " number" : " numbers") +
                              ", one angle per knuckle (finger.knuckles: " + std::to_string(n) + " in " + s.source +
                              "), got " + std::to_string(o.neutral_deg->size()));
    }
    s.finger.neutral_rad = *o.neutral_deg * (M_PI / 180.0);
  }
  if (o.iterations) s.planner.mcts.iterations = *o.iterations;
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

std::string to_yaml(const Scenario& s) {
  YamlOut y;
  Scenario named = s;
  if (named.goal.name.empty()) named.goal.name = "goal";
  for (const std::string& section : kSections) {
    if (!section_applies(s, section)) continue;
    y.section(section.c_str());
    for (const Key& k : schema())
      if (k.section == section) k.write(y, named);
  }
  return y.finish();
}

}  // namespace knuckle
