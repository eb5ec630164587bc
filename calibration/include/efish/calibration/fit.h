// Calibration of the 2-D/3-D coefficient eta (and per-electrode amplifier gain, offset and
// contact resistance) against measured currents, with Ceres (docs/calibration.md):
//   I_meas = g_e * eta * I2D / (1 + c_e * eta * |I2D|) + o_e
// I2D = the 2-D BEM current per metre of depth of the measurement's configuration (solved once
// per configuration and cached), g_e gain, o_e offset [A], c_e contact term [1/A] (R_c / V).
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "efish/calibration/lab_data.h"
#include "efish/core/rules.h"
#include "efish/electric/meshing.h"
#include "efish/electric/robot3d.h"

namespace efish::calibration {

enum class Loss { kNone, kHuber, kCauchy };

/// What eta depends on (docs/calibration.md): one eta for every measurement; one per electrode;
/// or linear in the configuration's water depth, eta(d) = eta + slope * (d - d_ref) with d_ref the
/// mean depth of the configurations.
enum class EtaLaw { kOne, kPerElectrode, kLinearInDepth };
const char* ToString(EtaLaw law);  ///< one | per_electrode | linear_in_depth

/// The names of the calibration file's enumerations (its keys `loss` and `eta_law`).
const schema::EnumTable<Loss>& LossNames();
const schema::EnumTable<EtaLaw>& EtaLawNames();

struct CalibrationConfig {
  bool fit_eta = true, fit_gains = false, fit_offsets = false, fit_contact = false;
  Loss loss = Loss::kNone;
  double loss_scale = 2.0;  ///< in units of the residual's sigma
  double eta_initial_m = 0.01, eta_min_m = 1e-4, eta_max_m = 1.0;
  double relative_sigma = 0.01;  ///< sigma = this * |I| for rows without current_std
  double conductivity_S_m = model::kWaterConductivity_S_m;
  double scene_element_m = 0.02, robot_element_m = 0.006;  ///< BEM mesh of the configurations
  EtaLaw eta_law = EtaLaw::kOne;
  bool compare_eta_laws = true;  ///< score every law the data can identify (CompareEtaLaws)
  std::string source = "calibration options";  ///< named in errors (the file when loaded)

  /// The file's keys (docs/calibration.md), read by the scenario's schema reader.
  template <class V>
  void Visit(V& v) {
    v("fit_eta", fit_eta);
    v("fit_gains", fit_gains);
    v("fit_offsets", fit_offsets);
    v("fit_contact", fit_contact);
    v.Enum("loss", loss, LossNames());
    v("loss_scale", loss_scale, schema::Positive());
    v("eta_initial_m", eta_initial_m, schema::Positive());
    v("eta_min_m", eta_min_m, schema::Positive());
    v("eta_max_m", eta_max_m, schema::Positive());
    v("relative_sigma", relative_sigma, schema::Positive());
    v("conductivity_S_m", conductivity_S_m, schema::Positive());
    v("scene_element_m", scene_element_m, schema::Positive());
    v("robot_element_m", robot_element_m, schema::Positive());
    v.Enum("eta_law", eta_law, EtaLawNames());
    v("compare_eta_laws", compare_eta_laws);
  }

