#include "knuckle/plant.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <mutex>

#include "knuckle/stiffness.h"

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

const char* const kJoints[3] = {"proximal", "middle", "distal"};
const char* const kKnuckles[3] = {"knuckle1", "knuckle2", "knuckle3"};
const char* const kWarnings[] = {"near-singular inertia", "contact list full", "constraint list full",
                                 "visual geom list full", "bad qpos", "bad qvel", "bad qacc (unstable)",
                                 "bad ctrl"};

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

Plant::Plant(const Scenario& s) : s_(s), rng_(Rng::derive(s.planner.seed, 3)) {
  install_mujoco_handlers();
  const std::string& path = s_.plant.model_path;
  char err[1024] = "";
  g_warning.clear();
  m_ = mj_loadXML(path.c_str(), nullptr, err, sizeof err);
  if (!m_) throw PlantError(path, std::string("cannot load the MJCF model: ") + (err[0] ? err : "unknown error"));
  auto fail = [&](const std::string& what) {
    mj_deleteModel(m_);
    m_ = nullptr;
    throw PlantError(path, what);
  };
  if (err[0] || !g_warning.empty()) fail(std::string("MuJoCo warned while loading: ") + err + g_warning);

  for (int j = 0; j < 3; ++j) {
    const int jid = mj_name2id(m_, mjOBJ_JOINT, kJoints[j]);
    if (jid < 0 || m_->jnt_type[jid] != mjJNT_HINGE)
      fail(std::string("expected a hinge joint named '") + kJoints[j] + "'");
    qadr_[j] = m_->jnt_qposadr[jid];
    dadr_[j] = m_->jnt_dofadr[jid];
    knuckle_[j] = mj_name2id(m_, mjOBJ_ACTUATOR, kKnuckles[j]);
    const int a = knuckle_[j];
    if (a < 0 || m_->actuator_trntype[a] != mjTRN_JOINT || m_->actuator_trnid[2 * a] != jid ||
        m_->actuator_gaintype[a] != mjGAIN_AFFINE || m_->actuator_biastype[a] != mjBIAS_AFFINE ||
        m_->actuator_dyntype[a] != mjDYN_FILTER)
      fail(std::string("expected a general actuator '") + kKnuckles[j] + "' on joint '" + kJoints[j] +
           "' with affine gain and bias and filter dynamics");
  }
  const int tendon = mj_name2id(m_, mjOBJ_TENDON, "flexor");
  if (tendon < 0) fail("expected a tendon named 'flexor'");
  tension_ = mj_name2id(m_, mjOBJ_ACTUATOR, "tension");
  if (tension_ < 0 || m_->actuator_trntype[tension_] != mjTRN_TENDON || m_->actuator_trnid[2 * tension_] != tendon)
    fail("expected an actuator 'tension' on the tendon 'flexor'");

  // The scenario onto the loaded model (DESIGN.md §3: no XML text editing).
  m_->opt.gravity[0] = m_->opt.gravity[1] = 0;
  m_->opt.gravity[2] = s_.plant.gravity ? -9.81 : 0.0;
  m_->actuator_ctrlrange[2 * tension_ + 1] = s_.finger.tension_max_n;
  for (int j = 0; j < 3; ++j) {
    m_->actuator_ctrlrange[2 * knuckle_[j] + 1] = s_.finger.pressure_max_psi;
    m_->actuator_dynprm[mjNDYN * knuckle_[j]] = s_.plant.fill_time_s;
  }
  // A fixed tendon's coefficients are Eq. 1's moment arms (shortening on flexion: −r_j). A spatial
  // tendon's arms come from its geometry.
  for (int w = m_->tendon_adr[tendon]; w < m_->tendon_adr[tendon] + m_->tendon_num[tendon]; ++w)
    for (int j = 0; j < 3; ++j)
      if (m_->wrap_type[w] == mjWRAP_JOINT && m_->wrap_objid[w] == mj_name2id(m_, mjOBJ_JOINT, kJoints[j]))
        m_->wrap_prm[w] = -s_.finger.moment_arm_mm[j] * 1e-3;
  if (m_->na != 3 || m_->nu - m_->na < 1) fail("expected the three filtered knuckles to be the only stateful actuators");
  d_ = mj_makeData(m_);
  reset();
}

Plant::~Plant() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double Plant::timestep_s() const { return m_->opt.timestep; }

void Plant::set_stiffness_factor(const Eigen::Vector3d& f) {
  factor_ = f;
  write_knuckles();
}

