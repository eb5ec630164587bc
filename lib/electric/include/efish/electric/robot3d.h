// The 3-D robot for the 3-D BEM (docs/bem3d.md): the 2-D outline of the Electro-AmphiBot at a
// pose, extruded over the body's height about its axis height, the head's and the modules' top
// and bottom edges rounded by quarter circles of RobotGeometry::edge_radius_m (the fin's square),
// closed by flat top and bottom caps. Each electrode is a hemisphere of its size as diameter
// standing on the skin at the axis height (the paper's electrodes: 15 mm), its rim on mesh edges;
// or, for comparison, the flat patch of its outline piece between -size/2 and +size/2 about the
// axis. The rest is insulating skin.
#pragma once

#include <array>
#include <vector>

#include "efish/bem3d/mesh.h"
#include "efish/model/robot_geometry.h"

namespace efish::electric {

enum class ElectrodeShape3 {
  kHemisphere,  ///< a hemisphere of diameter size_m on the skin (the Electro-AmphiBot's)
  kPatch,       ///< the skin's square of side size_m
};

/// Element sizes of the 3-D model.
struct Meshing3 {
  ElectrodeShape3 electrodes = ElectrodeShape3::kHemisphere;
  double robot_element_m = 0.008;  ///< along the skin and up its side
  /// On the hemispherical electrodes and the skin next to them: the dome has
  /// ceil((pi/2) a / this) rings from rim to pole (3 for the default 7.5 mm radius).
  double electrode_element_m = 0.004;
  double tank_element_m = 0.12;        ///< the tank far from the robot
  double tank_focus_element_m = 0.03;  ///< the tank nearest the robot (grading toward it)
  double object_element_m = 0.01;      ///< on the objects and free-standing electrodes
  /// The currents' relative accuracy that curved surfaces are meshed for: a sphere gets at least
  /// bem3d::RingsForAccuracy rings, a hemispherical electrode's dome half as many (rounded up)
  /// whatever the element sizes (docs/bem3d.md "Meshes for an accuracy"). 0: the sizes alone (a
  /// sphere at least 4 rings). Scenarios set it (electric.mesh_3d.accuracy, default 0.01).
  double accuracy = 0.0;
};

/// The robot's closed surface: electrode i Dirichlet at its potential with id i, skin Neumann.
bem3d::Mesh BuildRobotMesh3(const model::RobotGeometry& geometry, const Pose2& nose,
                            const std::array<double, 2>& joints, double axis_height_m,
                            const Meshing3& meshing);

/// The hemispherical electrodes' sections at the axis height: half circles of their radius
/// standing on the skin (polylines from skin to skin), for overlap checks in the plane.
std::array<std::vector<Vec2>, 5> HemisphereSections(const model::RobotGeometry& geometry,
                                                    const Pose2& nose,
                                                    const std::array<double, 2>& joints);

}  // namespace efish::electric
