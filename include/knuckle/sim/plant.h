// The MuJoCo ground truth behind a small interface (docs/DESIGN.md §3). With rendering, the only code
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

#include "knuckle/io/deadline.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"
#include "knuckle/scenario/scenario.h"

struct mjModel_;
struct mjData_;

namespace knuckle {

// A model file that cannot be used: missing, not MJCF, a MuJoCo warning on load, a missing named
// joint, tendon or actuator. The CLI exits with 2.
class PlantError : public InputError {
 public:
  PlantError(const std::string& file, const std::string& what) : InputError(file, "", what) {}
  PlantError(const std::string& file, const std::string& where, const std::string& what) : InputError(file, where, what) {}
};

// The MuJoCo library's version, e.g. "2.2.2" (for knuckle --version).
std::string mujoco_version();

// The most simulation steps one wait (an action's dwell, the gripper's lift) may take.
constexpr double kMaxStepsPerWait = 1e7;

// MuJoCo flagged the simulation (instability, bad acceleration, …): an error, never a warning.
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Observation {
  Joints theta_rad;
  Joints qvel_rad_s;
  // Generalised forces on each joint, N·m. At a settled state they sum to ~0 per joint.
  Joints knuckle_torque_nm;  // the knuckles' −K(P)(θ − θ0)
  Joints tendon_torque_nm;   // the tendon's r_j T
  Joints gravity_torque_nm;  // −qfrc_bias (gravity when at rest)
  Joints limit_torque_nm;    // joint-limit constraint forces
  Joints damping_torque_nm;  // joint damping (−c θ̇) and fluid drag
  Joints buoyancy_torque_nm; // the medium's buoyancy on the links
  Joints act_psi;            // the knuckles' filtered pressure
  // What a pressure sensor in each knuckle reads: act_psi, plus the squeeze of a sealed knuckle.
  Joints knuckle_pressure_psi;
  std::vector<Joints> finger_theta_rad;  // every finger's angles (the gripper has two)
  // Every finger's per-link contact sensors (MuJoCo touch: the summed normal force on the link's
  // touch site, N; proximal, middle, distal). Zero where the model has none.
  std::vector<Joints> finger_touch_n;
  double time_s = 0;      // simulated time since reset
  double step_s = 0;      // simulated time the last execute took
  bool settled = false;   // the last execute ended settled (else at the dwell cap)
};

// Routes MuJoCo's warnings to an error check and its errors (whose default handler exits the
// process) to a thrown SimulationError. Idempotent; the plant and the renderer call it.
void install_mujoco_handlers();
// Warnings MuJoCo reported on this thread since the last call, and clears them.
std::string take_mujoco_warnings();

// What the MuJoCo world is (docs/DESIGN.md §6), apart from what the planner believes: the finger
// as built (its calibration, and finger.sigma: the stiffness error its knuckles draw), the MJCF
// model and its physics (plant), the gripper and its object, and the seed of its own draws. The plant
// reads this and nothing else of a scenario.
struct PlantWorld {
  FingerParams finger;
  PlantParams plant;
  GripperParams gripper;          // enabled: the two-finger gripper, its object and its lift
  uint64_t seed = 1;              // streams::kPlant is drawn from it
};
PlantWorld plant_world(const Scenario& s);

class Plant {
 public:
  // Loads `w.plant.model_path` and writes the world onto the loaded model. Throws PlantError.
  explicit Plant(const PlantWorld& w);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Neutral pose, zero controls, settled (under gravity the start sags); draws the per-episode
  // stiffness error. The constructor calls it.
  Observation reset();

  // Applies the controls and simulates until settled or for at most `dwell_s` (default: the
  // scenario's). Draws the per-action stiffness error first. Throws SimulationError.
  Observation execute(const Joints& p_psi, double t_n, double dwell_s = -1);
  // The run's cut-off: execute, execute_fingers and lift throw DeadlinePassed when it passes during
  // their simulation (a step with a small timestep and a long dwell can take seconds).
  void set_deadline(const Deadline& d) { deadline_ = d; }
  // The gripper: each finger its own controls (`p_psi[k]`, `t_n[k]` for finger k).
  Observation execute_fingers(const std::vector<Joints>& p_psi, const std::vector<double>& t_n,
                              double dwell_s = -1);
  Observation observe() const;

