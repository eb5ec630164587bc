// The 3-D robot for the 3-D BEM (docs/bem3d.md): the 2-D outline of the Electro-AmphiBot at a
// pose, extruded over the body's height about its axis height, closed by flat top and bottom
// caps. Each electrode is the patch of its outline piece between -size/2 and +size/2 about the
// axis (15 mm x 15 mm for the default electrodes), on mesh edges; the rest is insulating skin.
#pragma once

#include <array>

#include "efish/bem3d/mesh.h"
#include "efish/model/robot_geometry.h"

namespace efish {

/// Element sizes of the 3-D model.
struct Meshing3 {
  double robot_element_m = 0.008;      ///< along the skin and up its side
  double tank_element_m = 0.12;        ///< the tank far from the robot
  double tank_focus_element_m = 0.03;  ///< the tank nearest the robot (grading toward it)
  double object_element_m = 0.01;      ///< on the objects and free-standing electrodes
};

/// The robot's closed surface: electrode i Dirichlet at its potential with id i, skin Neumann.
bem3d::Mesh BuildRobotMesh3(const RobotGeometry& geometry, const Pose2& nose,
                            const std::array<double, 2>& joints, double axis_height_m,
                            const Meshing3& meshing);

}  // namespace efish