  /// Reads calib.yaml (keys as above, see docs); unknown keys are errors.
  static CalibrationConfig Load(const std::filesystem::path& path);
  /// The same from text (`source` names it in messages).
  static CalibrationConfig Parse(const std::string& text, const std::string& source);
  /// Every key with its value, defaults included (`efish calibrate --check`).
  std::string ToYaml() const;
};

struct ParameterEstimate {
  std::string name;
  double value = 0, std_error = 0;
  bool fitted = false;
};

struct CalibrationResult {
  /// The law's eta parameters (one: eta_m; per_electrode: eta_e1_m..eta_e5_m; linear_in_depth:
  /// eta_m at the reference depth, eta_depth_slope), then gain_e1..5, offset_e1..5_A,
  /// contact_e1..5_per_A.
  std::vector<ParameterEstimate> parameters;
  EtaLaw law = EtaLaw::kOne;
  /// The one eta (per_electrode: the mean of the five; linear_in_depth: eta at depth_ref_m).
  double eta_m = 0, eta_std_error_m = 0;
  std::array<double, 5> eta_per_electrode_m{};  ///< per_electrode (the others: eta_m each)
  double eta_depth_slope = 0, depth_ref_m = 0;  ///< linear_in_depth
  std::array<double, 5> gain{1, 1, 1, 1, 1}, offset_A{}, contact_per_A{};
  double reduced_chi2 = 0;
  int iterations = 0;
  bool converged = false;
  /// Free etas that ended on a bound ("eta_m = eta_max_m"): the bound, not the data, holds them.
  std::vector<std::string> on_bound;
  /// Why the fit cannot be used (empty: it can): Ceres found no usable solution or did not
  /// converge, the cost is not finite, or the free parameters' covariance cannot be computed
  /// (the data does not determine them). `efish calibrate` writes the report and exits 2.
  std::string failure;
  std::vector<double> model_A, residual_sigma;  ///< per measurement
  std::array<double, 5> rms_relative_error{};   ///< per electrode
  double within_10_percent = 0;                 ///< fraction of measurements within 10 %
  double chi2 = 0;                              ///< sum of squared residuals in sigmas
  int free_parameters = 0;

