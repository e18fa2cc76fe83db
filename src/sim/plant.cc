#include "knuckle/sim/plant.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include "knuckle/sim/model_check.h"
#include "knuckle/sim/model_file.h"
#include "knuckle/model/stiffness.h"

namespace knuckle {
namespace {

// MuJoCo reports through global hooks. Warnings are collected here and turned into errors by
// whoever triggered them; an error (MuJoCo's default handler exits the process) is thrown.
thread_local std::string g_warning;
void on_warning(const char* msg) {
  if (!g_warning.empty()) g_warning += "; ";
  g_warning += msg;
}
void on_error(const char* msg) { throw SimulationError(std::string("MuJoCo error: ") + msg); }

const char* const kWarnings[] = {"near-singular inertia", "contact list full", "constraint list full",
                                 "visual geom list full", "bad qpos", "bad qvel", "bad qacc (unstable)",
                                 "bad ctrl"};

// The plant's waits read the clock once per this many simulation steps: often enough to end near
// the deadline, rarely enough to cost nothing beside the steps.
constexpr long kStepsPerDeadlineCheck = 256;

constexpr double kWaterDensity = kWaterDensityKgM3;  // kg/m³, fresh water
constexpr double kWaterViscosity = 0.0009;  // Pa·s, water at 25 °C

// The volume a geom displaces; 0 for shapes with none (planes, meshes: not used on moving bodies here).
double geom_volume_m3(int type, const mjtNum* size) {
  switch (type) {
    case mjGEOM_SPHERE: return 4.0 / 3.0 * M_PI * size[0] * size[0] * size[0];
    case mjGEOM_CAPSULE: return M_PI * size[0] * size[0] * (2 * size[1] + 4.0 / 3.0 * size[0]);
    case mjGEOM_CYLINDER: return M_PI * size[0] * size[0] * 2 * size[1];
    case mjGEOM_ELLIPSOID: return 4.0 / 3.0 * M_PI * size[0] * size[1] * size[2];
    case mjGEOM_BOX: return 8 * size[0] * size[1] * size[2];
    default: return 0;
  }
}

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_warning = on_warning;
    mju_user_error = on_error;
  });
}

std::string take_mujoco_warnings() {
  std::string w;
  w.swap(g_warning);
  return w;
}

std::string mujoco_version() {
  const int v = mj_version();  // 222 for 2.2.2
  return std::to_string(v / 100) + "." + std::to_string(v / 10 % 10) + "." + std::to_string(v % 10);
}

PlantWorld plant_world(const Scenario& s) {
  PlantWorld w;
  w.finger = s.finger;
  w.plant = s.plant;
  w.gripper = s.gripper;
  w.seed = s.planner.seed;
  w.plant.model_path = scenario_model_file(s);
  return w;
}

