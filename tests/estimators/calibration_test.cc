// The stiffness-map calibration (calibration.h) against data made from known maps: noise-free it is
// exact, under Fig. 4's multiplicative noise its simultaneous intervals cover the truth as often as
// they promise, a table map is recovered, a stiffening knuckle is caught by the lack-of-fit bins,
// and bad tables are refused naming the file, the line and the column.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "knuckle/estimators/calibration.h"
#include "knuckle/estimators/calibration_report.h"
#include "knuckle/estimators/distributions.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/rng.h"

using namespace knuckle;

namespace {

// A finger of up to three knuckles with known maps; the readings a lab would take of it.
struct Truth {
  std::vector<double> k0 = {100, 80, 120}, alpha = {0.3, 0.25, 0.4};
  std::vector<double> neutral_deg = {50, 0, 0}, arm_mm = {1, 1.2, 0.8};
  double sigma = 0;       // Fig. 4's multiplicative error, drawn per reading and knuckle
  double stiffening = 0;  // K × (1 + s |Δθ| / 90°), as the plant's option
  // K at a pressure: the linear map unless a table is given.
  std::function<double(int, double)> k_of = nullptr;
  int knuckles() const { return static_cast<int>(k0.size()); }
  double k(int j, double p) const { return k_of ? k_of(j, p) : k0[j] * (1 + alpha[j] * p); }

  CalibrationOptions options() const {
    CalibrationOptions o;
    o.neutral_rad.resize(knuckles());
    o.moment_arm_mm.resize(knuckles());
    for (int j = 0; j < knuckles(); ++j) o.neutral_rad[j] = deg2rad(neutral_deg[j]), o.moment_arm_mm[j] = arm_mm[j];
    return o;
  }

  // Pressures 0 … 5 psi in `levels` steps, at each a zero-tension reading and `tensions` tensions
  // that bend knuckle 1 by 15°, 30°, … at its nominal stiffness.
  CalibrationData readings(Rng& rng, int levels = 6, int tensions = 4) const {
    CalibrationData d;
    d.knuckles = knuckles();
    int line = 2;
    for (int l = 0; l < levels; ++l) {
      const double p = 5.0 * l / (levels - 1);
      for (int t = 0; t <= tensions; ++t) {
        CalibrationRow r;
        r.p_psi = Eigen::VectorXd::Constant(knuckles(), p);
        r.t_n = k(0, p) * deg2rad(15.0 * t) / arm_mm[0];
        r.theta_rad.resize(knuckles());
        for (int j = 0; j < knuckles(); ++j) {
          const double kj = k(j, p) * (sigma > 0 ? 1 + sigma * rng.normal() : 1.0), rt = arm_mm[j] * r.t_n;
          double dth = rt / kj;
          if (stiffening > 0) {  // kj (1 + s Δθ/(π/2)) Δθ = r T
            const double a = kj * stiffening / (M_PI / 2);
            dth = (-kj + std::sqrt(kj * kj + 4 * a * rt)) / (2 * a);
          }
          r.theta_rad[j] = deg2rad(neutral_deg[j]) + dth;
        }
        r.line = line++;
        d.rows.push_back(r);
      }
    }
    return d;
  }
};

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Distributions, QuantilesMatchTheTables) {
  EXPECT_NEAR(stats::student_t_quantile(0.975, 10), 2.228139, 1e-5);
  EXPECT_NEAR(stats::student_t_quantile(0.975, 1), 12.7062, 1e-3);
  EXPECT_NEAR(stats::student_t_quantile(0.025, 22), -2.073873, 1e-5);
  EXPECT_NEAR(stats::chi_square_quantile(0.025, 10), 3.246973, 1e-5);
  EXPECT_NEAR(stats::chi_square_quantile(0.975, 10), 20.483177, 1e-5);
  EXPECT_NEAR(stats::chi_square_quantile(0.975, 100), 129.561197, 1e-4);
  EXPECT_NEAR(stats::f_quantile(0.95, 2, 20), 3.492828, 1e-5);
  EXPECT_NEAR(stats::f_quantile(0.95, 3, 18), 3.159908, 1e-5);
  EXPECT_NEAR(stats::f_cdf(3.159908, 3, 18), 0.95, 1e-6);
}