  const ParameterEstimate& Parameter(const std::string& name) const;  ///< throws if absent
  /// The eta this result gives a measurement on electrode e (0..4) of configuration c.
  double EtaOf(const Configuration& c, int e) const;
  /// The model current [A] of electrode e of configuration c whose 2-D current is I2D [A/m].
  double ModelCurrent(const Configuration& c, int e, double I2D) const;
};

/// How well the fitted model reproduces the currents' changes caused by the objects, the signal
/// the sense uses: each configuration with an object against its reference, the configuration
/// without one that is otherwise the same (tank, pose, joints, potentials, depth, height).
/// Per electrode: dI/I measured and modelled (the model's I(object) / I(reference) - 1).
struct ObjectChanges {
  std::array<int, 5> pairs{};
  std::array<double, 5> measured_rms{};  ///< rms of the measured dI/I
  std::array<double, 5> error_rms{};     ///< rms of (modelled - measured) dI/I
  /// Least-squares slope of modelled on measured dI/I (1: the right size; 2: twice too large).
  std::array<double, 5> slope{};
  int Total() const { return pairs[0] + pairs[1] + pairs[2] + pairs[3] + pairs[4]; }
};
ObjectChanges CompareObjectChanges(const CalibrationResult& r, const LabData& data);

/// One law's score on the data: information criteria of the full fit and the error of
/// predicting each configuration from a fit on all the others (leave one configuration out).
struct EtaLawScore {
  EtaLaw law = EtaLaw::kOne;
  bool identifiable = false;  ///< false: the data cannot fit this law (`note` says why)
  std::string note;
  int parameters = 0, measurements = 0;
  double eta_m = 0, chi2 = 0;
  /// AIC = chi2 + 2p and BIC = chi2 + p ln n when every row gives current_std (chi2 is then
  /// -2 ln L up to a constant); otherwise the unknown common sigma is profiled out:
  /// n ln(chi2 / n) + 2p (BIC: p ln n).
  double aic = 0, bic = 0;
  double held_out_rms = 0;  ///< rms relative error of the held-out predictions
  double held_out_se = 0;   ///< its standard error (from the spread over the folds)
  int folds = 0;            ///< configurations predicted (those whose training set fits the law)
};

/// Hooks of a long calibration. `stop` is asked before each configuration's solve and between
/// the phases (true: end early, Calibration::interrupted); `progress(done, total)` after each
/// solve (called from one thread at a time). Both may be empty.
struct CalibrationHooks {
  std::function<bool()> stop;
  std::function<void(int, int)> progress;
};

/// The 2-D currents (per metre of depth, eta = 1) of every configuration: [config][electrode].
/// With hooks.stop, the configurations not solved when it said stop are NaN.
std::vector<std::array<double, 5>> SolveConfigurations(const LabData& data,
                                                       const CalibrationConfig& config,
                                                       const CalibrationHooks& hooks = {});

/// Fits config.eta_law and the free sensor parameters. A law the data cannot identify (a law in
/// depth on one depth) or that is not separable from the free parameters (per-electrode eta with
/// per-electrode gains) is an InputError naming `eta_law`.
CalibrationResult Fit(const LabData& data, const std::vector<std::array<double, 5>>& I2D,
                      const CalibrationConfig& config);

/// Every law, each with the config's other settings: its full fit's AIC/BIC and its
/// leave-one-configuration-out prediction error. Laws the data cannot identify are listed with
/// identifiable = false.
std::vector<EtaLawScore> CompareEtaLaws(const LabData& data,
                                        const std::vector<std::array<double, 5>>& I2D,
                                        const CalibrationConfig& config);
/// The simplest identifiable law (fewest free parameters) whose held-out error is within one
/// standard error of the smallest (the one-standard-error rule of cross-validation).
EtaLaw PreferredLaw(const std::vector<EtaLawScore>& scores);

/// A whole calibration as `efish calibrate` runs it: the 2-D solves, the fit and (with
/// config.compare_eta_laws) the laws' scores.
struct Calibration {
  CalibrationResult result;
  std::vector<EtaLawScore> laws;
  /// Stopped by hooks.stop: during the solves (no fit: `result` is empty) or after the fit
  /// (no laws' scores).
  bool interrupted = false;
  bool fitted = false;
  int configurations_solved = 0;
  std::vector<std::array<double, 5>> currents_2d;  ///< per configuration, NaN if not solved
};
Calibration Calibrate(const LabData& data, const CalibrationConfig& config,
                      const CalibrationHooks& hooks = {});
/// The refusals a calibration can make before any solve (Calibrate makes them first): nothing
/// free, parameters that are not separable, a law the data cannot identify. InputError.
void CheckCalibration(const LabData& data, const CalibrationConfig& config);

nlohmann::json ToJson(const CalibrationResult& r, const LabData& data,
                      const std::vector<EtaLawScore>& laws = {});
std::string ToMarkdown(const CalibrationResult& r, const LabData& data,
                       const std::vector<EtaLawScore>& laws = {});

/// How a synthetic lab differs from what its data file says (and so from what the fit is told):
/// the water's conductivity, each electrode's potential and its place along the body. The data
/// file keeps the nominal values (docs/calibration.md "A lab the fit does not know").
struct LabDeviation {
  double conductivity_scale = 1.0;              ///< the lab's conductivity / the config's
  std::array<double, 5> potential_offsets_V{};  ///< added to e1..e5's nominal potentials
  std::array<double, 5> electrode_shifts_m{};   ///< added to e1..e5's arclength (backwards)
  bool Any() const;
  nlohmann::json ToJson() const;
  /// A draw: conductivity within +-5 %, potentials within +-0.1 V (2 % of the 5 V drive),
  /// electrodes within +-2 mm along the body, uniform, from `seed`.
  static LabDeviation Draw(unsigned seed);
};

/// The same configurations solved by the 3-D model (docs/bem3d.md), in amperes: the tank a box of
/// each configuration's water depth, the robot's axis at its height (default half way up), the
/// object a column through the water column or a sphere; the lab as `lab` makes it.
std::vector<std::array<double, 5>> SolveConfigurations3d(const LabData& data,
                                                         const CalibrationConfig& config,
                                                         const electric::Meshing3& meshing,
                                                         const LabDeviation& lab = {});

/// A synthetic data set in the lab format from the model: a circular object (insulating) scanned
/// at `configs` positions around the robot's head in a 2 m x 1.5 m tank, currents
/// eta * gain * I2D with relative Gaussian noise and a fraction of gross outliers (x 1.5).
struct SynthesisOptions {
  int configs = 24;
  double eta_m = electric::kPaperEta_m;
  std::array<double, 5> gains = {1, 1, 1, 1, 1};
  double noise = 0.01, outliers = 0.0;
  unsigned seed = 1;
  bool write_std = true;
  /// The currents from the 3-D model (amperes, no eta: `eta_m` is not used) instead of
  /// eta * I2D, so that the 2-D calibration fits data it did not make.
  bool model_3d = false;
  std::vector<double> depths_m = {0.3};  ///< configuration k at depths_m[k % size] (3-D only)
  electric::Meshing3 meshing_3d;
  LabDeviation lab;  ///< 3-D only: the lab's own conductivity, potentials, electrode places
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
