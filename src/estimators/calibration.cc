#include "knuckle/estimators/calibration.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "knuckle/estimators/distributions.h"
#include "knuckle/io/csv.h"
#include "knuckle/io/errors.h"

namespace knuckle {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// (Appended, not "p" + …: GCC 12 warns falsely of an overlapping copy in operator+(const char*, string&&).)
std::string pressure_column(int j) { return std::string("p").append(std::to_string(j + 1)).append("_psi"); }
std::string angle_column(int j) { return std::string("theta").append(std::to_string(j + 1)).append("_deg"); }

const char* const kLayout =
    "the columns p1_psi … pN_psi, t_n, theta1_deg … thetaN_deg with N from 1 to 6 (docs/calibration.md)";

// A header name of a knuckle column, "p<j>_psi" or "theta<j>_deg": its knuckle number j (1-based),
// 0 if the name is of no knuckle column, −1 if it looks like one but is not numbered 1, 2, … plainly.
int knuckle_number(const std::string& name, const std::string& prefix, const std::string& suffix) {
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return 0;
  const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) return 0;
  if (digits[0] == '0' || digits.size() > 3) return -1;
  return std::stoi(digits);
}

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

// Student's t quantile; infinite with no degrees of freedom.
double t_quantile(double p, double dof) { return dof > 0 ? stats::student_t_quantile(p, dof) : kInf; }

}  // namespace

const char* to_string(Baseline b) {
  switch (b) {
    case Baseline::automatic: return "auto";
    case Baseline::scenario: return "scenario";
    case Baseline::rest: return "rest";
    case Baseline::per_pressure: return "per_pressure";
  }
  return "?";
}

const char* to_string(MapKind m) {
  switch (m) {
    case MapKind::automatic: return "auto";
    case MapKind::linear: return "linear";
    case MapKind::table: return "table";
  }
  return "?";
}

// ---- The CSV layout ----

CalibrationData read_calibration_csv(const std::string& text, const std::string& source) {
  const CsvTable t(text, source);
  // The header again, for the knuckle columns' numbers (CsvTable has checked its shape).
  std::string header = text.substr(0, text.find('\n'));
  if (!header.empty() && header.back() == '\r') header.pop_back();
  int knuckles = 0;
  for (size_t from = 0; from <= header.size();) {
    const size_t comma = std::min(header.find(',', from), header.size());
    const std::string name = header.substr(from, comma - from);
    from = comma + 1;
    for (const auto& [prefix, suffix] : {std::pair<std::string, std::string>{"p", "_psi"}, {"theta", "_deg"}}) {
      const int j = knuckle_number(name, prefix, suffix);
      if (j < 0)
        throw InputError(source, "line 1, column '" + name + "'",
                         "a knuckle column numbered other than 1, 2, …; expected " + std::string(kLayout));
      if (j > kMaxCalibrationKnuckles)
        throw InputError(source, "line 1, column '" + name + "'",
                         "knuckle " + std::to_string(j) + ": expected at most " +
                             std::to_string(kMaxCalibrationKnuckles) + " knuckles, " + kLayout);
      knuckles = std::max(knuckles, j);
    }
  }
  if (knuckles == 0) t.column(pressure_column(0), kLayout);  // throws, naming p1_psi
  std::vector<size_t> p_col, theta_col;
  for (int j = 0; j < knuckles; ++j) {
    p_col.push_back(t.column(pressure_column(j), kLayout));
    theta_col.push_back(t.column(angle_column(j), kLayout));
  }
  const size_t t_col = t.column("t_n", kLayout);
  if (t.rows() == 0) throw InputError(source, "", "no readings after the header; expected one row per settled reading");

  CalibrationData d;
  d.source = source;
  d.knuckles = knuckles;
  for (size_t i = 0; i < t.rows(); ++i) {
    CalibrationRow r;
    r.line = t.line(i);
    r.p_psi.resize(knuckles);
    r.theta_rad.resize(knuckles);
    for (int j = 0; j < knuckles; ++j) {
      r.p_psi[j] = t.number(i, p_col[j]);
      if (r.p_psi[j] < 0) t.fail(i, p_col[j], "expected a pressure ≥ 0 psi, got " + fmt("%g", r.p_psi[j]));
    }
    r.t_n = t.number(i, t_col);
    if (r.t_n < 0) t.fail(i, t_col, "expected a tension ≥ 0 N (a tendon only pulls), got " + fmt("%g", r.t_n));
    for (int j = 0; j < knuckles; ++j)
      r.theta_rad[j] = deg2rad(t.number_in(i, theta_col[j], -360, 360, "deg"));
    d.rows.push_back(std::move(r));
  }
  return d;
}

