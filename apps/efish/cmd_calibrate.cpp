#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "commands.h"
#include "efish/calibration/fit.h"
#include "efish/core/error.h"
#include "efish/core/io.h"
#include "efish/core/progress.h"
#include "efish/core/stop_signals.h"
#include "plots.h"

namespace efish::cli {

namespace {
std::string Format(const char* fmt, double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, x);
  return buf;
}

// The files `efish calibrate` writes in --out (a reused folder loses an earlier run's).
void PrepareCalibrationFolder(const std::filesystem::path& out) {
  PrepareOutputFolder(out, {"calibration.json", "calibration.md", "measured_vs_fitted.png",
                            "residuals_vs_distance.png"});
}

// An interrupted calibration: what was computed (the 2-D solves so far, the fit if it was
// made), marked so, then the Interrupted that makes the CLI exit 128 + signal.
[[noreturn]] void WriteInterrupted(const std::filesystem::path& out,
                                   const calibration::LabData& data,
                                   const calibration::Calibration& c, int signal) {
  const std::string reason = std::string("interrupted (") + StopSignals::Name(signal) + ")";
  const int total = static_cast<int>(data.configurations.size());
  nlohmann::json j = c.fitted ? calibration::ToJson(c.result, data) : nlohmann::json::object();
  j["end_reason"] = reason;
  j["fitted"] = c.fitted;
  j["configurations_solved"] = c.configurations_solved;
  j["configurations_total"] = total;
  nlohmann::json solves = nlohmann::json::array();
  for (int k = 0; k < total; ++k) {
    nlohmann::json I = nullptr;
    if (!std::isnan(c.currents_2d[k][0])) I = c.currents_2d[k];
    solves.push_back({{"config", data.configurations[k].id}, {"currents_2d_A_per_m", I}});
  }
  j["solves_2d"] = solves;
  WriteJson(out / "calibration.json", j);
  WriteFileAtomic(out / "calibration.md",
                  "# Calibration: " + reason + "\n\n" + std::to_string(c.configurations_solved) +
                      " of " + std::to_string(total) + " configurations solved in 2-D; " +
                      (c.fitted ? "the fit was made (calibration.json), the eta laws were not "
                                  "compared.\n"
                                : "no fit was made. The solved currents (per metre, eta = 1) "
                                  "are in calibration.json.\n"));
  throw Interrupted(signal, std::string("interrupted by ") + StopSignals::Name(signal) + " after " +
                                std::to_string(c.configurations_solved) + " of " +
                                std::to_string(total) + " 2-D solves" +
                                (c.fitted ? " and the fit" : "") + "; the outputs so far are in " +
                                out.string());
}
}  // namespace

