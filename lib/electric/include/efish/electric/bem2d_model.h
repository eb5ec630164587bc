// The 2-D electric model (docs/bem.md): the robot as a prism of infinite height, the objects as
// infinite cylinders; currents per metre of depth times eta [m] give amperes.
#pragma once

#include <memory>
#include <optional>

#include "efish/bem/fast_step.h"
#include "efish/bem/mesh.h"
#include "efish/electric/electric_model.h"
#include "efish/electric/meshing.h"
#include "efish/model/robot_geometry.h"
#include "efish/model/scene.h"

namespace efish::electric {

class Bem2dModel : public ElectricModel {
 public:
  /// kDense: scene + robot assembled and factored at every solve (the reference path).
  /// kStep: the scene factored once, a Schur complement on the robot at every solve (agrees with
  /// kDense to round-off; the path of a moving robot).
  /// kFast: kStep with the robot-scene blocks by expansions about a centre near the robot
  /// (bem::FastStepSolver, docs/bem.md "The fast step"); agrees with kDense to ~1e-13.
  enum class Method { kDense, kStep, kFast };

  struct Options {
    ElectricMeshing meshing;
    double eta_m = kPaperEta_m;  ///< 2-D -> 3-D coefficient [m]
    Method method = Method::kStep;
  };

  /// `robot`: nothing when the scene has no robot. Throws InputError for a bad scene.
  Bem2dModel(const model::Scene& scene, std::optional<model::RobotGeometry> robot,
             const Options& options);
  ~Bem2dModel() override;

  void Check(const std::optional<RobotPose>& pose) const override;
  void Prepare() override;
  using ElectricModel::Solve;
  ElectricSolution Solve(const std::optional<RobotPose>& pose,
                         const CoresFree& cores_free) override;
  std::vector<FieldValue> Field(const std::vector<Vec3>& points) const override;
  /// The boundaries of the scene mesh (the walls and bodies as meshed).
  std::vector<SceneOutline> Outlines() const override;
  std::vector<SceneOutline> LastOutlines() const override;

  /// The scene's mesh, and the mesh of the last solve (scene then robot).
  const bem::Mesh& scene_mesh() const;
  const bem::Mesh& last_mesh() const;
  /// kFast: how its steps went (expanded or handed to the reuse path); nullptr otherwise.
  const bem::FastStepStats* fast_stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish::electric
