#include "knuckle/experiments/design_study.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>

#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/io/hash.h"
#include "knuckle/io/parallel.h"
#include "knuckle/io/rng.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {
namespace {

constexpr const char* kDesignFolderKind = "design study of knuckle design";
constexpr const char* kJournalHeader = "# knuckle design journal: hash,goals,(reached,energy,steps,oracle_reached,mean,sd)...,invalid";
// The robustness draws' seeds: draw d of a study seeded s is planner.seed derive(s ^ salt, d).
constexpr uint64_t kDrawSeedSalt = 0xD51C;
// The exact search of every design: A* settles only the states its bound cannot rule out, which on the
// paper's finger is a fraction of the lattice Dijkstra settles (tests hold the two to the same optimum).
constexpr ExactSearch kSearch = ExactSearch::astar;

// As designs.csv prints a figure, and what it reads back: the same number either way.
double rounded(double v, int decimals = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return std::strtod(b, nullptr);
}
// As the report shows a design's value: four significant digits.
std::string short_num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}
std::string fixed(double v, int decimals = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", decimals, v);
  return b;
}

// A design's figures as one journal line (without the newline), and back.
std::string journal_line(const DesignFigures& f) {
  std::ostringstream o;
  o << f.hash << ',' << f.goals.size();
  for (const GoalFigures& g : f.goals)
    o << ',' << (g.reached ? 1 : 0) << ',' << fixed(g.energy_nmm) << ',' << g.steps << ',' << g.oracle_reached << ','
      << fixed(g.oracle_mean_nmm) << ',' << fixed(g.oracle_sd_nmm);
  std::string why = f.invalid;
  std::replace(why.begin(), why.end(), '\n', ' ');
  o << ',' << why;
  return o.str();
}
bool parse_journal_line(const std::string& line, size_t goals, DesignFigures& f) {
  std::vector<std::string> parts;
  size_t at = 0;
  const size_t fixed_fields = 2 + 6 * goals;
  while (parts.size() < fixed_fields) {
    const size_t comma = line.find(',', at);
    if (comma == std::string::npos) return false;
    parts.push_back(line.substr(at, comma - at));
    at = comma + 1;
  }
  f = DesignFigures();
  f.hash = parts[0];
  if (f.hash.size() != 16 || parts[1] != std::to_string(goals)) return false;
  f.invalid = line.substr(at);
  for (size_t g = 0; g < goals; ++g) {
    const std::string* p = &parts[2 + 6 * g];
    GoalFigures gf;
    char* end = nullptr;
    gf.reached = p[0] == "1";
    gf.energy_nmm = std::strtod(p[1].c_str(), &end);
    gf.steps = std::atoi(p[2].c_str());
    gf.oracle_reached = std::atoi(p[3].c_str());
    gf.oracle_mean_nmm = std::strtod(p[4].c_str(), &end);
    gf.oracle_sd_nmm = std::strtod(p[5].c_str(), &end);
    f.goals.push_back(gf);
  }
  return true;
}

// The totals over the goals (from the rounded figures, so a resumed design totals the same).
void total(const DesignStudy& st, DesignFigures& f) {
  f.energy_nmm = f.worst_energy_nmm = f.robust_nmm = 0;
  int least = st.draws;
  for (size_t g = 0; g < f.goals.size(); ++g) {
    const GoalFigures& x = f.goals[g];
    f.energy_nmm += st.goals[g].weight * x.energy_nmm;
    f.worst_energy_nmm = std::max(f.worst_energy_nmm, x.energy_nmm);
    f.robust_nmm += st.goals[g].weight * x.oracle_mean_nmm;
    least = std::min(least, x.oracle_reached);
  }
  f.draws_reached = st.draws > 0 && !f.goals.empty() ? static_cast<double>(least) / st.draws : 0;
  f.energy_nmm = rounded(f.energy_nmm), f.worst_energy_nmm = rounded(f.worst_energy_nmm), f.robust_nmm = rounded(f.robust_nmm);
}

