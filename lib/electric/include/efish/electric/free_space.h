// The free-space correction table Ibar_inf(alpha) (paper fig. 12; docs/physics.md section 6): the
// robot undulating with the steady CPG gait of average curvature alpha in unbounded water (no
// tank, no objects), its electrode currents averaged over one period. In unbounded water the
// currents depend only on the body's shape, so the period is sampled uniformly in phase with the
// robot's pose fixed.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "efish/control/cpg.h"
#include "efish/control/sensing.h"
#include "efish/electric/meshing.h"

namespace efish {

struct FreeSpaceOptions {
  control::GaitCommand gait;       ///< A, nu, k (alpha is swept)
  std::vector<double> alphas_deg;  ///< the grid (sorted)
  int samples_per_period = 40;     ///< even, so that alpha and -alpha sample mirror shapes
  ElectricMeshing meshing;
  double conductivity_S_m = kWaterConductivity_S_m;
  double eta_m = kPaperEta_m;
};

/// Steady CPG joint angles at phase phi (of joint 1): q_i = -alpha + A cos(phi - 2 pi k i / N).
std::array<double, 2> SteadyJoints(const control::GaitCommand& gait, double phi);

/// One line naming everything a table's values depend on (the robot's outline and electrodes, the
/// gait, the robot's mesh size, the water's conductivity, eta), "built for: ...". Written into
/// every table efish saves and compared when a scenario loads one.
inline constexpr std::string_view kRecipePrefix = "built for: ";
std::string FreeSpaceRecipe(const RobotGeometry& geometry, const FreeSpaceOptions& options);

control::FreeSpaceTable BuildFreeSpaceTable(const RobotGeometry& geometry,
                                            const FreeSpaceOptions& options,
                                            const std::function<void(double)>& progress = {});

/// BuildFreeSpaceTable built once per process for each set of inputs (all of them, to the last
/// bit) and shared: the runs of a study that need the same table wait for the first to build it.
/// The values are BuildFreeSpaceTable's (the build is deterministic).
control::FreeSpaceTable SharedFreeSpaceTable(const RobotGeometry& geometry,
                                             const FreeSpaceOptions& options);

}  // namespace efish
