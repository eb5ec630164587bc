// The compressed solve of a moving robot in a fixed scene (docs/bem3d.md "The compressed
// step"): the scene's layers (tank, objects) compressed and their near-field blocks factored
// once; each step compresses only the layers that involve the robot (robot-robot, robot-scene,
// scene-robot) and factors the robot's own preconditioner blocks, then runs GMRES from the last
// step's solution. A step that misses its tolerance in its iteration budget, or whose residual
// recomputed after GMRES misses it, falls back to a fresh compressed solve of the whole mesh.
#pragma once

#include <memory>
#include <span>

#include "efish/bem3d/compressed.h"

namespace efish::bem3d {

struct StepStats {
  CompressedStats solve;        ///< of the step's GMRES (or of the fresh solve it fell back to)
  double scene_bytes = 0.0;     ///< the scene's layers and preconditioner, kept across steps
  double robot_bytes = 0.0;     ///< the step's layers and robot preconditioner blocks
  double check_residual = 0.0;  ///< |b - A x| / |b| recomputed after GMRES
  bool fell_back = false;       ///< a fresh solve of the whole mesh was needed
  int kept_groups = 0;          ///< rigid groups whose own layers were kept from an earlier step
  double compress_s = 0.0, precondition_s = 0.0, gmres_s = 0.0;
};

class CompressedStep {
 public:
  /// `scene`: the fixed boundaries (may be empty: then each step is a fresh compressed solve).
  /// `step_iterations`: GMRES's budget in a step before the fallback (the fresh solve has
  /// compress.gmres_max_iterations).
  CompressedStep(Mesh scene, SolveOptions options = {}, CompressOptions compress = {},
                 int step_iterations = 200);
  ~CompressedStep();

  /// Solves scene + robot, starting from the last step's unknowns where the layout allows; the
  /// solution indexes combined(): the scene's triangles first. The robot's boundaries must be
  /// Dirichlet / Neumann (no floating or transmission body): InputError otherwise.
  ///
  /// `rigid` (empty, or one entry per robot triangle): the triangles of one group g >= 0 move
  /// rigidly together from step to step, -1 none. A group's own layers and preconditioner blocks
  /// are then kept from the step that made them for as long as its triangles are the same, with
  /// the same conditions, and the step finds them moved rigidly (checked, to 1e-9 of the robot's
  /// size; recomputed otherwise). A robot of the same triangle count and kinds starts from the
  /// last step's unknowns by index (its triangulation the same), else by nearest triangle.
  Solution Solve(const Mesh& robot, StepStats* stats = nullptr) { return Solve(robot, {}, stats); }
  Solution Solve(const Mesh& robot, std::span<const int> rigid, StepStats* stats = nullptr);

  const Mesh& combined() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace efish::bem3d
