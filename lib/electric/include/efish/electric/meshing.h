// The BEM meshes of the 2-D electric model: the fixed scene (tank, objects, free-standing
// electrodes) and the robot at a given pose and joint angles, with its electrodes as Dirichlet
// elements (docs/bem.md).
#pragma once

#include <array>
#include <string>

#include "efish/bem/mesh.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish {

/// Element sizes of the 2-D electric model.
struct ElectricMeshing {
  double scene_element_m = 0.01;   ///< tank walls and objects
  double robot_element_m = 0.004;  ///< robot skin (electrodes graded at their edges)
};

/// Tank + objects + free-standing electrodes (the part that never moves). The free-standing
/// electrodes get ids after the robot's five (5, 6, ...). Throws InputError for bad geometry.
bem::Mesh BuildSceneMesh(const Scene& scene, const ElectricMeshing& meshing);

/// The robot's contour: skin Neumann (insulating), electrode i Dirichlet at its potential.
bem::Mesh BuildRobotMesh(const RobotGeometry& geometry, const Pose2& nose,
                         const std::array<double, 2>& joints, const ElectricMeshing& meshing);

/// Checks scene + robot together (closed, simple, inside the tank, not overlapping): throws
/// InputError naming the offending bodies.
void ValidateElectricScene(const bem::Mesh& scene, const bem::Mesh& robot);

/// Electrode names e1..e5 in the order of RobotGeometry::electrodes.
std::string ElectrodeName(int index);

}  // namespace efish