Plant::Plant(const PlantWorld& s) : s_(s), n_(s.finger.knuckles()), rng_(Rng::derive(s.seed, streams::kPlant)) {
  install_mujoco_handlers();
  const std::string& path = s_.plant.model_path;
  try {
    check_model_file(path);  // before MuJoCo opens it or allocates what it asks for
  } catch (const InputError& e) {
    throw PlantError(e.file(), e.where(), e.detail());
  }
  char err[4096] = "";
  g_warning.clear();
  m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m_) throw PlantError(path, "cannot load the MJCF model: " + (err[0] ? one_line(err) : std::string("unknown error")));
  try {
    if (err[0] || !g_warning.empty()) throw PlantError(path, "MuJoCo warned while loading: " + one_line(err + g_warning));
    // Simulated time must advance, and an action must take a bounded number of steps: a zero
    // timestep would make every wait below loop forever.
    const double dt = m_->opt.timestep;
    if (!std::isfinite(dt) || dt <= 0)
      throw PlantError(path, "<option timestep=\"" + std::to_string(dt) + "\">: expected a finite timestep > 0 s");
    const double longest_s = std::max(s_.plant.dwell_s, s_.gripper.lift_time_s + s_.gripper.hold_s);
    if (longest_s / dt > kMaxStepsPerWait)
      throw PlantError(path, "<option timestep=\"" + std::to_string(dt) + "\">: an action of up to " +
                                 std::to_string(longest_s) + " s would take more than " +
                                 std::to_string(static_cast<long>(kMaxStepsPerWait)) +
                                 " steps; expected a larger timestep (or a shorter plant.dwell_s)");
    // The finger(s) the scenario describes, checked by name before anything relies on the names.
    const bool two = mj_name2id(m_, mjOBJ_JOINT, "left_proximal") >= 0;
    for (const char* prefix : two ? std::vector<const char*>{"left_", "right_"} : std::vector<const char*>{""})
      if (const std::string why = finger_model_mismatch(m_, n_, prefix); !why.empty())
        throw PlantError(path, std::string(*prefix ? prefix : "") + (*prefix ? "finger: " : "") + why);
    // One finger (finger.xml) or the gripper's two.
    if (two) {
      find_finger("left_", path);
      find_finger("right_", path);
    } else {
      find_finger("", path);
    }
    const int n = s_.finger.knuckles();
    if (m_->na != n * finger_count() || m_->nu - m_->na < finger_count())
      throw PlantError(path, "has " + std::to_string(m_->na) + " stateful (filter) actuators where the scenario's " +
                                 std::to_string(finger_count()) + " finger(s) of " + std::to_string(n) +
                                 " knuckles (finger.knuckles) need " + std::to_string(n * finger_count()) +
                                 ": expected one filtered knuckle actuator per hinge and no other stateful actuator");

    // The scenario onto the loaded model (docs/DESIGN.md §3: no XML text editing).
    m_->opt.gravity[0] = m_->opt.gravity[1] = 0;
    m_->opt.gravity[2] = s_.plant.gravity ? -kGravityM_S2 : 0.0;
    // The medium: MuJoCo's fluid model gives drag and added mass (the links' geoms use the
    // ellipsoid model, fluidshape="ellipsoid"); buoyancy is the plant's own (buoyant_).
    const bool water = s_.plant.medium == Medium::water;
    m_->opt.density = water ? kWaterDensity : 0.0;
    m_->opt.viscosity = water ? kWaterViscosity : 0.0;
    knuckle_beyond_eq1_ = s_.plant.stiffening_at_90deg > 0 || s_.plant.sealed_psi_per_deg > 0;
    for (const StiffnessTable& t : s_.finger.tables) knuckle_beyond_eq1_ = knuckle_beyond_eq1_ || !t.empty();
    for (Finger& f : fingers_) {
      m_->actuator_ctrlrange[2 * f.tension + 1] = s_.finger.tension_max_n;
      for (int j = 0; j < n; ++j) {
        m_->actuator_ctrlrange[2 * f.knuckle[j] + 1] = s_.finger.pressure_max_psi[j];
        m_->actuator_dynprm[mjNDYN * f.knuckle[j]] = s_.plant.fill_time_s;
      }
      // A fixed tendon's coefficients are Eq. 1's moment arms (shortening on flexion: −r_j). A
      // spatial tendon's arms come from its geometry.
      for (int w = m_->tendon_adr[f.tendon]; w < m_->tendon_adr[f.tendon] + m_->tendon_num[f.tendon]; ++w)
        for (int j = 0; j < n; ++j)
          if (m_->wrap_type[w] == mjWRAP_JOINT && m_->wrap_objid[w] == f.jnt[j])
            m_->wrap_prm[w] = -s_.finger.moment_arm_mm[j] * 1e-3;
    }
    if (s_.gripper.enabled || mj_name2id(m_, mjOBJ_ACTUATOR, "lift") >= 0) setup_gripper(path);
    if (water && s_.plant.gravity)  // after the gripper has sized its object
      for (int g = 0; g < m_->ngeom; ++g) {
        const int b = m_->geom_bodyid[g];
        // A geom meets the medium if its MJCF says so (fluidshape="ellipsoid"); one fixed to the
        // world has nothing to lift.
        if (m_->geom_fluid[mjNFLUID * g] <= 0 || b == 0 || m_->body_weldid[b] == 0) continue;
        const double v = geom_volume_m3(m_->geom_type[g], m_->geom_size + 3 * g);
        if (v > 0) buoyant_.push_back({g, kWaterDensity * v * kGravityM_S2});
      }
  } catch (...) {
    mj_deleteModel(m_);
    m_ = nullptr;
    throw;
  }
  d_ = mj_makeData(m_);
  reset();
}

