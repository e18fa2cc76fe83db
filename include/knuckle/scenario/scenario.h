// Scenario: every parameter of docs/DESIGN.md §1–2 and the planner's settings, as plain structs.
//
// This is the only module that reads files. Units at this edge are the paper's (deg, psi,
// N·mm/rad, mm, N); `finger.neutral_rad` and `goal.angles_rad` are converted once on load.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "knuckle/io/errors.h"
#include "knuckle/mcts/mcts_settings.h"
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

// The largest control lattice knuckle accepts: (P steps + 1)³ × (T steps + 1) states. The exact
// search keeps about 10 bytes per state (files.h has the other limits); the default is 1.4e6.
constexpr double kMaxLatticeStates = 1e8;

struct FingerParams {
  Eigen::Vector3d neutral_rad = Eigen::Vector3d::Zero();  // θ0_j
  Eigen::Vector3d k0_nmm_per_rad = Eigen::Vector3d::Constant(100.0);  // K0_j
  double alpha_per_psi = 0.3;                              // α: K = K0 (1 + α P)
  Eigen::Vector3d moment_arm_mm = Eigen::Vector3d::Ones(); // r_j
  double pressure_max_psi = 5.0;                           // hard limit of the paper
  double tension_max_n = 150.0;                            // T_max
  double sigma = 0.0;  // stiffness uncertainty, fraction of ideal K (paper Fig. 4)
};

struct GoalParams {
  std::string name;                                    // "pinch", "wrap", ...
  Eigen::Vector3d angles_rad = Eigen::Vector3d::Zero(); // θ*_j
  double tolerance_rad = 1.0 * M_PI / 180.0;           // every |θ_j − θ*_j| ≤ this
};

enum class CostMode { eq2, positive_work };

struct ProblemParams {
  double pressure_step_psi = 0.25;  // ΔP
  double tension_step_n = 1.0;      // ΔT
  CostMode cost = CostMode::positive_work;
  double gamma = 20.0;              // γ of Eq. 2, N·mm/psi²
};


// The most particles root sampling may draw (each holds its goal tables, ~80 kB).
constexpr int kMaxRootParticles = 1024;