std::string calibration_csv(const CalibrationData& d) {
  std::string out;
  for (int j = 0; j < d.knuckles; ++j) out.append(pressure_column(j)).append(",");
  out += "t_n";
  for (int j = 0; j < d.knuckles; ++j) out.append(",").append(angle_column(j));
  out += "\n";
  for (const CalibrationRow& r : d.rows) {
    for (int j = 0; j < d.knuckles; ++j) out.append(fmt("%.10g", r.p_psi[j])).append(",");
    out += fmt("%.10g", r.t_n);
    for (int j = 0; j < d.knuckles; ++j) out.append(",").append(fmt("%.10g", rad2deg(r.theta_rad[j])));
    out += "\n";
  }
  return out;
}

// ---- The finger's per-knuckle fields ----

KnuckleMaps knuckle_maps(const FingerParams& f) {
  const int n = static_cast<int>(f.neutral_rad.size());
  KnuckleMaps m;
  m.neutral_rad.resize(n);
  m.moment_arm_mm.resize(n);
  m.k0_nmm_per_rad.resize(n);
  m.alpha_per_psi.resize(n);
  for (int j = 0; j < n; ++j) {
    m.neutral_rad[j] = f.neutral_rad[j];
    m.moment_arm_mm[j] = f.moment_arm_mm[j];
    m.k0_nmm_per_rad[j] = f.k0_nmm_per_rad[j];
    m.alpha_per_psi[j] = f.alpha_per_psi[j];
  }
  return m;
}

// ---- The fits ----

std::vector<double> monotone_fit(const std::vector<double>& y, const std::vector<double>& w) {
  // Blocks of pooled neighbours: each holds its weighted mean, weight and length.
  struct Block {
    double mean, weight;
    size_t length;
  };
  std::vector<Block> blocks;
  for (size_t i = 0; i < y.size(); ++i) {
    blocks.push_back({y[i], w[i], 1});
    while (blocks.size() > 1 && blocks[blocks.size() - 2].mean > blocks.back().mean) {
      const Block b = blocks.back();
      blocks.pop_back();
      Block& a = blocks.back();
      a.mean = (a.mean * a.weight + b.mean * b.weight) / (a.weight + b.weight);
      a.weight += b.weight;
      a.length += b.length;
    }
  }
  std::vector<double> out;
  for (const Block& b : blocks) out.insert(out.end(), b.length, b.mean);
  return out;
}

bool LackOfFit::flagged() const {
  return std::any_of(bins.begin(), bins.end(), [](const ResidualBin& b) { return b.flagged; });
}