void Plant::find_finger(const std::string& prefix, const std::string& path) {
  Finger f;
  f.prefix = prefix;
  f.factor = Joints::Ones(n_);
  for (int j = 0; j < n_; ++j) {
    const std::string jn = prefix + knuckle_name(j, n_), an = prefix + "knuckle" + std::to_string(j + 1);
    const int jid = mj_name2id(m_, mjOBJ_JOINT, jn.c_str());
    if (jid < 0 || m_->jnt_type[jid] != mjJNT_HINGE)
      throw PlantError(path, "expected a hinge joint named '" + jn + "' (knuckle " + std::to_string(j + 1) + " of the " +
                                 std::to_string(n_) + " of finger.knuckles)");
    f.jnt[j] = jid;
    f.qadr[j] = m_->jnt_qposadr[jid];
    f.dadr[j] = m_->jnt_dofadr[jid];
    f.body[j] = m_->jnt_bodyid[jid];
    f.knuckle[j] = mj_name2id(m_, mjOBJ_ACTUATOR, an.c_str());
    const int a = f.knuckle[j];
    if (a < 0 || m_->actuator_trntype[a] != mjTRN_JOINT || m_->actuator_trnid[2 * a] != jid ||
        m_->actuator_gaintype[a] != mjGAIN_AFFINE || m_->actuator_biastype[a] != mjBIAS_AFFINE ||
        m_->actuator_dyntype[a] != mjDYN_FILTER)
      throw PlantError(path, "expected a general actuator '" + an + "' on joint '" + jn +
                                 "' with affine gain and bias and filter dynamics");
  }
  f.tendon = mj_name2id(m_, mjOBJ_TENDON, (prefix + "flexor").c_str());
  if (f.tendon < 0) throw PlantError(path, "expected a tendon named '" + prefix + "flexor'");
  f.tension = mj_name2id(m_, mjOBJ_ACTUATOR, (prefix + "tension").c_str());
  if (f.tension < 0 || m_->actuator_trntype[f.tension] != mjTRN_TENDON || m_->actuator_trnid[2 * f.tension] != f.tendon)
    throw PlantError(path, "expected an actuator '" + prefix + "tension' on the tendon '" + prefix + "flexor'");
  fingers_.push_back(f);
}