// The journal of finished designs beside the output (OUT.journal): appended a line per design as it
// finishes, read back by a study started again, removed once the output is in place.
class Journal {
 public:
  Journal(const std::string& out_dir, size_t goals) : path_(strip_trailing_slashes(out_dir) + ".journal"), goals_(goals) {}
  std::map<std::string, DesignFigures> read() const {
    std::map<std::string, DesignFigures> done;
    if (!std::filesystem::exists(path_)) return done;
    const std::string text = read_text_file(path_, size_t{1} << 30, "a journal of knuckle design");
    if (text.rfind(kJournalHeader, 0) != 0)
      throw InputError(path_, "", "is not a journal of knuckle design (its first line differs); knuckle keeps its "
                                  "resumable work there: move the file away or choose another --out");
    // A line is complete only up to its newline: a study stopped in the middle of a write leaves
    // a last line without one, which is dropped here and evaluated again.
    std::istringstream in(text.substr(0, text.rfind('\n') + 1));
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      DesignFigures f;
      if (parse_journal_line(line, goals_, f)) done[f.hash] = f;
    }
    return done;
  }
  void open() {
    const bool fresh = !std::filesystem::exists(path_);
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0666);
    if (fd_ < 0) throw std::runtime_error(path_ + ": cannot write (" + std::strerror(errno) + ")");
    if (fresh) append(kJournalHeader);
  }
  void append(const std::string& line) {
    const std::lock_guard<std::mutex> lock(mutex_);
    const std::string text = line + "\n";
    if (::write(fd_, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
      throw std::runtime_error(path_ + ": write failed (" + std::strerror(errno) + ")");
  }
  void remove() {
    close();
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  ~Journal() { close(); }

 private:
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  std::string path_;
  size_t goals_;
  int fd_ = -1;
  std::mutex mutex_;
};

}  // namespace

bool DesignFigures::feasible() const {
  if (!invalid.empty() || goals.empty()) return false;
  for (const GoalFigures& g : goals)
    if (!g.reached) return false;
  return true;
}

namespace {

// A design's scenarios (one per goal) and its hash: of every goal's scenario as it is evaluated and
// of the robustness settings, so that equal descriptions share their figures across studies. An
// invalid design is hashed by its values and gets the reason.
DesignFigures design_identity(const DesignStudy& st, const Design& d, std::vector<Scenario>& scenarios) {
  DesignFigures f;
  std::string key = "sigma " + shortest_decimal(st.sigma) + " draws " + std::to_string(st.draws) + " seed " + std::to_string(st.seed) + "\n";
  try {
    for (size_t g = 0; g < st.goals.size(); ++g) {
      scenarios.push_back(design_scenario(st, d, g));
      key += to_yaml(scenarios.back());
    }
  } catch (const InputError& e) {
    f.invalid = e.what();
    scenarios.clear();
    key += st.base_path + "\n" + st.base_text;
    for (const DesignVariable& v : st.variables) key += v.name() + "\n";
    for (double x : d.values) key += shortest_decimal(x) + "\n";
  }
  char h[24];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(fnv1a_64(key)));
  f.hash = h;
  f.goals.assign(st.goals.size(), GoalFigures());
  return f;
}

void evaluate_goals(const DesignStudy& st, const std::vector<Scenario>& scenarios, DesignFigures& f) {
  for (size_t g = 0; g < scenarios.size(); ++g) {
    GoalFigures& x = f.goals[g];
    const PlanResult opt = plan_optimal(scenarios[g], kSearch);
    x.reached = opt.status == PlanStatus::reached;
    if (!x.reached) continue;
    x.energy_nmm = rounded(opt.total().positive_work);
    x.steps = static_cast<int>(opt.trace.size()) - 1;
    // The oracle of each draw: the optimum for the stiffness that draw gives, which a planner that
    // learned the stiffness would pay. The same draws for every design and goal.
    std::vector<double> costs;
    for (int k = 0; k < st.draws; ++k) {
      Scenario s = scenarios[g];
      s.finger.sigma = st.sigma;
      s.plant.noise = PlantNoise::per_episode;
      s.planner.seed = Rng::derive(st.seed ^ kDrawSeedSalt, static_cast<uint64_t>(k)) % static_cast<uint64_t>(kMaxSeed);
      const PlanResult r = plan_oracle(s, nullptr, kSearch);
      if (r.status == PlanStatus::reached) costs.push_back(r.total().positive_work);
    }
    x.oracle_reached = static_cast<int>(costs.size());
    if (!costs.empty()) {
      const double mean = std::accumulate(costs.begin(), costs.end(), 0.0) / static_cast<double>(costs.size());
      double ss = 0;
      for (double c : costs) ss += (c - mean) * (c - mean);
      x.oracle_mean_nmm = rounded(mean);
      x.oracle_sd_nmm = costs.size() > 1 ? rounded(std::sqrt(ss / static_cast<double>(costs.size() - 1))) : 0;
    }
  }
}

// The feasible designs that no other feasible design beats: less or equal energy, less or equal
// robustness (the oracle's mean over the draws that reach) and as large a share of draws reaching,
// one of them strictly. Without robustness draws: energy against the worst goal's energy. Taken in
// the order (energy, robustness, −reach): a design is beaten only by one before it, and then by one
// already on the front (domination is transitive), so each is checked against the front alone.
std::vector<size_t> pareto_front(const DesignStudy& st, const std::vector<DesignFigures>& f) {
  const bool draws = st.draws > 0;
  auto second = [&](const DesignFigures& x) { return draws ? x.robust_nmm : x.worst_energy_nmm; };
  std::vector<size_t> idx;
  for (size_t i = 0; i < f.size(); ++i)
    if (f[i].feasible() && (!draws || f[i].draws_reached > 0)) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
    if (f[a].energy_nmm != f[b].energy_nmm) return f[a].energy_nmm < f[b].energy_nmm;
    if (second(f[a]) != second(f[b])) return second(f[a]) < second(f[b]);
    return f[a].draws_reached > f[b].draws_reached;
  });
  std::vector<size_t> front;
  for (size_t i : idx) {
    bool beaten = false;
    for (size_t k : front) {
      const DesignFigures &a = f[k], &b = f[i];
      const bool le = a.energy_nmm <= b.energy_nmm && second(a) <= second(b) && a.draws_reached >= b.draws_reached;
      const bool lt = a.energy_nmm < b.energy_nmm || second(a) < second(b) || a.draws_reached > b.draws_reached;
      if (le && lt) {
        beaten = true;
        break;
      }
    }
    if (!beaten) front.push_back(i);
  }
  std::sort(front.begin(), front.end());
  return front;
}

}  // namespace

