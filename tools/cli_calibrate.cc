// `knuckle calibrate` (docs/calibration.md): each knuckle's stiffness map fitted from readings at
// rest, a lab's CSV or the plant's protocol (--from-plant); the fit, its intervals and lack-of-fit
// verdict on stdout with a scenario fragment to paste in, and with --out a folder of them and the
// Fig. 4-style plot.

#include <iostream>
#include <string>
#include <vector>

#include "cli.h"
#include "knuckle/estimators/calibration.h"
#include "knuckle/estimators/calibration_report.h"
#include "knuckle/experiments/calibration_protocol.h"
#include "knuckle/experiments/plots.h"
#include "knuckle/experiments/sweep.h"
#include "knuckle/io/errors.h"
#include "knuckle/io/files.h"
#include "knuckle/io/json.h"

namespace knuckle::cli {
namespace {

constexpr const char* kCalibrationFolderKind = "calibration folder of knuckle calibrate";

struct CalibrateCommand : Command {
  std::string data, from_plant, scenario, out, map = "auto", baseline = "auto", plot_script, seed;
  std::vector<std::string> settings;
  CalibrationOptions o;
  CalibrationProtocol protocol;
  bool no_plot = false;

  const char* name() const override { return "calibrate"; }
  const char* help() const override { return sim_command("calibrate").help; }
  void add_flags(CLI::App& app) override {
    app.add_option("data", data, "readings at rest, CSV: p1_psi..pN_psi,t_n,theta1_deg..thetaN_deg (docs/calibration.md)");
    app.add_option("--from-plant", from_plant, "take the readings from the MuJoCo plant of this scenario (the protocol)");
    app.add_option("--scenario", scenario, "the finger's neutral angles and moment arms (default: models/pinch.yaml)");
    app.add_option("--set", settings, "any scenario key, section.key=value (YAML), e.g. plant.stiffening_at_90deg=0.5")
        ->allow_extra_args(false);
    app.add_option("--out", out, "folder for report.md, fit.json, fragment.yaml, fig4_calibration.png (and data.csv)");
    app.add_option("--map", map, "the map each knuckle gets in the fragment: auto (linear unless rejected) | linear | table")
        ->check(CLI::IsMember({"auto", "linear", "table"}));
    app.add_option("--baseline", baseline,
                   "deflections from: auto | scenario (its neutral angles) | rest (the mean zero-tension reading) | "
                   "per_pressure (the zero-tension reading at the same pressures); auto: per_pressure where every "
                   "pressure has one, else scenario")
        ->check(CLI::IsMember({"auto", "scenario", "rest", "per_pressure"}));
    app.add_option("--confidence", o.confidence, "level of the intervals and tests, in (0, 1)");
    app.add_option("--min-deflection-deg", o.min_deflection_deg, "smaller deflections are not fitted")
        ->check(CLI::Range(0.0, 90.0));
    app.add_option("--lack-of-fit-tolerance", o.lack_of_fit_tolerance,
                   "a residual bin is flagged only if also this far off, fraction of K")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--pressures", protocol.pressure_levels, "--from-plant: pressure levels, 0 … P_max");
    app.add_option("--tensions", protocol.tension_levels, "--from-plant: tensions per pressure, above zero");
    app.add_option("--max-deflection-deg", protocol.max_deflection_deg,
                   "--from-plant: the largest deflection aimed at (less near a joint's stop)");
    app.add_option("--seed", seed, "--from-plant: seed of the plant's stiffness draws and the sensor's noise");
    app.add_option("--plot-script", plot_script, "matplotlib script that draws the plot (default: tools/plot_calibration.py)");
    app.add_flag("--no-plot", no_plot, "skip the plot");
  }

