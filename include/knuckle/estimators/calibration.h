// Calibrating the knuckles' stiffness maps from readings at rest (paper Eq. 1 and Fig. 4;
// docs/calibration.md says what each part is for). MuJoCo-free: the readings come from a lab's CSV
// or from the plant's protocol (experiments/calibration_protocol.h).
//
// At rest θ_j = θ0_j + r_j T / K_j(P_j), and the knuckle's error is multiplicative (Fig. 4:
// K = K_ideal (1 + σ ε)). So each reading under tension gives K_obs = r T / Δθ = K_ideal (1 + σ ε):
// linear in (K0, K0 α) for the map K0 (1 + α P), with an error proportional to the mean. The fit
// is weighted least squares on K_obs with weights 1/K_fit², iterated (the weights depend on the
// fit): the weighted residuals are then the relative residuals (K_obs − K_fit)/K_fit, whose sd is
// σ itself, and the model being linear in its parameters gives exact intervals, which nonlinear
// least squares on the angles would give only to first order.
//
// Readings at zero tension carry no stiffness (Δθ = 0 whatever K): they are never fitted. They
// may give the baseline the deflections are measured from (Baseline below). Readings whose
// deflection is below `min_deflection_deg` are not fitted either (a reading error δ moves K_obs by
// δ/Δθ of itself), nor are deflections against the tendon (r T / Δθ ≤ 0); each is counted.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knuckle/scenario/scenario.h"