void Plant::setup_gripper(const std::string& path) {
  lift_ = mj_name2id(m_, mjOBJ_ACTUATOR, "lift");
  lift_jnt_ = mj_name2id(m_, mjOBJ_JOINT, "lift");
  const GripperParams& g = s_.gripper;
  // With no object, the ball is "used" but parked too (see place_object).
  const std::string used = g.object == "none" ? "ball" : g.object;
  object_body_ = mj_name2id(m_, mjOBJ_BODY, used.c_str());
  object_geom_ = mj_name2id(m_, mjOBJ_GEOM, used.c_str());
  object_jnt_ = mj_name2id(m_, mjOBJ_JOINT, used.c_str());
  parked_jnts_.clear();
  for (const char* other : {"ball", "can", "box"})
    if (used != other) parked_jnts_.push_back(mj_name2id(m_, mjOBJ_JOINT, other));
  bool parked_ok = true;
  for (int j : parked_jnts_) parked_ok &= j >= 0;
  if (lift_ < 0 || lift_jnt_ < 0 || fingers_.size() != 2 || object_body_ < 0 || object_geom_ < 0 || object_jnt_ < 0 ||
      !parked_ok)
    throw PlantError(path, "expected a gripper: a 'lift' slide and actuator, fingers 'left_' and 'right_', free "
                           "bodies 'ball', 'can' and 'box' with geoms of those names");
  // Per-link contact sensors. A model without them reads zero force, which only a closed loop that
  // reads them (gripper.touch_sensors) cannot take.
  std::string missing;
  for (Finger& f : fingers_)
    for (int j = 0; j < n_; ++j) {
      const std::string name = f.prefix + knuckle_name(j, n_) + "_touch";
      const int id = mj_name2id(m_, mjOBJ_SENSOR, name.c_str());
      f.touch_adr[j] = id >= 0 && m_->sensor_type[id] == mjSENS_TOUCH ? m_->sensor_adr[id] : -1;
      if (f.touch_adr[j] < 0) missing += (missing.empty() ? "'" : ", '") + name + "'";
    }
  if (!missing.empty() && g.touch_sensors && g.control == "closed_loop")
    throw PlantError(path, "gripper.touch_sensors is true but the model has no touch sensor " + missing +
                               ": expected a <touch> sensor per link, or gripper.touch_sensors: false");
  // The scenario's friction (sliding coefficient) on the links and the object. The object's geoms
  // have priority 1, so its value is what every contact of the object uses: with the links and with
  // the table.
  for (const Finger& f : fingers_)
    for (int j = 0; j < n_; ++j)
      for (int geom = 0; geom < m_->ngeom; ++geom)
        if (m_->geom_bodyid[geom] == f.body[j]) m_->geom_friction[3 * geom] = g.friction;
  m_->geom_friction[3 * object_geom_] = g.friction;
  // The gap: the finger bases sit at ±gap/2 on the palm.
  for (const char* base : {"left_base", "right_base"}) {
    const int b = mj_name2id(m_, mjOBJ_BODY, base);
    if (b < 0) throw PlantError(path, std::string("expected a body named '") + base + "'");
    m_->body_pos[3 * b] = (base[0] == 'l' ? -0.5 : 0.5) * g.gap_mm * 1e-3;
  }
  // The object's size and mass (volume × density), with the inertia of a solid sphere or cylinder.
  const double r = g.object_radius_mm * 1e-3, half = 0.5 * g.object_length_mm * 1e-3;
  mjtNum* size = m_->geom_size + 3 * object_geom_;
  mjtNum* inertia = m_->body_inertia + 3 * object_body_;
  if (g.object == "box") {
    // A box of half-width r in the fingers' plane (x and z), its length along y.
    size[0] = size[2] = r;
    size[1] = half;
    m_->geom_rbound[object_geom_] = std::sqrt(2 * r * r + half * half);
    const double mass = g.object_density * 8 * r * r * half;
    m_->body_mass[object_body_] = mass;
    inertia[0] = inertia[2] = mass * (4 * r * r + 4 * half * half) / 12.0;
    inertia[1] = mass * 8 * r * r / 12.0;
  } else if (g.object != "can") {
    size[0] = r;
    m_->geom_rbound[object_geom_] = r;
    const double mass = g.object_density * 4.0 / 3.0 * M_PI * r * r * r;
    m_->body_mass[object_body_] = mass;
    inertia[0] = inertia[1] = inertia[2] = 0.4 * mass * r * r;
  } else {
    size[0] = r;
    size[1] = half;
    m_->geom_rbound[object_geom_] = std::sqrt(r * r + half * half);
    const double mass = g.object_density * M_PI * r * r * 2 * half;
    m_->body_mass[object_body_] = mass;
    // Principal axes in the body frame: the cylinder's own axis is the geom's z (turned along y).
    inertia[0] = inertia[1] = mass * (3 * r * r + 4 * half * half) / 12.0;
    inertia[2] = 0.5 * mass * r * r;
    m_->body_ipos[3 * object_body_ + 0] = m_->body_ipos[3 * object_body_ + 1] = m_->body_ipos[3 * object_body_ + 2] = 0;
    for (int k = 0; k < 4; ++k) m_->body_iquat[4 * object_body_ + k] = m_->geom_quat[4 * object_geom_ + k];
  }
}

