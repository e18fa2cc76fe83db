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

#include <nlopt.hpp>

#include "knuckle/episodes/episode.h"
#include "knuckle/io/child_process.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/io/hash.h"
#include "knuckle/io/parallel.h"
#include "knuckle/io/progress.h"
#include "knuckle/io/rng.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/scenario/belief.h"

namespace knuckle {
namespace {

constexpr const char* kDesignFolderKind = "design study of knuckle design";
constexpr const char* kJournalHeader = "# knuckle design journal 2: hash,goals,(reached,energy,miss,steps,oracle_reached,mean,sd)...,invalid";
constexpr size_t kGoalFields = 7;  // a goal's fields in a journal line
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
    o << ',' << (g.reached ? 1 : 0) << ',' << fixed(g.energy_nmm) << ',' << fixed(g.miss_deg) << ',' << g.steps << ',' << g.oracle_reached << ','
      << fixed(g.oracle_mean_nmm) << ',' << fixed(g.oracle_sd_nmm);
  std::string why = f.invalid;
  std::replace(why.begin(), why.end(), '\n', ' ');
  o << ',' << why;
  return o.str();
}
bool parse_journal_line(const std::string& line, size_t goals, DesignFigures& f) {
  std::vector<std::string> parts;
  size_t at = 0;
  const size_t fixed_fields = 2 + kGoalFields * goals;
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
    const std::string* p = &parts[2 + kGoalFields * g];
    GoalFigures gf;
    gf.reached = p[0] == "1";
    gf.energy_nmm = std::strtod(p[1].c_str(), nullptr);
    gf.miss_deg = std::strtod(p[2].c_str(), nullptr);
    gf.steps = std::atoi(p[3].c_str());
    gf.oracle_reached = std::atoi(p[4].c_str());
    gf.oracle_mean_nmm = std::strtod(p[5].c_str(), nullptr);
    gf.oracle_sd_nmm = std::strtod(p[6].c_str(), nullptr);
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
    if (std::filesystem::exists(path_)) read_into(path_, goals_, done);
    return done;
  }
  // Adds the designs of the journal at `path` to `done`.
  static void read_into(const std::string& path, size_t goals, std::map<std::string, DesignFigures>& done) {
    const std::string text = read_text_file(path, size_t{1} << 30, "a journal of knuckle design");
    if (text.rfind(kJournalHeader, 0) != 0)
      throw InputError(path, "", "is not a journal of this version of knuckle design (its first line differs); knuckle keeps its "
                                 "resumable work there: move the file away or choose another --out");
    // A line is complete only up to its newline: a study stopped in the middle of a write leaves
    // a last line without one, which is dropped here and evaluated again.
    std::istringstream in(text.substr(0, text.rfind('\n') + 1));
    std::string line;
    std::getline(in, line);  // the header
    while (std::getline(in, line)) {
      DesignFigures f;
      if (parse_journal_line(line, goals, f)) done[f.hash] = f;
    }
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

// Every goal's optimum and reachability, then the oracle of each draw for the goals reached: the
// optimum for the stiffness that draw gives, which a planner that learned the stiffness would pay.
// The same draws for every design and goal. `jobs` threads share the solves.
void evaluate_goals(const DesignStudy& st, const std::vector<Scenario>& scenarios, DesignFigures& f, int jobs) {
  const size_t ng = scenarios.size();
  parallel_for(ng, jobs, false, "goals", [&](size_t g) {
    GoalFigures& x = f.goals[g];
    double path_nmm = 0;
    x.miss_deg = rounded(rad2deg(FingerProblem(nominal_belief(scenarios[g])).goal_miss_rad(&path_nmm)));
    const PlanResult opt = plan_optimal(scenarios[g], kSearch);
    x.reached = opt.status == PlanStatus::reached;
    x.energy_nmm = rounded(x.reached ? opt.total().positive_work : path_nmm);
    x.steps = x.reached ? opt.steps() : 0;
  });
  const size_t nd = static_cast<size_t>(st.draws);
  std::vector<double> cost(ng * nd, std::nan(""));
  parallel_for(ng * nd, jobs, false, "draws", [&](size_t i) {
    const size_t g = i / nd, k = i % nd;
    if (!f.goals[g].reached) return;
    Scenario s = scenarios[g];
    s.finger.sigma = st.sigma;
    s.plant.noise = PlantNoise::per_episode;
    s.planner.seed = Rng::derive(st.seed ^ kDrawSeedSalt, static_cast<uint64_t>(k)) % static_cast<uint64_t>(kMaxSeed);
    const PlanResult r = plan_oracle(s, nullptr, kSearch);
    if (r.status == PlanStatus::reached) cost[i] = r.total().positive_work;
  });
  for (size_t g = 0; g < ng; ++g) {
    std::vector<double> costs;
    for (size_t k = 0; k < nd; ++k)
      if (!std::isnan(cost[g * nd + k])) costs.push_back(cost[g * nd + k]);
    GoalFigures& x = f.goals[g];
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

DesignFigures evaluate_design(const DesignStudy& st, const Design& d, int jobs) {
  std::vector<Scenario> scenarios;
  DesignFigures f = design_identity(st, d, scenarios);
  if (f.invalid.empty()) evaluate_goals(st, scenarios, f, jobs);
  total(st, f);
  return f;
}

namespace {

// What an invalid design (not a valid finger) gives the optimiser: a miss of this many degrees on
// every goal, and an objective no feasible design has. Validity is a box the study's ranges nearly
// always keep (their extremes are checked at load), so this is a wall, not a penalty to trade.
constexpr double kInvalidMissDeg = 90;
constexpr double kInvalidObjectiveNmm = 1e9;

// Method nlopt: NLopt over the study's ranges scaled to [0, 1] (one value: held fixed). The
// objective is the weighted energy (an unreached goal adds its stand-in, GoalFigures::energy_nmm);
// every goal's miss is an inequality constraint miss ≤ 0, so an unreachable design is infeasible to
// the optimiser, never a huge cost. First pass ISRES (a seeded evolution strategy with stochastic
// ranking of the constraints) over the box; then COBYLA from the best feasible design so far (else
// the least infeasible one). `evaluate` returns the design's index in r.
// A goal's constraint value: its miss, kept on the side of the verdict where rounding to the
// journal's four decimals would put an unreached goal at 0 (met).
double constraint(const DesignFigures& f, const GoalFigures& g) {
  if (!f.invalid.empty()) return kInvalidMissDeg;
  return g.reached ? std::min(g.miss_deg, 0.0) : std::max(g.miss_deg, 1e-4);
}

void optimise(const DesignStudy& st, DesignStudyResult& r, const std::function<size_t(const Design&, const std::string&)>& evaluate) {
  std::vector<size_t> free;
  for (size_t i = 0; i < st.variables.size(); ++i)
    if (st.variables[i].is_range()) free.push_back(i);
  const unsigned n = static_cast<unsigned>(free.size());
  auto design_of = [&](const double* u) {
    Design d;
    for (const DesignVariable& v : st.variables) d.values.push_back(v.is_range() ? v.lo : v.values.front());
    for (unsigned k = 0; k < n; ++k) {
      const DesignVariable& v = st.variables[free[k]];
      d.values[free[k]] = v.lo + std::clamp(u[k], 0.0, 1.0) * (v.hi - v.lo);
    }
    return d;
  };
  auto violation = [&](const DesignFigures& f) {
    double worst = -INFINITY;
    for (const GoalFigures& g : f.goals) worst = std::max(worst, constraint(f, g));
    return worst;
  };
  auto feasible_better = [&](long a, long b) {  // is design a better than b (b may be -1)?
    if (b < 0) return true;
    const DesignFigures &fa = r.figures[static_cast<size_t>(a)], &fb = r.figures[static_cast<size_t>(b)];
    if (fa.feasible() != fb.feasible()) return fa.feasible();
    return fa.feasible() ? fa.energy_nmm < fb.energy_nmm : violation(fa) < violation(fb);
  };
  struct Context {
    std::string phase;
    std::map<std::vector<double>, size_t> seen;  // this pass's designs
    long best = -1;  // this pass's best (feasible first)
  };
  Context ctx;
  auto figures_at = [&](const double* u) -> const DesignFigures& {
    const Design d = design_of(u);
    auto it = ctx.seen.find(d.values);
    if (it == ctx.seen.end()) {
      it = ctx.seen.emplace(d.values, evaluate(d, ctx.phase)).first;
      if (feasible_better(static_cast<long>(it->second), ctx.best)) ctx.best = static_cast<long>(it->second);
    }
    return r.figures[it->second];
  };
  using Fn = std::function<double(const double*)>;
  Fn objective = [&](const double* u) {
    const DesignFigures& f = figures_at(u);
    if (!f.invalid.empty()) return kInvalidObjectiveNmm;
    double sum = 0;
    for (size_t g = 0; g < f.goals.size(); ++g) sum += st.goals[g].weight * f.goals[g].energy_nmm;
    return sum;
  };
  // NLopt's C++ wrapper turns an exception in a callback into its own "nlopt failure": the first
  // one is kept here and NLopt stopped, and optimize()'s caller rethrows it (an InputError stays one).
  struct Callbacks {
    Fn* objective;
    std::function<const DesignFigures&(const double*)>* figures;
    std::exception_ptr error;
  };
  std::function<const DesignFigures&(const double*)> figures_fn = figures_at;
  Callbacks cb{&objective, &figures_fn, nullptr};
  auto f_c = [](unsigned, const double* u, double*, void* data) {
    Callbacks& c = *static_cast<Callbacks*>(data);
    try {
      return (*c.objective)(u);
    } catch (...) {
      if (!c.error) c.error = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  auto c_c = [](unsigned m, double* out, unsigned, const double* u, double*, void* data) {
    Callbacks& c = *static_cast<Callbacks*>(data);
    try {
      const DesignFigures& f = (*c.figures)(u);
      for (unsigned g = 0; g < m; ++g) out[g] = constraint(f, f.goals[g]);
    } catch (...) {
      if (!c.error) c.error = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  const std::vector<double> tol(st.goals.size(), 0.0);
  std::vector<double> start(n, 0.5);
  auto run = [&](const std::string& name, nlopt::algorithm alg, int evaluations) {
    ctx = Context{name, {}, -1};
    nlopt::opt opt(alg, n);
    opt.set_lower_bounds(std::vector<double>(n, 0.0));
    opt.set_upper_bounds(std::vector<double>(n, 1.0));
    opt.set_min_objective(f_c, &cb);
    opt.add_inequality_mconstraint(c_c, &cb, tol);
    opt.set_maxeval(evaluations);
    if (alg == nlopt::GN_ISRES && st.population > 0) opt.set_population(static_cast<unsigned>(st.population));
    if (alg == nlopt::LN_COBYLA) {
      opt.set_initial_step(0.1);  // a tenth of each range
      opt.set_xtol_abs(1e-4);     // a ten-thousandth of each range
    }
    OptimiserPass pass{name, opt.get_algorithm_name(), 0, "", -1};
    nlopt::srand(st.seed);  // ISRES's draws (and NLopt's own)
    std::vector<double> u = start;
    double value = 0;
    try {
      pass.result = nlopt_result_to_string(static_cast<nlopt_result>(opt.optimize(u, value)));
    } catch (const nlopt::roundoff_limited&) {
      pass.result = "ROUNDOFF_LIMITED";
    } catch (const nlopt::forced_stop&) {
      pass.result = "FORCED_STOP";
    } catch (const std::exception&) {
      if (!cb.error) throw;
    }
    if (cb.error) std::rethrow_exception(cb.error);
    pass.evaluations = static_cast<int>(ctx.seen.size());
    pass.best = ctx.best >= 0 && r.figures[static_cast<size_t>(ctx.best)].feasible() ? ctx.best : -1;
    r.passes.push_back(pass);
    // The next pass starts from the best so far (feasible first, then the least miss).
    long best = -1;
    for (size_t i = 0; i < r.figures.size(); ++i)
      if (feasible_better(static_cast<long>(i), best)) best = static_cast<long>(i);
    if (best >= 0)
      for (unsigned k = 0; k < n; ++k) {
        const DesignVariable& v = st.variables[free[k]];
        start[k] = (r.designs[static_cast<size_t>(best)].values[free[k]] - v.lo) / (v.hi - v.lo);
      }
  };
  if (st.global == "isres") run("global", nlopt::GN_ISRES, st.global_evaluations);
  if (st.local == "cobyla") run("local", nlopt::LN_COBYLA, st.local_evaluations);
}

// The best k distinct feasible designs looked at closer: each goal closed loop in MuJoCo at σ = 0
// with the base's planner, and the lattice MDP at the per-action σ (the base's too, beside them).
void confirm_best(const DesignStudy& st, DesignStudyResult& r, const DesignOptions& o) {
  std::vector<size_t> order;
  for (size_t i = 0; i < r.figures.size(); ++i)
    if (r.figures[i].feasible()) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return r.figures[a].energy_nmm < r.figures[b].energy_nmm; });
  // Distinct designs: an optimiser's last designs differ by less than a hundredth of each range,
  // and confirming one of them says what confirming the others would.
  auto near = [&](size_t a, size_t b) {
    for (size_t k = 0; k < st.variables.size(); ++k) {
      const DesignVariable& v = st.variables[k];
      const double span = v.is_range() ? v.hi - v.lo : 0;
      if (std::fabs(r.designs[a].values[k] - r.designs[b].values[k]) > 0.01 * span) return false;
    }
    return true;
  };
  std::vector<long> picked;
  for (size_t i : order) {
    if (picked.size() == static_cast<size_t>(st.confirm_designs)) break;
    // The same finger (a value that its knuckle count does not use) is the same hash.
    if (std::none_of(picked.begin(), picked.end(), [&](long k) {
          return near(i, static_cast<size_t>(k)) || r.figures[i].hash == r.figures[static_cast<size_t>(k)].hash;
        }))
      picked.push_back(static_cast<long>(i));
  }
  const bool mdp = st.confirm_mdp_sigma > 0;
  if (mdp) picked.push_back(-1);  // the base, for the MDP's figure beside the designs'
  const size_t ng = st.goals.size();
  r.confirmed.assign(picked.size(), DesignConfirmation());
  for (size_t k = 0; k < picked.size(); ++k) {
    DesignConfirmation& c = r.confirmed[k];
    c.design = picked[k];
    c.status.resize(ng), c.energy_nmm.assign(ng, std::nan("")), c.optimum_nmm.assign(ng, std::nan(""));
    c.ratio.assign(ng, std::nan("")), c.mdp_nmm.assign(ng, std::nan(""));
  }
  parallel_for(picked.size() * ng, o.jobs, !o.quiet, "best designs confirmed", [&](size_t i) {
    DesignConfirmation& c = r.confirmed[i / ng];
    const size_t g = i % ng;
    Scenario s = design_scenario(st, c.design >= 0 ? r.designs[static_cast<size_t>(c.design)] : Design{}, g, true);
    s.finger.sigma = 0;
    const PlanResult opt = plan_optimal(s, kSearch);
    if (opt.status != PlanStatus::reached) return;  // the base may not reach a goal
    c.optimum_nmm[g] = rounded(opt.total().positive_work);
    if (st.confirm_mujoco && c.design >= 0) {
      const EpisodeResult e = run_episode(s);
      c.status[g] = to_string(e.status);
      c.energy_nmm[g] = rounded(e.total().positive_work);
      c.ratio[g] = rounded(c.energy_nmm[g] / c.optimum_nmm[g]);
    }
    if (mdp) {
      Scenario n = s;
      n.finger.sigma = st.confirm_mdp_sigma;
      n.plant.noise = PlantNoise::per_action;
      LatticeMdpOptions mo;
      mo.threads = 1;  // the goals and designs are the parallel work
      require_eq1_for_lattice_mdp(n);
      const LatticeMdp m(FingerProblem(nominal_belief(n)), mo);
      if (m.solved()) c.mdp_nmm[g] = rounded(m.start_value());
    }
  });
}

// The best and the base finger's optimal plans per goal (as evaluated), "best" and "base" rows of
// best_plan.csv; an unreachable goal has no rows.
struct BestPlans {
  std::vector<PlanResult> best, base;  // per goal (status says whether reached)
};
BestPlans best_plans(const DesignStudy& st, const DesignStudyResult& r, int jobs) {
  BestPlans p;
  const size_t ng = st.goals.size();
  p.best.resize(ng), p.base.resize(ng);
  parallel_for(2 * ng, jobs, false, "best plans", [&](size_t i) {
    const size_t g = i % ng;
    if (i < ng) p.base[g] = plan_optimal(design_scenario(st, Design{}, g), kSearch);
    else if (r.best >= 0) p.best[g] = plan_optimal(design_scenario(st, r.designs[static_cast<size_t>(r.best)], g), kSearch);
  });
  return p;
}
std::string best_plan_csv(const DesignStudy& st, const BestPlans& p) {
  const int n = st.bases.rbegin()->first;  // the most knuckles of the study's fingers; a finger of fewer leaves the rest empty
  std::ostringstream o;
  o << "design,goal,step,action";
  for (int j = 1; j <= n; ++j) o << ",p" << j << "_psi";
  o << ",t_n";
  for (int j = 1; j <= n; ++j) o << ",theta" << j << "_deg";
  o << ",work_nmm\n";
  for (const auto& [name, plans] : {std::pair{"best", &p.best}, std::pair{"base", &p.base}})
    for (size_t g = 0; g < plans->size(); ++g) {
      const PlanResult& pr = (*plans)[g];
      if (pr.status != PlanStatus::reached) continue;
      for (const TraceRow& row : pr.trace) {
        o << name << ',' << st.goals[g].name << ',' << row.step << ',' << row.action;
        const int k = static_cast<int>(row.p_psi.size());
        for (int j = 0; j < n; ++j) o << ',' << (j < k ? fixed(row.p_psi[j], 4) : "");
        o << ',' << fixed(row.t_n, 4);
        for (int j = 0; j < n; ++j) o << ',' << (j < k ? fixed(rad2deg(row.theta_rad[j]), 4) : "");
        o << ',' << fixed(row.cumulative.positive_work, 4) << "\n";
      }
    }
  return o.str();
}

// The still: per goal, the base and the best finger at the end of their optimal plans (the goal as
// a green ghost, the neutral pose as a blue one).
void render_best_vs_base(const DesignStudy& st, const DesignStudyResult& r, const BestPlans& p, const std::string& png) {
  auto joined = [](const Joints& v) {
    std::string t;
    for (int j = 0; j < v.size(); ++j) t += (j ? " " : "") + fixed(v[j], 2);
    return t;
  };
  std::vector<PosePanel> panels;
  char letter = 'a';
  for (size_t g = 0; g < st.goals.size(); ++g)
    for (const bool best : {false, true}) {
      if (best && r.best < 0) continue;
      const Scenario s = design_scenario(st, best ? r.designs[static_cast<size_t>(r.best)] : Design{}, g);
      const PlanResult& pr = best ? p.best[g] : p.base[g];
      const bool reached = pr.status == PlanStatus::reached;
      PosePanel panel{s, reached ? pr.trace.back().theta_rad : s.finger.neutral_rad, s.goal.angles_rad, s.finger.neutral_rad, "", "", ""};
      panel.labels = std::string("(") + letter++ + ") " + (best ? "best design " + std::to_string(r.best) : std::string("base")) + "\ngoal\nenergy\nP\nT";
      panel.values = "\n" + st.goals[g].name + "\n" +
                     (reached ? fixed(pr.total().positive_work, 1) + " N mm\n" + joined(pr.trace.back().p_psi) +
                                    " psi\n" + fixed(pr.trace.back().t_n, 0) + " N"
                              : std::string("unreachable\n-\n-"));  // the overlay's font is ASCII
      panel.legend = "optimal plan's end; green: goal, blue: neutral";
      panels.push_back(panel);
    }
  render_pose_panels(panels, png, 480, 360);
}

// The journal lines of designs `which` of r, in their order: a folder's figures.journal.
std::string journal_text(const DesignStudyResult& r) {
  std::string out = std::string(kJournalHeader) + "\n";
  std::set<std::string> written;
  for (const DesignFigures& f : r.figures)
    if (!f.hash.empty() && written.insert(f.hash).second) out += journal_line(f) + "\n";
  return out;
}

}  // namespace

DesignStudyResult run_design_study(const DesignStudy& st, const DesignOptions& o) {
  check_output_folder(o.out_dir, kDesignFolderKind);  // before the work
  if ((o.shards > 1 || !o.merge.empty()) && st.method == "nlopt")
    throw InputError(st.source, "key 'search.method'", std::string("nlopt is one optimiser's sequence of designs, which ") +
                                                         (o.merge.empty() ? "--shard cannot split" : "--merge cannot join") + "; expected grid or lhs");
  const std::string study_text = read_text_file(st.source, kMaxScenarioBytes, "a design study (docs/design.md)");
  DesignStudyResult r;
  Journal journal(o.out_dir, st.goals.size());
  std::map<std::string, DesignFigures> done = journal.read();
  for (const std::string& dir : o.merge) {  // a shard's folder: made by this study, its figures taken
    const std::string made_by = read_text_file(dir + "/study.yaml", kMaxScenarioBytes, "a design shard's study");
    if (made_by != study_text)
      throw InputError(dir + "/study.yaml", "", "differs from the study " + st.source + "; expected shard folders of this study");
    Journal::read_into(dir + "/figures.journal", st.goals.size(), done);
  }
  const bool merging = !o.merge.empty();
  if (!merging) journal.open();
  if (o.shards > 1) r.shard = std::to_string(o.shard) + "/" + std::to_string(o.shards);

  std::mutex m;  // r's vectors, as the optimiser's evaluations append to them
  size_t missing = 0;
  long first_missing = -1;
  // A design's figures, from the journal (or the shards) or evaluated now (and journalled); `f` and
  // `scenarios` are its identity (design_identity).
  auto figures_of = [&](DesignFigures f, const std::vector<Scenario>& scenarios, int jobs, bool& resumed) {
    if (const auto it = done.find(f.hash); it != done.end()) {
      f = it->second;
      resumed = true;
    } else if (!merging) {
      if (f.invalid.empty()) evaluate_goals(st, scenarios, f, jobs);
      journal.append(journal_line(f));
    }
    total(st, f);
    return f;
  };
  if (st.method == "nlopt") {
    const size_t budget = static_cast<size_t>((st.global == "none" ? 0 : st.global_evaluations) + (st.local == "none" ? 0 : st.local_evaluations));
    Progress progress("designs (optimiser)", budget, !o.quiet);
    std::map<std::string, size_t> row_of;  // a design asked for again (by a later pass) is not evaluated again
    auto evaluate = [&](const Design& d, const std::string& phase) {
      std::vector<Scenario> scenarios;
      const DesignFigures identity = design_identity(st, d, scenarios);
      const std::string hash = identity.hash;
      if (const auto it = row_of.find(hash); it != row_of.end()) return it->second;
      bool resumed = false;
      DesignFigures f = figures_of(identity, scenarios, o.jobs, resumed);
      const std::lock_guard<std::mutex> lock(m);
      r.number.push_back(r.designs.size());
      r.designs.push_back(d), r.phase.push_back(phase), r.figures.push_back(f);
      r.resumed += resumed;
      progress.set_what("designs (optimiser, " + phase + " pass)");
      progress.advance();
      return row_of[hash] = r.designs.size() - 1;
    };
    optimise(st, r, evaluate);
  } else {
    const std::vector<Design> all = study_designs(st);
    for (size_t i = 0; i < all.size(); ++i)
      if (static_cast<int>(i % static_cast<size_t>(o.shards)) == o.shard) r.designs.push_back(all[i]), r.number.push_back(i);
    r.phase.assign(r.designs.size(), st.method);
    r.figures.resize(r.designs.size());
    std::vector<char> resumed(r.designs.size(), 0);
    parallel_for(r.designs.size(), o.jobs, !o.quiet, "designs", [&](size_t i) {
      bool was = false;
      std::vector<Scenario> scenarios;
      const DesignFigures identity = design_identity(st, r.designs[i], scenarios);
      r.figures[i] = figures_of(identity, scenarios, 1, was);
      resumed[i] = was;
      if (merging && !was) {
        const std::lock_guard<std::mutex> lock(m);
        ++missing;
        if (first_missing < 0 || static_cast<long>(i) < first_missing) first_missing = static_cast<long>(i);
      }
    });
    r.resumed = static_cast<int>(std::count(resumed.begin(), resumed.end(), 1));
  }
  if (missing)
    throw InputError(o.merge.front(), "", "the shard folders hold " + std::to_string(r.designs.size() - missing) + " of the study's " +
                                              std::to_string(r.designs.size()) + " designs (design " + std::to_string(r.number[static_cast<size_t>(first_missing)]) +
                                              " is in none of them); expected every shard of the study");
  r.evaluated = static_cast<int>(r.designs.size()) - r.resumed;
  r.baseline = evaluate_design(st, Design{}, o.jobs);
  r.pareto = pareto_front(st, r.figures);
  for (size_t i = 0; i < r.figures.size(); ++i)
    if (r.figures[i].feasible() && (r.best < 0 || r.figures[i].energy_nmm < r.figures[static_cast<size_t>(r.best)].energy_nmm))
      r.best = static_cast<long>(i);
  const bool whole = o.shards == 1;
  if (st.confirm_designs > 0 && whole) confirm_best(st, r, o);
  const BestPlans plans = whole ? best_plans(st, r, o.jobs) : BestPlans{};
  OutputFolder out(o.out_dir, kDesignFolderKind);
  out.write("designs.csv", designs_csv(st, r));
  out.write("report.md", design_report_md(st, r));
  out.write("study.yaml", study_text);
  out.write("base.yaml", st.base_text);
  for (const auto& [count, base] : st.bases)  // the fingers of the other knuckle counts
    if (base.path != st.base_path) out.write("base_" + std::to_string(count) + "_knuckles.yaml", base.text);
  out.write("figures.journal", journal_text(r));
  if (whole) out.write("best_plan.csv", best_plan_csv(st, plans));
  // The pictures go into the folder being built, so they appear with it; one that fails costs
  // neither the tables nor the other pictures.
  std::string error;
  if (whole && !o.plot_script.empty()) try {
      const ChildStatus cs = run_child({o.python, path_argument(o.plot_script), path_argument(out.path())});
      if (!cs.ok()) error = o.python + " " + o.plot_script + ": " + cs.describe();
    } catch (const std::exception& e) {
      error = e.what();
    }
  if (whole && o.still) try {
      render_best_vs_base(st, r, plans, out.path() + "/best_vs_base.png");
    } catch (const std::exception& e) {
      error += (error.empty() ? "" : "; ") + std::string("best_vs_base.png: ") + e.what();
    }
  out.commit();
  journal.remove();
  if (!error.empty())
    throw std::runtime_error("the pictures were not all drawn (" + error + "); the tables and the report are complete in " +
                             out.target() + " (--no-plot skips the pictures)");
  return r;
}

std::string design_journal_line(const DesignFigures& f) { return journal_line(f); }
std::string design_journal_header() { return kJournalHeader; }

std::string designs_csv(const DesignStudy& st, const DesignStudyResult& r) {
  std::ostringstream o;
  o << "design,phase,hash";
  for (const DesignVariable& v : st.variables) o << ',' << v.name();
  o << ",feasible,energy_nmm,worst_energy_nmm,robust_nmm,draws_reached,pareto";
  for (const DesignGoal& g : st.goals)
    o << ',' << g.name << "_reached," << g.name << "_miss_deg," << g.name << "_energy_nmm," << g.name << "_steps," << g.name << "_oracle_reached,"
      << g.name << "_oracle_mean_nmm," << g.name << "_oracle_sd_nmm";
  o << ",invalid\n";
  const std::set<size_t> front(r.pareto.begin(), r.pareto.end());
  for (size_t i = 0; i < r.designs.size(); ++i) {
    const DesignFigures& f = r.figures[i];
    o << r.number[i] << ',' << r.phase[i] << ',' << f.hash;
    const int n = design_count(st, r.designs[i]);
    for (size_t k = 0; k < st.variables.size(); ++k)  // a knuckle this design's finger has not: blank
      o << ',' << (st.variables[k].knuckle > n ? "" : shortest_decimal(r.designs[i].values[k]));
    o << ',' << (f.feasible() ? 1 : 0) << ',' << (f.feasible() ? fixed(f.energy_nmm) : "") << ','
      << (f.feasible() ? fixed(f.worst_energy_nmm) : "") << ','
      << (f.feasible() && f.draws_reached > 0 ? fixed(f.robust_nmm) : "") << ',' << fixed(f.draws_reached, 4) << ','
      << (front.count(i) ? 1 : 0);
    for (const GoalFigures& g : f.goals)
      o << ',' << (g.reached ? 1 : 0) << ',' << (f.invalid.empty() ? fixed(g.miss_deg) : "") << ',' << (g.reached ? fixed(g.energy_nmm) : "") << ',' << (g.reached ? std::to_string(g.steps) : "")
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
    o << " `" << v.name() << "` "
      << (v.is_range() ? "[" + shortest_decimal(v.lo) + ", " + shortest_decimal(v.hi) + "]"
                       : v.values.size() == 1 ? "= " + shortest_decimal(v.values[0]) + " (held)" : std::to_string(v.values.size()) + " values");
  size_t feasible = 0;
  for (const DesignFigures& f : r.figures) feasible += f.feasible();
  if (!r.shard.empty())
    o << ".\n\n**Shard " << r.shard << "** of the study: its designs alone; `knuckle design STUDY --merge` of every shard's folder "
      << "gives the whole study";
  o << ".\n\n" << r.designs.size() << " designs (" << st.method << (st.method != "grid" ? ", seed " + std::to_string(st.seed) : "")
    << "), " << feasible << " feasible (every goal reachable). Energy: the exact optimum's positive work on Eq. 1, weighted over the goals (N·mm). "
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
  if (r.best >= 0) row(std::to_string(r.number[static_cast<size_t>(r.best)]), r.designs[static_cast<size_t>(r.best)].values, r.figures[static_cast<size_t>(r.best)]);
  else o << "| none feasible |\n";
  row("base", {}, r.baseline);
  if (!r.passes.empty()) {
    o << "\n## The optimiser (NLopt)\n\nThe objective: the weighted energy; each goal's miss (the lattice's least worst-joint error "
         "beyond the tolerance, degrees) a constraint miss ≤ 0, so an unreachable design is infeasible, not expensive. Each pass "
         "starts from the best design before it.\n\n| pass | algorithm | designs asked for | NLopt's result | its best feasible energy |\n"
         "|---|---|---|---|---|\n";
    for (const OptimiserPass& p : r.passes)
      o << "| " << p.name << " | " << p.algorithm << " | " << p.evaluations << " | " << p.result << " | "
        << (p.best >= 0 ? fixed(r.figures[static_cast<size_t>(p.best)].energy_nmm, 1) + " (design " + std::to_string(p.best) + ")" : "none feasible")
        << " |\n";
    o << "\n" << r.designs.size() << " distinct designs evaluated in all.\n";
  }
  if (!r.confirmed.empty()) {
    const bool mdp = st.confirm_mdp_sigma > 0;
    o << "\n## The best designs looked at closer\n\n";
    if (st.confirm_mujoco)
      o << "MuJoCo: each goal planned and executed step by step in MuJoCo at σ = 0 with the base's planner at the goal's full "
           "tolerance, against the exact optimum on Eq. 1 at that tolerance"
        << (st.margin_deg > 0 ? " (the study's energy is judged " + shortest_decimal(st.margin_deg) + "° inside it)" : std::string()) << ". ";
    if (mdp)
      o << "Lattice MDP: the expected positive work of the best angle-blind policy under per-action stiffness noise σ = "
        << shortest_decimal(st.confirm_mdp_sigma) << " (docs/DESIGN.md §6), the base's beside.";
    o << "\n\n| design | goal | study's energy | exact optimum |" << (st.confirm_mujoco ? " MuJoCo closed loop | ratio | status |" : "")
      << (mdp ? " lattice MDP at σ |" : "") << "\n|---|---|---|---|" << (st.confirm_mujoco ? "---|---|---|" : "") << (mdp ? "---|" : "") << "\n";
    auto cell = [](double v, int d) { return std::isnan(v) ? std::string("—") : fixed(v, d); };
    for (const DesignConfirmation& c : r.confirmed)
      for (size_t g = 0; g < st.goals.size(); ++g) {
        const DesignFigures& f = c.design >= 0 ? r.figures[static_cast<size_t>(c.design)] : r.baseline;
        o << "| " << (c.design >= 0 ? std::to_string(c.design) : "base") << " | " << st.goals[g].name << " | "
          << (f.goals[g].reached ? fixed(f.goals[g].energy_nmm, 1) : "unreachable") << " | " << cell(c.optimum_nmm[g], 1) << " |";
        if (st.confirm_mujoco)
          o << ' ' << cell(c.energy_nmm[g], 1) << " | " << cell(c.ratio[g], 3) << " | " << (c.status[g].empty() ? "—" : c.status[g]) << " |";
        if (mdp) o << ' ' << cell(c.mdp_nmm[g], 1) << " |";
        o << "\n";
      }
  }
  o << "\n## Pareto front: energy against " << (st.draws > 0 ? "robustness" : "the worst goal's energy") << "\n\n";
  header();
  for (size_t i : r.pareto) row(std::to_string(r.number[i]), r.designs[i].values, r.figures[i]);
  if (r.pareto.empty()) o << "| none |\n";
  if (r.designs.size() <= 40) {
    o << "\n## Every design\n\n";
    header();
    for (size_t i = 0; i < r.designs.size(); ++i) row(std::to_string(r.number[i]), r.designs[i].values, r.figures[i]);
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
