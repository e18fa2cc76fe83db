// knuckle's Python bindings (pybind11): the module `knuckle._knuckle`, which python/knuckle/
// wraps (load_scenario with overrides, plan, optimal, episode, render, the Gymnasium-style
// environment). Results keep their trace as columns in C++ memory, and the NumPy arrays Python
// sees are views of it (no copy; the array keeps its result alive). Long calls release the GIL.
// knuckle's InputError (bad input: file, key, expectation) becomes knuckle.InputError, a
// ValueError, with the same message the CLI prints.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "knuckle/sim/model_file.h"
#include "knuckle/scenario/belief.h"
#include "knuckle/episodes/env.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/loop/agent.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"
#include "knuckle/problem/finger_problem.h"
#include "knuckle/planners/lattice_mdp.h"
#include "knuckle/planners/lattice_search.h"
#include "knuckle/loop/loop.h"
#include "knuckle/sim/mujoco_world.h"
#include "knuckle/planners/plan_result.h"
#include "knuckle/sim/plant.h"
#include "knuckle/render/render_episode.h"
#include "knuckle/render/renderer.h"
#include "knuckle/records/run_folder.h"
#include "knuckle/scenario/scenario.h"
#include "knuckle/records/trace.h"
#include "knuckle/loop/plan.h"
#include "knuckle/worlds/quasi_static_world.h"
#include "knuckle/worlds/noisy_sensor_world.h"

namespace py = pybind11;

namespace knuckle::python {
namespace {

constexpr double kDeg = 180.0 / M_PI;
constexpr long long kMaxFrameBytes = 4ll << 30;  // frames rendered into memory (4 GiB)

// A trace as columns: name → values (rows × width, row-major). What Result.trace and Env.trace
// show as NumPy arrays without copying.
struct Columns {
  struct Column {
    std::vector<double> values;
    int width = 1;
  };
  std::vector<std::string> order;
  std::map<std::string, Column> by_name;