TEST(Calibration, NoiseFreeReadingsOfALinearMapFitExactly) {
  const Truth truth;
  Rng rng(1);
  const Calibration c = calibrate(truth.readings(rng), truth.options());
  ASSERT_EQ(c.knuckles.size(), 3u);
  EXPECT_EQ(c.baseline, Baseline::per_pressure);  // every pressure has its zero-tension reading
  for (int j = 0; j < 3; ++j) {
    const KnuckleCalibration& k = c.knuckles[j];
    EXPECT_EQ(k.zero_tension, 6);
    EXPECT_EQ(k.linear.n, 24);
    EXPECT_NEAR(k.linear.k0, truth.k0[j], 1e-9 * truth.k0[j]) << j;
    EXPECT_NEAR(k.linear.alpha, truth.alpha[j], 1e-9 * truth.alpha[j]) << j;
    EXPECT_LT(k.linear.sigma, 1e-9);
    EXPECT_NEAR(k.linear.r2, 1, 1e-12);
    EXPECT_LT(k.linear.rms_deg, 1e-9);
    EXPECT_FALSE(k.linear_rejected) << calibration_report(c);
    EXPECT_FALSE(k.use_table);
    for (const TableLevel& l : k.table) EXPECT_NEAR(l.k, truth.k(j, l.p_psi), 1e-9 * l.k);
  }
  // The fragment as the scenario's per-knuckle lists, without maps when no knuckle needs a table.
  EXPECT_EQ(scenario_fragment(c), "finger:\n  k0_nmm_per_rad: [100, 80, 120]\n  alpha_per_psi: [0.3, 0.25, 0.4]\n");
}

// Fig. 4's noise, σ = 0.05, 24 readings a knuckle: the simultaneous 95 % intervals must hold both K0
// and α in at least 95 of 100 seeded trials, and σ's estimate must be near σ.
TEST(Calibration, SimultaneousIntervalsCoverK0AndAlphaTogetherInAtLeast95Of100Trials) {
  Truth truth;
  truth.sigma = 0.05;
  std::vector<int> both(3, 0), sigma_in(3, 0), rejected(3, 0);
  std::vector<double> sigma_sum(3, 0);
  for (int trial = 0; trial < 100; ++trial) {
    Rng rng(Rng::derive(2026, trial));
    const Calibration c = calibrate(truth.readings(rng), truth.options());
    for (int j = 0; j < 3; ++j) {
      const LinearMapFit& f = c.knuckles[j].linear;
      both[j] += f.k0_ci.contains(truth.k0[j]) && f.alpha_ci.contains(truth.alpha[j]);
      sigma_in[j] += f.sigma_ci.contains(truth.sigma);
      sigma_sum[j] += f.sigma;
      rejected[j] += c.knuckles[j].linear_rejected;
    }
  }
  for (int j = 0; j < 3; ++j) {
    EXPECT_GE(both[j], 95) << "knuckle " << j + 1;
    EXPECT_GE(sigma_in[j], 88) << "knuckle " << j + 1;  // a 95 % interval: 88 is 3 sd below 95
    EXPECT_NEAR(sigma_sum[j] / 100, truth.sigma, 0.1 * truth.sigma) << "knuckle " << j + 1;
    // The linear map is true: a false alarm has a chance of at most 5 % (Bonferroni over the bins).
    EXPECT_LE(rejected[j], 10) << "knuckle " << j + 1;
  }
}

TEST(Calibration, IntervalsNarrowWithMoreReadingsAndWidenWithConfidence) {
  Truth truth;
  truth.sigma = 0.05;
  Rng a(7), b(7);
  const Calibration coarse = calibrate(truth.readings(a, 3, 2), truth.options());
  const Calibration fine = calibrate(truth.readings(b, 11, 8), truth.options());
  const auto width = [](const Interval& i) { return i.hi - i.lo; };
  EXPECT_LT(width(fine.knuckles[0].linear.k0_ci), width(coarse.knuckles[0].linear.k0_ci));
  EXPECT_LT(width(fine.knuckles[0].linear.alpha_ci), width(coarse.knuckles[0].linear.alpha_ci));
  Rng c(7);
  CalibrationOptions o = truth.options();
  o.confidence = 0.99;
  const Calibration wide = calibrate(truth.readings(c, 3, 2), o);
  EXPECT_GT(width(wide.knuckles[0].linear.k0_ci), width(coarse.knuckles[0].linear.k0_ci));
}