namespace {

// The weighted least squares of K_obs = K0 + (K0 α) P with weights 1/K_fit², reweighted until the
// weights are those of the fit they give (a few iterations). `rt` is each point's r T (N·mm).
LinearMapFit fit_linear(std::vector<CalibrationPoint>& pts, const Eigen::VectorXd& rt,
                        double confidence, const std::string& source, const std::string& column) {
  const int n = static_cast<int>(pts.size());
  Eigen::MatrixXd x(n, 2);
  Eigen::VectorXd y(n), w = Eigen::VectorXd::Ones(n);
  for (int i = 0; i < n; ++i) x(i, 0) = 1, x(i, 1) = pts[i].p_psi, y[i] = pts[i].k_obs;
  Eigen::Vector2d beta = Eigen::Vector2d::Zero();
  LinearMapFit f;
  f.n = n;
  for (int it = 1; it <= 100; ++it) {
    const Eigen::VectorXd sw = w.cwiseSqrt();
    const Eigen::Vector2d next = (sw.asDiagonal() * x).colPivHouseholderQr().solve(sw.cwiseProduct(y));
    const Eigen::VectorXd mu = x * next;
    if (mu.minCoeff() <= 0)
      throw InputError(source, "column '" + column + "'",
                       "the fitted map K0 (1 + α P) is not positive at every measured pressure; expected readings "
                       "of a knuckle that stiffens with pressure");
    w = mu.cwiseInverse().cwiseAbs2();
    const bool done = it > 1 && (next - beta).cwiseAbs().maxCoeff() <= 1e-13 * next.cwiseAbs().maxCoeff();
    beta = next;
    f.iterations = it;
    if (done) break;
  }
  const Eigen::VectorXd mu = x * beta;
  w = mu.cwiseInverse().cwiseAbs2();
  const Eigen::VectorXd e = (y - mu).cwiseQuotient(mu);  // the weighted residuals are the relative ones
  const double rss = e.squaredNorm();
  const int dof = n - 2;
  const double s2 = rss / dof;
  const Eigen::Matrix2d xtwx = x.transpose() * w.asDiagonal() * x;
  f.cov = s2 * xtwx.inverse();
  f.k0 = beta[0];
  f.alpha = beta[1] / beta[0];
  f.sigma = std::sqrt(s2);

  // Scheffé over the two parameters: the ellipse (β − β̂)ᵀ cov⁻¹ (β − β̂) ≤ 2 F(2, n − 2), whose
  // F quantile has a closed form for 2 numerator degrees of freedom.
  const double q = 2 * (dof / 2.0) * (std::pow(1 - confidence, -2.0 / dof) - 1);
  const double half_k0 = std::sqrt(q * f.cov(0, 0));
  f.k0_ci = {beta[0] - half_k0, beta[0] + half_k0};
  // α = b/a on the same ellipse (Fieller): the α whose line b = α a meets it, where
  // (b̂ − α â)² ≤ q var(b − α a), a quadratic A α² − 2 B α + C ≤ 0.
  const double a = beta[0] * beta[0] - q * f.cov(0, 0), b = beta[0] * beta[1] - q * f.cov(0, 1),
               c = beta[1] * beta[1] - q * f.cov(1, 1);
  if (a > 0) {
    const double root = std::sqrt(std::max(0.0, b * b - a * c));
    f.alpha_ci = {(b - root) / a, (b + root) / a};
  } else {
    f.alpha_ci = {-kInf, kInf};  // K0 itself is not known to be positive: α is not bounded
  }
  f.sigma_ci = {f.sigma * std::sqrt(dof / stats::chi_square_quantile(0.5 * (1 + confidence), dof)),
                f.sigma * std::sqrt(dof / stats::chi_square_quantile(0.5 * (1 - confidence), dof))};

  const double ybar = w.dot(y) / w.sum();
  const double tss = (y.array() - ybar).square().matrix().dot(w);
  f.r2 = tss > 0 ? 1 - rss / tss : (rss == 0 ? 1 : 0);
  double sq_deg = 0;
  for (int i = 0; i < n; ++i) {
    pts[i].k_fit = mu[i];
    pts[i].residual = e[i];
    const double predicted = rt[i] / mu[i];
    sq_deg = sq_deg + std::pow(rad2deg(pts[i].deflection_rad - predicted), 2);
  }
  f.rms_deg = std::sqrt(sq_deg / n);
  f.rms_rel = std::sqrt(rss / n);
  return f;
}

// Groups of sorted values: bin k holds sorted positions [cuts[k], cuts[k+1]).
std::vector<int> equal_count_bins(const std::vector<double>& values, int bins) {
  const int n = static_cast<int>(values.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });
  std::vector<int> cuts = {0};
  for (int k = 1; k < bins; ++k) {
    int c = static_cast<int>(std::lround(static_cast<double>(k) * n / bins));
    // Never between equal values: move the cut up past a tie.
    while (c < n && c > 0 && values[order[c]] == values[order[c - 1]]) ++c;
    if (c > cuts.back() && c < n) cuts.push_back(c);
  }
  cuts.push_back(n);
  std::vector<int> bin(n);
  for (size_t k = 0; k + 1 < cuts.size(); ++k)
    for (int i = cuts[k]; i < cuts[k + 1]; ++i) bin[order[i]] = static_cast<int>(k);
  return bin;
}