DesignFigures evaluate_design(const DesignStudy& st, const Design& d) {
  std::vector<Scenario> scenarios;
  DesignFigures f = design_identity(st, d, scenarios);
  if (f.invalid.empty()) evaluate_goals(st, scenarios, f);
  total(st, f);
  return f;
}

DesignStudyResult run_design_study(const DesignStudy& st, const DesignOptions& o) {
  check_output_folder(o.out_dir, kDesignFolderKind);  // before the work
  DesignStudyResult r;
  r.designs = study_designs(st);
  Journal journal(o.out_dir, st.goals.size());
  const std::map<std::string, DesignFigures> done = journal.read();
  journal.open();
  r.figures.resize(r.designs.size());
  std::vector<char> resumed(r.designs.size(), 0);
  parallel_for(r.designs.size(), o.jobs, !o.quiet, "designs", [&](size_t i) {
    std::vector<Scenario> scenarios;
    DesignFigures f = design_identity(st, r.designs[i], scenarios);
    if (const auto it = done.find(f.hash); it != done.end()) {
      f = it->second;
      resumed[i] = 1;
    } else {
      if (f.invalid.empty()) evaluate_goals(st, scenarios, f);
      journal.append(journal_line(f));
    }
    total(st, f);
    r.figures[i] = f;
  });
  r.resumed = static_cast<int>(std::count(resumed.begin(), resumed.end(), 1));
  r.evaluated = static_cast<int>(r.designs.size()) - r.resumed;
  r.baseline = evaluate_design(st, Design{});
  r.pareto = pareto_front(st, r.figures);
  for (size_t i = 0; i < r.figures.size(); ++i)
    if (r.figures[i].feasible() && (r.best < 0 || r.figures[i].energy_nmm < r.figures[static_cast<size_t>(r.best)].energy_nmm))
      r.best = static_cast<long>(i);
  OutputFolder out(o.out_dir, kDesignFolderKind);
  out.write("designs.csv", designs_csv(st, r));
  out.write("report.md", design_report_md(st, r));
  out.write("study.yaml", read_text_file(st.source, kMaxScenarioBytes, "a design study (docs/design.md)"));
  out.write("base.yaml", st.base_text);
  out.commit();
  journal.remove();
  return r;
}

