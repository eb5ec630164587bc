// Calibration of the 2-D/3-D coefficient eta (and per-electrode amplifier gain, offset and
// contact resistance) against measured currents, with Ceres (docs/calibration.md):
//   I_meas = g_e * eta * I2D / (1 + c_e * eta * |I2D|) + o_e
// I2D = the 2-D BEM current per metre of depth of the measurement's configuration (solved once
// per configuration and cached), g_e gain, o_e offset [A], c_e contact term [1/A] (R_c / V).
#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "efish/calibration/lab_data.h"
#include "efish/electric/meshing.h"
#include "efish/electric/robot3d.h"

namespace efish::calibration {

enum class Loss { kNone, kHuber, kCauchy };

struct CalibrationConfig {
  bool fit_eta = true, fit_gains = false, fit_offsets = false, fit_contact = false;
  Loss loss = Loss::kNone;
  double loss_scale = 2.0;  ///< in units of the residual's sigma
  double eta_initial_m = 0.01, eta_min_m = 1e-4, eta_max_m = 1.0;
  double relative_sigma = 0.01;  ///< sigma = this * |I| for rows without current_std
  double conductivity_S_m = kWaterConductivity_S_m;
  double scene_element_m = 0.02, robot_element_m = 0.006;  ///< BEM mesh of the configurations

  /// Reads calib.yaml (keys as above, see docs); unknown keys are errors.
  static CalibrationConfig Load(const std::filesystem::path& path);
};

struct ParameterEstimate {
  std::string name;
  double value = 0, std_error = 0;
  bool fitted = false;
};

struct CalibrationResult {
  std::vector<ParameterEstimate> parameters;  ///< eta, g1..g5, o1..o5, c1..c5
  double eta_m = 0, eta_std_error_m = 0;
  double reduced_chi2 = 0;
  int iterations = 0;
  bool converged = false;
  std::vector<double> model_A, residual_sigma;  ///< per measurement
  std::array<double, 5> rms_relative_error{};   ///< per electrode
  double within_10_percent = 0;                 ///< fraction of measurements within 10 %
};

/// The 2-D currents (per metre of depth, eta = 1) of every configuration: [config][electrode].
std::vector<std::array<double, 5>> SolveConfigurations(const LabData& data,
                                                       const CalibrationConfig& config);

CalibrationResult Fit(const LabData& data, const std::vector<std::array<double, 5>>& I2D,
                      const CalibrationConfig& config);

nlohmann::json ToJson(const CalibrationResult& r, const LabData& data);
std::string ToMarkdown(const CalibrationResult& r, const LabData& data);

/// The same configurations solved by the 3-D model (docs/bem3d.md), in amperes: the tank a box of
/// each configuration's water depth, the robot's axis at its height (default half way up), the
/// object a column through the water column or a sphere.
std::vector<std::array<double, 5>> SolveConfigurations3d(const LabData& data,
                                                         const CalibrationConfig& config,
                                                         const Meshing3& meshing);

/// A synthetic data set in the lab format from the model: a circular object (insulating) scanned
/// at `configs` positions around the robot's head in a 2 m x 1.5 m tank, currents
/// eta * gain * I2D with relative Gaussian noise and a fraction of gross outliers (x 1.5).
struct SynthesisOptions {
  int configs = 24;
  double eta_m = kPaperEta_m;
  std::array<double, 5> gains = {1, 1, 1, 1, 1};
  double noise = 0.01, outliers = 0.0;
  unsigned seed = 1;
  bool write_std = true;
  /// The currents from the 3-D model (amperes, no eta: `eta_m` is not used) instead of
  /// eta * I2D, so that the 2-D calibration fits data it did not make.
  bool model_3d = false;
  double depth_m = 0.3;
  Meshing3 meshing_3d;
};
LabData Synthesize(const SynthesisOptions& options, const CalibrationConfig& config,
                   std::vector<std::array<double, 5>>* I2D_out = nullptr);

/// Replaces the measured currents by a new noise draw around the same model (for repeated
/// experiments on fixed geometry).
void Redraw(LabData& data, const std::vector<std::array<double, 5>>& I2D,
            const SynthesisOptions& options);
/// The same around given model currents in amperes (gains applied, no eta).
void RedrawAround(LabData& data, const std::vector<std::array<double, 5>>& currents_A,
                  const SynthesisOptions& options);

}  // namespace efish::calibration
