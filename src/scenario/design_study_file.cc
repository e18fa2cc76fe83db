#include "knuckle/scenario/design_study_file.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>

#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/io/rng.h"

namespace knuckle {
namespace {

[[noreturn]] void bad(const DesignStudy& st, const std::string& key, const std::string& what) {
  throw InputError(st.source, "key '" + key + "'", what);
}

double number(const DesignStudy& st, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) bad(st, key, "expected a number");
  const std::string t = n.Scalar();
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0' || !std::isfinite(v)) bad(st, key, "expected a number, got '" + t + "'");
  return v;
}
long whole(const DesignStudy& st, const YAML::Node& n, const std::string& key, long lo, long hi) {
  const double v = number(st, n, key);
  if (v != std::floor(v) || v < lo || v > hi)
    bad(st, key, "expected a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + n.Scalar());
  return static_cast<long>(v);
}
void only_keys(const DesignStudy& st, const YAML::Node& n, const std::string& where, const std::set<std::string>& allowed) {
  if (!n.IsMap()) bad(st, where, "expected a map of " + std::accumulate(std::next(allowed.begin()), allowed.end(), *allowed.begin(),
                                                                       [](std::string a, const std::string& b) { return a + ", " + b; }));
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!allowed.count(k)) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      bad(st, where.empty() ? k : where + "." + k, "unknown key; expected one of " + list);
    }
  }
}

// The base scenario's YAML value of `key` ("section.name"), or a null node.
YAML::Node base_value(const YAML::Node& base, const std::string& key) {
  const size_t dot = key.find('.');
  if (dot == std::string::npos || !base.IsMap()) return YAML::Node();
  const YAML::Node sec = base[key.substr(0, dot)];
  if (!sec || !sec.IsMap()) return YAML::Node();
  const YAML::Node v = sec[key.substr(dot + 1)];
  return v ? v : YAML::Node();
}

// The settings that make design `d` out of the base: one per key (a per-knuckle key's list has the
// base's entries with the design's in their places).
std::vector<Setting> design_settings(const DesignStudy& st, const Design& d) {
  std::map<std::string, std::vector<std::string>> lists;
  std::vector<Setting> out;
  const int n = design_count(st, d);
  for (size_t i = 0; i < d.values.size(); ++i) {  // none: the base as it is
    const DesignVariable& v = st.variables[i];
    if (static_cast<int>(i) == st.count_variable) continue;  // the count picks the base
    if (v.knuckle == 0) {
      out.push_back({v.key, shortest_decimal(d.values[i])});
      continue;
    }
    if (v.knuckle > n) continue;  // a knuckle this finger does not have
    const auto it = lists.emplace(v.key, v.base_entries.at(n)).first;  // the first of a key's variables seeds its list
    it->second.at(static_cast<size_t>(v.knuckle - 1)) = shortest_decimal(d.values[i]);
  }
  for (const auto& [key, items] : lists) {
    std::string yaml = "[";
    for (size_t j = 0; j < items.size(); ++j) yaml += (j ? ", " : "") + items[j];
    out.push_back({key, yaml + "]"});
  }
  return out;
}