std::string design_journal_line(const DesignFigures& f) { return journal_line(f); }

std::string designs_csv(const DesignStudy& st, const DesignStudyResult& r) {
  std::ostringstream o;
  o << "design,hash";
  for (const DesignVariable& v : st.variables) o << ',' << v.name();
  o << ",feasible,energy_nmm,worst_energy_nmm,robust_nmm,draws_reached,pareto";
  for (const DesignGoal& g : st.goals)
    o << ',' << g.name << "_reached," << g.name << "_energy_nmm," << g.name << "_steps," << g.name << "_oracle_reached,"
      << g.name << "_oracle_mean_nmm," << g.name << "_oracle_sd_nmm";
  o << ",invalid\n";
  const std::set<size_t> front(r.pareto.begin(), r.pareto.end());
  for (size_t i = 0; i < r.designs.size(); ++i) {
    const DesignFigures& f = r.figures[i];
    o << i << ',' << f.hash;
    for (double x : r.designs[i].values) o << ',' << shortest_decimal(x);
    o << ',' << (f.feasible() ? 1 : 0) << ',' << (f.feasible() ? fixed(f.energy_nmm) : "") << ','
      << (f.feasible() ? fixed(f.worst_energy_nmm) : "") << ','
      << (f.feasible() && f.draws_reached > 0 ? fixed(f.robust_nmm) : "") << ',' << fixed(f.draws_reached, 4) << ','
      << (front.count(i) ? 1 : 0);
    for (const GoalFigures& g : f.goals)
      o << ',' << (g.reached ? 1 : 0) << ',' << (g.reached ? fixed(g.energy_nmm) : "") << ',' << (g.reached ? std::to_string(g.steps) : "")
        << ',' << g.oracle_reached << ',' << (g.oracle_reached ? fixed(g.oracle_mean_nmm) : "") << ','
        << (g.oracle_reached ? fixed(g.oracle_sd_nmm) : "");
    std::string why = f.invalid;
    std::replace(why.begin(), why.end(), '"', '\'');
    std::replace(why.begin(), why.end(), '\n', ' ');
    o << ',' << (why.empty() ? "" : "\"" + why + "\"") << "\n";
  }
  return o.str();
}