// The pressure levels of the points (sorted, closer than `tol` one level) and each point's level.
std::vector<int> pressure_levels(const std::vector<CalibrationPoint>& pts, double tol, std::vector<double>* level_p) {
  std::vector<double> p;
  for (const CalibrationPoint& c : pts) p.push_back(c.p_psi);
  std::vector<double> sorted = p;
  std::sort(sorted.begin(), sorted.end());
  std::vector<double> starts;  // each level's smallest pressure
  for (double v : sorted)
    if (starts.empty() || v - starts.back() > tol) starts.push_back(v);
  std::vector<int> level(pts.size());
  std::vector<double> sum(starts.size(), 0.0), count(starts.size(), 0.0);
  for (size_t i = 0; i < pts.size(); ++i) {
    level[i] = static_cast<int>(std::upper_bound(starts.begin(), starts.end(), p[i]) - starts.begin()) - 1;
    sum[level[i]] += p[i];
    count[level[i]] += 1;
  }
  if (level_p) {
    level_p->clear();
    for (size_t l = 0; l < starts.size(); ++l) level_p->push_back(sum[l] / count[l]);
  }
  return level;
}

// Adjacent levels merged until each bin has at least `min_points` (the last one into its left).
std::vector<int> merge_small_bins(const std::vector<int>& level, int levels, int min_points) {
  std::vector<int> count(levels, 0);
  for (int l : level) ++count[l];
  std::vector<int> to(levels);
  int bin = 0, in_bin = 0;
  for (int l = 0; l < levels; ++l) {
    to[l] = bin;
    in_bin += count[l];
    if (in_bin >= min_points && l + 1 < levels) ++bin, in_bin = 0;
  }
  if (in_bin < min_points && bin > 0)  // the last bin is short: into the one before it
    for (int l = 0; l < levels; ++l)
      if (to[l] == bin) to[l] = bin - 1;
  std::vector<int> out;
  for (int l : level) out.push_back(to[l]);
  return out;
}

int bin_count(const std::vector<int>& bin) { return bin.empty() ? 0 : *std::max_element(bin.begin(), bin.end()) + 1; }

// The binned lack-of-fit test of one variable (LackOfFit in the header). `critical_bins` is the
// number of bins tested in all (Bonferroni).
LackOfFit binned_test(const std::vector<CalibrationPoint>& pts, const LinearMapFit& fit, const std::string& by,
                      const std::vector<double>& value, const std::vector<int>& bin, int critical_bins,
                      const CalibrationOptions& o) {
  LackOfFit lf;
  lf.by = by;
  const int n = static_cast<int>(pts.size()), nb = bin_count(bin);
  if (nb < 2) return lf;
  // Weighted coordinates: y_w = K_obs / K_fit, the map's columns (1, P) / K_fit; a relative shift
  // per bin is its indicator there.
  Eigen::MatrixXd xw(n, 2), z(n, 2 + nb - 1);
  Eigen::VectorXd yw(n), e(n);
  for (int i = 0; i < n; ++i) {
    xw(i, 0) = 1 / pts[i].k_fit, xw(i, 1) = pts[i].p_psi / pts[i].k_fit;
    yw[i] = pts[i].k_obs / pts[i].k_fit;
    e[i] = pts[i].residual;
  }
  z.setZero();
  z.leftCols(2) = xw;
  for (int i = 0; i < n; ++i)
    if (bin[i] < nb - 1) z(i, 2 + bin[i]) = 1;
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(z);
  const int rank = static_cast<int>(qr.rank());
  const double rss_aug = (yw - z * qr.solve(yw)).squaredNorm(), rss_lin = e.squaredNorm();
  lf.dof1 = rank - 2;
  lf.dof2 = n - rank;
  double s = fit.sigma;  // the bins' noise: the binned model's where it has degrees of freedom left
  double dof = fit.n - 2;
  if (lf.dof1 > 0 && lf.dof2 > 0) {
    lf.tested = true;
    const double gain = std::max(0.0, rss_lin - rss_aug) / lf.dof1;
    lf.f = rss_aug > 0 ? gain / (rss_aug / lf.dof2) : (gain > 0 ? kInf : 0);
    lf.p_value = 1 - stats::f_cdf(lf.f, lf.dof1, lf.dof2);
    s = std::sqrt(rss_aug / lf.dof2);
    dof = lf.dof2;
  }
  lf.critical_t = t_quantile(1 - (1 - o.confidence) / (2.0 * critical_bins), dof);
  // var(Σ_bin e) = σ² 1ᵀ (I − H) 1 with H the map's hat matrix in weighted coordinates.
  const Eigen::Matrix2d inv = (xw.transpose() * xw).inverse();
  for (int k = 0; k < nb; ++k) {
    ResidualBin rb;
    rb.lo = kInf, rb.hi = -kInf;
    Eigen::Vector2d xsum = Eigen::Vector2d::Zero();
    double esum = 0;
    for (int i = 0; i < n; ++i)
      if (bin[i] == k) {
        ++rb.n;
        esum += e[i];
        xsum += xw.row(i).transpose();
        rb.lo = std::min(rb.lo, value[i]);
        rb.hi = std::max(rb.hi, value[i]);
      }
    rb.mean = esum / rb.n;
    const double c = rb.n - xsum.dot(inv * xsum);
    if (c > 1e-9 * rb.n) {
      const double se = s * std::sqrt(c) / rb.n;
      rb.t = se > 0 ? rb.mean / se : (rb.mean != 0 ? std::copysign(kInf, rb.mean) : 0);
    }
    rb.flagged = std::fabs(rb.t) > lf.critical_t && std::fabs(rb.mean) >= o.lack_of_fit_tolerance;
    lf.bins.push_back(rb);
  }
  return lf;
}

