// knuckle's Python bindings (pybind11): the module `knuckle._knuckle`, which python/knuckle/
// wraps (load_scenario with overrides, plan, optimal, episode, render, the Gymnasium-style
// environment). Results keep their trace as columns in C++ memory, and the NumPy arrays Python
// sees are views of it (no copy; the array keeps its result alive). Long calls release the GIL.
// knuckle's InputError (bad input: file, key, expectation) becomes knuckle.InputError, a
// ValueError, with the same message the CLI prints.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "knuckle/scenario/belief.h"
#include "knuckle/episodes/episode.h"
#include "knuckle/io/errors.h"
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
  void add(const std::string& name, const Eigen::Vector3d& v, double scale = 1) {
    Column& c = column(name, 3);
    for (int j = 0; j < 3; ++j) c.values.push_back(v[j] * scale);
  }
  // One row of what every run records (plan_result.h TraceRow), in the paper's units.
  void add_row(const TraceRow& w) {
    add("step", w.step);
    add("action", w.action);
    add("p_psi", w.p_psi);
    add("t_n", w.t_n);
    add("theta_deg", w.theta_rad, kDeg);
    add("theta_pred_deg", w.theta_pred_rad, kDeg);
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
    out.qpos.push_back({w.theta_rad[0], w.theta_rad[1], w.theta_rad[2]});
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
  for (const EpisodeRow& w : r.rows) {
    out.trace.add_row(w);
    out.trace.add("theta_eq1_deg", w.theta_eq1_rad, kDeg);
    out.trace.add("sim_time_s", w.sim_time_s);
    out.trace.add("settled", w.settled ? 1 : 0);
    out.trace.add("offset_deg", w.offset_rad, kDeg);
    out.trace.add("stiffness_factor", w.stiffness_factor);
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
    st.action = action_name(static_cast<int>(col.at("action").values[i]));
    for (int j = 0; j < 3; ++j) {
      st.p_psi[j] = col.at("p_psi").values[3 * i + j];
      st.predicted_rad[j] = col.at("theta_pred_deg").values[3 * i + j] / kDeg;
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

// The environment: one finger, one world (Eq. 1 or MuJoCo), driven one action at a time by the
// loop's own steps (loop.h), so its costs and goal test are the CLI's.
class Env {
 public:
  Env(const Scenario& s, const std::string& world) : s_(s), mujoco_(world == "mujoco") {
    if (world != "mujoco" && world != "quasi_static")
      throw InputError("Env", "world", "expected 'quasi_static' or 'mujoco', got '" + world + "'");
    refuse_gripper(s, "The environment");
    nominal_ = std::make_unique<FingerProblem>(planner_belief(s_, s_.plant.noise == PlantNoise::per_action));
  }

  // Starts a run: `seed` seeds the world's draws as planner.seed does in the CLI (the quasi-static
  // world's per-action stiffness, the MuJoCo plant's per-episode error). Without one, the first run
  // takes the scenario's planner.seed and every further run the next seed after the last one, so
  // runs differ and a sequence of resets is reproducible.
  void reset(std::optional<uint64_t> seed) {
    if (seed) s_.planner.seed = *seed;
    else if (world_) ++s_.planner.seed;
    world_.reset();
    inner_.reset();
    plant_.reset();
    if (mujoco_) {
      plant_ = std::make_unique<Plant>(plant_world(s_));
      inner_ = std::make_unique<MujocoWorld>(*plant_, s_.finger);
    } else {
      inner_ = std::make_unique<QuasiStaticWorld>(nominal_belief(s_), Rng::derive(s_.planner.seed, streams::kQuasiStaticWorld),
                                                  s_.plant.noise);
    }
    // Read through the (possibly noisy) encoder, as plan and episode do.
    world_ = std::make_unique<NoisySensorWorld>(*inner_, s_.plant.sensor_noise_deg, Rng::derive(s_.planner.seed, streams::kSensor));
    rows_.clear();
    trace_ = Columns{};
    rows_.push_back(start_world(*world_, *nominal_, ls_));
    record(rows_.back());
    unreachable_ = unreachable_reason(*nominal_);
  }

  // Executes one of the 8 lattice actions (finger_problem.h: ±ΔP on a knuckle, ±ΔT).
  void step(int action) {
    if (!world_) throw std::logic_error("Env.step() before reset()");
    if (action < 0 || action >= FingerProblem::kNumActions)
      throw InputError("Env.step", "action", "expected an integer in [0, 8) (see Env.action_names), got " +
                                                 std::to_string(action));
    if (terminated()) throw std::logic_error("Env.step() after the goal was reached: call reset()");
    if (!available(action))
      throw InputError("Env.step", "action",
                       std::to_string(action) + " (" + action_name(action) + ") is not available at P = (" +
                           std::to_string(ls_.controls.p_psi[0]) + ", " + std::to_string(ls_.controls.p_psi[1]) + ", " +
                           std::to_string(ls_.controls.p_psi[2]) + ") psi, T = " + std::to_string(ls_.controls.t_n) +
                           " N: it would leave the control limits; see info['action_mask']");
    rows_.push_back(execute_action(*world_, *nominal_, nominal_->finger(), rows_.back(), action, ls_));
    record(rows_.back());
  }

  bool available(int a) const {
    if (!world_) throw std::logic_error("Env: no run yet: call reset()");
    FingerState at;
    at.p = ls_.controls.p_idx;
    at.t = ls_.controls.t_idx;
    return nominal_->available(at, a);
  }
  bool terminated() const { return world_ && at_goal(*nominal_, ls_); }
  bool truncated() const { return steps() >= s_.planner.step_cap && !terminated(); }
  int steps() const { return static_cast<int>(rows_.size()) - 1; }
  const TraceRow& last() const {
    if (rows_.empty()) throw std::logic_error("Env: no run yet: call reset()");
    return rows_.back();
  }
  const LoopState& state() const { return ls_; }
  const Scenario& scenario() const { return s_; }
  const std::string& unreachable() const { return unreachable_; }
  const Columns& trace() const { return trace_; }
  bool mujoco() const { return mujoco_; }
  double reward_of(const TraceRow& w) const {
    return -(s_.problem.cost == CostMode::eq2 ? w.cost.eq2 : w.cost.positive_work);
  }

  std::vector<unsigned char> render(int width, int height) {
    if (!world_) throw std::logic_error("Env.render() before reset()");
    if (!renderer_ || renderer_->width() != width || renderer_->height() != height)
      renderer_ = std::make_unique<Renderer>(s_.plant.model_path, width, height, s_.render.view(false));
    Frame f;
    if (mujoco_) {
      const std::vector<double> st = plant_->state();
      f.qpos.assign(st.begin() + 1, st.begin() + 1 + renderer_->nq());
    } else {
      f.qpos = {ls_.seen.true_theta()[0], ls_.seen.true_theta()[1], ls_.seen.true_theta()[2]};
    }
    f.goal_rad = s_.goal.angles_rad;
    f.predicted_rad = last().theta_pred_rad;
    std::vector<unsigned char> rgb;
    renderer_->render(f, rgb);
    return rgb;
  }

 private:
  void record(const TraceRow& w) {
    trace_.add_row(w);
    if (mujoco_) trace_.add("sim_time_s", plant_->observe().time_s);
  }

  Scenario s_;
  bool mujoco_;
  std::unique_ptr<FingerProblem> nominal_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<World> inner_;  // the world itself, read through the sensor world_
  std::unique_ptr<World> world_;
  LoopState ls_;
  std::vector<TraceRow> rows_;
  Columns trace_;
  std::string unreachable_;
  std::unique_ptr<Renderer> renderer_;

 public:
  // Every binding holds this while it uses the environment: its long calls release the GIL, so
  // two Python threads may reach one Env at once (a reset would free the world under a step).
  mutable std::recursive_mutex mu;
};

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

// An action for Env.step / Env.available: any Python int; out of [0, 8) an InputError naming the range.
int action_of(const py::handle& v, const char* where) {
  const std::string expected = "expected an integer in [0, " + std::to_string(FingerProblem::kNumActions) +
                               ") (see Env.action_names)";
  const long long a = whole_number(v, where, "action", expected);
  if (a < 0 || a >= FingerProblem::kNumActions) throw InputError(where, "action", expected + ", got " + std::to_string(a));
  return static_cast<int>(a);
}

py::array_t<double> vec(const Eigen::Vector3d& v, double scale = 1) {
  py::array_t<double> a(3);
  for (int j = 0; j < 3; ++j) a.mutable_at(j) = v[j] * scale;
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
    Renderer renderer(s.plant.model_path, width, height, o.view(false));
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

// Env.render: the environment's pose now, one frame of width x height.
py::array env_render(Env& e, const py::object& w, const py::object& h) {
  const std::string pixels = "expected a whole number in [" + std::to_string(kMinPixels) + ", " +
                             std::to_string(kMaxPixels) + "] pixels";
  auto size = [&](const py::object& v, const char* name) {
    const long long n = whole_number(v, "Env.render", name, pixels);
    if (n < kMinPixels || n > kMaxPixels) throw InputError("Env.render", name, pixels + ", got " + std::to_string(n));
    return static_cast<int>(n);
  };
  const int width = size(w, "width"), height = size(h, "height");
  std::vector<unsigned char> rgb;
  {
    py::gil_scoped_release free;
    Lock lock(e.mu);
    rgb = e.render(width, height);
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
      .def_property_readonly("pressure_max_psi", [](const Scenario& s) { return s.finger.pressure_max_psi; })
      .def_property_readonly("tension_max_n", [](const Scenario& s) { return s.finger.tension_max_n; })
      .def_property_readonly("gripper", [](const Scenario& s) { return s.gripper.enabled; })
      .def_property_readonly("model_path", [](const Scenario& s) { return s.plant.model_path; })
      .def("to_yaml", &to_yaml, "The scenario in the file format, overrides included.")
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

void bind_env(py::module_& m) {
  // Each method locks the environment (Env::mu) after releasing the GIL where it does.
  py::class_<Env>(m, "_Env")
      .def(py::init<const Scenario&, const std::string&>(), py::arg("scenario"), py::arg("world"))
      .def("reset", [](Env& e, std::optional<uint64_t> seed) {
        py::gil_scoped_release free;
        Lock lock(e.mu);
        e.reset(seed);
      }, py::arg("seed") = py::none())
      .def("step", [](Env& e, const py::object& action) {
        const int a = action_of(action, "Env.step");
        py::gil_scoped_release free;
        Lock lock(e.mu);
        e.step(a);
      }, py::arg("action"))
      .def("available", [](const Env& e, const py::object& action) {
        const int a = action_of(action, "Env.available");
        Lock lock(e.mu);
        return e.available(a);
      }, py::arg("action"))
      .def_property_readonly("terminated", [](const Env& e) { Lock lock(e.mu); return e.terminated(); })
      .def_property_readonly("truncated", [](const Env& e) { Lock lock(e.mu); return e.truncated(); })
      .def_property_readonly("steps", [](const Env& e) { Lock lock(e.mu); return e.steps(); })
      .def_property_readonly("unreachable", [](const Env& e) { Lock lock(e.mu); return e.unreachable(); })
      .def_property_readonly("mujoco", &Env::mujoco)
      .def_property_readonly("scenario", [](const Env& e) { Lock lock(e.mu); return e.scenario(); })
      .def_property_readonly("seed", [](const Env& e) { Lock lock(e.mu); return e.scenario().planner.seed; })
      .def_property_readonly("reward", [](const Env& e) {
        Lock lock(e.mu);
        return e.steps() > 0 ? e.reward_of(e.last()) : 0.0;
      })
      .def_property_readonly("theta_deg", [](const Env& e) { Lock lock(e.mu); return vec(e.state().seen.theta_rad, kDeg); })
      .def_property_readonly("p_psi", [](const Env& e) { Lock lock(e.mu); return vec(e.state().controls.p_psi); })
      .def_property_readonly("t_n", [](const Env& e) { Lock lock(e.mu); return e.state().controls.t_n; })
      .def_property_readonly("last_row", [](const Env& e) {
        Lock lock(e.mu);
        const TraceRow& w = e.last();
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
      .def_property_readonly("trace", [](const Env& e) { Lock lock(e.mu); return trace_dict(e.trace(), py::none()); },
                             "The run so far, copied (it grows with every step).")
      .def("render", &env_render, py::arg("width"), py::arg("height"));
}

// The action names, the MuJoCo version, the render limits.
void bind_constants(py::module_& m) {
  m.attr("action_names") = [] {
    std::vector<std::string> v;
    for (int a = 0; a < FingerProblem::kNumActions; ++a) v.push_back(action_name(a));
    return v;
  }();
  m.attr("mujoco_version") = mujoco_version();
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
  bind_constants(m);
}