  Column& column(const std::string& name, int width) {
    auto [it, added] = by_name.try_emplace(name);
    if (added) {
      order.push_back(name);
      it->second.width = width;
    }
    return it->second;
  }
  void add(const std::string& name, double v) { column(name, 1).values.push_back(v); }
  // One number per knuckle (`n` of them; a vector a row leaves unset, as a plan's prediction, is zeros).
  void add(const std::string& name, const Joints& v, int n, double scale = 1) {
    if (n < 1 || n > kMaxKnuckles) throw std::logic_error("Columns::add: a per-knuckle column of " + std::to_string(n));
    Column& c = column(name, n);
    for (int j = 0; j < n; ++j) c.values.push_back(j < v.size() ? v[j] * scale : 0.0);
  }
  // One row of what every run records (plan_result.h TraceRow), in the paper's units.
  void add_row(const TraceRow& w) {
    add("step", w.step);
    add("action", w.action);
    const int n = static_cast<int>(w.p_psi.size());
    add("p_psi", w.p_psi, n);
    add("t_n", w.t_n);
    add("theta_deg", w.theta_rad, n, kDeg);
    add("theta_pred_deg", w.theta_pred_rad, n, kDeg);
    add("cost_eq2_nmm", w.cost.eq2);
    add("cost_positive_work_nmm", w.cost.positive_work);
    add("cum_eq2_nmm", w.cumulative.eq2);
    add("cum_positive_work_nmm", w.cumulative.positive_work);
    add("plan_s", w.plan_s);
  }
};

// One column as an array: a view kept alive by `owner` (the Python object holding the Columns),
// or, with a null handle, a copy (pybind11 copies when an array has no base).
py::array column_view(const Columns& c, const std::string& name, py::handle owner) {
  const Columns::Column& col = c.by_name.at(name);
  const py::ssize_t rows = static_cast<py::ssize_t>(col.values.size() / static_cast<size_t>(col.width));
  py::array a = col.width == 1
                    ? py::array(py::dtype::of<double>(), {rows}, {py::ssize_t(sizeof(double))}, col.values.data(), owner)
                    : py::array(py::dtype::of<double>(), {rows, py::ssize_t(col.width)},
                                {py::ssize_t(sizeof(double)) * col.width, py::ssize_t(sizeof(double))},
                                col.values.data(), owner);
  // Read-only: the trace is what happened.
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// `owner` none: copies (a trace that still grows, the environment's, would move under a view).
py::dict trace_dict(const Columns& c, const py::object& owner) {
  py::dict d;
  for (const std::string& name : c.order) {
    d[py::str(name)] = column_view(c, name, owner.is_none() ? py::handle() : py::handle(owner));
  }
  return d;
}

// What plan, optimal and episode return.
struct Result {
  std::string method;  // "mcts", "optimal", "episode"
  RunSummary summary;
  StepCost total;
  int steps = 0;
  double wall_s = 0, sim_s = 0;  // episodes
  Columns trace;
  std::vector<std::vector<double>> qpos;  // per row, for drawing it
  std::string summary_text;
};

Result from_plan(const Scenario& s, const PlanResult& r) {
  Result out;
  out.method = r.method;
  out.summary = r;
  out.total = r.total();
  out.steps = r.steps();
  for (const TraceRow& w : r.trace) {
    out.trace.add_row(w);
    out.qpos.push_back({w.theta_rad.data(), w.theta_rad.data() + w.theta_rad.size()});
  }
  out.summary_text = summary_text(s, r);
  return out;
}

Result from_episode(const Scenario& s, const EpisodeResult& r) {
  Result out;
  out.method = "episode";
  out.summary = r;
  out.total = r.total();
  out.steps = r.steps();
  out.wall_s = r.wall_s;
  out.sim_s = r.sim_s;
  const RecordedEpisode drawn = record(s, r);
  for (const EpisodeRow& w : r.trace) {
    out.trace.add_row(w);
    const int n = s.finger.knuckles();
    out.trace.add("theta_eq1_deg", w.theta_eq1_rad, n, kDeg);
    out.trace.add("sim_time_s", w.sim_time_s);
    out.trace.add("settled", w.settled ? 1 : 0);
    out.trace.add("offset_deg", w.offset_rad, n, kDeg);
    out.trace.add("stiffness_factor", w.stiffness_factor.size() ? w.stiffness_factor : Joints::Ones(n), n);
    out.qpos.push_back(drawn.steps[static_cast<size_t>(w.step)].qpos);
  }
  out.summary_text = episode_summary_text(s, r);
  return out;
}

void refuse_gripper(const Scenario& s, const char* what) {
  if (s.gripper.enabled)
    throw InputError(s.source, "key 'gripper'",
                     std::string(what) + " drives one finger; this scenario has a gripper section (two fingers and an "
                                         "object): run it with `knuckle episode`");
}

// Frames of a result, interpolated as `knuckle render` does them (render_episode.h), as RGB.
RecordedEpisode recorded(const Scenario& s, const Result& r) {
  RecordedEpisode e;
  e.scenario = s;
  const auto& col = r.trace.by_name;
  for (size_t i = 0; i < r.qpos.size(); ++i) {
    RecordedStep st;
    st.step = static_cast<int>(col.at("step").values[i]);
    const int n = s.finger.knuckles();
    st.action = action_name(static_cast<int>(col.at("action").values[i]), n);
    st.p_psi = st.predicted_rad = Joints::Zero(n);
    for (int j = 0; j < n; ++j) {
      st.p_psi[j] = col.at("p_psi").values[n * i + j];
      st.predicted_rad[j] = col.at("theta_pred_deg").values[n * i + j] / kDeg;
    }
    st.t_n = col.at("t_n").values[i];
    st.cum_eq2 = col.at("cum_eq2_nmm").values[i];
    st.cum_positive_work = col.at("cum_positive_work_nmm").values[i];
    st.sim_time_s = col.count("sim_time_s") ? col.at("sim_time_s").values[i] : 0;
    st.qpos = r.qpos[i];
    e.steps.push_back(st);
  }
  return e;
}

// The environment (episodes/env.h) with the lock every binding holds while it uses it: its long
// calls release the GIL, so two Python threads may reach one environment at once (a reset would
// free the world under a step).
struct LockedEnv {
  LockedEnv(const Scenario& s, EnvWorld world, EnvOptions o) : env(s, world, o) {}
  Env env;
  std::unique_ptr<Renderer> renderer;
  mutable std::recursive_mutex mu;
};

// An environment's rows as columns, with the MuJoCo time of each where it has one.
Columns env_columns(const Env& e) {
  Columns c;
  for (size_t i = 0; i < e.trace().size(); ++i) {
    c.add_row(e.trace()[i]);
    if (!e.sim_time_s().empty()) c.add("sim_time_s", e.sim_time_s()[i]);
  }
  return c;
}

// A Python int (any size; a NumPy integer too) as a long long, or an InputError naming `where` and
// `name` and what was expected. pybind11's own conversion to int raises a TypeError listing the C++
// signatures for an int beyond 64 bits, and takes a bool for an int.
long long whole_number(const py::handle& v, const std::string& where, const std::string& name, const std::string& expected) {
  auto refuse = [&]() -> long long {
    throw InputError(where, name, expected + ", got " + py::repr(v).cast<std::string>());
  };
  if (PyBool_Check(v.ptr()) || !PyIndex_Check(v.ptr())) return refuse();
  const py::object i = py::reinterpret_steal<py::object>(PyNumber_Index(v.ptr()));
  if (!i) {
    PyErr_Clear();
    return refuse();
  }
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0 || (n == -1 && PyErr_Occurred())) {
    PyErr_Clear();
    return refuse();
  }
  return n;
}

// An action for FingerEnv.step / available: any Python int; out of [0, 2N + 2) an InputError naming the range.
int action_of(const py::handle& v, const char* where, int actions) {
  const std::string expected = "expected an integer in [0, " + std::to_string(actions) +
                               ") (see FingerEnv.action_names)";
  const long long a = whole_number(v, where, "action", expected);
  if (a < 0 || a >= actions) throw InputError(where, "action", expected + ", got " + std::to_string(a));
  return static_cast<int>(a);
}

py::array_t<double> vec(const Joints& v, double scale = 1) {
  py::array_t<double> a(v.size());
  for (int j = 0; j < v.size(); ++j) a.mutable_at(j) = v[j] * scale;
  return a;
}

py::array frames_array(std::vector<unsigned char>&& rgb, py::ssize_t frames, int width, int height) {
  auto* owned = new std::vector<unsigned char>(std::move(rgb));
  py::capsule free_it(owned, [](void* p) { delete static_cast<std::vector<unsigned char>*>(p); });
  std::vector<py::ssize_t> shape = {height, width, 3};
  if (frames >= 0) shape.insert(shape.begin(), frames);
  return py::array(py::dtype::of<unsigned char>(), shape, owned->data(), free_it);
}

// `_render`: the episode `r` of `s` drawn to a video (mp4 or gif: returns None) or into memory
// (an array of frames, height x width x 3).
py::object render_result(const Scenario& s, const Result& r, int width, int height, int frames_per_step,
                         const std::string& mp4, const std::string& gif) {
  refuse_gripper(s, "render");
  RenderOptions o = render_options(s);
  o.width = width, o.height = height, o.frames_per_step = frames_per_step;
  o.mp4 = mp4, o.gif = gif;
  check_render_settings(o);  // as `knuckle render` does: before anything is sized or drawn
  const RecordedEpisode e = recorded(s, r);
  if (!mp4.empty() || !gif.empty()) {
    py::gil_scoped_release free;
    render_episode(e, o);
    return py::object(py::none());
  }
  // Into memory: the frames `knuckle render` would draw, without the hold at the end; refused
  // before drawing if they would not fit in a bound a machine can hold.
  const double bytes = (1.0 + static_cast<double>(e.steps.size() - 1) * frames_per_step) * width * height * 3;
  if (bytes > kMaxFrameBytes)
    throw InputError("render", "frames",
                     "the frames would take " + std::to_string(static_cast<long long>(bytes / (1 << 20))) +
                         " MiB; expected at most " + std::to_string(kMaxFrameBytes >> 20) +
                         " MiB in memory: render fewer or smaller frames, or to a video (mp4=...)");
  std::vector<unsigned char> all;
  all.reserve(static_cast<size_t>(bytes));
  py::ssize_t n = 0;
  {
    py::gil_scoped_release free;
    Renderer renderer(scenario_model_file(s), width, height, o.view(false));
    std::vector<unsigned char> rgb;
    auto draw = [&](const RecordedStep& st, const std::vector<double>& qpos) {
      Frame f;
      f.qpos = qpos;
      f.goal_rad = s.goal.angles_rad;
      f.predicted_rad = st.predicted_rad;
      renderer.render(f, rgb);
      all.insert(all.end(), rgb.begin(), rgb.end());
      ++n;
    };
    draw(e.steps[0], e.steps[0].qpos);
    for (size_t k = 1; k < e.steps.size(); ++k)
      for (int f = 1; f <= frames_per_step; ++f) {
        const double t = static_cast<double>(f) / frames_per_step;
        std::vector<double> q(e.steps[k].qpos.size());
        for (size_t i = 0; i < q.size(); ++i) q[i] = (1 - t) * e.steps[k - 1].qpos[i] + t * e.steps[k].qpos[i];
        draw(e.steps[k], q);
      }
  }
  return py::object(frames_array(std::move(all), n, width, height));
}

// Env's methods hold its lock (Env::mu) while they touch it.
using Lock = std::lock_guard<std::recursive_mutex>;

// FingerEnv.render: the environment's pose now, one frame of width x height.
py::array env_render(LockedEnv& e, const py::object& w, const py::object& h) {
  const std::string pixels = "expected a whole number in [" + std::to_string(kMinPixels) + ", " +
                             std::to_string(kMaxPixels) + "] pixels";
  auto size = [&](const py::object& v, const char* name) {
    const long long n = whole_number(v, "FingerEnv.render", name, pixels);
    if (n < kMinPixels || n > kMaxPixels) throw InputError("FingerEnv.render", name, pixels + ", got " + std::to_string(n));
    return static_cast<int>(n);
  };
  const int width = size(w, "width"), height = size(h, "height");
  std::vector<unsigned char> rgb;
  {
    py::gil_scoped_release free;
    Lock lock(e.mu);
    const Scenario& s = e.env.scenario();
    if (!e.renderer || e.renderer->width() != width || e.renderer->height() != height)
      e.renderer = std::make_unique<Renderer>(scenario_model_file(s), width, height, s.render.view(false));
    Frame f;
    f.qpos = e.env.pose(e.renderer->nq());
    f.goal_rad = s.goal.angles_rad;
    f.predicted_rad = e.env.last().theta_pred_rad;
    e.renderer->render(f, rgb);
  }
  return frames_array(std::move(rgb), -1, width, height);
}

// InputError raised in C++ arrives in Python as knuckle.InputError (a ValueError).
void bind_errors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    }
  });
}