TEST(Calibration, AKnownTableMapIsRecoveredWhereTheLinearMapIsRejected) {
  Truth truth;
  truth.k0 = {100};
  truth.alpha = {0.3};
  truth.neutral_deg = {10};
  truth.arm_mm = {1};
  truth.sigma = 0.01;
  const std::vector<double> table = {100, 110, 170, 180, 260, 270};  // at 0 … 5 psi: steps, not a line
  truth.k_of = [&](int, double p) { return table[static_cast<int>(std::lround(p))]; };
  Rng rng(11);
  const Calibration c = calibrate(truth.readings(rng), truth.options());
  const KnuckleCalibration& k = c.knuckles[0];
  EXPECT_TRUE(k.linear_rejected) << calibration_report(c);
  EXPECT_TRUE(k.lack_of_fit[1].flagged());  // by pressure
  EXPECT_FALSE(k.lack_of_fit[0].flagged()) << calibration_report(c);  // not by deflection
  EXPECT_TRUE(k.use_table);
  ASSERT_EQ(k.table.size(), table.size());
  for (size_t l = 0; l < table.size(); ++l) {
    EXPECT_NEAR(k.table[l].p_psi, static_cast<double>(l), 1e-12);
    EXPECT_NEAR(k.table[l].k, table[l], 0.02 * table[l]) << l;
    EXPECT_NEAR(k.table[l].sigma, 0.01, 0.01) << l;
    EXPECT_TRUE(k.table[l].k_ci.contains(table[l]) || std::fabs(k.table[l].k_mean / table[l] - 1) < 0.02) << l;
  }
  const std::string fragment = scenario_fragment(c);
  EXPECT_NE(fragment.find("  stiffness_maps:"), std::string::npos) << fragment;
  EXPECT_NE(fragment.find("    - {p_psi: [0, 1, 2, 3, 4, 5], k_nmm_per_rad: ["), std::string::npos) << fragment;
  EXPECT_NE(fragment.find("interp: monotone}"), std::string::npos) << fragment;
}

TEST(Calibration, TheTableIsMadeNonDecreasingByPoolingAdjacentViolators) {
  EXPECT_EQ(monotone_fit({1, 3, 2, 4}, {1, 1, 1, 1}), (std::vector<double>{1, 2.5, 2.5, 4}));
  EXPECT_EQ(monotone_fit({5, 4, 3}, {1, 1, 2}), (std::vector<double>{3.75, 3.75, 3.75}));
  Truth truth;
  truth.k0 = {100};
  truth.alpha = {0.3};
  truth.neutral_deg = {0};
  truth.arm_mm = {1};
  const std::vector<double> table = {100, 150, 140, 200};  // a dip at 2 psi
  truth.k_of = [&](int, double p) { return table[static_cast<int>(std::lround(p * 3 / 5))]; };
  Rng rng(1);
  CalibrationOptions o = truth.options();
  o.map = MapKind::table;
  const Calibration c = calibrate(truth.readings(rng, 4, 4), o);
  const std::vector<TableLevel>& t = c.knuckles[0].table;
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[1].k, t[2].k, 1e-9);
  EXPECT_GT(t[1].k, 140);
  EXPECT_LT(t[1].k, 150);
  EXPECT_NEAR(t[0].k, 100, 1e-9);
  EXPECT_NEAR(t[3].k, 200, 1e-9);
  EXPECT_TRUE(c.knuckles[0].use_table);  // asked for, whatever the verdict
}

// The plant's stiffening option, K × (1 + 0.5 |Δθ| / 90°): the deflection bins must show it, and
// say where.
TEST(Calibration, AKnuckleThatStiffensWithDeflectionIsFlaggedAtLargeDeflections) {
  Truth truth;
  truth.stiffening = 0.5;
  truth.sigma = 0.01;
  Rng rng(5);
  const Calibration c = calibrate(truth.readings(rng), truth.options());
  for (const KnuckleCalibration& k : c.knuckles) {
    EXPECT_TRUE(k.linear_rejected) << calibration_report(c);
    const LackOfFit& by_deflection = k.lack_of_fit[0];
    ASSERT_EQ(by_deflection.by, "deflection");
    EXPECT_TRUE(by_deflection.tested);
    EXPECT_LT(by_deflection.p_value, 1e-6);
    EXPECT_TRUE(by_deflection.bins.back().flagged) << calibration_report(c);
    EXPECT_GT(by_deflection.bins.back().mean, 0.05);  // the map under-predicts K there
    bool above = false;
    for (const std::string& f : k.findings) above = above || f.rfind("above ", 0) == 0;
    EXPECT_TRUE(above) << calibration_report(c);
  }
  EXPECT_NE(calibration_report(c).find("under-predicts K by"), std::string::npos);
}