  // The knuckles' true stiffness factors (1 + σ ε_j) now in force (the first finger's; each finger
  // of a gripper draws its own).
  const Joints& stiffness_factor() const { return fingers_[0].factor; }
  const Joints& stiffness_factor(int finger) const { return fingers_[static_cast<size_t>(finger)].factor; }
  // Sets them directly (tests, replays of a known miscalibration), on every finger.
  void set_stiffness_factor(const Joints& f);
  int finger_count() const { return static_cast<int>(fingers_.size()); }

  // The gripper (a model with a palm on a 'lift' slide and objects 'ball' and 'can').
  bool is_gripper() const { return lift_ >= 0; }
  struct Contact {
    int finger, link;  // link 0 proximal … N − 1 distal
  };
  std::vector<Contact> object_contacts() const;  // links touching the object now
  bool fingers_touch() const;                    // any contact between the two fingers' links
  // Every contact between a link and the object: its normal force (N), point (m, world) and the
  // unit normal from the link into the object (world).
  struct LinkContact {
    int finger = 0, link = 0;
    double normal_n = 0;
    Eigen::Vector3d pos_m = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  };
  std::vector<LinkContact> link_contacts() const;
  // A fixture for tests of the contact model: the object held where it was placed (its free joint
  // reset to the placed pose, at rest, before every step), so a finger presses on a fixed body.
  void pin_object(bool on);
  double palm_z() const;                         // m
  Eigen::Vector3d object_pos() const;  // m
  // Raises the palm by dz (m) along a ramp of `ramp_s`, then holds `hold_s`; samples states every
  // `sample_s` into `states` when given (for video).
  Observation lift(double dz, double ramp_s, double hold_s, std::vector<std::vector<double>>* states = nullptr,
                   double sample_s = 1.0 / 30);

  // Time, qpos, qvel, act: enough to redraw a frame without re-simulating.
  std::vector<double> state() const;

  const mjModel_* model() const { return m_; }
  const mjData_* data() const { return d_; }
  const PlantWorld& world() const { return s_; }
  double timestep_s() const;

 private:
  struct Finger {
    std::string prefix;  // "" for finger.xml, "left_" / "right_" for the gripper
    int jnt[kMaxKnuckles], qadr[kMaxKnuckles], dadr[kMaxKnuckles], body[kMaxKnuckles], knuckle[kMaxKnuckles];
    int tension = -1, tendon = -1;
    int touch_adr[kMaxKnuckles] = {-1, -1, -1, -1, -1, -1};  // sensordata address of each link's touch sensor
    Joints factor;
  };
  void find_finger(const std::string& prefix, const std::string& path);
  void setup_gripper(const std::string& path);
  void place_object();
  void draw_noise();
  void write_knuckles();
  void check_warnings() const;
  void settle(double dwell_s, Observation& o);
  // One simulation step with the forces MuJoCo 2.2.2 cannot express itself (below).
  void step();
  // Adds to qfrc (length nv) the buoyancy on every moving geom and, per knuckle, what the scenario's
  // K(P, θ) and sealed pressure add to the actuator's Eq. 1 torque. Needs positions computed.
  // `pressure_psi`, if given, receives the first finger's knuckle pressures.
  void add_applied_forces(double* qfrc, bool buoyancy, bool knuckles, Joints* pressure_psi = nullptr) const;

  PlantWorld s_;
  mjModel_* m_ = nullptr;
  mjData_* d_ = nullptr;
  std::vector<Finger> fingers_;
  // Archimedes: MuJoCo 2.2.2's fluid models have drag and added mass but no buoyancy, so the plant
  // applies ρ_medium V g upwards at each moving geom's centre (geom id, force in N).
  std::vector<std::pair<int, double>> buoyant_;
  bool knuckle_beyond_eq1_ = false;
  int n_ = 3;  // knuckles per finger (finger.knuckles)
  int lift_ = -1, lift_jnt_ = -1, object_body_ = -1, object_geom_ = -1, object_jnt_ = -1;
  std::vector<int> parked_jnts_;  // the objects not used, parked off the table
  bool pinned_ = false;
  Deadline deadline_;
  std::vector<double> pinned_qpos_;
  Rng rng_;
};

}  // namespace knuckle