void bind_scenario(py::module_& m) {
  py::class_<Scenario>(m, "Scenario", "A validated scenario (models/*.yaml) with any overrides applied.")
      .def_readonly("source", &Scenario::source)
      .def_property_readonly("goal_name", [](const Scenario& s) { return s.goal.name; })
      .def_property_readonly("goal_deg", [](const Scenario& s) { return vec(s.goal.angles_rad, kDeg); })
      .def_property_readonly("neutral_deg", [](const Scenario& s) { return vec(s.finger.neutral_rad, kDeg); })
      .def_property_readonly("tolerance_deg", [](const Scenario& s) { return s.goal.tolerance_rad * kDeg; })
      .def_property_readonly("sigma", [](const Scenario& s) { return s.finger.sigma; })
      .def_property_readonly("seed", [](const Scenario& s) { return s.planner.seed; })
      .def_property_readonly("step_cap", [](const Scenario& s) { return s.planner.step_cap; })
      .def_property_readonly("pressure_max_psi", [](const Scenario& s) { return vec(s.finger.pressure_max_psi); })
      .def_property_readonly("knuckles", [](const Scenario& s) { return s.finger.knuckles(); })
      .def_property_readonly("tension_max_n", [](const Scenario& s) { return s.finger.tension_max_n; })
      .def_property_readonly("gripper", [](const Scenario& s) { return s.gripper.enabled; })
      .def_property_readonly("model_path", [](const Scenario& s) { return scenario_model_file(s); })
      .def_property_readonly("render_fps", [](const Scenario& s) { return s.render.fps; })
      .def_property_readonly("pressure_step_psi", [](const Scenario& s) { return s.problem.pressure_step_psi; })
      .def_property_readonly("tension_step_n", [](const Scenario& s) { return s.problem.tension_step_n; })
      .def("to_yaml", &to_yaml, "The scenario in the file format, overrides included.")
      // Pickled as its YAML and its source, with the keys the file holds in degrees and the
      // scenario in radians carried as the radians themselves: degrees × π/180 cannot give back every
      // double (it skips some), and a restored environment must continue exactly.
      .def(py::pickle(
          [](const Scenario& s) {
            std::vector<double> rad;
            for (int j = 0; j < s.finger.knuckles(); ++j) rad.push_back(s.finger.neutral_rad[j]);
            for (int j = 0; j < s.finger.knuckles(); ++j) rad.push_back(s.goal.angles_rad[j]);
            rad.push_back(s.goal.tolerance_rad);
            return py::make_tuple(to_yaml(s), s.source, rad);
          },
          [](const py::tuple& t) {
            if (t.size() != 3) throw InputError("Scenario", "pickle", "expected (yaml, source, radians)");
            Scenario s = parse_scenario(t[0].cast<std::string>(), t[1].cast<std::string>());
            const std::vector<double> rad = t[2].cast<std::vector<double>>();
            const int n = s.finger.knuckles();
            if (rad.size() != static_cast<size_t>(2 * n + 1))
              throw InputError("Scenario", "pickle", "expected " + std::to_string(2 * n + 1) + " angles in radians");
            for (int j = 0; j < n; ++j) s.finger.neutral_rad[j] = rad[static_cast<size_t>(j)];
            for (int j = 0; j < n; ++j) s.goal.angles_rad[j] = rad[static_cast<size_t>(n + j)];
            s.goal.tolerance_rad = rad[static_cast<size_t>(2 * n)];
            validate(s);
            return s;
          }))
      .def("__repr__", [](const Scenario& s) { return "<knuckle.Scenario " + s.goal.name + " from " + s.source + ">"; });

  m.def("_load_scenario", [](const std::string& path, const std::vector<std::pair<std::string, std::string>>& settings) {
    std::vector<Setting> set;
    for (const auto& [k, v] : settings) set.push_back({k, v});
    return load_scenario(path, set);
  }, py::arg("path"), py::arg("settings"));
}