TEST(Calibration, ZeroTensionReadingsGiveTheBaselineAndAreNeverFitted) {
  const Truth truth;
  Rng rng(1);
  CalibrationData d = truth.readings(rng);
  // Knuckle 1 sags by an amount that depends on the pressure (what gravity does to the rest pose),
  // knuckle 2's encoder reads 0.7° high throughout.
  for (CalibrationRow& r : d.rows) {
    r.theta_rad[0] -= deg2rad(0.5 + 0.2 * r.p_psi[0]);
    r.theta_rad[1] += deg2rad(0.7);
  }
  const auto error = [&](const Calibration& c, int j) {
    return std::max(std::fabs(c.knuckles[j].linear.k0 / truth.k0[j] - 1),
                    std::fabs(c.knuckles[j].linear.alpha / truth.alpha[j] - 1));
  };
  CalibrationOptions o = truth.options();
  o.baseline = Baseline::per_pressure;  // removes both
  const Calibration per = calibrate(d, o);
  EXPECT_LT(error(per, 0), 1e-9);
  EXPECT_LT(error(per, 1), 1e-9);
  EXPECT_NEAR(rad2deg(per.rest_offset_rad[0]), -1.0, 1e-9);  // the mean sag over 0 … 5 psi
  EXPECT_NEAR(rad2deg(per.rest_offset_rad[1]), 0.7, 1e-9);
  o.baseline = Baseline::rest;  // removes the constant offset only
  const Calibration rest = calibrate(d, o);
  EXPECT_GT(error(rest, 0), 0.01);
  EXPECT_LT(error(rest, 1), 1e-9);
  o.baseline = Baseline::scenario;  // neither
  const Calibration fixed = calibrate(d, o);
  EXPECT_GT(error(fixed, 0), 0.01);
  EXPECT_GT(error(fixed, 1), 0.01);
  EXPECT_LT(error(fixed, 2), 1e-9);
  // Without zero-tension readings there is nothing to measure from but θ0.
  CalibrationData loaded = d;
  std::erase_if(loaded.rows, [](const CalibrationRow& r) { return r.t_n == 0; });
  o.baseline = Baseline::automatic;
  EXPECT_EQ(calibrate(loaded, o).baseline, Baseline::scenario);
  o.baseline = Baseline::rest;
  EXPECT_NE(error_of([&] { calibrate(loaded, o); }).find("there are none"), std::string::npos);
  o.baseline = Baseline::per_pressure;
  EXPECT_NE(error_of([&] { calibrate(loaded, o); }).find("line 3: --baseline per_pressure"), std::string::npos)
      << error_of([&] { calibrate(loaded, o); });
}

TEST(Calibration, DeflectionsTooSmallToResolveAreCountedAndLeftOut) {
  const Truth truth;
  Rng rng(1);
  CalibrationData d = truth.readings(rng);
  CalibrationRow tiny = d.rows[1];
  tiny.t_n = 0.01;  // 0.006°
  tiny.theta_rad = d.rows[0].theta_rad + Eigen::VectorXd::Constant(3, 1e-4);
  d.rows.push_back(tiny);
  const Calibration c = calibrate(d, truth.options());
  EXPECT_EQ(c.knuckles[0].too_small, 1);
  EXPECT_EQ(c.knuckles[0].linear.n, 24);
  // Too few readings left: the error says which knuckle and why.
  CalibrationData few;
  few.knuckles = 3;
  few.source = "few.csv";
  few.rows = {d.rows[0], d.rows[1], d.rows[2]};
  const std::string e = error_of([&] { calibrate(few, truth.options()); });
  EXPECT_NE(e.find("few.csv: column 'theta1_deg': 2 readings at 1 pressure level(s)"), std::string::npos) << e;
}

// ---- The CSV layout ----

const char* const kGood =
    "trial,p1_psi,p2_psi,t_n,theta1_deg,theta2_deg\n"
    "1,0,0,0,50,0\n"
    "2,0,0,20,61.459,11.459\n"
    "3,0,0,40,72.918,22.918\n"
    "4,2,2,0,50,0\n"
    "5,2,2,20,57.162,7.162\n";

TEST(CalibrationCsv, TheHeaderGivesTheKnuckleCountAndOtherColumnsAreIgnored) {
  const CalibrationData d = read_calibration_csv(kGood, "good.csv");
  EXPECT_EQ(d.knuckles, 2);
  ASSERT_EQ(d.rows.size(), 5u);
  EXPECT_EQ(d.rows[2].line, 4);
  EXPECT_DOUBLE_EQ(d.rows[2].t_n, 40);
  EXPECT_NEAR(d.rows[2].theta_rad[1], deg2rad(22.918), 1e-15);
  EXPECT_DOUBLE_EQ(d.rows[4].p_psi[0], 2);
  // Written and read back.
  const CalibrationData again = read_calibration_csv(calibration_csv(d), "again.csv");
  ASSERT_EQ(again.rows.size(), d.rows.size());
  for (size_t i = 0; i < d.rows.size(); ++i) {
    EXPECT_EQ(again.rows[i].p_psi, d.rows[i].p_psi);
    EXPECT_NEAR((again.rows[i].theta_rad - d.rows[i].theta_rad).cwiseAbs().maxCoeff(), 0, 1e-12);
  }
}