// Object on the table below the palm, the palm at the height that puts it `object_depth_mm` above
// the object's centre; the other object parked off the table's far end.
void Plant::place_object() {
  const GripperParams& g = s_.gripper;
  const double table_top = 0.10, r = g.object_radius_mm * 1e-3;
  const int palm = m_->jnt_bodyid[lift_jnt_];
  m_->body_pos[3 * palm + 2] = table_top + r + g.object_depth_mm * 1e-3;
  mjtNum* q = d_->qpos + m_->jnt_qposadr[object_jnt_];
  q[0] = g.object == "none" ? -0.5 : g.object_offset_mm * 1e-3, q[1] = 0, q[2] = table_top + r;
  for (size_t k = 0; k < parked_jnts_.size(); ++k) {
    mjtNum* qp = d_->qpos + m_->jnt_qposadr[parked_jnts_[k]];
    qp[0] = 0.5, qp[1] = 0.2 * static_cast<double>(k), qp[2] = table_top + 0.05;
  }
  // Upright bodies: the can's geom is already turned to lie along y (across the fingers' plane).
  q[3] = 1, q[4] = q[5] = q[6] = 0;
}

Plant::~Plant() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double Plant::timestep_s() const { return m_->opt.timestep; }

void Plant::set_stiffness_factor(const Joints& f) {
  for (Finger& fi : fingers_) fi.factor = f;
  write_knuckles();
}

void Plant::draw_noise() {
  for (Finger& f : fingers_)
    for (int j = 0; j < n_; ++j) f.factor[j] = knuckle::stiffness_factor(s_.finger.sigma, rng_);
}

void Plant::write_knuckles() {
  // τ = −K0 f (1 + α P)(θ − θ0) = gain·P + bias with gain = K0 f α (θ0 − θ), bias = K0 f (θ0 − θ).
  for (const Finger& f : fingers_)
    for (int j = 0; j < n_; ++j) {
      const double k0 = s_.finger.k0_nmm_per_rad[j] * 1e-3 * f.factor[j];  // N·mm/rad → N·m/rad
      const double a = s_.finger.alpha_per_psi[j], th0 = s_.finger.neutral_rad[j];
      mjtNum* g = m_->actuator_gainprm + mjNGAIN * f.knuckle[j];
      mjtNum* b = m_->actuator_biasprm + mjNBIAS * f.knuckle[j];
      g[0] = k0 * a * th0, g[1] = -k0 * a, g[2] = 0;
      b[0] = k0 * th0, b[1] = -k0, b[2] = 0;
    }
}

void Plant::check_warnings() const {
  for (int i = 0; i < mjNWARNING; ++i)
    if (d_->warning[i].number > 0) {
      g_warning.clear();  // reported here: the text MuJoCo also sent is the same warning
      throw SimulationError(std::string("MuJoCo warning at t = ") + std::to_string(d_->time) + " s: " +
                            (i < 8 ? kWarnings[i] : "warning") + " (info " + std::to_string(d_->warning[i].lastinfo) + ")");
    }
  if (!g_warning.empty()) {
    const std::string w = g_warning;
    g_warning.clear();
    throw SimulationError("MuJoCo warning: " + w);
  }
}

Observation Plant::reset() {
  mj_resetData(m_, d_);
  for (const Finger& f : fingers_)
    for (int j = 0; j < n_; ++j) d_->qpos[f.qadr[j]] = s_.finger.neutral_rad[j];
  if (is_gripper()) place_object();
  for (Finger& f : fingers_) f.factor = Joints::Ones(n_);
  if (s_.plant.noise == PlantNoise::per_episode) draw_noise();
  write_knuckles();
  mju_zero(d_->ctrl, m_->nu);
  mj_forward(m_, d_);
  Observation o;
  settle(s_.plant.dwell_s, o);  // the start pose under gravity is not θ0: let it sag first
  d_->time = 0;
  o = observe();
  return o;
}

