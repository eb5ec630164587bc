// eta from the 3-D model (docs/eta.md): the 2-D model gives currents per metre of depth, the 3-D
// model amperes; eta [m] is the length that maps the first onto the second. `MeasureEta` solves
// a scenario's robot at its start pose in both; `RunEtaStudy` measures how eta depends on the
// water depth, the robot's height above the floor, its joint angles and the distance to a wall,
// and how well the 2-D model reproduces the relative current changes caused by objects and walls.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "efish/scenario/scenario.h"

namespace efish::studies {

/// One eta for the robot's five electrodes.
struct EtaFit {
  double eta_m = 0.0;                       ///< least squares: min sum (eta I2 - I3)^2
  std::vector<double> per_electrode_m;      ///< I3 / I2, electrode by electrode
  std::vector<double> currents_2d_A_per_m;  ///< the 2-D model with eta = 1 m
  std::vector<double> currents_3d_A;        ///< the 3-D model
  double misfit_relative = 0.0;             ///< rms(eta I2 - I3) / rms(I3)
  int elements_2d = 0, elements_3d = 0;
  /// The 3-D mesh's share of eta's error: |eta - eta at twice the accuracy| a / (A - a).
  double uncertainty_m = 0.0;
  int uncertainty_elements_3d = 0;  ///< that second mesh's triangles
  double neutral_m = 0.0;           ///< eta of the straight robot at the tank's centre, no objects
};

/// The least-squares eta of currents per metre `i2` onto amperes `i3` (same electrodes).
EtaFit FitEta(const std::vector<double>& i2, const std::vector<double>& i3);

/// Solves the scenario's robot at its start pose with both models (its electric.model is
/// ignored), the 3-D one again at twice the accuracy (the uncertainty), and both at the neutral
/// pose. Its bodies must have a 2-D counterpart (circle columns); throws InputError naming
/// the key otherwise.
EtaFit MeasureEta(const scenario::Scenario& scenario);

nlohmann::json ToJson(const EtaFit& fit);
/// A readable report of the fit, with the paper's 16.5 mm beside it.
std::string ToMarkdown(const EtaFit& fit, const std::string& scenario_name);

struct EtaStudyOptions {
  bool quick = false;  ///< fewer values per factor (a smoke run)
  bool progress = true;
};

/// The study: writes DIR/eta_study.json and DIR/eta_study.md; returns the JSON.
nlohmann::json RunEtaStudy(const scenario::Scenario& base, const std::filesystem::path& out,
                           const EtaStudyOptions& options = {});

}  // namespace efish::studies