void Plant::write_knuckles() {
  // τ = −K0 f (1 + α P)(θ − θ0) = gain·P + bias with gain = K0 f α (θ0 − θ), bias = K0 f (θ0 − θ).
  for (int j = 0; j < 3; ++j) {
    const double k0 = s_.finger.k0_nmm_per_rad[j] * 1e-3 * factor_[j];  // N·mm/rad → N·m/rad
    const double a = s_.finger.alpha_per_psi, th0 = s_.finger.neutral_rad[j];
    mjtNum* g = m_->actuator_gainprm + mjNGAIN * knuckle_[j];
    mjtNum* b = m_->actuator_biasprm + mjNBIAS * knuckle_[j];
    g[0] = k0 * a * th0, g[1] = -k0 * a, g[2] = 0;
    b[0] = k0 * th0, b[1] = -k0, b[2] = 0;
  }
}

void Plant::check_warnings() const {
  for (int i = 0; i < mjNWARNING; ++i)
    if (d_->warning[i].number > 0)
      throw SimulationError(std::string("MuJoCo warning at t = ") + std::to_string(d_->time) + " s: " +
                            (i < 8 ? kWarnings[i] : "warning") + " (info " + std::to_string(d_->warning[i].lastinfo) + ")");
  if (!g_warning.empty()) {
    const std::string w = g_warning;
    g_warning.clear();
    throw SimulationError("MuJoCo warning: " + w);
  }
}

Observation Plant::reset() {
  mj_resetData(m_, d_);
  for (int j = 0; j < 3; ++j) d_->qpos[qadr_[j]] = s_.finger.neutral_rad[j];
  factor_ = Eigen::Vector3d::Ones();
  if (s_.plant.noise == PlantNoise::per_episode)
    for (int j = 0; j < 3; ++j) factor_[j] = knuckle::stiffness_factor(s_.finger.sigma, rng_);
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
  while (d_->time - t0 < dwell_s - 0.5 * dt) {
    mj_step(m_, d_);
    check_warnings();
    double vmax = 0;
    for (int j = 0; j < 3; ++j) vmax = std::max(vmax, std::fabs(d_->qvel[dadr_[j]]));
    held = vmax < s_.plant.settle_speed_rad_s ? held + dt : 0.0;
    if (held >= s_.plant.settle_hold_s - 0.5 * dt) {
      o.settled = true;
      break;
    }
  }
  o.step_s = d_->time - t0;
}

Observation Plant::execute(const Eigen::Vector3d& p_psi, double t_n, double dwell_s) {
  if (s_.plant.noise == PlantNoise::per_action) {
    for (int j = 0; j < 3; ++j) factor_[j] = knuckle::stiffness_factor(s_.finger.sigma, rng_);
    write_knuckles();
  }
  d_->ctrl[tension_] = t_n;
  for (int j = 0; j < 3; ++j) d_->ctrl[knuckle_[j]] = p_psi[j];
  Observation o;
  settle(dwell_s > 0 ? dwell_s : s_.plant.dwell_s, o);
  const Observation now = observe();
  o = Observation{now.theta_rad, now.qvel_rad_s, now.knuckle_torque_nm, now.tendon_torque_nm, now.gravity_torque_nm,
                  now.limit_torque_nm, now.damping_torque_nm, now.act_psi, now.time_s, o.step_s, o.settled};
  return o;
}

Observation Plant::observe() const {
  Observation o;
  const int nv = m_->nv;
  for (int j = 0; j < 3; ++j) {
    const int v = dadr_[j];
    o.theta_rad[j] = d_->qpos[qadr_[j]];
    o.qvel_rad_s[j] = d_->qvel[v];
    o.knuckle_torque_nm[j] = d_->qfrc_actuator[v] - d_->actuator_moment[tension_ * nv + v] * d_->actuator_force[tension_];
    o.tendon_torque_nm[j] = d_->actuator_moment[tension_ * nv + v] * d_->actuator_force[tension_];
    o.gravity_torque_nm[j] = -d_->qfrc_bias[v];
    o.limit_torque_nm[j] = d_->qfrc_constraint[v];
    o.damping_torque_nm[j] = d_->qfrc_passive[v];
    // MuJoCo 2.2.2 keeps stateful actuators last, so actuator a's activation is act[a − (nu − na)].
    o.act_psi[j] = d_->act[knuckle_[j] - (m_->nu - m_->na)];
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