// The study's goals: a name each (designs.csv's columns), one angle per knuckle of the base.
void read_goals(DesignStudy& st, const YAML::Node& goals) {
  if (!goals || !goals.IsSequence() || goals.size() == 0) bad(st, "goals", "missing or empty; expected a list of goals, each {name, angles_deg}");
  for (size_t i = 0; i < goals.size(); ++i) {
    const std::string where = "goals[" + std::to_string(i) + "]";
    only_keys(st, goals[i], where, {"name", "angles_deg", "weight", "tolerance_deg"});
    DesignGoal g;
    if (!goals[i]["name"] || !goals[i]["name"].IsScalar() || goals[i]["name"].Scalar().empty())
      bad(st, where + ".name", "missing; expected the goal's name");
    g.name = goals[i]["name"].Scalar();
    if (g.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
      bad(st, where + ".name", "expected lower-case letters, digits and '_' (it names designs.csv's columns), got '" + g.name + "'");
    for (const DesignGoal& other : st.goals)
      if (other.name == g.name) bad(st, where + ".name", "'" + g.name + "' names two goals; expected a name per goal");
    // One list for a study of one knuckle count; with bases of other counts, a list per count.
    const YAML::Node a = goals[i]["angles_deg"];
    const bool counts = st.bases.size() > 1;
    if (counts && (!a || !a.IsMap()))
      bad(st, where + ".angles_deg", "expected the goal's angles for each knuckle count of the study (bases:), as {count: [angles]}");
    for (const auto& [n, base] : st.bases) {
      const std::string at = counts ? where + ".angles_deg." + std::to_string(n) : where + ".angles_deg";
      const YAML::Node list = counts ? a[std::to_string(n)] : a;
      if (!list || !list.IsSequence() || static_cast<int>(list.size()) != n)
        bad(st, at, "expected " + std::to_string(n) + " angles in degrees (one per knuckle of the " + (counts ? std::to_string(n) + "-knuckle" : std::string("base's")) +
                        " finger, finger.knuckles " + std::to_string(n) + "), got " + (list && list.IsSequence() ? std::to_string(list.size()) : std::string("none")));
      Joints angles = Joints::Zero(n);
      for (int j = 0; j < n; ++j) angles[j] = deg2rad(number(st, list[j], at));
      g.angles_by_count[n] = angles;
    }
    if (counts)
      for (const auto& kv : a) {
        const std::string at = where + ".angles_deg." + kv.first.Scalar();
        if (!st.bases.count(static_cast<int>(whole(st, kv.first, at, 1, kMaxKnuckles))) || kv.first.Scalar() != std::to_string(whole(st, kv.first, at, 1, kMaxKnuckles)))
          bad(st, at, "is not a knuckle count of the study; expected one of its bases' counts, written as a whole number");
      }
    g.angles_rad = g.angles_by_count.at(st.base.finger.knuckles());
    if (goals[i]["weight"]) {
      g.weight = number(st, goals[i]["weight"], where + ".weight");
      if (!(g.weight > 0)) bad(st, where + ".weight", "expected a weight > 0, got " + goals[i]["weight"].Scalar());
    }
    if (goals[i]["tolerance_deg"]) {
      g.tolerance_deg = number(st, goals[i]["tolerance_deg"], where + ".tolerance_deg");
      if (!(g.tolerance_deg > 0)) bad(st, where + ".tolerance_deg", "expected a tolerance > 0 deg");
    }
    st.goals.push_back(g);
  }

}

// The design variables: a scenario key, or one knuckle's entry of one, over a list or a range.
void read_variables(DesignStudy& st, const YAML::Node& vars) {
  const int n = st.bases.rbegin()->first;  // the most knuckles of the study's fingers
  if (!vars || !vars.IsSequence() || vars.size() == 0)
    bad(st, "variables", "missing or empty; expected a list of design variables, each {key, values} or {key, range, steps}");
  std::map<int, YAML::Node> base_yaml;
  for (const auto& [count, base] : st.bases) base_yaml[count] = YAML::Load(base.text);
  for (size_t i = 0; i < vars.size(); ++i) {
    const std::string where = "variables[" + std::to_string(i) + "]";
    only_keys(st, vars[i], where, {"key", "knuckle", "values", "range", "steps"});
    DesignVariable v;
    if (!vars[i]["key"] || !vars[i]["key"].IsScalar()) bad(st, where + ".key", "missing; expected a scenario key, section.name");
    v.key = vars[i]["key"].Scalar();
    if (v.key == "finger.knuckles") {
      // The knuckle count: a list of counts, each the base's or one of bases:.
      const YAML::Node values = vars[i]["values"];
      if (vars[i]["knuckle"] || vars[i]["range"] || !values || !values.IsSequence() || values.size() == 0)
        bad(st, where, "the knuckle count takes values: [counts] (each the base's count or one of bases:), no range or knuckle");
      for (const auto& e : values) {
        const int c = static_cast<int>(whole(st, e, where + ".values", 1, kMaxKnuckles));
        if (!st.bases.count(c))
          bad(st, where + ".values", std::to_string(c) + " knuckles: no finger of that count; expected the base's count (" +
                                          std::to_string(st.base.finger.knuckles()) + ") or one of bases:, which names the scenario of each other count");
        v.values.push_back(c);
      }
      if (st.count_variable >= 0) bad(st, where + ".key", "finger.knuckles is varied twice; expected it once");
      st.count_variable = static_cast<int>(i);
      st.variables.push_back(v);
      continue;
    }
    if (v.key.rfind("goal.", 0) == 0) bad(st, where + ".key", "the goals are the study's (goals:); expected a key of the finger or the problem");
    if (vars[i]["knuckle"]) {
      v.knuckle = static_cast<int>(whole(st, vars[i]["knuckle"], where + ".knuckle", 1, n));
      for (const auto& [count, base] : st.bases) {
        const YAML::Node b = base_value(base_yaml[count], v.key);
        if (!(b.IsSequence() && static_cast<int>(b.size()) == count) && !b.IsScalar())
          bad(st, where + ".knuckle", "varies one knuckle's entry of " + v.key + ", which the base scenario (" + base.path +
                                          ") does not give; expected the key in the base, a list of " + std::to_string(count) + " or one number");
        std::vector<std::string>& entries = v.base_entries[count];
        if (b.IsSequence())
          for (const auto& e : b) entries.push_back(YAML::Dump(e));
        else
          entries.assign(static_cast<size_t>(count), b.Scalar());
      }
    }
    for (const DesignVariable& other : st.variables)
      if (other.key == v.key && (other.knuckle == v.knuckle || other.knuckle == 0 || v.knuckle == 0))
        bad(st, where + ".key", v.name() + " is varied twice (also as " + other.name() + "); expected each entry once");
    const YAML::Node values = vars[i]["values"], range = vars[i]["range"];
    if (values && range) bad(st, where, "has both values and range; expected one of them");
    if (values) {
      if (!values.IsSequence() || values.size() == 0) bad(st, where + ".values", "expected a non-empty list of numbers");
      for (const auto& e : values) v.values.push_back(number(st, e, where + ".values"));
    } else if (range) {
      if (!range.IsSequence() || range.size() != 2) bad(st, where + ".range", "expected [low, high]");
      v.lo = number(st, range[0], where + ".range");
      v.hi = number(st, range[1], where + ".range");
      if (!(v.lo < v.hi))
        bad(st, where + ".range", "is empty or inverted: [" + shortest_decimal(v.lo) + ", " + shortest_decimal(v.hi) + "]; expected low < high");
      v.steps = vars[i]["steps"] ? static_cast<int>(whole(st, vars[i]["steps"], where + ".steps", 2, 100000)) : 0;
    } else {
      bad(st, where, "has neither values nor range; expected values: [...] or range: [low, high]");
    }
    st.variables.push_back(v);
  }

}

}  // namespace