  int run() override {
    if (data.empty() == from_plant.empty())
      throw InputError("command line", "", "expected a readings CSV or --from-plant SCENARIO, one of them");
    if (!from_plant.empty() && !scenario.empty())
      throw InputError("command line", "--scenario", "--from-plant names the scenario; expected no --scenario with it");
    if (!(o.confidence > 0 && o.confidence < 1))
      throw InputError("command line", "--confidence", "expected a level in (0, 1), like 0.95");
    if (!out.empty()) check_output_folder(out, kCalibrationFolderKind);
    const bool plant = !from_plant.empty();
    const std::string scenario_path = plant ? from_plant : !scenario.empty() ? scenario : default_models_dir() + "/pinch.yaml";
    std::vector<Setting> set;
    for (const std::string& t : settings) set.push_back(parse_setting(t));
    Scenario s = load_scenario(scenario_path, set);
    if (!seed.empty()) {
      Overrides ov;
      ov.seed = parse_seed(seed, "--seed");
      apply_overrides(s, ov);
    }
    SweepOptions plots;  // only its plot script and interpreter (plots.h's finish_folder)
    if (!out.empty() && !no_plot) {
      const PlotScript p = find_plot_script(plot_script, "plot_calibration.py");
      plots.plot_script = p.script, plots.python = p.python;
    }
    IoPaths io;
    io.input(data, "the readings").input(scenario_path, plant ? "--from-plant" : "--scenario");
    if (plant) io.input(s.plant.model_path, "the scenario's MJCF model (plant.model)");
    io.input(plots.plot_script, "the plot script").output_folder(out, "--out").check();

    const KnuckleMaps m = knuckle_maps(s.finger);
    CalibrationData d;
    ProtocolResult pr;
    if (plant) {
      pr = run_calibration_protocol(s, protocol);
      d = pr.data;
      if (!out.empty()) d.source = out + "/data.csv";
    } else {
      d = read_calibration_csv(read_text_file(data, kMaxTableBytes, "a calibration CSV"), data);
      if (d.knuckles != m.knuckles())
        throw InputError(data, "line 1", "the table has " + std::to_string(d.knuckles) + " knuckle" +
                                             (d.knuckles == 1 ? "" : "s") + " (p1_psi … p" + std::to_string(d.knuckles) +
                                             "_psi) but the finger of " + scenario_path + " has " +
                                             std::to_string(m.knuckles()) + "; expected one column pair per knuckle "
                                             "(or --scenario with the finger measured)");
    }
    o.neutral_rad = m.neutral_rad;
    o.moment_arm_mm = m.moment_arm_mm;
    o.map = map == "linear" ? MapKind::linear : map == "table" ? MapKind::table : MapKind::automatic;
    o.baseline = baseline == "scenario"       ? Baseline::scenario
                 : baseline == "rest"         ? Baseline::rest
                 : baseline == "per_pressure" ? Baseline::per_pressure
                                              : Baseline::automatic;
    const Calibration c = calibrate(d, o);
    const std::string fragment = scenario_fragment(c);
    std::string report = "# knuckle calibrate\n\nθ0 and r of " + scenario_path + "; fragment.yaml at the end.\n\n";
    if (plant) report += protocol_report(s, pr, c) + "\n";
    report += calibration_report(c) + "\n## Scenario fragment\n\n```yaml\n" + fragment + "```\n";
    std::cout << report;
    if (out.empty()) return kExitOk;

    OutputFolder folder(out, kCalibrationFolderKind);
    folder.write("report.md", report);
    folder.write("fit.json", json_text(calibration_json(c)));
    folder.write("fragment.yaml", "# knuckle calibrate " + (plant ? "--from-plant " + from_plant : data) + "\n" + fragment);
    if (plant) folder.write("data.csv", calibration_csv(d));
    finish_folder(folder, plots);  // commits, then reports a plot that failed
    std::cout << "\nwrote " << out << "/: report.md, fit.json, fragment.yaml" << (plant ? ", data.csv" : "")
              << (plots.plot_script.empty() ? "" : ", fig4_calibration.png") << "\n";
    return kExitOk;
  }
};

}  // namespace

std::unique_ptr<Command> calibrate_command() { return std::make_unique<CalibrateCommand>(); }

}  // namespace knuckle::cli
