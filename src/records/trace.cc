#include "knuckle/records/trace.h"

#include <cstdio>
#include <sstream>

#include "knuckle/io/files.h"
#include "knuckle/io/json.h"
#include "knuckle/planners/plan_result.h"

namespace knuckle {

namespace {
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
}  // namespace

std::string trace_csv(const PlanResult& r) {
  std::ostringstream o;
  const int n = r.knuckles();
  o << "step,action," << knuckle_columns("p", "_psi", n) << ",t_n," << knuckle_columns("theta", "_deg", n)
    << ",cost_eq2_nmm,cost_positive_work_nmm,cum_eq2_nmm,cum_positive_work_nmm,plan_s\n";
  for (const TraceRow& w : r.trace) {
    o << w.step << ',' << action_name(w.action, n);
    for (int j = 0; j < n; ++j) o << ',' << fmt("%.4f", w.p_psi[j]);
    o << ',' << fmt("%.4f", w.t_n);
    for (int j = 0; j < n; ++j) o << ',' << fmt("%.6f", rad2deg(w.theta_rad[j]));
    o << ',' << fmt("%.9g", w.cost.eq2) << ',' << fmt("%.9g", w.cost.positive_work) << ','
      << fmt("%.9g", w.cumulative.eq2) << ',' << fmt("%.9g", w.cumulative.positive_work) << ','
      << fmt("%.6f", w.plan_s) << '\n';
  }
  return o.str();
}

std::string trace_json(const PlanResult& r) {
  // One row per line: a long trace stays readable and diffable.
  std::string o = "[\n";
  for (size_t i = 0; i < r.trace.size(); ++i) {
    const TraceRow& w = r.trace[i];
    const Json row = {{"step", w.step},
                      {"action", action_name(w.action, r.knuckles())},
                      {"p_psi", json_vector(w.p_psi)},
                      {"t_n", w.t_n},
                      {"theta_deg", json_vector(w.theta_rad * (180 / M_PI))},
                      {"cost_eq2_nmm", w.cost.eq2},
                      {"cost_positive_work_nmm", w.cost.positive_work},
                      {"cum_eq2_nmm", w.cumulative.eq2},
                      {"cum_positive_work_nmm", w.cumulative.positive_work},
                      {"plan_s", w.plan_s}};
    o += "  " + row.dump(-1, ' ', false, Json::error_handler_t::replace) + (i + 1 < r.trace.size() ? ",\n" : "\n");
  }
  return o + "]\n";
}

void write_trace(const std::string& path, const PlanResult& r) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  write_file_atomic(path, json ? trace_json(r) : trace_csv(r));
}

namespace {
std::string deg3(const Joints& v_rad) { return joined_deg(v_rad); }
}  // namespace

std::string summary_text(const Scenario& s, const PlanResult& r) {
  const TraceRow& f = r.trace.back();
  char tree_line[128] = "";
  if (r.method == "mcts")
    std::snprintf(tree_line, sizeof tree_line, "tree             %zu nodes at most, deepest selection path %d\n", r.nodes,
                  r.max_depth);
  if (std::isfinite(r.expected_nmm))
    std::snprintf(tree_line, sizeof tree_line, "expected cost    %.3f N·mm (the lattice MDP's, over the noise; %zu states, %ld policy iterations)\n",
                  r.expected_nmm, r.nodes, r.iterations);
  const std::string tree = tree_line;
  char b[2048];
  std::snprintf(b, sizeof b,
                "method           %s (planner cost: %s, sigma %.3g%s, seed %llu)\n"
                "goal             %s (%s) deg from neutral (%s) deg\n"
                "status           %s%s%s\n"
                "steps            %d (reversals %d, of which pressure %d, free %d)\n"
                "cost eq2         %.3f N·mm\n"
                "cost pos. work   %.3f N·mm\n"
                "planning time    %.4f s (%ld %s)\n"
                "%s"
                "final P          %s psi\n"
                "final T          %.2f N\n"
                "final theta      %s deg\n",
                r.method.c_str(), to_string(s.problem.cost), s.finger.sigma,
                s.plant.noise == PlantNoise::per_episode && s.finger.sigma > 0 ? " per episode" : "",
                static_cast<unsigned long long>(s.planner.seed), s.goal.name.c_str(), deg3(s.goal.angles_rad).c_str(),
                deg3(s.finger.neutral_rad).c_str(), to_string(r.status), r.reason.empty() ? "" : ": ",
                r.reason.c_str(), r.steps(), r.reversals, r.pressure_reversals, r.free_reversals, r.total().eq2,
                r.total().positive_work, r.planning_s, r.iterations,
                r.method == "mcts" ? "iterations" : r.method == "lattice-mdp" ? "policy iterations" : "states settled", tree.c_str(), joined(f.p_psi).c_str(), f.t_n,
                deg3(f.theta_rad).c_str());
  if (f.theta_true_rad != f.theta_rad)  // the readings above (a noisy sensor); what the finger really did
    return std::string(b) + probe_line(r) + "true theta       " + deg3(f.theta_true_rad) + " deg (the reading's noise " +
           std::to_string(plant_sensing(s.plant).reading_sd_deg()).substr(0, 5) + " deg, plant.sensors " +
           to_string(s.plant.sensors) + ")\n";
  return std::string(b) + probe_line(r);
}

std::string probe_line(const RunSummary& r) {
  if (r.probe_steps == 0) return "";
  return "probe            " + std::to_string(r.probe_steps) +
         " steps of T+ before any pressure, while the stiffness was uncertain (planner.probe_sd)\n";
}

std::string summary_json(const Scenario& s, const PlanResult& r) {
  const TraceRow& f = r.trace.back();
  const Json j = {{"method", r.method},
                  {"goal", s.goal.name},
                  {"status", to_string(r.status)},
                  {"reason", r.reason},
                  {"sigma", s.finger.sigma},
                  {"seed", s.planner.seed},
                  {"planner_cost", to_string(s.problem.cost)},
                  {"steps", r.steps()},
                  {"cost_eq2_nmm", r.total().eq2},
                  {"cost_positive_work_nmm", r.total().positive_work},
                  {"planning_s", r.planning_s},
                  {"iterations", r.iterations},
                  {"nodes", r.nodes},
                  {"max_depth", r.max_depth},
                  {"reversals", r.reversals},
                  {"pressure_reversals", r.pressure_reversals}, {"free_reversals", r.free_reversals},
                  {"probe_steps", r.probe_steps},
                  {"expected_nmm", std::isfinite(r.expected_nmm) ? Json(r.expected_nmm) : Json(nullptr)},
                  {"final_p_psi", json_vector(f.p_psi)},
                  {"final_t_n", f.t_n},
                  {"final_theta_deg", json_vector(f.theta_rad * (180 / M_PI))}};
  return json_text(j);
}

}  // namespace knuckle