void bind_results(py::module_& m) {
  py::class_<Result>(m, "Result", "A run: its verdict, costs, planning figures and per-step trace.")
      .def_readonly("method", &Result::method)
      .def_property_readonly("status", [](const Result& r) { return std::string(to_string(r.summary.status)); })
      .def_property_readonly("reached", [](const Result& r) { return r.summary.status == PlanStatus::reached; })
      .def_property_readonly("reason", [](const Result& r) { return r.summary.reason; })
      .def_readonly("steps", &Result::steps)
      .def_property_readonly("cost_positive_work_nmm", [](const Result& r) { return r.total.positive_work; })
      .def_property_readonly("cost_eq2_nmm", [](const Result& r) { return r.total.eq2; })
      .def_property_readonly("planning_s", [](const Result& r) { return r.summary.planning_s; })
      .def_property_readonly("iterations", [](const Result& r) { return r.summary.iterations; })
      .def_property_readonly("reversals", [](const Result& r) { return r.summary.reversals; })
      .def_property_readonly("pressure_reversals", [](const Result& r) { return r.summary.pressure_reversals; })
      .def_property_readonly("free_reversals", [](const Result& r) { return r.summary.free_reversals; })
      .def_property_readonly("probe_steps", [](const Result& r) { return r.summary.probe_steps; })
      .def_readonly("wall_s", &Result::wall_s)
      .def_readonly("sim_s", &Result::sim_s)
      .def_readonly("summary", &Result::summary_text, "The summary the CLI prints.")
      .def_property_readonly("trace", [](py::object self) { return trace_dict(self.cast<const Result&>().trace, self); },
                             "Per-step columns as read-only NumPy views (row 0 is the start).")
      .def("__repr__", [](const Result& r) {
        char b[160];
        std::snprintf(b, sizeof b, "<knuckle.Result %s %s, %d steps, %.3f N·mm positive work>", r.method.c_str(),
                      to_string(r.summary.status), r.steps, r.total.positive_work);
        return std::string(b);
      });
}