std::string design_report_md(const DesignStudy& st, const DesignStudyResult& r) {
  std::ostringstream o;
  o << "# Design study: " << st.source << "\n\n";
  o << "Base scenario `" << st.base_path << "` (" << st.base.finger.knuckles() << " knuckles); goals:";
  for (const DesignGoal& g : st.goals) o << " " << g.name << " [" << joined_deg(g.angles_rad, "%.4g") << "] deg (weight " << shortest_decimal(g.weight) << ")";
  o << ".\n\nVariables:";
  for (const DesignVariable& v : st.variables)
    o << " `" << v.name() << "` " << (v.is_range() ? "[" + shortest_decimal(v.lo) + ", " + shortest_decimal(v.hi) + "]" : std::to_string(v.values.size()) + " values");
  size_t feasible = 0;
  for (const DesignFigures& f : r.figures) feasible += f.feasible();
  o << ".\n\n" << r.designs.size() << " designs (" << st.method << (st.method == "lhs" ? ", seed " + std::to_string(st.seed) : "")
    << "), " << feasible << " feasible (every goal reachable); " << r.evaluated << " evaluated now, " << r.resumed
    << " taken from the journal. Energy: the exact optimum's positive work on Eq. 1, weighted over the goals (N·mm). "
    << "Robustness: the per-episode oracle's mean over " << st.draws << " seeded draws at σ = " << shortest_decimal(st.sigma)
    << " (the same draws for every design), weighted the same way, over the draws whose stiffness still reaches the goal; "
    << "draws reaching: the least share over the goals.\n\n";
  auto row = [&](const std::string& name, const std::vector<double>& values, const DesignFigures& f) {
    o << "| " << name << " |";
    for (double x : values) o << ' ' << short_num(x) << " |";
    if (values.empty())
      for (size_t k = 0; k < st.variables.size(); ++k) o << " (base) |";
    o << ' ' << (f.feasible() ? fixed(f.energy_nmm, 1) : "infeasible") << " | "
      << (f.feasible() && f.draws_reached > 0 ? fixed(f.robust_nmm, 1) : "—") << " | " << fixed(100 * f.draws_reached, 0) << " % |";
    for (const GoalFigures& g : f.goals)
      o << ' ' << (g.reached ? fixed(g.energy_nmm, 1) : "unreachable") << " | "
        << (g.oracle_reached ? fixed(g.oracle_mean_nmm, 1) + " ± " + fixed(g.oracle_sd_nmm, 1) : "—") << " (" << g.oracle_reached << "/"
        << st.draws << ") |";
    o << "\n";
  };
  auto header = [&] {
    o << "| design |";
    for (const DesignVariable& v : st.variables) o << ' ' << v.name() << " |";
    o << " energy | robust | draws reaching |";
    for (const DesignGoal& g : st.goals) o << ' ' << g.name << " energy | " << g.name << " oracle |";
    o << "\n|---|";
    for (size_t k = 0; k < st.variables.size() + 3 + 2 * st.goals.size(); ++k) o << "---|";
    o << "\n";
  };
  o << "## Best design (least energy) and the base\n\n";
  header();
  if (r.best >= 0) row(std::to_string(r.best), r.designs[static_cast<size_t>(r.best)].values, r.figures[static_cast<size_t>(r.best)]);
  else o << "| none feasible |\n";
  row("base", {}, r.baseline);
  o << "\n## Pareto front: energy against " << (st.draws > 0 ? "robustness" : "the worst goal's energy") << "\n\n";
  header();
  for (size_t i : r.pareto) row(std::to_string(i), r.designs[i].values, r.figures[i]);
  if (r.pareto.empty()) o << "| none |\n";
  if (r.designs.size() <= 40) {
    o << "\n## Every design\n\n";
    header();
    for (size_t i = 0; i < r.designs.size(); ++i) row(std::to_string(i), r.designs[i].values, r.figures[i]);
  }
  // What each variable does, one at a time: the designs in each slice of its range (or at each of
  // its values), how many are feasible, and their energies (a partial dependence by slices).
  o << "\n## Each variable's slices\n\n| variable | slice | designs | feasible | mean energy of the feasible | least |\n"
       "|---|---|---|---|---|---|\n";
  for (size_t k = 0; k < st.variables.size(); ++k) {
    const DesignVariable& v = st.variables[k];
    std::set<double> distinct;
    for (const Design& d : r.designs) distinct.insert(d.values[k]);
    const bool by_value = distinct.size() <= 8;
    const std::vector<double> cuts(distinct.begin(), distinct.end());
    const int slices = by_value ? static_cast<int>(cuts.size()) : 5;
    for (int b = 0; b < slices; ++b) {
      const double lo = by_value ? cuts[static_cast<size_t>(b)] : v.lo + (v.hi - v.lo) * b / slices;
      const double hi = by_value ? lo : v.lo + (v.hi - v.lo) * (b + 1) / slices;
      int n = 0, ok = 0;
      double sum = 0, least = INFINITY;
      for (size_t i = 0; i < r.designs.size(); ++i) {
        const double x = r.designs[i].values[k];
        if (by_value ? x != lo : (x < lo || (b + 1 < slices ? x >= hi : x > hi))) continue;
        ++n;
        if (!r.figures[i].feasible()) continue;
        ++ok, sum += r.figures[i].energy_nmm, least = std::min(least, r.figures[i].energy_nmm);
      }
      o << "| " << v.name() << " | " << (by_value ? short_num(lo) : "[" + short_num(lo) + ", " + short_num(hi) + (b + 1 < slices ? ")" : "]"))
        << " | " << n << " | " << ok << " | " << (ok ? fixed(sum / ok, 1) : "—") << " | " << (ok ? fixed(least, 1) : "—") << " |\n";
    }
  }
  o << "\nEvery design's figures: designs.csv.\n";
  return o.str();
}

}  // namespace knuckle