void AddCalibrate(CLI::App& app) {
  struct Args {
    std::string data, config, out = "out/calibration";
    bool synthesize = false, no_plot = false, lab_error = false, check_only = false;
    std::string model = "2d";
    calibration::SynthesisOptions synth;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand(
      "calibrate",
      "Fit eta (and per-electrode gain, offset, contact resistance) to measured currents "
      "with Ceres; or --synthesize a data set in the lab format");
  cmd->add_option("data", args->data,
                  "Lab data CSV (docs/calibration.md); with --synthesize: the file to write");
  cmd->add_option("--config", args->config,
                  "Calibration options (YAML): free parameters, loss, bounds, mesh");
  cmd->add_option("--out", args->out, "Output folder (calibration.json, calibration.md, PNGs)")
      ->capture_default_str();
  cmd->add_flag("--no-plot", args->no_plot, "Do not draw the PNG figures");
  cmd->add_flag("--check", args->check_only,
                "Only validate the options (--config) and the data file, and print the options "
                "resolved (all defaults visible)");
  cmd->add_flag("--synthesize", args->synthesize,
                "Write a synthetic data set to DATA instead of fitting");
  cmd->add_option("--eta", args->synth.eta_m, "synthesis: eta [m]")->capture_default_str();
  cmd->add_option("--noise", args->synth.noise, "synthesis: relative noise (std)")
      ->capture_default_str();
  cmd->add_option("--outliers", args->synth.outliers,
                  "synthesis: fraction of gross outliers (x 1.5)")
      ->capture_default_str();
  cmd->add_option("--configs", args->synth.configs, "synthesis: configurations (object positions)")
      ->capture_default_str();
  cmd->add_option("--seed", args->synth.seed, "synthesis: random seed")->capture_default_str();
  cmd->add_option("--model", args->model,
                  "synthesis: the model that makes the data: 2d (eta * the 2-D currents) or 3d "
                  "(the 3-D model's amperes, in a tank of --depth; then --eta is not used)")
      ->check(CLI::IsMember({"2d", "3d"}))
      ->capture_default_str();
  CLI::Option* depth =
      cmd->add_option("--depth", args->synth.depths_m,
                      "synthesis with --model 3d: water depth [m]; several (0.1,0.3): the "
                      "configurations take them in turn")
          ->delimiter(',')
          ->capture_default_str();  // checked below, with NaN
  cmd->add_flag("--lab-error", args->lab_error,
                "synthesis with --model 3d: a lab that differs from what its data file says (the "
                "fit is not told): conductivity within 5 %, potentials within 0.1 V, electrodes "
                "within 2 mm along the body, drawn from --seed; written to DATA's stem + "
                ".deviation.json");
  cmd->callback([args, depth] {
    if (args->check_only) {
      if (args->synthesize) throw InputError("calibrate --check: not with --synthesize");
      const calibration::CalibrationConfig cfg =
          args->config.empty() ? calibration::CalibrationConfig{}
                               : calibration::CalibrationConfig::Load(args->config);
      // The data file, when given, is refused here as the fit would refuse it.
      if (!args->data.empty()) calibration::LoadLabData(args->data);
      std::fputs(cfg.ToYaml().c_str(), stdout);
      return;
    }
    if (args->data.empty())
      throw InputError("calibrate: give the data file (or the file to write with --synthesize)");
    const calibration::CalibrationConfig cfg =
        args->config.empty() ? calibration::CalibrationConfig{}
                             : calibration::CalibrationConfig::Load(args->config);
    if (args->synthesize) {
      if (args->synth.configs < 1 || args->synth.noise < 0 || args->synth.outliers < 0 ||
          args->synth.outliers > 1 || !(args->synth.eta_m > 0)) {
        throw InputError(
            "calibrate --synthesize: need configs >= 1, noise >= 0, outliers in [0, 1], eta > 0");
      }
      for (double d : args->synth.depths_m) {
        if (!(d > 0))  // NaN passes CLI11's range check
          throw InputError("calibrate --depth: expected positive water depths [m]");
      }
      args->synth.model_3d = args->model == "3d";
      if (depth->count() > 0 && !args->synth.model_3d)
        throw InputError(
            "calibrate --depth: the water's depth is --model 3d's (the 2-D model's currents are "
            "per metre of depth: it has no depth to set): add --model 3d, or leave --depth out");
      if (args->lab_error && !args->synth.model_3d)
        throw InputError(
            "calibrate --lab-error: the lab's own deviations are --model 3d's (with the 2-D "
            "model the data would be the fit's own): add --model 3d");
      std::filesystem::path deviation_file;
      if (args->lab_error) {
        args->synth.lab = calibration::LabDeviation::Draw(args->synth.seed);
        deviation_file = std::filesystem::path(args->data).replace_extension(".deviation.json");
      }
      const auto data = calibration::Synthesize(args->synth, cfg);
      calibration::SaveLabData(data, args->data);
      if (!deviation_file.empty()) {
        WriteJson(deviation_file, args->synth.lab.ToJson());
        std::printf("the lab's deviations from %s (the fit is not told): %s\n", args->data.c_str(),
                    deviation_file.c_str());
      }
      if (args->synth.model_3d) {
        std::string depths;
        for (double d : args->synth.depths_m)
          depths += (depths.empty() ? "" : ", ") + Format("%g", d);
        std::printf(
            "synthetic lab data: %zu measurements in %s (3-D model, depth %s m, noise %g, "
            "outliers %g)\n",
            data.measurements.size(), args->data.c_str(), depths.c_str(), args->synth.noise,
            args->synth.outliers);
      } else {
        std::printf(
            "synthetic lab data: %zu measurements in %s (eta = %g m, noise %g, outliers %g)\n",
            data.measurements.size(), args->data.c_str(), args->synth.eta_m, args->synth.noise,
            args->synth.outliers);
      }
      return;
    }
    const auto data = calibration::LoadLabData(args->data);
    calibration::CheckCalibration(data, cfg);  // a refused fit writes nothing
    const std::filesystem::path out(args->out);
    PrepareCalibrationFolder(out);  // an unwritable --out is found before the solves
    const StopSignals signals;      // Ctrl-C / SIGTERM: stop, write what was computed
    Progress progress("efish calibrate: 2-D solves", data.configurations.size());
    calibration::CalibrationHooks hooks;
    hooks.stop = [] { return StopSignals::Caught() != 0; };
    hooks.progress = [&](int done, int) { progress.Update(done); };
    const calibration::Calibration calibration = calibration::Calibrate(data, cfg, hooks);
    progress.Finish();
    if (calibration.interrupted) {
      WriteInterrupted(out, data, calibration, StopSignals::Caught());
      return;
    }
    const calibration::CalibrationResult& r = calibration.result;
    const std::vector<calibration::EtaLawScore>& laws = calibration.laws;
    WriteJson(out / "calibration.json", calibration::ToJson(r, data, laws));
    WriteFileAtomic(out / "calibration.md", calibration::ToMarkdown(r, data, laws));
    if (!r.failure.empty()) {  // no estimate to print or plot
      std::fprintf(stderr, "efish: calibrate: the fit failed: %s (the report in %s says so)\n",
                   r.failure.c_str(), (out / "calibration.md").c_str());
      ExitStatus() = 2;
      return;
    }
    using calibration::EtaLaw;
    if (r.law == EtaLaw::kPerElectrode) {
      std::printf("eta per electrode = %.5g, %.5g, %.5g, %.5g, %.5g m (mean %.6g m +- %.2g)",
                  r.eta_per_electrode_m[0], r.eta_per_electrode_m[1], r.eta_per_electrode_m[2],
                  r.eta_per_electrode_m[3], r.eta_per_electrode_m[4], r.eta_m, r.eta_std_error_m);
    } else if (r.law == EtaLaw::kLinearInDepth) {
      std::printf("eta = %.6g m +- %.2g at depth %.4g m, slope %.4g per m of depth", r.eta_m,
                  r.eta_std_error_m, r.depth_ref_m, r.eta_depth_slope);
    } else {
      std::printf("eta = %.6g m +- %.2g (1 s.e.)", r.eta_m, r.eta_std_error_m);
    }
    std::printf(", %.1f %% of %zu measurements within 10 %%; report in %s\n",
                100 * r.within_10_percent, data.measurements.size(),
                (out / "calibration.md").c_str());
    for (const std::string& b : r.on_bound) {
      std::fprintf(stderr,
                   "efish: calibrate: %s: the fit ended on the bound, which holds it there, not "
                   "the data (widen eta_min_m / eta_max_m in the calibration file)\n",
                   b.c_str());
      ExitStatus() = 2;
    }
    if (!laws.empty()) {
      std::string line;
      for (const auto& s : laws) {
        line += std::string(line.empty() ? "" : ", ") + calibration::ToString(s.law) + " " +
                (s.identifiable && s.folds > 0 ? Format("%.3g %%", 100 * s.held_out_rms) : "n/a");
      }
      std::printf("eta laws, held-out rms error: %s; preferred: %s\n", line.c_str(),
                  calibration::ToString(calibration::PreferredLaw(laws)));
    }
    if (!args->no_plot)
      RunPlotScript("plot_calibration.py", {(out / "calibration.json").string(), out.string()});
  });
}

}  // namespace efish::cli
