// Manufactured-solution study on the AmphiBot-in-rectangular-tank geometry: a harmonic
// u = Re f(z) (with a source inside the robot) is imposed as Dirichlet data on the electrode
// elements and as Neumann data elsewhere; the BEM must return u and du/dn (constant elements).
#pragma once

#include <vector>

#include "efish/bem/mesh.h"
#include "efish/validation/bem_convergence.h"

namespace efish::validation {

/// The robot-in-tank mesh used by the study, with the robot's elements about robot_h long
/// (tank elements 4x longer), and the electrodes' elements Dirichlet with the manufactured data.
bem::Mesh RobotInTankMesh(double robot_h, bool manufactured_data);

/// Runs the study at robot element sizes 0.4 m / n for n in `levels`.
CaseStudy RobotManufacturedStudy(const std::vector<int>& levels);

}  // namespace efish::validation
