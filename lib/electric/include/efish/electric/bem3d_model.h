// The 3-D electric model (docs/bem3d.md) behind the ElectricModel interface: the scene's
// rectangular tank as a box of the water's depth (walls, floor and free surface insulating; none:
// unbounded water), the robot as its outline extruded over its height at its axis height,
// spheres (objects and free-standing electrodes) and circle columns from the floor to the free
// surface, and electrode currents in amperes with no eta.
#pragma once

#include <memory>
#include <optional>

#include "efish/bem3d/compressed.h"
#include "efish/electric/electric_model.h"
#include "efish/electric/robot3d.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish::electric {

class Bem3dModel : public ElectricModel {
 public:
  /// kDense: SolveDense of the whole mesh; kStep: the scene factored once (StepSolver);
  /// kCompressed: the scene compressed once, each pose's robot layers compressed and GMRES run
  /// from the last solution (CompressedStep).
  enum class Method { kDense, kStep, kCompressed };
  struct Options {
    Meshing3 meshing;
    double depth_m = 0.3;         ///< water depth: the box spans z in [0, depth]
    double axis_height_m = 0.15;  ///< the robot's axis above the floor
    Method method = Method::kStep;
    bem3d::CompressOptions compress;  ///< kCompressed
    /// The robot's mesh: re-made from its outline at every pose (false), or one triangulation
    /// bent at the joints (BentRobotMesh3), whose links' own layers the compressed step keeps.
    bool bent_robot = false;
  };

  /// Throws InputError for what the 3-D model does not hold: a tank that is not an axis-aligned
  /// rectangle, a column that is not a circle or is a finite conductor or stands in unbounded
  /// water, a free-standing electrode without a height, a body that does not fit between the
  /// floor and the free surface.
  Bem3dModel(const model::Scene& scene, std::optional<model::RobotGeometry> robot,
             const Options& options);
  ~Bem3dModel() override;

  void Check(const std::optional<RobotPose>& pose) const override;
  using ElectricModel::Solve;
  ElectricSolution Solve(const std::optional<RobotPose>& pose,
                         const CoresFree& cores_free) override;
  /// phi in the water from the last solve; E by central differences of phi (1e-4 m).
  std::vector<FieldValue> Field(const std::vector<Vec3>& points) const override;
  /// The tank, and each object and free-standing electrode in plan view (a sphere or a column its
  /// circle, a Gmsh body its hull).
  std::vector<SceneOutline> Outlines() const override;
  std::vector<SceneOutline> LastOutlines() const override;

  /// The last solve's mesh (tank first).
  const bem3d::Mesh& last_mesh() const;
  /// kCompressed: the last solve's statistics (iterations, residual, memory).
  const bem3d::CompressedStats& last_compressed_stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish::electric