void Plant::settle(double dwell_s, Observation& o) {
  const double t0 = d_->time, dt = m_->opt.timestep;
  double held = 0;
  o.settled = false;
  // Bounded in steps as well as in simulated time (the constructor bounds the count).
  const long max_steps = static_cast<long>(std::ceil(dwell_s / dt)) + 1;
  for (long k = 0; k < max_steps && d_->time - t0 < dwell_s - 0.5 * dt; ++k) {
    if (k % kStepsPerDeadlineCheck == 0 && deadline_.passed()) throw DeadlinePassed();
    step();
    check_warnings();
    double vmax = 0;
    for (const Finger& f : fingers_)
      for (int j = 0; j < n_; ++j) vmax = std::max(vmax, std::fabs(d_->qvel[f.dadr[j]]));
    held = vmax < s_.plant.settle_speed_rad_s ? held + dt : 0.0;
    if (held >= s_.plant.settle_hold_s - 0.5 * dt) {
      o.settled = true;
      break;
    }
  }
  o.step_s = d_->time - t0;
}

void Plant::pin_object(bool on) {
  pinned_ = on && is_gripper();
  if (!pinned_) return;
  const int a = m_->jnt_qposadr[object_jnt_];
  pinned_qpos_.assign(d_->qpos + a, d_->qpos + a + 7);
}

void Plant::step() {
  if (pinned_) {
    for (int k = 0; k < 7; ++k) d_->qpos[m_->jnt_qposadr[object_jnt_] + k] = pinned_qpos_[k];
    for (int k = 0; k < 6; ++k) d_->qvel[m_->jnt_dofadr[object_jnt_] + k] = 0;
  }
  if (buoyant_.empty() && !knuckle_beyond_eq1_) {
    mj_step(m_, d_);
    return;
  }
  // Euler: step1 computes the positions and velocities, step2 the forces and the integration, so
  // the applied forces below are those of the present state (no one-step lag).
  mj_step1(m_, d_);
  mju_zero(d_->qfrc_applied, m_->nv);
  add_applied_forces(d_->qfrc_applied, true, knuckle_beyond_eq1_);
  mj_step2(m_, d_);
}

void Plant::add_applied_forces(double* qfrc, bool buoyancy, bool knuckles, Joints* pressure_psi) const {
  if (buoyancy)
    for (const auto& [g, f] : buoyant_) {
      mjtNum force[3] = {0, 0, f}, torque[3] = {0, 0, 0};
      mj_applyFT(m_, d_, force, torque, d_->geom_xpos + 3 * g, m_->geom_bodyid[g], qfrc);
    }
  if (!knuckles) return;
  const double per_rad = s_.plant.sealed_psi_per_deg * 180 / M_PI;
  const double stiffening_per_rad = s_.plant.stiffening_at_90deg / (M_PI / 2);
  for (size_t k = 0; k < fingers_.size(); ++k) {
    const Finger& f = fingers_[k];
    for (int j = 0; j < n_; ++j) {
      const double a = s_.finger.alpha_per_psi[j];
      const double dth = d_->qpos[f.qadr[j]] - s_.finger.neutral_rad[j];
      const double act = d_->act[f.knuckle[j] - (m_->nu - m_->na)];
      const double pk = std::max(0.0, act + per_rad * dth);
      if (k == 0 && pressure_psi) (*pressure_psi)[j] = pk;
      if (!knuckle_beyond_eq1_) continue;
      const double k0 = s_.finger.k0_nmm_per_rad[j] * 1e-3 * f.factor[j];  // N·m/rad
      const double k_eq1 = k0 * (1 + a * act);                              // what the actuator applies
      // A measured table's K(P) at the knuckle's pressure; the actuator applies its secant K0 (1 + α P).
      const bool table = j < static_cast<int>(s_.finger.tables.size()) && !s_.finger.tables[j].empty();
      const double k_map = table ? table_stiffness(s_.finger.tables[j], pk) * 1e-3 * f.factor[j] : k0 * (1 + a * pk);
      const double k_true = k_map * (1 + stiffening_per_rad * std::fabs(dth));
      qfrc[f.dadr[j]] -= (k_true - k_eq1) * dth;
    }
  }
}