int design_count(const DesignStudy& st, const Design& d) {
  if (st.count_variable < 0 || d.values.empty()) return st.base.finger.knuckles();
  return static_cast<int>(d.values[static_cast<size_t>(st.count_variable)]);
}

std::string DesignVariable::name() const { return knuckle ? key + "[" + std::to_string(knuckle) + "]" : key; }

DesignStudy load_design_study(const std::string& path) {
  DesignStudy st;
  st.source = path;
  const std::string text = read_text_file(path, kMaxScenarioBytes, "a design study (docs/design.md)");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(path, "line " + std::to_string(e.mark.line + 1), "not YAML: " + e.msg);
  }
  only_keys(st, root, "", {"base", "bases", "goals", "margin_deg", "variables", "search", "robustness", "confirm"});
  if (!root["base"] || !root["base"].IsScalar()) bad(st, "base", "missing; expected the base scenario's file, relative to the study");
  namespace fs = std::filesystem;
  const fs::path base = root["base"].Scalar();
  st.base_path = (base.is_absolute() ? base : fs::path(path).parent_path() / base).lexically_normal().string();
  st.base_text = read_text_file(st.base_path, kMaxScenarioBytes, "the study's base scenario");
  st.base = parse_scenario(st.base_text, st.base_path);
  st.bases[st.base.finger.knuckles()] = {st.base_path, st.base_text, st.base};
  if (const YAML::Node b = root["bases"]) {
    if (!b.IsMap()) bad(st, "bases", "expected {count: scenario}: the finger of each other knuckle count, relative to the study");
    for (const auto& kv : b) {
      const std::string where = "bases." + kv.first.Scalar();
      const int c = static_cast<int>(whole(st, kv.first, where, 1, kMaxKnuckles));
      if (st.bases.count(c)) bad(st, where, std::to_string(c) + " knuckles: the base's count or a count given twice; expected another count");
      if (!kv.second.IsScalar()) bad(st, where, "expected the scenario's file, relative to the study");
      const fs::path f = kv.second.Scalar();
      DesignStudy::CountBase cb;
      cb.path = (f.is_absolute() ? f : fs::path(path).parent_path() / f).lexically_normal().string();
      cb.text = read_text_file(cb.path, kMaxScenarioBytes, "a base scenario of the study (" + where + ")");
      cb.scenario = parse_scenario(cb.text, cb.path);
      if (cb.scenario.finger.knuckles() != c)
        bad(st, where, cb.path + " has finger.knuckles " + std::to_string(cb.scenario.finger.knuckles()) + "; expected " + std::to_string(c));
      st.bases[c] = cb;
    }
  }

  read_goals(st, root["goals"]);
  if (root["margin_deg"]) {
    st.margin_deg = number(st, root["margin_deg"], "margin_deg");
    for (const DesignGoal& g : st.goals)
      for (const auto& [count, base] : st.bases) {  // each count's finger has its own base tolerance
        const double tol = g.tolerance_deg > 0 ? g.tolerance_deg : rad2deg(base.scenario.goal.tolerance_rad);
        if (!(st.margin_deg >= 0 && st.margin_deg < tol))
          bad(st, "margin_deg", "expected a margin in [0, the tolerance) deg; goal '" + g.name + "' has a tolerance of " + shortest_decimal(tol) +
                                    " deg (" + base.path + ")");
      }
  }
  read_variables(st, root["variables"]);
  if (const YAML::Node s = root["search"]) {
    only_keys(st, s, "search", {"method", "samples", "seed", "global", "global_evaluations", "population", "local", "local_evaluations"});
    if (s["method"]) {
      st.method = s["method"].Scalar();
      if (st.method != "grid" && st.method != "lhs" && st.method != "nlopt")
        bad(st, "search.method", "expected grid, lhs or nlopt, got '" + st.method + "'");
    }
    if (s["samples"]) st.samples = static_cast<int>(whole(st, s["samples"], "search.samples", 1, static_cast<long>(kMaxDesigns)));
    if (s["seed"]) st.seed = static_cast<uint64_t>(whole(st, s["seed"], "search.seed", 0, 1L << 53));
    for (const char* k : {"global", "global_evaluations", "population", "local", "local_evaluations"})
      if (s[k] && st.method != "nlopt") bad(st, std::string("search.") + k, "is the optimiser's; expected it with method: nlopt only");
    if (s["global"]) {
      st.global = s["global"].Scalar();
      if (st.global != "isres" && st.global != "none") bad(st, "search.global", "expected isres or none, got '" + st.global + "'");
    }
    if (s["local"]) {
      st.local = s["local"].Scalar();
      if (st.local != "cobyla" && st.local != "none") bad(st, "search.local", "expected cobyla or none, got '" + st.local + "'");
    }
    if (s["global_evaluations"]) st.global_evaluations = static_cast<int>(whole(st, s["global_evaluations"], "search.global_evaluations", 1, 1000000));
    if (s["local_evaluations"]) st.local_evaluations = static_cast<int>(whole(st, s["local_evaluations"], "search.local_evaluations", 1, 1000000));
    if (s["population"]) st.population = static_cast<int>(whole(st, s["population"], "search.population", 2, 100000));
  }
  if (st.method == "nlopt") {
    if (st.global == "none" && st.local == "none") bad(st, "search", "method nlopt with global: none and local: none searches nothing; expected a pass");
    if (st.population > 0 && st.global == "none") bad(st, "search.population", "is the global pass's; expected it with global: isres");
    if (st.population > st.global_evaluations)
      bad(st, "search.population", "is larger than global_evaluations (" + std::to_string(st.global_evaluations) +
                                       "): ISRES would not finish one generation; expected at most that");
    bool free = false;
    for (size_t i = 0; i < st.variables.size(); ++i) {
      const DesignVariable& v = st.variables[i];
      if (!v.is_range() && v.values.size() > 1)
        bad(st, "variables[" + std::to_string(i) + "].values", "the optimiser searches ranges; expected range: [low, high] (or one value, held fixed)");
      free = free || v.is_range();
    }
    if (!free) bad(st, "variables", "method nlopt has no range to search; expected a variable with range: [low, high]");
  }
  if (st.bases.size() > 1 && st.count_variable < 0)
    bad(st, "bases", "names fingers of other knuckle counts, which only a finger.knuckles variable uses; expected that variable");
  if (const YAML::Node c = root["confirm"]) {
    only_keys(st, c, "confirm", {"designs", "mujoco", "mdp_sigma"});
    if (c["designs"]) st.confirm_designs = static_cast<int>(whole(st, c["designs"], "confirm.designs", 0, 100));
    if (c["mujoco"]) {
      const std::string v = c["mujoco"].IsScalar() ? c["mujoco"].Scalar() : "";
      if (v != "true" && v != "false") bad(st, "confirm.mujoco", "expected true or false, got '" + v + "'");
      st.confirm_mujoco = v == "true";
    }
    if (c["mdp_sigma"]) {
      st.confirm_mdp_sigma = number(st, c["mdp_sigma"], "confirm.mdp_sigma");
      if (!(st.confirm_mdp_sigma > 0 && st.confirm_mdp_sigma <= 0.2))
        bad(st, "confirm.mdp_sigma", "expected σ in (0, 0.2], a fraction of K (the lattice MDP's quadrature holds up to 0.2)");
    }
  }
  if (st.method == "grid")
    for (size_t i = 0; i < st.variables.size(); ++i)
      if (st.variables[i].is_range() && st.variables[i].steps < 2)
        bad(st, "variables[" + std::to_string(i) + "].steps", "missing; a grid over a range needs steps ≥ 2 (or give values)");
  if (const YAML::Node r = root["robustness"]) {
    only_keys(st, r, "robustness", {"sigma", "draws"});
    if (r["sigma"]) {
      st.sigma = number(st, r["sigma"], "robustness.sigma");
      if (!(st.sigma >= 0 && st.sigma <= 0.5)) bad(st, "robustness.sigma", "expected σ in [0, 0.5], a fraction of K");
    }
    if (r["draws"]) st.draws = static_cast<int>(whole(st, r["draws"], "robustness.draws", 0, 10000));
  }
  double count = st.method == "lhs" ? st.samples : st.method == "nlopt" ? st.global_evaluations + st.local_evaluations : 1;
  if (st.method == "grid")
    for (const DesignVariable& v : st.variables) count *= v.is_range() ? v.steps : static_cast<double>(v.values.size());
  if (count > static_cast<double>(kMaxDesigns))
    bad(st, st.method == "lhs" ? "search.samples" : "variables",
        "gives " + shortest_decimal(count) + " designs; expected at most " + std::to_string(kMaxDesigns));

  // Each variable's extremes must make a valid scenario: a bad key or a value out of its range is
  // said now, naming the study's variable, not found in the middle of the study.
  for (size_t i = 0; i < st.variables.size(); ++i) {
    const DesignVariable& v = st.variables[i];
    const std::vector<double> ends = v.is_range() ? std::vector<double>{v.lo, v.hi}
                                                  : std::vector<double>{*std::min_element(v.values.begin(), v.values.end()),
                                                                        *std::max_element(v.values.begin(), v.values.end())};
    const std::vector<double> counts = st.count_variable >= 0 ? st.variables[static_cast<size_t>(st.count_variable)].values : std::vector<double>{0};
    for (double c : counts)
      for (double x : ends) {
        Design d;
        for (const DesignVariable& w : st.variables) d.values.push_back(w.is_range() ? w.lo : w.values.front());
        if (st.count_variable >= 0) d.values[static_cast<size_t>(st.count_variable)] = c;
        d.values[i] = x;
        try {
          design_scenario(st, d, 0);
        } catch (const InputError& e) {
          bad(st, "variables[" + std::to_string(i) + "]", v.name() + " = " + shortest_decimal(x) + " is not a valid finger" +
                                                           (st.count_variable >= 0 ? " of " + shortest_decimal(design_count(st, d)) + " knuckles" : std::string()) +
                                                           ": " + e.what());
        }
      }
  }
  return st;
}

