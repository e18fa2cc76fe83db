#include "knuckle/estimators/calibration_report.h"

#include <cmath>
#include <cstdio>

namespace knuckle {
namespace {

std::string fmt(const char* f, double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string interval(const char* f, const Interval& i) { return "[" + fmt(f, i.lo) + ", " + fmt(f, i.hi) + "]"; }

std::string percent(double confidence) { return fmt("%g", 100 * confidence) + " %"; }

std::string baseline_text(const Calibration& c) {
  switch (c.baseline) {
    case Baseline::scenario: return "the scenario's θ0 (baseline scenario)";
    case Baseline::rest: return "the mean zero-tension reading (baseline rest)";
    case Baseline::per_pressure:
      return "the zero-tension reading at the same pressures (baseline per_pressure, " +
             std::to_string(c.baseline_groups) + " pressure settings)";
    case Baseline::automatic: break;
  }
  return "?";
}

std::string list(const Eigen::VectorXd& v, const char* f, double scale = 1) {
  std::string s;
  for (int j = 0; j < v.size(); ++j) s += (j ? ", " : "") + fmt(f, v[j] * scale);
  return s;
}

// A number for the fragment: 4 significant digits, never "-0".
std::string yaml_number(double v, const char* f = "%.4g") {
  std::string s = fmt(f, v);
  return s == "-0" ? "0" : s;
}

std::string verdict(const KnuckleCalibration& k, const CalibrationOptions& o) {
  if (!k.linear_rejected)
    return "the linear map fits: no residual bin is both significant (" + percent(o.confidence) +
           ", Bonferroni over the bins) and " + fmt("%g", 100 * o.lack_of_fit_tolerance) + " % or more off";
  std::string s = "the linear map is rejected: ";
  for (size_t i = 0; i < k.findings.size(); ++i) s += (i ? "; " : "") + k.findings[i];
  for (const LackOfFit& lf : k.lack_of_fit)
    if (lf.by == "deflection" && lf.flagged())
      s += ". K depends on the deflection, which neither map in the fragment holds (the table is K over the "
           "deflections measured at each pressure)";
  return s;
}

Json interval_json(const Interval& i) {
  auto num = [](double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); };
  return Json::array({num(i.lo), num(i.hi)});
}

}  // namespace

std::string calibration_report(const Calibration& c) {
  const CalibrationOptions& o = c.options;
  std::string r = "## Stiffness maps from " + c.source + "\n\n";
  r += std::to_string(c.rows) + " readings, " + std::to_string(c.zero_tension_rows) +
       " at zero tension (not fitted: they show no stiffness). Deflections from " + baseline_text(c) + ".\n";
  if (c.zero_tension_rows > 0)
    r += "Zero-tension readings less the scenario's θ0: " + list(c.rest_offset_rad, "%+.3f", 180 / M_PI) + " deg.\n";
  r += "\n| knuckle | n | K0 (N·mm/rad) | α (1/psi) | σ | R² | RMS (deg) | RMS (rel. K) | linear map |\n";
  r += "|---|---|---|---|---|---|---|---|---|\n";
  for (const KnuckleCalibration& k : c.knuckles) {
    const LinearMapFit& f = k.linear;
    r += "| " + std::to_string(k.knuckle + 1) + " | " + std::to_string(f.n) + " | " + fmt("%.4g", f.k0) + " " +
         interval("%.4g", f.k0_ci) + " | " + fmt("%.4g", f.alpha) + " " + interval("%.4g", f.alpha_ci) + " | " +
         fmt("%.3g", f.sigma) + " " + interval("%.3g", f.sigma_ci) + " | " + fmt("%.5f", f.r2) + " | " +
         fmt("%.3f", f.rms_deg) + " | " + fmt("%.4f", f.rms_rel) + " | " + (k.linear_rejected ? "rejected" : "fits") +
         " |\n";
  }
  r += "\nK0 and α: simultaneous " + percent(o.confidence) +
       " intervals (Scheffé: the projections of the F(2, n − 2) confidence ellipse of K0 and K0 α, so K0 and α are "
       "both inside theirs with probability ≥ " + percent(o.confidence) + "). σ (relative sd of K, Fig. 4): its own "
       "chi-square " + percent(o.confidence) + " interval, n − 2 degrees of freedom.\n";

  for (const KnuckleCalibration& k : c.knuckles) {
    r += "\n### Knuckle " + std::to_string(k.knuckle + 1) + "\n\n";
    r += "Not fitted: " + std::to_string(k.zero_tension) + " at zero tension, " + std::to_string(k.too_small) +
         " below " + fmt("%g", o.min_deflection_deg) + "° of deflection, " + std::to_string(k.against_tendon) +
         " against the tendon. Map K = " + fmt("%.4g", k.linear.k0) + " (1 + " + fmt("%.4g", k.linear.alpha) +
         " P), " + std::to_string(k.linear.iterations) + " reweightings.\n";
    for (const LackOfFit& lf : k.lack_of_fit) {
      const bool deg = lf.by == "deflection";
      r += "\nResiduals by " + lf.by + (lf.tested ? ": F(" + std::to_string(lf.dof1) + ", " + std::to_string(lf.dof2) +
                                                        ") = " + fmt("%.3g", lf.f) + ", p = " + fmt("%.2g", lf.p_value) +
                                                        "; a bin is flagged at |t| > " + fmt("%.2f", lf.critical_t)
                                                  : std::string(": too few bins or points for the F test")) +
           "\n\n";
      if (lf.bins.empty()) continue;
      r += std::string("| ") + (deg ? "deflection r T / K_fit (deg)" : "pressure (psi)") + " | n | mean residual | t | |\n";
      r += "|---|---|---|---|---|\n";
      for (const ResidualBin& b : lf.bins)
        r += "| " + fmt(deg ? "%.1f" : "%.3g", b.lo) + (b.hi > b.lo ? " – " + fmt(deg ? "%.1f" : "%.3g", b.hi) : "") + " | " +
             std::to_string(b.n) + " | " + fmt("%+.2f", 100 * b.mean) + " % | " + fmt("%+.2f", b.t) + " | " +
             (b.flagged ? "**flagged**" : "") + " |\n";
    }
    r += "\nVerdict: " + verdict(k, o) + ".\n";
    r += "\nTable map (K per pressure level, made non-decreasing by pool-adjacent-violators; " +
         std::string(k.use_table ? "in the fragment" : "not in the fragment") + "; RMS relative residual " +
         fmt("%.4f", k.table_rms_rel) + "):\n\n";
    r += "| P (psi) | n | mean K_obs | K | σ | " + percent(o.confidence) + " interval of the mean |\n";
    r += "|---|---|---|---|---|---|\n";
    for (const TableLevel& l : k.table)
      r += "| " + fmt("%.4g", l.p_psi) + " | " + std::to_string(l.n) + " | " + fmt("%.4g", l.k_mean) + " | " +
           fmt("%.4g", l.k) + " | " + fmt("%.3g", l.sigma) + " | " + interval("%.4g", l.k_ci) + " |\n";
  }
  return r;
}

Json calibration_json(const Calibration& c) {
  const CalibrationOptions& o = c.options;
  Json j;
  j["source"] = c.source;
  j["rows"] = c.rows;
  j["zero_tension_rows"] = c.zero_tension_rows;
  j["baseline"] = to_string(c.baseline);
  j["confidence"] = o.confidence;
  j["intervals"] = "K0 and alpha simultaneous (Scheffe, F(2, n-2) ellipse; alpha by Fieller); sigma chi-square, alone";
  j["min_deflection_deg"] = o.min_deflection_deg;
  j["lack_of_fit_tolerance"] = o.lack_of_fit_tolerance;
  j["map"] = to_string(o.map);
  Json rest = Json::array();
  for (int k = 0; k < c.rest_offset_rad.size(); ++k)
    rest.push_back(std::isfinite(c.rest_offset_rad[k]) ? Json(rad2deg(c.rest_offset_rad[k])) : Json(nullptr));
  j["rest_offset_deg"] = rest;
  Json ks = Json::array();
  for (const KnuckleCalibration& k : c.knuckles) {
    const LinearMapFit& f = k.linear;
    Json e;
    e["knuckle"] = k.knuckle + 1;
    e["not_fitted"] = {{"zero_tension", k.zero_tension}, {"below_min_deflection", k.too_small},
                       {"against_tendon", k.against_tendon}};
    e["linear"] = {{"k0_nmm_per_rad", f.k0},
                   {"k0_interval", interval_json(f.k0_ci)},
                   {"alpha_per_psi", f.alpha},
                   {"alpha_interval", interval_json(f.alpha_ci)},
                   {"sigma", f.sigma},
                   {"sigma_interval", interval_json(f.sigma_ci)},
                   {"r2", f.r2},
                   {"rms_deg", f.rms_deg},
                   {"rms_relative", f.rms_rel},
                   {"n", f.n},
                   {"iterations", f.iterations},
                   {"covariance_k0_k0alpha", Json::array({Json::array({f.cov(0, 0), f.cov(0, 1)}),
                                                          Json::array({f.cov(1, 0), f.cov(1, 1)})})}};
    Json lofs = Json::array();
    for (const LackOfFit& lf : k.lack_of_fit) {
      Json bins = Json::array();
      for (const ResidualBin& b : lf.bins)
        bins.push_back({{"lo", b.lo}, {"hi", b.hi}, {"n", b.n}, {"mean_residual", b.mean},
                        {"t", std::isfinite(b.t) ? Json(b.t) : Json(nullptr)}, {"flagged", b.flagged}});
      lofs.push_back({{"by", lf.by}, {"unit", lf.by == "deflection" ? "deg" : "psi"}, {"tested", lf.tested},
                      {"f", std::isfinite(lf.f) ? Json(lf.f) : Json(nullptr)}, {"p_value", lf.p_value},
                      {"dof", Json::array({lf.dof1, lf.dof2})}, {"critical_t", lf.critical_t}, {"bins", bins}});
    }
    e["lack_of_fit"] = lofs;
    e["linear_rejected"] = k.linear_rejected;
    e["findings"] = k.findings;
    e["verdict"] = verdict(k, o);
    e["map"] = k.use_table ? "table" : "linear";
    Json table = Json::array();
    for (const TableLevel& l : k.table)
      table.push_back({{"p_psi", l.p_psi}, {"n", l.n}, {"k_mean", l.k_mean}, {"k_nmm_per_rad", l.k},
                       {"sigma", l.sigma}, {"k_mean_interval", interval_json(l.k_ci)}});
    e["table"] = table;
    e["table_rms_relative"] = k.table_rms_rel;
    Json pts = Json::array();
    for (const CalibrationPoint& p : k.points)
      pts.push_back({{"line", p.line}, {"p_psi", p.p_psi}, {"t_n", p.t_n}, {"deflection_deg", rad2deg(p.deflection_rad)},
                     {"k_obs", p.k_obs}, {"k_fit", p.k_fit}, {"residual", p.residual}});
    e["points"] = pts;
    ks.push_back(e);
  }
  j["knuckles"] = ks;
  return j;
}

std::string scenario_fragment(const Calibration& c) {
  std::string k0, alpha;
  bool table = false;
  for (const KnuckleCalibration& k : c.knuckles) {
    if (k.knuckle) k0 += ", ", alpha += ", ";
    k0 += yaml_number(k.linear.k0);
    alpha += yaml_number(k.linear.alpha);
    table = table || k.use_table;
  }
  std::string y = "finger:\n  k0_nmm_per_rad: [" + k0 + "]\n  alpha_per_psi: [" + alpha + "]\n";
  if (!table) return y;
  y += "  stiffness_maps:        # one entry per knuckle: linear (the lists above) or its table\n";
  for (const KnuckleCalibration& k : c.knuckles) {
    if (!k.use_table) {
      y += "    - linear\n";
      continue;
    }
    std::string p, kk, s;
    for (size_t i = 0; i < k.table.size(); ++i) {
      if (i) p += ", ", kk += ", ", s += ", ";
      p += yaml_number(k.table[i].p_psi);
      kk += yaml_number(k.table[i].k);
      s += yaml_number(k.table[i].sigma, "%.3g");
    }
    y += "    - {p_psi: [" + p + "], k_nmm_per_rad: [" + kk + "], sigma: [" + s + "], interp: monotone}\n";
  }
  return y;
}

}  // namespace knuckle