namespace knuckle {

// The most knuckles a calibration table may have (p1_psi … p6_psi).
constexpr int kMaxCalibrationKnuckles = 6;

// One settled reading: every knuckle's pressure, the tendon's tension, every joint's angle.
struct CalibrationRow {
  Eigen::VectorXd p_psi;      // psi, one per knuckle
  double t_n = 0;             // N
  Eigen::VectorXd theta_rad;  // rad, one per knuckle
  int line = 0;               // its line in the file (1-based); 0 when not read from one
};

struct CalibrationData {
  std::string source = "<memory>";  // the file, for messages
  int knuckles = 0;                 // N, 1 … kMaxCalibrationKnuckles
  std::vector<CalibrationRow> rows;
};

// Reads the CSV layout of docs/calibration.md: a header naming p1_psi … pN_psi, t_n, theta1_deg …
// thetaN_deg (N from the header, 1 … 6; other columns are ignored), angles in degrees. Throws
// InputError naming `source`, the line and the column: a missing column, a field that is not a
// finite number, a negative pressure or tension, more than 6 knuckles, no rows.
CalibrationData read_calibration_csv(const std::string& text, const std::string& source);
// The same layout, written (degrees, as read).
std::string calibration_csv(const CalibrationData& d);

// Per knuckle what the calibration takes from a finger (θ0, r) and what the protocol aims with
// (the nominal K0, α). The one place calibration reads FingerParams' per-knuckle fields.
struct KnuckleMaps {
  Eigen::VectorXd neutral_rad, moment_arm_mm, k0_nmm_per_rad, alpha_per_psi;
  int knuckles() const { return static_cast<int>(neutral_rad.size()); }
};
KnuckleMaps knuckle_maps(const FingerParams& f);

// What the deflections are measured from.
enum class Baseline {
  automatic,     // per_pressure when every pressure setting has a zero-tension reading, else scenario
  scenario,      // the scenario's θ0
  rest,          // the mean of all zero-tension readings (one θ0 per knuckle)
  per_pressure,  // the mean zero-tension reading at the same pressures (removes a pose's sag under gravity)
};
// Which map each knuckle gets in the scenario fragment.
enum class MapKind {
  automatic,  // the linear map unless its lack-of-fit test rejects it, then the table
  linear,
  table,
};
const char* to_string(Baseline b);
const char* to_string(MapKind m);

struct CalibrationOptions {
  Eigen::VectorXd neutral_rad;    // θ0 per knuckle, rad (Baseline::scenario)
  Eigen::VectorXd moment_arm_mm;  // r per knuckle, mm
  Baseline baseline = Baseline::automatic;
  MapKind map = MapKind::automatic;
  double confidence = 0.95;           // of every interval and test, in (0, 1)
  double min_deflection_deg = 1.0;    // smaller deflections are not fitted
  // A residual bin is flagged only if its mean is significant and at least this large, as a fraction
  // of K: with σ = 0 (a simulation) any systematic deviation is significant, however small.
  double lack_of_fit_tolerance = 0.02;
  double pressure_tolerance_psi = 0.01;  // pressures closer than this are one level
};

struct Interval {
  double lo = 0, hi = 0;
  bool contains(double x) const { return x >= lo && x <= hi; }
};

// One reading as knuckle j's fit used it.
struct CalibrationPoint {
  int line = 0;
  double p_psi = 0, t_n = 0;
  double deflection_rad = 0;  // from the baseline
  double k_obs = 0;           // r T / Δθ, N·mm/rad
  double k_fit = 0;           // the linear map at p_psi
  double residual = 0;        // (k_obs − k_fit) / k_fit
};

// The linear map K0 (1 + α P), by iterated weighted least squares on K_obs.
struct LinearMapFit {
  double k0 = 0, alpha = 0;  // N·mm/rad, 1/psi
  // Simultaneous intervals at the confidence level: the projections of the F(2, n − 2) confidence
  // ellipse of (K0, K0 α) (Scheffé; α = (K0 α)/K0 by Fieller's construction on the same ellipse), so
  // that K0 and α are both inside theirs with at least that probability.
  Interval k0_ci, alpha_ci;
  double sigma = 0;     // the relative residuals' sd (n − 2 degrees of freedom): σ of Fig. 4
  Interval sigma_ci;    // chi-square, n − 2 degrees of freedom (on its own, not simultaneous)
  double r2 = 0;        // weighted R² of K_obs
  double rms_deg = 0;   // RMS of observed − predicted deflection, deg
  double rms_rel = 0;   // RMS of the relative K residual
  int n = 0;            // points fitted
  int iterations = 0;   // of the reweighting
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();  // of (K0, K0 α), σ² (Xᵀ W X)⁻¹
};

// One bin of the relative residuals, by deflection (deg) or by pressure (psi).
struct ResidualBin {
  double lo = 0, hi = 0;  // the bin's data range (deg or psi)
  int n = 0;
  double mean = 0;        // mean relative residual: > 0, the map under-predicts K there
  double t = 0;           // mean over its standard error under the map (the binned model's σ)
  bool flagged = false;   // |t| above the Bonferroni critical value and |mean| ≥ the tolerance
};

// Where K0 (1 + α P) stops fitting: the residuals binned by one variable; the F test of the map
// against the map plus one level per bin, whose residuals also give the bins' standard errors (so
// a systematic deviation between bins does not inflate the noise they are tested against).
struct LackOfFit {
  std::string by;  // "deflection" (deg) or "pressure" (psi)
  std::vector<ResidualBin> bins;
  bool tested = false;  // enough points and bins for the F test
  double f = 0, p_value = 1;
  int dof1 = 0, dof2 = 0;
  double critical_t = 0;  // the bins' two-sided Bonferroni critical value
  bool flagged() const;
};

// One pressure level of the table map.
struct TableLevel {
  double p_psi = 0;
  int n = 0;
  double k_mean = 0;  // mean K_obs at this level, N·mm/rad
  double k = 0;       // after pool-adjacent-violators (non-decreasing in P)
  double sigma = 0;   // relative sd of K_obs about k (the fit's σ where the level has one point)
  Interval k_ci;      // t interval of the level's mean (pointwise)
};

struct KnuckleCalibration {
  int knuckle = 0;  // 0-based
  std::vector<CalibrationPoint> points;  // the readings fitted, in file order
  int zero_tension = 0, too_small = 0, against_tendon = 0;  // readings not fitted, by reason
  LinearMapFit linear;
  std::vector<LackOfFit> lack_of_fit;  // by deflection, then by pressure
  bool linear_rejected = false;        // some bin flagged
  std::vector<std::string> findings;   // e.g. "above 41° of deflection the map under-predicts K by 12 %"
  bool use_table = false;              // the fragment gives this knuckle the table
  std::vector<TableLevel> table;       // always fitted (the plot and the report show it)
  double table_rms_rel = 0;            // RMS relative residual about the table
};

struct Calibration {
  std::string source;
  CalibrationOptions options;
  Baseline baseline = Baseline::scenario;  // the one used (automatic resolved)
  int rows = 0, zero_tension_rows = 0, baseline_groups = 0;
  // Mean zero-tension reading less the scenario's θ0, rad (NaN without such readings): a sag
  // under gravity, an encoder's offset.
  Eigen::VectorXd rest_offset_rad;
  std::vector<KnuckleCalibration> knuckles;
};

// Fits every knuckle. Throws InputError naming the source: options for another number of knuckles,
// a knuckle with fewer than 3 fitted readings or fewer than 2 pressure levels, a baseline that
// needs zero-tension readings where there are none.
Calibration calibrate(const CalibrationData& d, const CalibrationOptions& o);

// Pool-adjacent-violators: the non-decreasing sequence closest to `y` in weighted least squares.
std::vector<double> monotone_fit(const std::vector<double>& y, const std::vector<double>& w);

}  // namespace knuckle