std::vector<Design> study_designs(const DesignStudy& st) {
  std::vector<Design> out;
  if (st.method == "nlopt") return out;
  const size_t nv = st.variables.size();
  auto axis = [&](const DesignVariable& v) {
    if (!v.is_range()) return v.values;
    std::vector<double> a;
    for (int k = 0; k < v.steps; ++k) a.push_back(v.lo + (v.hi - v.lo) * k / (v.steps - 1));
    return a;
  };
  if (st.method == "grid") {
    std::vector<std::vector<double>> axes;
    for (const DesignVariable& v : st.variables) axes.push_back(axis(v));
    std::vector<size_t> at(nv, 0);
    for (;;) {
      Design d;
      for (size_t i = 0; i < nv; ++i) d.values.push_back(axes[i][at[i]]);
      out.push_back(d);
      size_t i = nv;
      while (i > 0 && ++at[i - 1] == axes[i - 1].size()) at[--i] = 0;
      if (i == 0) break;
    }
    return out;
  }
  // A Latin hypercube: each variable's range (or list) cut into `samples` strata, each stratum used
  // once, the strata shuffled independently per variable, a uniform point inside each.
  const size_t n = static_cast<size_t>(st.samples);
  Rng rng(Rng::derive(st.seed, streams::kDesignSamples));
  std::vector<std::vector<double>> columns(nv);
  for (size_t i = 0; i < nv; ++i) {
    std::vector<size_t> perm(n);
    std::iota(perm.begin(), perm.end(), 0);
    for (size_t k = n; k > 1; --k) std::swap(perm[k - 1], perm[static_cast<size_t>(rng.below(static_cast<int>(k)))]);
    const DesignVariable& v = st.variables[i];
    for (size_t k = 0; k < n; ++k) {
      const double u = (static_cast<double>(perm[k]) + rng.uniform()) / static_cast<double>(n);
      columns[i].push_back(v.is_range() ? v.lo + u * (v.hi - v.lo)
                                        : v.values[std::min(v.values.size() - 1, static_cast<size_t>(u * static_cast<double>(v.values.size())))]);
    }
  }
  for (size_t k = 0; k < n; ++k) {
    Design d;
    for (size_t i = 0; i < nv; ++i) d.values.push_back(columns[i][k]);
    out.push_back(d);
  }
  return out;
}

Scenario design_scenario(const DesignStudy& st, const Design& d, size_t goal, bool full_tolerance) {
  std::vector<Setting> settings = design_settings(st, d);
  const DesignGoal& g = st.goals.at(goal);
  const int n = design_count(st, d);
  const Joints& goal_rad = g.angles_by_count.at(n);
  std::string angles = "[";
  for (int j = 0; j < goal_rad.size(); ++j) angles += (j ? ", " : "") + shortest_decimal(rad2deg(goal_rad[j]));
  settings.push_back({"goal.name", "\"" + g.name + "\""});
  settings.push_back({"goal.angles_deg", angles + "]"});
  const DesignStudy::CountBase& base = st.bases.at(n);
  const double tolerance_deg = (g.tolerance_deg > 0 ? g.tolerance_deg : rad2deg(base.scenario.goal.tolerance_rad)) - (full_tolerance ? 0 : st.margin_deg);
  if (g.tolerance_deg > 0 || (st.margin_deg > 0 && !full_tolerance)) settings.push_back({"goal.tolerance_deg", shortest_decimal(tolerance_deg)});
  return parse_scenario(base.text, base.path, settings);
}

}  // namespace knuckle
