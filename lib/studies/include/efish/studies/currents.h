// The electric problem of a scenario as `efish currents` solves it: the robot at its start pose
// and joint angles (if present), the tank, the objects and the free-standing electrodes, with the
// scenario's model (2-D or 3-D) on the dense reference path.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "efish/electric/electric_model.h"
#include "efish/scenario/scenario.h"

namespace efish::studies {

struct CurrentsSolve {
  std::unique_ptr<electric::ElectricModel> model;  ///< holds the solve (for the field and the mesh)
  /// {"currents_A": {name: I}, "conservation_residual_A", "conservation_residual_relative",
  ///  "elements", "eta_m" (2-D) or "model": "3d" with "current_error_estimate_relative" (the
  ///  largest current's error from a second solve at twice the accuracy, relative to the
  ///  largest current) and "current_error_estimate_elements" (that mesh's), "conductivity_S_m"}
  nlohmann::json report;
};

/// The 3-D error estimate's second mesh: the scenario at twice electric.mesh_3d.accuracy (kept
/// below 1; element sizes sqrt(2) larger), and Richardson at the currents' order 2, which turns
/// a difference between the two solves into the estimate. `efish currents` and `efish eta` both
/// use it.
struct EstimateMesh {
  scenario::Scenario scenario;                ///< at accuracy A
  double run_accuracy = 0.0, accuracy = 0.0;  ///< a, A
  /// difference a / (A - a)
  double Estimate(double difference) const {
    return difference * run_accuracy / (accuracy - run_accuracy);
  }
};
EstimateMesh EstimateMeshOf(const scenario::Scenario& s);

/// Told after each solve (3-D: the run's, then the error estimate's): a line for the user.
using CurrentsProgress = std::function<void(const std::string&)>;

/// Throws InputError (naming `source`) when there is no electrode or the robot does not fit.
CurrentsSolve SolveCurrents(const scenario::Scenario& s, const std::string& source,
                            const CurrentsProgress& progress = {});

}  // namespace efish::studies