Observation Plant::execute(const Joints& p_psi, double t_n, double dwell_s) {
  return execute_fingers(std::vector<Joints>(fingers_.size(), p_psi), std::vector<double>(fingers_.size(), t_n),
                         dwell_s);
}

Observation Plant::execute_fingers(const std::vector<Joints>& p_psi, const std::vector<double>& t_n,
                                   double dwell_s) {
  if (p_psi.size() != fingers_.size() || t_n.size() != fingers_.size())
    throw SimulationError("execute_fingers: expected the controls of " + std::to_string(fingers_.size()) + " fingers");
  if (s_.plant.noise == PlantNoise::per_action) {
    draw_noise();
    write_knuckles();
  }
  for (size_t k = 0; k < fingers_.size(); ++k) {
    d_->ctrl[fingers_[k].tension] = t_n[k];
    if (p_psi[k].size() != n_)
      throw SimulationError("execute_fingers: expected " + std::to_string(n_) + " pressures per finger, got " +
                            std::to_string(p_psi[k].size()));
    for (int j = 0; j < n_; ++j) d_->ctrl[fingers_[k].knuckle[j]] = p_psi[k][j];
  }
  Observation o;
  settle(dwell_s > 0 ? dwell_s : s_.plant.dwell_s, o);
  const double step_s = o.step_s;
  const bool settled = o.settled;
  o = observe();
  o.step_s = step_s;
  o.settled = settled;
  return o;
}

std::vector<Plant::LinkContact> Plant::link_contacts() const {
  std::vector<LinkContact> out;
  if (!is_gripper()) return out;
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& c = d_->contact[i];
    const int b1 = m_->geom_bodyid[c.geom1], b2 = m_->geom_bodyid[c.geom2];
    const bool object_first = b1 == object_body_;
    const int other = object_first ? b2 : b2 == object_body_ ? b1 : -1;
    if (other < 0) continue;
    for (int k = 0; k < finger_count(); ++k)
      for (int j = 0; j < n_; ++j)
        if (fingers_[k].body[j] == other) {
          mjtNum f[6];
          mj_contactForce(m_, d_, i, f);
          LinkContact lc;
          lc.finger = k, lc.link = j, lc.normal_n = f[0];
          // The frame's first row points from geom1 to geom2: turned to point from the link into
          // the object.
          const double sign = object_first ? -1.0 : 1.0;
          for (int a = 0; a < 3; ++a) lc.pos_m[a] = c.pos[a], lc.normal[a] = sign * c.frame[a];
          out.push_back(lc);
        }
  }
  return out;
}

std::vector<Plant::Contact> Plant::object_contacts() const {
  std::vector<Contact> out;
  for (const LinkContact& c : link_contacts()) out.push_back({c.finger, c.link});
  return out;
}

bool Plant::fingers_touch() const {
  for (int i = 0; i < d_->ncon; ++i) {
    const int b1 = m_->geom_bodyid[d_->contact[i].geom1], b2 = m_->geom_bodyid[d_->contact[i].geom2];
    int f1 = -1, f2 = -1;
    for (int k = 0; k < finger_count(); ++k)
      for (int j = 0; j < n_; ++j) {
        if (fingers_[k].body[j] == b1) f1 = k;
        if (fingers_[k].body[j] == b2) f2 = k;
      }
    if (f1 >= 0 && f2 >= 0) return true;
  }
  return false;
}

double Plant::palm_z() const {
  return is_gripper() ? d_->xpos[3 * m_->jnt_bodyid[lift_jnt_] + 2] : 0.0;
}

