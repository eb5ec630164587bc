// The electric model as the rest of efish sees it: the scene and the robot's description go in
// at construction; each solve takes the robot's pose and gives the electrode currents in
// amperes; the potential and the field can then be evaluated at points. The 2-D BEM implements
// it (Bem2dModel: currents per metre of depth times eta, docs/bem.md); a 3-D model implements the
// same interface. The coupled loop does not know which one it has.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "efish/core/threads.h"
#include "efish/core/types.h"

namespace efish::electric {

/// Where the robot is: the nose (head frame) pose in the tank and the joint angles [rad].
struct RobotPose {
  Pose2 nose;
  std::array<double, 2> joints_rad{};
};

struct ElectricSolution {
  /// Current into each electrode [A], by id: the robot's e1..e5 (ids 0-4), then the
  /// free-standing electrodes (5, 6, ...).
  std::vector<double> currents_A;
  /// Sum of the currents through every boundary [A] (zero for exact conservation).
  double conservation_residual_A = 0.0;
  int elements = 0;  ///< boundary elements of the solve
  /// An iterative solve's account (the 3-D compressed solver); absent for direct solves.
  struct Iterative {
    int iterations = 0;         ///< GMRES's products
    double residual = 0.0;      ///< |b - A x| / |b| at the end
    double memory_bytes = 0.0;  ///< the compressed operators and the preconditioner
  };
  std::optional<Iterative> iterative;
};

/// The potential and the field E = -grad phi at a point (NaN inside an insulator or outside the
/// tank). 2-D models leave E's z component zero.
struct FieldValue {
  double phi_V = 0.0;
  Vec3 e_V_m = Vec3::Zero();
};

/// A body of the scene as drawn in the tank's plane (for figures): the tank's wall, or an
/// object's or a free-standing electrode's outline (a 3-D body's plan view).
struct SceneOutline {
  std::string name;
  bool tank = false;
  std::vector<Vec2> vertices_m;  ///< a closed polygon (the last vertex joins the first)
};

class ElectricModel {
 public:
  virtual ~ElectricModel() = default;

  /// Throws InputError naming the bodies when the robot at `pose` crosses the scene.
  virtual void Check(const std::optional<RobotPose>& pose) const = 0;
  /// Makes now what every solve needs and that depends on the scene alone (the 2-D step paths'
  /// factored scene), instead of at the first solve: in a real-time loop the first tick then
  /// costs what the others do. Optional; after Check, so that a bad scene fails by its name.
  virtual void Prepare() {}
  /// Solves with the robot at `pose` (nothing: a scene without the robot). `cores_free` is
  /// called, once, if the solve goes on alone on its thread for a while (core/threads.h: the
  /// 2-D fast step before its GMRES); a model may never call it.
  virtual ElectricSolution Solve(const std::optional<RobotPose>& pose,
                                 const CoresFree& cores_free) = 0;
  ElectricSolution Solve(const std::optional<RobotPose>& pose) { return Solve(pose, {}); }
  /// The potential and the field of the last solve at `points` [m].
  virtual std::vector<FieldValue> Field(const std::vector<Vec3>& points) const = 0;
  /// The scene's bodies in the plane, as this model holds them.
  virtual std::vector<SceneOutline> Outlines() const = 0;
  /// Outlines() and, after a solve with the robot, the robot's outline at that solve's pose
  /// (named "robot"; 2-D: its mesh's boundary, 3-D: the outline its surface is made from).
  virtual std::vector<SceneOutline> LastOutlines() const = 0;
};

}  // namespace efish::electric
