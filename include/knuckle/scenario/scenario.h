// Scenario: every parameter of docs/DESIGN.md §1–2 and the planner's settings, as plain structs.
//
// This is the only module that reads files. Units at this edge are the paper's (deg, psi,
// N·mm/rad, mm, N); `finger.neutral_rad` and `goal.angles_rad` are converted once on load.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "knuckle/io/errors.h"
#include "knuckle/mcts/mcts_settings.h"
#include "knuckle/scenario/joints.h"
#include "knuckle/scenario/render_settings.h"

namespace knuckle {

// The largest seed a scenario or --seed takes: every whole number up to it is exact in a double,
// as YAML reads numbers.
constexpr long long kMaxSeed = 9000000000000000ll;

// Bad input in a scenario (or a flag that overrides one): which file, which key, what was
// expected. An InputError, so the CLI exits with 2.
class ScenarioError : public InputError {
 public:
  ScenarioError(const std::string& file, const std::string& key, const std::string& what);
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// The largest control lattice knuckle accepts: Π_j (P steps_j + 1) × (T steps + 1) states, each
// kept by the exact search (files.h has the other limits).
constexpr double kMaxLatticeStates = 1e8;
// The largest lattice a scenario may describe at all: MCTS never enumerates it, so it may exceed what
// the exact search holds (five knuckles at the shipped steps have 6.2e8 states; six, 1.3e10).
constexpr double kMaxKeyedStates = 1e11;

// A knuckle's measured stiffness map (docs/DESIGN.md §1): K at bench pressures, interpolated
// between them, constant beyond the last. Pressures strictly increasing from 0; stiffness positive
// and non-decreasing (a knuckle does not soften as it fills).
struct StiffnessTable {
  std::vector<double> p_psi;          // psi
  std::vector<double> k_nmm_per_rad;  // N·mm/rad
  // The map's uncertainty as a fraction of K: one per point, or one for the knuckle; empty: not given.
  // What the estimators' priors take (belief.h); the world's noise stays finger.sigma.
  std::vector<double> sigma;
  bool monotone_spline = false;  // false: linear between points; true: Fritsch–Carlson monotone cubic
  std::string csv;               // the CSV file it was read from, as written ("" if inline)
  bool empty() const { return p_psi.empty(); }
};

// What a quasi-static model holds beyond Eq. 1 (model/equilibrium.h, docs/physics.md): a belief's
// finger carries the plant's terms when the planner thinks with them (belief.model); a scenario's
// own finger, which the plant reads, never does (the plant takes them from its plant section).
struct StaticTerms {
  double stiffening_at_90deg = 0;  // K × (1 + this · |Δθ| / 90°)
  double sealed_psi_per_deg = 0;   // the knuckle's pressure is P + this · Δθ (deg), floored at 0
  Joints link_weight_n;            // each link's weight less its buoyancy, N, at its centre; empty: none
  bool any() const { return stiffening_at_90deg > 0 || sealed_psi_per_deg > 0 || link_weight_n.size() > 0; }
};

// The finger (docs/DESIGN.md §1): everything else (the lattice, the goal's size, the MJCF the plant
// loads, the contact model's links) is built from it. Index j = 0 is the proximal knuckle.
struct FingerParams {
  Joints neutral_rad = Joints::Zero(3);                 // θ0_j, the neutral pose, rad
  Joints k0_nmm_per_rad = Joints::Constant(3, 100.0);   // K0_j, unpressurised stiffness, N·mm/rad
  Joints alpha_per_psi = Joints::Constant(3, 0.3);      // α_j of K = K0 (1 + α P), 1/psi
  // Per knuckle, empty or a measured map that replaces K0 (1 + α P) (then K0_j is the table's K at 0
  // and α_j its mean slope over the table, kept for what needs one number: the MuJoCo actuator's
  // affine part, the closed-form reachability bound).
  std::vector<StiffnessTable> tables = std::vector<StiffnessTable>(3);
  Joints moment_arm_mm = Joints::Ones(3);               // r_j, the tendon's moment arm, mm
  Joints link_length_mm = (Joints(3) << 50, 35, 25).finished();  // link j's capsule, joint to joint, mm
  Joints link_radius_mm = (Joints(3) << 8, 7, 6).finished();     // its radius, mm
  Joints range_min_rad = (Joints(3) << -20, -20, -20).finished() * (M_PI / 180.0);  // joint limits, rad
  Joints range_max_rad = (Joints(3) << 120, 115, 100).finished() * (M_PI / 180.0);
  Joints pressure_max_psi = Joints::Constant(3, 5.0);   // P_max,j, the knuckle's hard limit, psi
  double tension_max_n = 150.0;                         // T_max, N
  double sigma = 0.0;  // σ, stiffness error, fraction of the ideal K (paper Fig. 4)
  StaticTerms statics;  // the model's terms beyond Eq. 1; none in a scenario's finger (StaticTerms)
  // The MJCF the plant loads is written from the above unless plant.model names a file.
  int knuckles() const { return static_cast<int>(neutral_rad.size()); }
};

struct GoalParams {
  std::string name;                                     // "pinch", "wrap", ...
  Joints angles_rad = Joints::Zero(3);  // θ*_j, rad, one per knuckle
  double tolerance_rad = 1.0 * M_PI / 180.0;            // every |θ_j − θ*_j| ≤ this, rad
};

enum class CostMode { eq2, positive_work };

struct ProblemParams {
  double pressure_step_psi = 0.25;  // ΔP of one action, psi
  double tension_step_n = 1.0;      // ΔT of one action, N
  CostMode cost = CostMode::positive_work;  // what the planner minimises
  double gamma = 20.0;              // γ of Eq. 2, N·mm/psi²
};


// The most particles root sampling may draw (each holds its goal tables).
constexpr int kMaxRootParticles = 1024;

// Planner settings that were measured and not kept (docs/planner.md, "Experiments"): the
// scenario's `experimental:` section, which the shipped scenarios omit.
struct ExperimentalParams {
  bool noise_aware_target = false;  // rollouts head for the point cheapest with its expected redraws (σ > 0)
  int root_particles = 0;           // stiffness particles each search root-samples from the posterior; 0: off
};

// The planner and its closed loop (docs/planner.md explains each choice).
struct PlannerParams {
  MctsSettings mcts;  // the MCTS's own settings (mcts_settings.h), keys planner.iterations … backup
  double terminal_penalty_per_deg = 10.0;  // charged per degree a rollout ends outside the goal, N·mm/deg
  double step_penalty_nmm = 0.01;          // added to every step of the planner's objective only, N·mm
  bool expected_step_costs = true;         // charge each step its expected positive work under σ > 0
  int step_cap = 600;                      // real steps before the run is cut off
  double offset_drift_deg = 0.2;           // the estimators' angle-offset drift, deg per step
  double probe_sd = 0.02;                  // probe (T+ first) while a stiffness factor's sd is above this; 0: off
  double probe_tension_n = 10.0;           // the probe's tension cap, N
  double undo_surprise_deg = 0.1;          // a step predicted within this is not undone next; 0: off, deg
  double release_margin = 1;               // under a noisy sensor a release must save this × raising it back; 0: off
  double cutoff_s = 100.0;                 // the paper's overall cut-off, wall s
  uint64_t seed = 1;                       // in [0, kMaxSeed]
  ExperimentalParams experimental;         // the `experimental:` section
};

// How the MuJoCo ground truth draws the knuckles' stiffness error (docs/DESIGN.md §1).
enum class PlantNoise { per_action, per_episode };

// What the closed loop reads of the finger (docs/uncertainty.md, "Reading the knuckle's pressure"):
// joint encoders, the sealed knuckles' pressures (no encoder: a soft finger without joint sensors),
// or both.
enum class PlantSensors { angles, pressures, angles_and_pressures };

// What the finger is immersed in (docs/DESIGN.md §3): water, the paper's (buoyancy, drag and
// added mass on the links), or air, modelled as no medium at all.
enum class Medium { water, air };

// The MuJoCo ground truth (docs/DESIGN.md §3). Read by the plant module only. The knuckle beyond
// Eq. 1 (model mismatch: the planner keeps Eq. 1): K(P, θ) = K0 (1 + α P_k) (1 + stiffening_at_90deg
// · |θ − θ0| / 90°), with P_k = P + sealed_psi_per_deg · (θ − θ0) (floored at 0) when sealed.
struct PlantParams {
  // The MJCF file as written, relative to the scenario's folder, or "generated": the model written
  // from the finger description (sim/model_file.h scenario_model_file), the default.
  std::string model = "generated";
  std::string model_path;  // the file, resolved on load; "" when generated
  bool gravity = true;                // along −z; the finger's plane is vertical
  double fill_time_s = 0.05;          // a knuckle's hydraulic fill time constant, s
  double dwell_s = 2.0;               // cap on simulated time per executed action, s
  double settle_speed_rad_s = 1e-6;   // settled: every |joint speed| below this, rad/s …
  double settle_hold_s = 0.05;        // … for this long, s
  PlantNoise noise = PlantNoise::per_action;  // stiffness error drawn per action (the paper) or per episode
  Medium medium = Medium::water;      // what the finger is immersed in
  double stiffening_at_90deg = 0;     // fraction by which K has risen at 90° of deflection
  double sealed_psi_per_deg = 0;      // a sealed knuckle's pressure rise per degree of flexion, psi/deg; 0: pump-held
  double sensor_noise_deg = 0;        // joint-angle reading noise (sd; costs on the true angles), deg
  PlantSensors sensors = PlantSensors::angles;  // what the loop reads: encoders, pressures (sealed), both
  double pressure_sensor_noise_psi = 0.01;      // a knuckle pressure reading's noise (sd), psi
};

// How the loop's angle reading comes about (worlds/noisy_sensor_world.h): the encoder's reading, the
// angle a sealed knuckle's pressure reading implies (Δθ = (P̃ − P) / c), or the two fused by their
// inverse variances.
struct Sensing {
  double angle_sd_deg = 0;        // plant.sensor_noise_deg
  PlantSensors sensors = PlantSensors::angles;
  double pressure_sd_psi = 0;     // plant.pressure_sensor_noise_psi
  double sealed_psi_per_deg = 0;  // plant.sealed_psi_per_deg: c
  // The noise (sd) of the angle the loop reads, deg: the encoder's, the pressure's σ_P / c, or
  // 1 / sqrt(1/σ_θ² + c²/σ_P²) for both. What the estimators weigh a reading by.
  double reading_sd_deg() const;
};
Sensing plant_sensing(const PlantParams& p);

// Gravity along −z when plant.gravity is on (the plant), and the weight of the gripper's object
// (the contact model), m/s².
constexpr double kGravityM_S2 = 9.81;
// The links' density (silicone and plastic; the generated MJCF's, sim/mjcf_writer.cc says why) and
// the water's, kg/m³: the links' weight in the medium, for the plant's buoyancy and the planner's
// model alike.
constexpr double kLinkDensityKgM3 = 1100;
constexpr double kWaterDensityKgM3 = 1000;

// The paper's gripper (docs/gripper.md): two fingers on a palm, an object on a table.
struct GripperParams {
  bool enabled = false;          // a `gripper:` section turns episodes into grasps
  double gap_mm = 75;            // between the two finger bases, mm
  std::string object = "ball";   // ball | can | box | none (docs/gripper.md)
  double object_radius_mm = 10;  // the ball's or can's radius, the box's half-width, mm
  double object_length_mm = 40;  // the can's and the box's length along y, mm
  double object_offset_mm = 0;   // the object's centre off the centre line, towards the right finger, mm
  double friction = 1.0;         // sliding friction of the links and the object
  std::string control = "closed_loop";  // closed_loop (each finger replans, then squeezes) | open_loop
  bool touch_sensors = true;     // the closed loop reads each link's contact sensor
  double hold_margin = 3;        // the hold model must carry this many times the object's weight
  bool try_anyway = false;       // the closed loop executes a grasp its hold plan says cannot hold
  double object_depth_mm = 100;  // the object's centre below the finger bases, mm
  double object_density = 100;   // kg/m³ (foam)
  double lift_mm = 50;           // the palm's lift after the last step, mm
  double lift_time_s = 1.0;      // s
  double hold_s = 0.5;           // held still after the lift, before judging, s
  double max_slip_mm = 10;       // held: the object rose with the palm to within this, mm
};

// How the closed loop's belief follows what the world shows (estimator.h, resolve_estimator):
// automatic ("auto") chooses from the world's error; none keeps the nominal model.
enum class EstimatorKind { automatic, none, offset, fit, posterior };

// The quasi-static model the planner thinks with (model/equilibrium.h): Eq. 1, or the static
// equilibrium with the plant's terms (its stiffening, sealed knuckles, the links' weight in the
// medium); automatic takes the plant's terms where the plant has them (resolved_belief_model).
enum class BeliefModel { automatic, eq1, plant };

// What the planner believes, where it differs from the nominal model (belief.h). The world
// (finger, plant) is what really executes.
struct BeliefParams {
  std::optional<double> sigma;  // noise assumed per transition, fraction of K; unset: σ per action, 0 per episode
  EstimatorKind estimator = EstimatorKind::automatic;  // the closed loop's estimator
  BeliefModel model = BeliefModel::automatic;          // the planner's quasi-static model
  // Under a noisy sensor, when set: judge the goal on the estimator's estimate of the angles (every
  // reading through the model), aiming this many of its standard deviations inside the tolerance.
  // Unset: the goal is judged on the reading.
  std::optional<double> aim_inside_sd;
};

struct Scenario {
  std::string source = "<defaults>";  // file the scenario came from (for messages)
  FingerParams finger;
  GoalParams goal;
  ProblemParams problem;
  PlannerParams planner;
  PlantParams plant;
  GripperParams gripper;
  RenderSettings render;  // render_settings.h
  BeliefParams belief;
};

// Reads and validates a scenario file; throws ScenarioError naming file, key and expectation.
Scenario load_scenario(const std::string& path);

// One key set over what a scenario file says: `key` is "section.name" (e.g. "planner.iterations"),
// `yaml` its value as YAML text ("200", "[50, 0, 0]", "true", "\"pinch\""). The `--set` flag and
// the Python bindings' overrides; checked like the file's own keys, errors name the setting.
struct Setting {
  std::string key;
  std::string yaml;
};

// Reads and validates a scenario file with settings over it.
Scenario load_scenario(const std::string& path, const std::vector<Setting>& settings);

// Parses scenario text (what load_scenario does after reading); `source` names it in errors.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::vector<Setting>& settings = {});

// Checks every range; `source` is reported as the file. Throws ScenarioError.
void validate(const Scenario& s);

// The control lattice's size: Π_j (P_max,j / ΔP + 1) × (T_max / ΔT + 1).
double lattice_states(const Scenario& s);

// A knuckle with a measured table takes K0_j (the table's K at 0 psi) and α_j (its mean slope to
// the last point) from it; the loader calls this, and so must code that sets a table itself.
void derive_table_parameters(FingerParams& f);

// Command-line overrides of the common keys; re-validated, errors name the flag.
struct Overrides {
  std::optional<uint64_t> seed;
  std::optional<double> sigma;
  std::optional<Joints> neutral_deg;
  std::optional<int> iterations;
  std::optional<std::string> cost;  // "eq2" | "positive_work"
};
void apply_overrides(Scenario& s, const Overrides& o);

const char* to_string(CostMode m);
const char* to_string(RolloutPolicy p);
const char* to_string(Backup b);
const char* to_string(NoiseModel m);
const char* to_string(PlantNoise m);
const char* to_string(Medium m);
const char* to_string(EstimatorKind k);  // "auto", "none", "offset", "fit", "posterior"
const char* to_string(BeliefModel m);    // "auto", "eq1", "plant"
const char* to_string(PlantSensors s);   // "angles", "pressures", "both"
CostMode parse_cost_mode(const std::string& text, const std::string& file, const std::string& key);

// The scenario as YAML in the file format (what was run, overrides included).
std::string to_yaml(const Scenario& s);
// The shortest decimal that reads back as the same double (so a run folder's scenario.yaml holds
// exactly what was run, and 0.1 stays "0.1"; a design study's values are written the same way).
std::string shortest_decimal(double v);

inline double deg2rad(double deg) { return deg * M_PI / 180.0; }
inline double rad2deg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace knuckle
