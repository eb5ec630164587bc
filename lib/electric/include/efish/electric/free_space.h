// The free-space correction table Ibar_inf(alpha) (paper fig. 12; docs/physics.md section 6): the
// robot undulating with the steady CPG gait of average curvature alpha in unbounded water (no
// tank, no objects), its electrode currents averaged over one period. In unbounded water the
// currents depend only on the body's shape, so the period is sampled uniformly in phase with the
// robot's pose fixed. The table is solved through the electric model a run senses with
// (Bem2dModel, or Bem3dModel in unbounded water), so that the correction subtracts what that
// model gives in open water.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "efish/control/cpg.h"
#include "efish/control/sensing.h"
#include "efish/electric/bem3d_model.h"
#include "efish/electric/meshing.h"

namespace efish::electric {

struct FreeSpaceOptions {
  control::GaitCommand gait;       ///< A, nu, k (alpha is swept)
  std::vector<double> alphas_deg;  ///< the grid (sorted)
  int samples_per_period = 40;     ///< even, so that alpha and -alpha sample mirror shapes
  ElectricMeshing meshing;         ///< the 2-D model's
  double conductivity_S_m = model::kWaterConductivity_S_m;
  double eta_m = kPaperEta_m;  ///< the 2-D model's
  /// The 3-D model's meshing and solver: the table is built in 3-D (amperes, no eta; the depth
  /// and the axis height play no part in unbounded water). Nothing: in 2-D.
  std::optional<Bem3dModel::Options> model_3d;
};

/// The electric model the table is solved with: the robot alone in unbounded water of the
/// options' conductivity, in 2-D (dense solves) or in 3-D (`model_3d`'s solver).
std::unique_ptr<ElectricModel> FreeSpaceModel(const model::RobotGeometry& geometry,
                                              const FreeSpaceOptions& options);

/// Steady CPG joint angles at phase phi (of joint 1): q_i = -alpha + A cos(phi - 2 pi k i / N).
std::array<double, 2> SteadyJoints(const control::GaitCommand& gait, double phi);

/// One line naming everything a table's values depend on (the robot's outline and electrodes, the
/// gait, the electric model and its mesh sizes, the water's conductivity, eta in 2-D), "built
/// for: ...". Written into
/// every table efish saves and compared when a scenario loads one.
inline constexpr std::string_view kRecipePrefix = "built for: ";
std::string FreeSpaceRecipe(const model::RobotGeometry& geometry, const FreeSpaceOptions& options);

/// Where two recipe lines differ, part by part (robot, electrodes, gait, mesh, water, eta):
/// "'theirs' where this run has 'ours'", comma-separated; empty when they are the same.
std::string FreeSpaceRecipeDifference(const std::string& theirs, const std::string& ours);

control::FreeSpaceTable BuildFreeSpaceTable(const model::RobotGeometry& geometry,
                                            const FreeSpaceOptions& options,
                                            const std::function<void(double)>& progress = {});

/// BuildFreeSpaceTable built once per process for each set of inputs (all of them, to the last
/// bit) and shared: the runs of a study that need the same table wait for the first to build it.
/// The values are BuildFreeSpaceTable's (the build is deterministic); `progress` hears the build
/// of the caller that builds it.
control::FreeSpaceTable SharedFreeSpaceTable(const model::RobotGeometry& geometry,
                                             const FreeSpaceOptions& options,
                                             const std::function<void(double)>& progress = {});

}  // namespace efish::electric