// The runs: plan, optimal, episode (the GIL released while they run).
void bind_runs(py::module_& m) {
  m.def("plan", [](const Scenario& s) {
    refuse_gripper(s, "plan");
    py::gil_scoped_release free;
    return from_plan(s, plan_mcts(s));
  }, py::arg("scenario"), "MCTS in a receding horizon on the quasi-static world (`knuckle plan`).");
  m.def("optimal", [](const Scenario& s) {
    refuse_gripper(s, "optimal");
    py::gil_scoped_release free;
    return from_plan(s, plan_reference(s));
  }, py::arg("scenario"),
     "The exact reference (`knuckle optimal`): the lattice optimum at sigma 0; with noise per action the lattice "
     "MDP's policy run on the seed's draws; with plant.noise per_episode, the oracle of the draw.");
  m.def("episode", [](const Scenario& s) {
    refuse_gripper(s, "episode");
    py::gil_scoped_release free;
    return from_episode(s, run_episode(s));
  }, py::arg("scenario"), "The closed loop in MuJoCo (`knuckle episode`).");
}

void bind_render(py::module_& m) {
  m.def("_render", &render_result);
}

py::array_t<double> observation_array(const Env& e) {
  py::array_t<double> a(e.observation_size());
  e.observation(a.mutable_data());
  return a;
}

// A seed for reset: None, or a whole number in [0, planner.seed's limit].
std::optional<uint64_t> seed_of(const py::handle& v, const char* where) {
  if (v.is_none()) return std::nullopt;
  const std::string expected = "expected None or a whole number in [0, " + std::to_string(kMaxSeed) + "]";
  const long long n = whole_number(v, where, "seed", expected);
  if (n < 0 || n > kMaxSeed) throw InputError(where, "seed", expected + ", got " + std::to_string(n));
  return static_cast<uint64_t>(n);
}

// What one reset or step shows, taken under the environment's lock in one go (another thread's
// step cannot land between the observation, the reward, the flags and the info), then made
// into Python objects with the GIL held.
struct EnvShot {
  double obs[Env::kMaxObservationSize];
  int obs_size = 0, actions = 0;
  double reward = 0;
  bool terminated = false, truncated = false, applied = true;
  int steps = 0;
  uint64_t seed = 0;
  std::array<bool, FingerProblem::kMaxActions> mask{};
  TraceRow last;
  Joints theta_rad, goal_rad;
  std::string unreachable;

  explicit EnvShot(const Env& e)
      : reward(e.reward()), terminated(e.terminated()), truncated(e.truncated()), applied(e.last_applied()),
        steps(e.steps()), seed(e.seed()), mask(e.action_mask()), last(e.last()), theta_rad(e.state().seen.theta_rad),
        goal_rad(e.scenario().goal.angles_rad), unreachable(e.unreachable()) {
    obs_size = e.observation_size(), actions = e.num_actions();
    e.observation(obs);
  }
  py::array_t<double> observation() const {
    py::array_t<double> a(obs_size);
    std::copy(obs, obs + obs_size, a.mutable_data());
    return a;
  }
  // FingerEnv's info (env.py documents it).
  py::dict info() const {
    py::array_t<int8_t> m(static_cast<py::ssize_t>(actions));
    for (size_t i = 0; i < static_cast<size_t>(actions); ++i) m.mutable_at(static_cast<py::ssize_t>(i)) = mask[i] ? 1 : 0;
    py::dict d;
    d["step"] = steps;
    d["seed"] = seed;
    d["action_mask"] = m;
    d["action_applied"] = applied;
    d["step_cost_positive_work_nmm"] = steps > 0 ? last.cost.positive_work : 0.0;
    d["step_cost_eq2_nmm"] = steps > 0 ? last.cost.eq2 : 0.0;
    d["cost_positive_work_nmm"] = last.cumulative.positive_work;
    d["cost_eq2_nmm"] = last.cumulative.eq2;
    d["theta_rad"] = vec(theta_rad);
    d["theta_pred_deg"] = vec(last.theta_pred_rad, kDeg);
    d["goal_deg"] = vec(goal_rad, kDeg);
    d["unreachable"] = unreachable;
    return d;
  }
};

