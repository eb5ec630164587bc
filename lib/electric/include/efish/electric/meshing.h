// The BEM meshes of the 2-D electric model: the fixed scene (tank, objects, free-standing
// electrodes) and the robot at a given pose and joint angles, with its electrodes as Dirichlet
// elements (docs/bem.md).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "efish/bem/fast_step.h"
#include "efish/bem/mesh.h"
#include "efish/core/rules.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish::electric {

/// The 2-D -> 3-D coefficient eta [m]: the paper's 16.5, read as millimetres (docs/physics.md
/// section 2).
inline constexpr double kPaperEta_m = 0.0165;

/// Element sizes of the 2-D electric model, per kind of boundary (docs/bem.md, "Element sizes").
struct ElectricMeshing {
  ElectricMeshing() = default;
  /// The walls' (and so the objects' and electrodes') size and the robot's.
  ElectricMeshing(double scene, double robot) : scene_element_m(scene), robot_element_m(robot) {}

  double scene_element_m = 0.01;   ///< tank walls (and objects, electrodes unless set below)
  double robot_element_m = 0.004;  ///< robot electrodes and skin (graded at electrode edges)
  std::optional<double> object_element_m;     ///< objects; unset: scene_element_m
  std::optional<double> electrode_element_m;  ///< free-standing electrodes; unset: scene_element_m
  /// The robot's insulating skin between the graded zones at its electrodes' edges and corners
  /// (those, the electrodes and the nose and joint arcs stay at robot_element_m); unset:
  /// robot_element_m.
  std::optional<double> robot_skin_element_m;

  double ObjectElement() const { return object_element_m.value_or(scene_element_m); }
  double ElectrodeElement() const { return electrode_element_m.value_or(scene_element_m); }

  /// The scenario keys (in `electric`, docs/scenario.md).
  template <class V>
  void Visit(V& v) {
    v("element_size_m", scene_element_m, schema::Positive());
    v("robot_element_size_m", robot_element_m, schema::Positive());
    v("object_element_size_m", object_element_m, schema::Positive());
    v("electrode_element_size_m", electrode_element_m, schema::Positive());
    v("robot_skin_element_size_m", robot_skin_element_m, schema::Positive());
  }
};

/// Chords of a circle of radius r at element size h: ceil(2 pi r / h), at least 12.
int CircleChords(double radius, double element_size);

/// Tank + objects + free-standing electrodes (the part that never moves). The free-standing
/// electrodes get ids after the robot's five (5, 6, ...). Throws InputError for bad geometry.
bem::Mesh BuildSceneMesh(const model::Scene& scene, const ElectricMeshing& meshing);

/// The robot's contour: skin Neumann (insulating), electrode i Dirichlet at its potential.
bem::Mesh BuildRobotMesh(const model::RobotGeometry& geometry, const Pose2& nose,
                         const std::array<double, 2>& joints, const ElectricMeshing& meshing);

/// Where each element of `robot` (BuildRobotMesh at this pose) sits on the body: ToBody of its
/// midpoint, and of its ends when all three lie beside the same link. The fast step pairs the
/// elements of two steps by these keys.
std::vector<bem::BodyKey> RobotBodyKeys(const model::RobotGeometry& geometry, const Pose2& nose,
                                        const std::array<double, 2>& joints,
                                        const bem::Mesh& robot);

/// Checks scene + robot together (closed, simple, inside the tank, not overlapping): throws
/// InputError naming the offending bodies.
void ValidateElectricScene(const bem::Mesh& scene, const bem::Mesh& robot);

/// Electrode names e1..e5 in the order of RobotGeometry::electrodes.
std::string ElectrodeName(int index);

}  // namespace efish::electric