Eigen::Vector3d Plant::object_pos() const {
  if (!is_gripper()) return Eigen::Vector3d::Zero();
  const mjtNum* p = d_->xpos + 3 * object_body_;
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

Observation Plant::lift(double dz, double ramp_s, double hold_s, std::vector<std::vector<double>>* states,
                        double sample_s) {
  if (!is_gripper()) throw SimulationError("lift: this model has no palm slide");
  const double t0 = d_->time, start = d_->ctrl[lift_], dt = m_->opt.timestep;
  double next_sample = t0;
  const long max_steps = static_cast<long>(std::ceil((ramp_s + hold_s) / dt)) + 1;
  for (long k = 0; k < max_steps && d_->time - t0 < ramp_s + hold_s - 0.5 * dt; ++k) {
    if (k % kStepsPerDeadlineCheck == 0 && deadline_.passed()) throw DeadlinePassed();
    const double a = std::min(1.0, (d_->time - t0) / ramp_s);
    d_->ctrl[lift_] = start + a * dz;
    step();
    check_warnings();
    if (states && d_->time >= next_sample) {
      states->push_back(state());
      next_sample += sample_s;
    }
  }
  Observation o = observe();
  o.step_s = d_->time - t0;
  return o;
}

Observation Plant::observe() const {
  Observation o;
  const int nv = m_->nv;
  // The plant's own forces, apart: buoyancy, and the knuckles' torque beyond the actuator's.
  std::vector<mjtNum> lift(nv, 0.0), beyond(nv, 0.0);
  for (Joints* v : {&o.theta_rad, &o.qvel_rad_s, &o.knuckle_torque_nm, &o.tendon_torque_nm, &o.gravity_torque_nm,
                    &o.limit_torque_nm, &o.damping_torque_nm, &o.buoyancy_torque_nm, &o.act_psi, &o.knuckle_pressure_psi})
    *v = Joints::Zero(n_);
  add_applied_forces(lift.data(), true, false);
  add_applied_forces(beyond.data(), false, true, &o.knuckle_pressure_psi);
  for (size_t k = 0; k < fingers_.size(); ++k) {
    const Finger& f = fingers_[k];
    Joints th(n_);
    for (int j = 0; j < n_; ++j) th[j] = d_->qpos[f.qadr[j]];
    o.finger_theta_rad.push_back(th);
    Joints touch = Joints::Zero(n_);
    for (int j = 0; j < n_; ++j)
      if (f.touch_adr[j] >= 0) touch[j] = d_->sensordata[f.touch_adr[j]];
    o.finger_touch_n.push_back(touch);
    if (k > 0) continue;
    for (int j = 0; j < n_; ++j) {
      const int v = f.dadr[j];
      const double tendon = d_->actuator_moment[f.tension * nv + v] * d_->actuator_force[f.tension];
      o.theta_rad[j] = th[j];
      o.qvel_rad_s[j] = d_->qvel[v];
      o.knuckle_torque_nm[j] = d_->actuator_force[f.knuckle[j]] + beyond[v];
      o.buoyancy_torque_nm[j] = lift[v];
      o.tendon_torque_nm[j] = tendon;
      o.gravity_torque_nm[j] = -d_->qfrc_bias[v];
      o.limit_torque_nm[j] = d_->qfrc_constraint[v];
      o.damping_torque_nm[j] = d_->qfrc_passive[v];
      // MuJoCo 2.2.2 keeps stateful actuators last, so actuator a's activation is act[a − (nu − na)].
      o.act_psi[j] = d_->act[f.knuckle[j] - (m_->nu - m_->na)];
    }
  }
  o.time_s = d_->time;
  return o;
}

std::vector<double> Plant::state() const {
  std::vector<double> st;
  st.push_back(d_->time);
  st.insert(st.end(), d_->qpos, d_->qpos + m_->nq);
  st.insert(st.end(), d_->qvel, d_->qvel + m_->nv);
  st.insert(st.end(), d_->act, d_->act + m_->na);
  return st;
}

}  // namespace knuckle