void bind_env(py::module_& m) {
  // Each method locks the environment (LockedEnv::mu) after releasing the GIL where it does.
  py::class_<LockedEnv>(m, "_Env")
      .def(py::init([](const Scenario& s, const std::string& world, bool strict) {
             EnvOptions o;
             o.strict_actions = strict;
             return std::make_unique<LockedEnv>(s, parse_env_world(world, "FingerEnv"), o);
           }),
           py::arg("scenario"), py::arg("world"), py::arg("strict_actions") = false)
      .def("reset", [](LockedEnv& e, const py::object& seed) {
        const std::optional<uint64_t> sd = seed_of(seed, "FingerEnv.reset");
        py::gil_scoped_release free;
        Lock lock(e.mu);
        e.env.reset(sd);
      }, py::arg("seed") = py::none())
      .def("step", [](LockedEnv& e, const py::object& action) {
        const int a = action_of(action, "FingerEnv.step", e.env.num_actions());
        py::gil_scoped_release free;
        Lock lock(e.mu);
        return e.env.step(a);
      }, py::arg("action"), "Returns whether the action was applied (one at a control limit is a no-op).")
      .def("reset_result", [](LockedEnv& e, const py::object& seed) {
        const std::optional<uint64_t> sd = seed_of(seed, "FingerEnv.reset");
        std::optional<EnvShot> shot;
        {
          py::gil_scoped_release free;
          Lock lock(e.mu);
          e.env.reset(sd);
          shot.emplace(e.env);
        }
        return py::make_tuple(shot->observation(), shot->info());
      }, py::arg("seed") = py::none(), "reset, then (observation, info) of that moment")
      .def("step_result", [](LockedEnv& e, const py::object& action) {
        const int a = action_of(action, "FingerEnv.step", e.env.num_actions());
        std::optional<EnvShot> shot;
        {
          py::gil_scoped_release free;
          Lock lock(e.mu);
          e.env.step(a);
          shot.emplace(e.env);
        }
        return py::make_tuple(shot->observation(), shot->reward, shot->terminated, shot->truncated, shot->info());
      }, py::arg("action"), "step, then Gymnasium's five results of that moment")
      .def("available", [](const LockedEnv& e, const py::object& action) {
        const int a = action_of(action, "FingerEnv.available", e.env.num_actions());
        Lock lock(e.mu);
        return e.env.available(a);
      }, py::arg("action"))
      .def_property_readonly("action_mask", [](const LockedEnv& e) {
        Lock lock(e.mu);
        const auto mask = e.env.action_mask();
        const size_t n = static_cast<size_t>(e.env.num_actions());
        py::array_t<int8_t> a(static_cast<py::ssize_t>(n));
        for (size_t i = 0; i < n; ++i) a.mutable_at(static_cast<py::ssize_t>(i)) = mask[i] ? 1 : 0;
        return a;
      })
      .def_property_readonly("started", [](const LockedEnv& e) { Lock lock(e.mu); return e.env.started(); })
      .def_property_readonly("seed", [](const LockedEnv& e) { Lock lock(e.mu); return e.env.seed(); })
      .def_property_readonly("actions", [](const LockedEnv& e) { Lock lock(e.mu); return e.env.actions(); })
      .def_property_readonly("observation", [](const LockedEnv& e) { Lock lock(e.mu); return observation_array(e.env); })
      .def_property_readonly("observation_bounds", [](const LockedEnv& e) {
        py::array_t<double> low(e.env.observation_size()), high(e.env.observation_size());
        e.env.observation_bounds(low.mutable_data(), high.mutable_data());
        return py::make_tuple(low, high);
      })
      .def_property_readonly("last_row", [](const LockedEnv& e) {
        Lock lock(e.mu);
        const TraceRow& w = e.env.last();
        py::dict d;
        d["step"] = w.step;
        d["action"] = w.action;
        d["theta_pred_deg"] = vec(w.theta_pred_rad, kDeg);
        d["cost_positive_work_nmm"] = w.cost.positive_work;
        d["cost_eq2_nmm"] = w.cost.eq2;
        d["cum_positive_work_nmm"] = w.cumulative.positive_work;
        d["cum_eq2_nmm"] = w.cumulative.eq2;
        return d;
      })
      .def_property_readonly("trace", [](const LockedEnv& e) { Lock lock(e.mu); return trace_dict(env_columns(e.env), py::none()); },
                             "The run so far, copied (it grows with every step).")
      .def("render", &env_render, py::arg("width"), py::arg("height"))
      .def("close", [](LockedEnv& e) {
        py::gil_scoped_release free;
        Lock lock(e.mu);
        e.renderer.reset();  // its OSMesa context and buffers; a later render makes a new one
      });
}

// The vector of environments, with a lock every call holds (after releasing the GIL): its pool
// runs one batch at a time, so two Python threads' calls must not meet in it.
struct LockedVector {
  LockedVector(const Scenario& s, EnvWorld world, int n, int threads, bool strict) : v(s, world, n, threads, strict) {}
  VectorEnv v;
  std::mutex mu;
};

// Each environment's action mask as an n × 8 int8 array.
py::array_t<int8_t> masks_array(const VectorEnv& v) {
  const int na = v.env(0).num_actions();
  py::array_t<int8_t> a({py::ssize_t(v.size()), py::ssize_t(na)});
  for (int i = 0; i < v.size(); ++i) {
    const auto mask = v.env(i).action_mask();
    for (int k = 0; k < na; ++k) a.mutable_at(i, k) = mask[static_cast<size_t>(k)] ? 1 : 0;
  }
  return a;
}

py::array_t<uint64_t> seeds_array(const VectorEnv& v) {
  py::array_t<uint64_t> a(v.size());
  for (int i = 0; i < v.size(); ++i) a.mutable_at(i) = v.env(i).seed();
  return a;
}