struct PlannerParams {
  // The MCTS's own settings, as the MCTS declares them (keys planner.iterations, time_per_step_s,
  // exploration, tree_depth, rollout, epsilon, rollout_depth, noise, backup).
  MctsSettings mcts;
  double terminal_penalty_per_deg = 10.0;  // N·mm per degree left to the goal
  // Added to every step of the planner's objective only (never to reported costs). Eq. 2 makes
  // the first step off zero pressure or zero tension free, so without it an undo-redo cycle ties
  // with progress and the planner wanders; 0.01 N·mm × ~80 steps is below 1 % of a grasp's cost.
  double step_penalty_nmm = 0.01;
  // Charge the planner each step's expected positive work under its belief's noise instead of the
  // noise-free step's (FingerProblem::step_mean; only where the belief has σ > 0): under per-action
  // noise it brings the planner closer to the lattice MDP (docs/uncertainty.md, "Per-action noise
  // against the lattice MDP").
  bool expected_step_costs = true;
  // Under a noisy belief (σ > 0, positive work) the default policy heads for the lattice point whose
  // monotone path plus the expected redraws of a failing goal test ((1 − p)/p of them, p the point's
  // closed-form goal probability) is cheapest, not the noise-free optimum's (FingerProblem::
  // greedy_action). The rollouts' target is what the tree's values can see 20 steps ahead. Off by
  // default: it helps the pinch but not the wrap, and a tree built afresh every step (a belief the
  // estimator corrects) can cycle a pressure under tension, because the tree may not revisit a key
  // and so cannot value the dither the target needs (docs/uncertainty.md, "The rollouts' target
  // under noise").
  bool noise_aware_target = false;
  int step_cap = 600;            // real steps before the run is cut off
  // Closed loop only (episodes): how the planner's Eq. 1 model follows what MuJoCo shows
  // (estimator.h): offset_drift_deg is the OffsetFilter's drift per step (0 turns it off);
  // adapt_stiffness picks the StiffnessFit, Eq. 1 solved for K.
  double offset_drift_deg = 0.2;
  // Under per-action noise (plant.noise per_action, σ > 0) an episode's offset filter follows no
  // offset unless this is set: each draw moves a joint by σ × its deflection (0.5–4° at σ 0.05–0.10,
  // against the 1° tolerance), which the filter takes in part for a bias and carries into the
  // planner's target (docs/uncertainty.md, "The noise rows: `knuckle sweep`"). At σ = 0 the filter
  // is what absorbs gravity (per episode the posterior takes over: posterior_under_episode_noise).
  // At small σ in air (no buoyancy) gravity's sag is larger than the draws and following it pays
  // (docs/uncertainty.md); set this there. The stiffness fit and posterior follow their own offsets
  // whatever this says; the gripper's fingers are not affected.
  bool offset_under_action_noise = false;
  bool adapt_stiffness = false;
  // stiffness_posterior picks the StiffnessPosterior: a Bayesian belief over each
  // knuckle's factor, its prior the scenario's finger.sigma; the planner plans on its mean.
  bool stiffness_posterior = false;
  // Under per-episode stiffness error (plant.noise per_episode, finger.sigma > 0) the closed loop's
  // estimator is the stiffness posterior (with its probe) unless this is false or adapt_stiffness is
  // set: the error is a fixed bias there, which the posterior learns and the offset filter only
  // partly absorbs (docs/uncertainty.md, "Per-episode stiffness error against its oracle"). The
  // gripper's fingers are not affected.
  bool posterior_under_episode_noise = true;
  // Probe before committing a pressure (mcts_planner.h ProbeRule, docs/DESIGN.md §6): with a
  // belief unsure of the stiffness (only the posterior is: the others have no sd), the run opens
  // with T+ until every knuckle's sd is at most probe_sd or the tension reaches probe_tension_n
  // (with the defaults the cap ends most probes). 0 turns it off. The gripper's fingers never probe.
  double probe_sd = 0.02;
  double probe_tension_n = 10.0;
  // Root sampling (root_sampling.h): with a belief unsure of the stiffness (the
  // posterior's), each search draws this many stiffness particles from it and runs each iteration
  // in one of them (POMCP-style). 0: certainty equivalence on the posterior mean (the default;
  // measured against each other in docs/uncertainty.md, "Root sampling").
  int root_particles = 0;  // at most kMaxRootParticles
  // Hold the course (mcts_planner.h ConsistencyRule): a step whose outcome the (noise-free) belief predicted
  // within this, on every joint, is not undone at the next step; positive work only, not in the
  // gripper. With a noisy sensor the surprise includes the reading's noise. 0 turns it off.
  double undo_surprise_deg = 0.1;
  double cutoff_s = 100.0;       // the paper's overall cut-off, wall seconds
  uint64_t seed = 1;             // in [0, kMaxSeed]
};

// How the MuJoCo ground truth draws the knuckles' stiffness error (docs/DESIGN.md §1).
enum class PlantNoise { per_action, per_episode };

// What the finger is immersed in (docs/DESIGN.md §3). Water is the paper's setting (its knuckles
// are filled from the surrounding water): buoyancy, drag and added mass act on the links. Air is
// the dry variant, modelled as no medium at all: air's buoyancy is 0.1 % of the links' weight and
// its drag negligible at these speeds.
enum class Medium { water, air };