// The flagged bins as sentences: runs of adjacent flagged bins of one sign, e.g. "above 41° of
// deflection the map under-predicts K by 12 %".
std::vector<std::string> findings(const LackOfFit& lf) {
  std::vector<std::string> out;
  const bool deg = lf.by == "deflection";
  const std::string unit = deg ? "°" : " psi", of = deg ? " of deflection" : "";
  const size_t nb = lf.bins.size();
  for (size_t k = 0; k < nb;) {
    if (!lf.bins[k].flagged) {
      ++k;
      continue;
    }
    size_t end = k;
    double sum = 0;
    int count = 0;
    while (end < nb && lf.bins[end].flagged && (lf.bins[end].mean > 0) == (lf.bins[k].mean > 0)) {
      sum += lf.bins[end].mean * lf.bins[end].n;
      count += lf.bins[end].n;
      ++end;
    }
    const double mean = sum / count;
    const char* f = deg ? "%.0f" : "%.3g";
    const std::string lo = fmt(f, lf.bins[k].lo) + unit, hi = fmt(f, lf.bins[end - 1].hi) + unit;
    std::string where;
    if (k > 0 && end == nb) where = "above " + lo + of;
    else if (k == 0 && end < nb) where = "below " + hi + of;
    else if (k == 0 && end == nb) where = "at every " + lf.by;
    else where = "from " + fmt(f, lf.bins[k].lo) + " to " + hi + of;
    out.push_back(where + " the map " + (mean > 0 ? "under-predicts" : "over-predicts") + " K by " +
                  fmt("%.1f", 100 * std::fabs(mean)) + " %");
    k = end;
  }
  return out;
}

// The table map: K per pressure level, then made non-decreasing.
std::vector<TableLevel> fit_table(const std::vector<CalibrationPoint>& pts, const LinearMapFit& lin,
                                  const CalibrationOptions& o, double* rms_rel) {
  std::vector<double> level_p;
  const std::vector<int> level = pressure_levels(pts, o.pressure_tolerance_psi, &level_p);
  const size_t nl = level_p.size();
  std::vector<TableLevel> t(nl);
  for (size_t l = 0; l < nl; ++l) t[l].p_psi = level_p[l];
  for (size_t i = 0; i < pts.size(); ++i) {
    ++t[level[i]].n;
    t[level[i]].k_mean += pts[i].k_obs;
  }
  std::vector<double> y, w;
  for (TableLevel& l : t) {
    l.k_mean /= l.n;
    y.push_back(l.k_mean);
    w.push_back(l.n / (l.k_mean * l.k_mean));  // var(mean) ∝ K² / n under a relative error
  }
  const std::vector<double> k = monotone_fit(y, w);
  std::vector<double> sq(nl, 0.0);
  double all = 0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double r = (pts[i].k_obs - k[level[i]]) / k[level[i]];
    sq[level[i]] += r * r;
    all += r * r;
  }
  *rms_rel = std::sqrt(all / pts.size());
  for (size_t l = 0; l < nl; ++l) {
    TableLevel& v = t[l];
    v.k = k[l];
    v.sigma = v.n >= 2 ? std::sqrt(sq[l] / (v.n - 1)) : lin.sigma;
    const double tq = t_quantile(0.5 * (1 + o.confidence), v.n >= 2 ? v.n - 1 : lin.n - 2);
    const double half = tq * v.sigma * v.k_mean / std::sqrt(v.n);
    v.k_ci = {v.k_mean - half, v.k_mean + half};
  }
  return t;
}

}  // namespace

