// Convergence of the 3-D BEM against analytic sphere and spheroid solutions (docs/bem3d.md,
// docs/physics.md section 8): each case is solved on ring meshes of increasing refinement; errors
// and observed orders go into the same report schema as the 2-D study.
#pragma once

#include <vector>

#include "efish/validation/bem_convergence.h"

namespace efish::validation {

struct Bem3dConvergenceOptions {
  std::vector<int> rings = {8, 16, 32};  ///< latitude intervals pole to pole, per level
  /// The manufactured cases (the robot in a box tank, a column in a box tank): every element
  /// size times these, per level.
  std::vector<double> scales = {1.0, 2.0 / 3.0, 0.5};
  bool include_manufactured = true;
  /// The robot with hemispherical electrodes, manufactured too (long: ~2 min).
  bool include_hemisphere_robot = true;
  bool include_analytic = true;  ///< the sphere and spheroid cases
  /// Each selected case also on the compressed solve (named *_compressed; the hemisphere robot
  /// on the dense path only).
  bool include_compressed = true;
};

std::vector<CaseStudy> RunBem3dConvergence(const Bem3dConvergenceOptions& options = {});

/// The current between two equal spheres (radius a, centres d apart) at +V and -V in unbounded
/// water of conductivity gamma, from the bispherical series of the capacitance coefficients.
double TwoSpheresCurrent(double a, double d, double V, double gamma);

/// The depolarisation factor of a prolate spheroid (semi-axes a > b = c) along its long axis.
double ProlateDepolarisation(double a, double b);

}  // namespace efish::validation