// The MuJoCo ground truth (docs/DESIGN.md §3). Read by the plant module only.
struct PlantParams {
  std::string model = "finger.xml";  // as written in the file: relative to the scenario's folder
  std::string model_path = "models/finger.xml";  // resolved on load
  bool gravity = true;                // along −z, the finger's plane is vertical
  double fill_time_s = 0.05;          // hydraulic fill time constant of a knuckle (filter dynamics)
  double dwell_s = 2.0;               // cap on simulated time per executed action
  double settle_speed_rad_s = 1e-6;   // settled: every |joint speed| below this …
  double settle_hold_s = 0.05;        // … for this long
  PlantNoise noise = PlantNoise::per_action;  // the paper's model; per_episode: a miscalibrated knuckle
  Medium medium = Medium::water;      // the paper's finger works underwater
  // The knuckle beyond Eq. 1 (the planner keeps Eq. 1, so these are model mismatch):
  // K(P, θ) = K0 (1 + α P_k) (1 + stiffening_at_90deg · |θ − θ0| / 90°), with the knuckle's own
  // pressure P_k = P + sealed_psi_per_deg · (θ − θ0) (floored at 0) when the knuckle is sealed:
  // the control sets the fill pressure at the rest angle, and flexion squeezes the bulb.
  double stiffening_at_90deg = 0;     // fraction by which K has risen at 90° of deflection
  double sealed_psi_per_deg = 0;      // psi of pressure rise per degree of flexion; 0: pump-held (Eq. 1)
  // Joint-angle sensor (encoder) noise, degrees: every reading the planner gets is the
  // true angle plus N(0, this²), drawn from its own stream. Costs are charged on the true angles,
  // the goal test on the readings. Here for the MuJoCo world and the quasi-static one alike.
  double sensor_noise_deg = 0;
};

// Gravity along −z when plant.gravity is on (the plant), and the weight of the gripper's object
// (the contact model), m/s².
constexpr double kGravityM_S2 = 9.81;

// The paper's gripper (docs/gripper.md): two fingers on a palm, an object on a table.
struct GripperParams {
  bool enabled = false;         // a `gripper:` section turns episodes into grasps
  double gap_mm = 75;           // between the two finger bases
  // ball (a sphere, for pinch) | can (a cylinder lying across, for wrap) | box (a square prism lying
  // across, half-width object_radius_mm in the fingers' plane) | none
  std::string object = "ball";
  double object_radius_mm = 10;
  double object_length_mm = 40;  // the can's and the box's length along y
  double object_offset_mm = 0;   // the object's centre off the centre line, towards the right finger
  double friction = 1.0;         // sliding friction of the links and the object (MuJoCo's geom friction)
  // closed_loop: each finger replans on its own observations (angles, and touch where
  // touch_sensors), then squeezes until the grasp holds; open_loop: the one-finger plan as it is
  // (the baseline the closed loop is measured against).
  std::string control = "closed_loop";
  bool touch_sensors = true;     // the closed loop reads each link's contact sensor
  double hold_margin = 3;        // holding: friction must carry this many times the object's weight
  double object_depth_mm = 100;  // the object's centre below the finger bases
  double object_density = 100;   // kg/m³ (foam)
  double lift_mm = 50;           // the palm's lift after the last step
  double lift_time_s = 1.0;
  double hold_s = 0.5;           // held still after the lift, before judging
  double max_slip_mm = 10;       // held: the object rose with the palm to within this
};

// What the planner believes, where it differs from the nominal model (belief.h). Unset keys
// believe the nominal model; the world (finger, plant) is what really executes.
struct BeliefParams {
  // The stiffness noise the planner assumes per transition, a fraction of K. Unset: finger.sigma
  // when the world redraws the error per action (the quasi-static world, plant.noise: per_action),
  // 0 when it is drawn once per episode (a bias the estimator follows, not noise to average).
  std::optional<double> sigma;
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

// Command-line overrides of the common keys; re-validated, errors name the flag.
struct Overrides {
  std::optional<uint64_t> seed;
  std::optional<double> sigma;
  std::optional<Eigen::Vector3d> neutral_deg;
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
CostMode parse_cost_mode(const std::string& text, const std::string& file, const std::string& key);

// The scenario as YAML in the file format (what was run, overrides included).
std::string to_yaml(const Scenario& s);

inline double deg2rad(double deg) { return deg * M_PI / 180.0; }
inline double rad2deg(double rad) { return rad * 180.0 / M_PI; }

}  // namespace knuckle