Calibration calibrate(const CalibrationData& d, const CalibrationOptions& o) {
  const int nk = d.knuckles;
  if (o.neutral_rad.size() != nk || o.moment_arm_mm.size() != nk)
    throw InputError(d.source, "", "the table has " + std::to_string(nk) + " knuckles but the finger has " +
                                       std::to_string(o.neutral_rad.size()) + "; expected the same number");
  if (!(o.confidence > 0 && o.confidence < 1))
    throw InputError("command line", "--confidence", "expected a level in (0, 1), got " + fmt("%g", o.confidence));
  Calibration c;
  c.source = d.source;
  c.options = o;
  c.rows = static_cast<int>(d.rows.size());

  // The pressure settings (rows whose pressures all agree within the tolerance) and the mean
  // zero-tension reading of each.
  std::vector<int> group(d.rows.size());
  std::vector<Eigen::VectorXd> setting, rest_sum;
  std::vector<int> rest_count, loaded_count;
  Eigen::VectorXd all_rest = Eigen::VectorXd::Zero(nk);
  for (size_t i = 0; i < d.rows.size(); ++i) {
    const CalibrationRow& r = d.rows[i];
    int g = 0;
    while (g < static_cast<int>(setting.size()) && (setting[g] - r.p_psi).cwiseAbs().maxCoeff() > o.pressure_tolerance_psi) ++g;
    if (g == static_cast<int>(setting.size())) {
      setting.push_back(r.p_psi);
      rest_sum.push_back(Eigen::VectorXd::Zero(nk));
      rest_count.push_back(0);
      loaded_count.push_back(0);
    }
    group[i] = g;
    if (r.t_n <= 0) {
      rest_sum[g] += r.theta_rad;
      ++rest_count[g];
      all_rest += r.theta_rad;
      ++c.zero_tension_rows;
    } else {
      ++loaded_count[g];
    }
  }
  c.rest_offset_rad = c.zero_tension_rows > 0 ? Eigen::VectorXd(all_rest / c.zero_tension_rows - o.neutral_rad)
                                              : Eigen::VectorXd::Constant(nk, kNaN);
  // The first loaded setting without a zero-tension reading, for the messages.
  int bare = -1;
  for (size_t g = 0; g < setting.size() && bare < 0; ++g)
    if (loaded_count[g] > 0 && rest_count[g] == 0) bare = static_cast<int>(g);
  c.baseline = o.baseline;
  if (c.baseline == Baseline::automatic) c.baseline = bare < 0 && c.zero_tension_rows > 0 ? Baseline::per_pressure : Baseline::scenario;
  if (c.baseline == Baseline::rest && c.zero_tension_rows == 0)
    throw InputError(d.source, "", "--baseline rest takes θ0 from the zero-tension readings (t_n = 0), and there are none");
  if (c.baseline == Baseline::per_pressure && bare >= 0) {
    int line = 0;
    for (size_t i = 0; i < d.rows.size() && !line; ++i)
      if (group[i] == bare) line = d.rows[i].line;
    std::string p;
    for (int j = 0; j < nk; ++j) p += (j ? ", " : "") + fmt("%g", setting[bare][j]);
    throw InputError(d.source, line ? "line " + std::to_string(line) : "",
                     "--baseline per_pressure measures each deflection from the zero-tension reading at the same "
                     "pressures, and there is none at (" + p + ") psi; expected a row with t_n = 0 there");
  }
  c.baseline_groups = c.baseline == Baseline::per_pressure ? static_cast<int>(setting.size()) : 1;

  const double min_deflection = deg2rad(o.min_deflection_deg);
  for (int j = 0; j < nk; ++j) {
    KnuckleCalibration k;
    k.knuckle = j;
    std::vector<double> rt;  // r T of each fitted point
    for (size_t i = 0; i < d.rows.size(); ++i) {
      const CalibrationRow& r = d.rows[i];
      if (r.t_n <= 0) {
        ++k.zero_tension;
        continue;
      }
      const double base = c.baseline == Baseline::scenario ? o.neutral_rad[j]
                          : c.baseline == Baseline::rest    ? all_rest[j] / c.zero_tension_rows
                                                            : rest_sum[group[i]][j] / rest_count[group[i]];
      const double dth = r.theta_rad[j] - base;
      if (std::fabs(dth) < min_deflection) {
        ++k.too_small;
        continue;
      }
      const double k_obs = o.moment_arm_mm[j] * r.t_n / dth;
      if (!(k_obs > 0)) {
        ++k.against_tendon;
        continue;
      }
      CalibrationPoint pt;
      pt.line = r.line;
      pt.p_psi = r.p_psi[j];
      pt.t_n = r.t_n;
      pt.deflection_rad = dth;
      pt.k_obs = k_obs;
      k.points.push_back(pt);
      rt.push_back(o.moment_arm_mm[j] * r.t_n);
    }
    const std::string column = angle_column(j);
    std::vector<double> level_p;
    const std::vector<int> level = pressure_levels(k.points, o.pressure_tolerance_psi, &level_p);
    if (k.points.size() < 3 || level_p.size() < 2)
      throw InputError(d.source, "column '" + column + "'",
                       std::to_string(k.points.size()) + " readings at " + std::to_string(level_p.size()) +
                           " pressure level(s) resolve a deflection of knuckle " + std::to_string(j + 1) +
                           " (of " + std::to_string(d.rows.size()) + ": " + std::to_string(k.zero_tension) +
                           " at zero tension, " + std::to_string(k.too_small) + " below " +
                           fmt("%g", o.min_deflection_deg) + "°, " + std::to_string(k.against_tendon) +
                           " against the tendon); expected at least 3 at 2 or more pressures");
    k.linear = fit_linear(k.points, Eigen::Map<const Eigen::VectorXd>(rt.data(), rt.size()), o.confidence, d.source, column);

    // The residuals by deflection (equal-count bins of about 4 points or more, at most 6) and by
    // pressure level (at least 3 points a bin). The deflection binned is the map's, r T / K_fit, not
    // the reading's: a reading's own error moves its deflection against its residual (a knuckle
    // drawn stiff bends less), so bins of read deflections would sort the noise into false trends.
    std::vector<double> deflection_deg, p;
    for (size_t i = 0; i < k.points.size(); ++i) {
      deflection_deg.push_back(rad2deg(std::fabs(rt[i] / k.points[i].k_fit)));
      p.push_back(k.points[i].p_psi);
    }
    const int n = static_cast<int>(k.points.size());
    const std::vector<int> by_deflection = equal_count_bins(deflection_deg, std::clamp(n / 4, 1, 6));
    const std::vector<int> by_pressure = merge_small_bins(level, static_cast<int>(level_p.size()), 3);
    const int bins = bin_count(by_deflection) + bin_count(by_pressure);
    k.lack_of_fit.push_back(binned_test(k.points, k.linear, "deflection", deflection_deg, by_deflection, bins, o));
    k.lack_of_fit.push_back(binned_test(k.points, k.linear, "pressure", p, by_pressure, bins, o));
    for (const LackOfFit& lf : k.lack_of_fit) {
      k.linear_rejected = k.linear_rejected || lf.flagged();
      for (const std::string& s : findings(lf)) k.findings.push_back(s);
    }
    k.table = fit_table(k.points, k.linear, o, &k.table_rms_rel);
    k.use_table = o.map == MapKind::table || (o.map == MapKind::automatic && k.linear_rejected);
    c.knuckles.push_back(std::move(k));
  }
  return c;
}

}  // namespace knuckle