void bind_vector(py::module_& m) {
  using VLock = std::lock_guard<std::mutex>;
  py::class_<LockedVector>(m, "_VectorEnv")
      .def(py::init([](const Scenario& s, const std::string& world, const py::object& n, const py::object& threads,
                       bool strict) {
             const long long num = whole_number(n, "VectorFingerEnv", "num_envs", "expected a whole number >= 1");
             const long long th = whole_number(threads, "VectorFingerEnv", "threads", "expected a whole number >= 0");
             if (num < 1 || num > 1 << 20)
               throw InputError("VectorFingerEnv", "num_envs", "expected a whole number in [1, 1048576], got " + std::to_string(num));
             if (th < 0 || th > 1024)
               throw InputError("VectorFingerEnv", "threads", "expected a whole number in [0, 1024] (0: the machine's cores), got " +
                                                                  std::to_string(th));
             return std::make_unique<LockedVector>(s, parse_env_world(world, "VectorFingerEnv"), static_cast<int>(num),
                                                   static_cast<int>(th), strict);
           }),
           py::arg("scenario"), py::arg("world"), py::arg("num_envs"), py::arg("threads") = 0, py::arg("strict_actions") = false)
      .def_property_readonly("num_envs", [](const LockedVector& l) { return l.v.size(); })
      .def_property_readonly("threads", [](const LockedVector& l) { return l.v.threads(); })
      // reset(seed) → (observations n × 7, seeds n, masks n × 8)
      .def("reset", [](LockedVector& l, const py::object& seed) {
        const size_t n = static_cast<size_t>(l.v.size());
        std::vector<std::optional<uint64_t>> seeds;
        if (py::isinstance<py::list>(seed) || py::isinstance<py::tuple>(seed)) {
          for (const py::handle& x : seed) seeds.push_back(seed_of(x, "VectorFingerEnv.reset"));
        } else {
          const std::optional<uint64_t> one = seed_of(seed, "VectorFingerEnv.reset");
          seeds.resize(n);
          if (one)
            for (size_t i = 0; i < n; ++i) seeds[i] = *one + i;
        }
        const py::ssize_t kObs = l.v.env(0).observation_size();
        py::array_t<double> obs({py::ssize_t(n), kObs});
        double* out = obs.mutable_data();
        {
          py::gil_scoped_release free;
          VLock lock(l.mu);
          l.v.reset(seeds, out);
        }
        VLock lock(l.mu);
        return py::make_tuple(obs, seeds_array(l.v), masks_array(l.v));
      }, py::arg("seed") = py::none())
      // step(actions) → (observations, rewards, terminations, truncations, applied, seeds, masks)
      .def("step", [](LockedVector& l, const py::handle& actions) {
        const py::ssize_t n = l.v.size();
        const int na = l.v.env(0).num_actions();
        const py::ssize_t kObs = l.v.env(0).observation_size();
        const std::string expected = "expected " + std::to_string(n) + " integer actions in [0, " + std::to_string(na) +
                                     ") (an array of shape (" +
                                     std::to_string(n) + ",))";
        // Integers only (a float action is a mistake, not a rounding), range-checked as they are:
        // no narrowing turns 2^32 + 1 into 1.
        if (!py::isinstance<py::array>(actions))
          throw InputError("VectorFingerEnv.step", "actions", expected + ", got " + py::repr(actions).cast<std::string>().substr(0, 120));
        const py::array given = py::reinterpret_borrow<py::array>(actions);
        const char kind = given.dtype().kind();
        if (given.ndim() != 1 || given.shape(0) != n || !(kind == 'i' || kind == 'u'))
          throw InputError("VectorFingerEnv.step", "actions",
                           expected + ", got an array of dtype " + py::str(given.dtype()).cast<std::string>() + " and shape " +
                               py::str(py::tuple(py::cast(std::vector<py::ssize_t>(given.shape(), given.shape() + given.ndim())))).cast<std::string>());
        std::vector<int> act(static_cast<size_t>(n));
        if (kind == 'u') {
          const auto a = py::array_t<uint64_t, py::array::c_style | py::array::forcecast>::ensure(given);
          for (py::ssize_t i = 0; i < n; ++i) {
            const uint64_t x = a.at(i);
            if (x >= static_cast<uint64_t>(na))
              throw InputError("VectorFingerEnv.step", "actions[" + std::to_string(i) + "]", "expected an integer in [0, " + std::to_string(na) + "), got " + std::to_string(x));
            act[static_cast<size_t>(i)] = static_cast<int>(x);
          }
        } else {
          const auto a = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(given);
          for (py::ssize_t i = 0; i < n; ++i) {
            const int64_t x = a.at(i);
            if (x < 0 || x >= na)
              throw InputError("VectorFingerEnv.step", "actions[" + std::to_string(i) + "]", "expected an integer in [0, " + std::to_string(na) + "), got " + std::to_string(x));
            act[static_cast<size_t>(i)] = static_cast<int>(x);
          }
        }
        py::array_t<double> obs({n, kObs}), reward(n);
        py::array_t<bool> term(n), trunc(n), applied(n);
        double *o = obs.mutable_data(), *r = reward.mutable_data();
        bool *te = term.mutable_data(), *tr = trunc.mutable_data(), *ap = applied.mutable_data();
        {
          py::gil_scoped_release free;
          VLock lock(l.mu);
          l.v.step(act.data(), o, r, te, tr, ap);
        }
        VLock lock(l.mu);
        return py::make_tuple(obs, reward, term, trunc, applied, seeds_array(l.v), masks_array(l.v));
      }, py::arg("actions"))
      .def("action_masks", [](LockedVector& l) {
        VLock lock(l.mu);
        return masks_array(l.v);
      })
      .def("seeds", [](LockedVector& l) {
        VLock lock(l.mu);
        return seeds_array(l.v);
      });
}

