// The MuJoCo ground truth behind a small interface (DESIGN.md §3). With rendering, the only code
// that includes MuJoCo; the planner never sees it.
//
// Units: SI inside (m, N, N·m, rad, s); this interface takes the paper's control units (psi, N)
// and returns angles in rad and torques in N·m.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "knuckle/rng.h"
#include "knuckle/scenario.h"

struct mjModel_;
struct mjData_;

namespace knuckle {

// A model file that cannot be used: missing, not MJCF, a MuJoCo warning on load, a missing named
// joint, tendon or actuator. The CLI exits with 2.
class PlantError : public std::runtime_error {
 public:
  PlantError(const std::string& file, const std::string& what) : std::runtime_error(file + ": " + what) {}
};

// MuJoCo flagged the simulation (instability, bad acceleration, …): an error, never a warning.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Observation {
  Eigen::Vector3d theta_rad = Eigen::Vector3d::Zero();
  Eigen::Vector3d qvel_rad_s = Eigen::Vector3d::Zero();
  // Generalised forces on each joint, N·m. At a settled state they sum to ~0 per joint.
  Eigen::Vector3d knuckle_torque_nm = Eigen::Vector3d::Zero();  // the knuckles' −K(P)(θ − θ0)
  Eigen::Vector3d tendon_torque_nm = Eigen::Vector3d::Zero();   // the tendon's r_j T
  Eigen::Vector3d gravity_torque_nm = Eigen::Vector3d::Zero();  // −qfrc_bias (gravity when at rest)
  Eigen::Vector3d limit_torque_nm = Eigen::Vector3d::Zero();    // joint-limit constraint forces
  Eigen::Vector3d damping_torque_nm = Eigen::Vector3d::Zero();  // joint damping (−c θ̇)
  Eigen::Vector3d act_psi = Eigen::Vector3d::Zero();            // the knuckles' filtered pressure
  double time_s = 0;      // simulated time since reset
  double step_s = 0;      // simulated time the last execute took
  bool settled = false;   // the last execute ended settled (else at the dwell cap)
};

// Routes MuJoCo's warnings to an error check and its errors (whose default handler exits the
// process) to a thrown SimulationError. Idempotent; the plant and the renderer call it.
void install_mujoco_handlers();
// Warnings MuJoCo reported on this thread since the last call, and clears them.
std::string take_mujoco_warnings();

class Plant {
 public:
  // Loads `s.plant.model_path` and writes the scenario onto the loaded model. Throws PlantError.
  explicit Plant(const Scenario& s);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Neutral pose, zero controls, settled (under gravity the start sags); draws the per-episode
  // stiffness error. The constructor calls it.
  Observation reset();

  // Applies the controls and simulates until settled or for at most `dwell_s` (default: the
  // scenario's). Draws the per-action stiffness error first. Throws SimulationError.
  Observation execute(const Eigen::Vector3d& p_psi, double t_n, double dwell_s = -1);
  Observation observe() const;

  // The knuckles' true stiffness factors (1 + σ ε_j) now in force.
  const Eigen::Vector3d& stiffness_factor() const { return factor_; }
  // Sets them directly (tests, replays of a known miscalibration).
  void set_stiffness_factor(const Eigen::Vector3d& f);

  // Time, qpos, qvel, act: enough to redraw a frame without re-simulating.
  std::vector<double> state() const;

  const mjModel_* model() const { return m_; }
  const mjData_* data() const { return d_; }
  const Scenario& scenario() const { return s_; }
  double timestep_s() const;

 private:
  void write_knuckles();
  void check_warnings() const;
  void settle(double dwell_s, Observation& o);

  Scenario s_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  int qadr_[3], dadr_[3], knuckle_[3], tension_ = -1;
  Rng rng_;
  Eigen::Vector3d factor_ = Eigen::Vector3d::Ones();
};

}  // namespace knuckle