TEST(CalibrationCsv, BadTablesAreRefusedNamingTheFileTheLineAndTheColumn) {
  const auto read = [](const std::string& text) { return error_of([&] { read_calibration_csv(text, "lab.csv"); }); };
  // A missing column.
  EXPECT_NE(read("p1_psi,p2_psi,t_n,theta1_deg\n0,0,1,50\n").find("lab.csv: column 'theta2_deg': missing; expected"),
            std::string::npos)
      << read("p1_psi,p2_psi,t_n,theta1_deg\n0,0,1,50\n");
  EXPECT_NE(read("p1_psi,theta1_deg\n0,50\n").find("lab.csv: column 't_n': missing"), std::string::npos);
  EXPECT_NE(read("trial,t_n\n1,0\n").find("lab.csv: column 'p1_psi': missing"), std::string::npos);
  // NaN on line 7, column theta2_deg.
  std::string nan = kGood;
  nan += "6,2,2,40,nan,nan\n";
  EXPECT_NE(read(nan).find("lab.csv: line 7, column 'theta1_deg': expected a finite number, got 'nan'"),
            std::string::npos)
      << read(nan);
  std::string nan2 = kGood;
  nan2 += "6,2,2,40,64.3,nan\n";
  EXPECT_NE(read(nan2).find("lab.csv: line 7, column 'theta2_deg': expected a finite number, got 'nan'"),
            std::string::npos)
      << read(nan2);
  // Not a number; negative pressure and tension; too many knuckles; misnumbered columns; no rows.
  std::string word = kGood;
  word += "6,2,x2,40,64.3,14.3\n";
  EXPECT_NE(read(word).find("line 7, column 'p2_psi': expected a finite number, got 'x2'"), std::string::npos);
  std::string negative = kGood;
  negative += "6,-1,2,40,64.3,14.3\n";
  EXPECT_NE(read(negative).find("line 7, column 'p1_psi': expected a pressure ≥ 0 psi, got -1"), std::string::npos);
  std::string pull = kGood;
  pull += "6,1,2,-3,64.3,14.3\n";
  EXPECT_NE(read(pull).find("line 7, column 't_n': expected a tension ≥ 0 N"), std::string::npos);
  EXPECT_NE(read("p7_psi,t_n,theta7_deg\n0,0,0\n").find("column 'p7_psi': knuckle 7: expected at most 6 knuckles"),
            std::string::npos);
  EXPECT_NE(read("p01_psi,t_n,theta1_deg\n0,0,0\n").find("column 'p01_psi': a knuckle column numbered"),
            std::string::npos);
  EXPECT_NE(read("p1_psi,t_n,theta1_deg\n").find("lab.csv: no readings"), std::string::npos);
  EXPECT_NE(read("p1_psi,t_n,theta1_deg\n0,1\n").find("lab.csv: line 2: expected 3 fields"), std::string::npos);
  EXPECT_NE(read("p1_psi,t_n,theta1_deg\n0,1,400\n").find("line 2, column 'theta1_deg': expected a value in [-360, 360]"),
            std::string::npos);
}

TEST(Calibration, TheReportAndItsJsonSayWhatWasFitted) {
  Truth truth;
  truth.sigma = 0.05;
  Rng rng(3);
  const Calibration c = calibrate(truth.readings(rng), truth.options());
  const std::string r = calibration_report(c);
  EXPECT_NE(r.find("simultaneous 95 % intervals (Scheffé"), std::string::npos) << r;
  EXPECT_NE(r.find("### Knuckle 3"), std::string::npos);
  EXPECT_NE(r.find("Residuals by deflection: F("), std::string::npos);
  const Json j = calibration_json(c);
  ASSERT_EQ(j["knuckles"].size(), 3u);
  EXPECT_EQ(j["knuckles"][0]["points"].size(), 24u);
  EXPECT_EQ(j["baseline"], "per_pressure");
  EXPECT_DOUBLE_EQ(j["knuckles"][1]["linear"]["k0_nmm_per_rad"].get<double>(), c.knuckles[1].linear.k0);
  // The finger's own per-knuckle fields, however they are stored.
  const KnuckleMaps m = knuckle_maps(FingerParams{});
  EXPECT_EQ(m.knuckles(), 3);
  EXPECT_DOUBLE_EQ(m.k0_nmm_per_rad[0], 100);
}

}  // namespace