// The closed loop's planner as an agent (loop/agent.h), with the lock every call holds: a reset
// rebuilds what an act() in another thread would still be using.
struct LockedAgent {
  LockedAgent(const Scenario& s, AgentWorld w) : agent(s, w) {}
  Agent agent;
  std::mutex mu;
};

void bind_agent(py::module_& m) {
  using ALock = std::lock_guard<std::mutex>;
  py::class_<LockedAgent>(m, "_Agent")
      .def(py::init([](const Scenario& s, const std::string& world) {
             return std::make_unique<LockedAgent>(s, parse_env_world(world, "Planner") == EnvWorld::mujoco
                                                         ? AgentWorld::mujoco
                                                         : AgentWorld::quasi_static);
           }),
           py::arg("scenario"), py::arg("world"))
      .def("reset", [](LockedAgent& l, const py::object& seed) {
        const std::optional<uint64_t> sd = seed_of(seed, "Planner.reset");
        py::gil_scoped_release free;
        ALock lock(l.mu);
        l.agent.reset(sd);
      }, py::arg("seed") = py::none())
      .def("act", [](LockedAgent& l, const py::array_t<double, py::array::forcecast>& p_psi, double t_n,
                     const py::array_t<double, py::array::forcecast>& theta_rad) {
        const int n = l.agent.scenario().finger.knuckles();
        if (p_psi.size() != n || theta_rad.size() != n)
          throw InputError("Planner.act", "observation",
                           "expected " + std::to_string(n) + " pressures and " + std::to_string(n) + " joint angles");
        const Joints p = Eigen::Map<const Joints>(p_psi.data(), n);
        const Joints th = Eigen::Map<const Joints>(theta_rad.data(), n);
        py::gil_scoped_release free;
        ALock lock(l.mu);
        return l.agent.act(p, t_n, th);
      }, py::arg("p_psi"), py::arg("t_n"), py::arg("theta_rad"))
      .def_property_readonly("stopped", [](LockedAgent& l) { ALock lock(l.mu); return l.agent.stopped(); })
      .def_property_readonly("status", [](LockedAgent& l) { ALock lock(l.mu); return std::string(to_string(l.agent.status())); })
      .def_property_readonly("reason", [](LockedAgent& l) { ALock lock(l.mu); return l.agent.reason(); })
      .def_property_readonly("seed", [](LockedAgent& l) { ALock lock(l.mu); return l.agent.seed(); })
      .def_property_readonly("steps", [](LockedAgent& l) { ALock lock(l.mu); return l.agent.steps(); })
      .def_property_readonly("estimator", [](LockedAgent& l) { ALock lock(l.mu); return std::string(l.agent.estimator().name()); })
      .def_property_readonly("last_search", [](LockedAgent& l) {
        ALock lock(l.mu);
        const SearchStats& st = l.agent.last_search();
        py::dict d;
        d["action"] = st.action;
        d["iterations"] = st.iterations;
        d["nodes"] = st.nodes;
        d["max_depth"] = st.max_depth;
        d["seconds"] = st.seconds;
        d["root_value"] = st.root_value;
        d["probe"] = st.probe;
        return d;
      });
}

// Random actions from knuckle's own generator (io/rng.h): the stream `knuckle bench`'s vector block
// steps with, so tools/bench_vector_env.py's figures are for the same actions.
void bind_bench(py::module_& m) {
  m.def("_random_actions", [](uint64_t seed, py::ssize_t count) {
    py::array_t<int64_t> a(count);
    Rng rng(seed);
    for (py::ssize_t i = 0; i < count; ++i) a.mutable_at(i) = static_cast<int64_t>(rng.uniform() * 8) % 8;
    return a;
  }, py::arg("seed"), py::arg("count"));
}

// The action names, the MuJoCo version, the render limits.
void bind_constants(py::module_& m) {
  m.attr("action_names") = [] {
    std::vector<std::string> v;
    for (int a = 0; a < num_actions(3); ++a) v.push_back(action_name(a, 3));
    return v;
  }();  // the paper's three-knuckle finger's; _action_names(n) gives any finger's
  m.def("_action_names", [](int n) {
    if (n < 1 || n > kMaxKnuckles) throw InputError("action_names", "knuckles", "expected 1 to " + std::to_string(kMaxKnuckles));
    std::vector<std::string> v;
    for (int a = 0; a < num_actions(n); ++a) v.push_back(action_name(a, n));
    return v;
  });
  m.attr("mujoco_version") = mujoco_version();
  m.attr("max_seed") = kMaxSeed;
  // The ranges render options are checked against (render_settings.h), for the Python side's checks.
  py::dict limits;
  limits["min_pixels"] = kMinPixels;
  limits["max_pixels"] = kMaxPixels;
  limits["max_fps"] = kMaxFps;
  limits["max_frames_per_step"] = kMaxFramesPerStep;
  m.attr("render_limits") = limits;
}

}  // namespace
}  // namespace knuckle::python

PYBIND11_MODULE(_knuckle, m) {
  using namespace knuckle::python;
  m.doc() = "knuckle: energy-optimal control of a variable-stiffness tendon-driven finger (C++ core)";
  bind_errors(m);
  bind_scenario(m);
  bind_results(m);
  bind_runs(m);
  bind_render(m);
  bind_env(m);
  bind_vector(m);
  bind_agent(m);
  bind_bench(m);
  bind_constants(m);
}
