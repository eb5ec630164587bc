#include "efish/electric/bem2d_model.h"

#include "efish/bem/solver.h"
#include "efish/core/error.h"
#include "efish/core/parallel.h"

namespace efish::electric {

struct Bem2dModel::Impl {
  double gamma = 0.0;
  std::optional<model::RobotGeometry> robot;
  Options options;
  bem::Mesh scene;
  std::unique_ptr<bem::StepSolver> step;      // kStep
  std::unique_ptr<bem::FastStepSolver> fast;  // kFast
  bem::Mesh dense_mesh;                       // kDense: the last solve's mesh
  bem::Solution last;

  bem::Mesh RobotMesh(const std::optional<RobotPose>& pose) const {
    if (!pose) return {};
    if (!robot) throw InternalError("Bem2dModel: a robot pose for a scene without the robot");
    return BuildRobotMesh(*robot, pose->nose, pose->joints_rad, options.meshing);
  }
  const bem::Mesh& Last() const {
    return fast ? fast->combined() : step ? step->combined() : dense_mesh;
  }
  // (Before the first solve both are empty: Field then has nothing to evaluate.)
};

Bem2dModel::Bem2dModel(const model::Scene& scene, std::optional<model::RobotGeometry> robot,
                       const Options& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.gamma = scene.conductivity_S_m;
  m.robot = std::move(robot);
  m.options = options;
  m.scene = BuildSceneMesh(scene, options.meshing);
}

Bem2dModel::~Bem2dModel() = default;

void Bem2dModel::Check(const std::optional<RobotPose>& pose) const {
  ValidateElectricScene(impl_->scene, impl_->RobotMesh(pose));
}

void Bem2dModel::Prepare() {
  Impl& m = *impl_;
  if (m.options.method == Method::kStep && !m.step)
    m.step = std::make_unique<bem::StepSolver>(m.scene);
  if (m.options.method == Method::kFast && !m.fast)
    m.fast = std::make_unique<bem::FastStepSolver>(m.scene);
}

ElectricSolution Bem2dModel::Solve(const std::optional<RobotPose>& pose,
                                   const CoresFree& cores_free) {
  Impl& m = *impl_;
  const bem::Mesh robot = m.RobotMesh(pose);
  // The step solvers factor the scene at the first solve unless Prepare did (after a Check has
  // had its say).
  Prepare();
  if (m.fast) {
    // Where each element sits on the body, so that the next steps can reuse this one's factors
    // and its rigid modules' kernel values.
    std::vector<bem::BodyKey> keys;
    if (pose) keys = RobotBodyKeys(*m.robot, pose->nose, pose->joints_rad, robot);
    m.last = m.fast->Solve(robot, keys, cores_free);
  } else if (m.step) {
    m.last = m.step->Solve(robot);
  } else {
    m.dense_mesh = m.scene;
    bem::Append(m.dense_mesh, robot);
    m.last = bem::SolveDense(m.dense_mesh);
  }
  const bem::Mesh& mesh = m.Last();
  ElectricSolution out;
  out.currents_A = bem::ElectrodeCurrents(mesh, m.last, m.gamma, m.options.eta_m);
  out.conservation_residual_A = bem::ConservationResidual(mesh, m.last, m.gamma, m.options.eta_m);
  out.elements = mesh.size();
  return out;
}

std::vector<FieldValue> Bem2dModel::Field(const std::vector<Vec3>& points) const {
  const Impl& m = *impl_;
  std::vector<FieldValue> out(points.size());
  const bem::Mesh& mesh = m.Last();
  ExceptionCarrier carry;  // an exception must not leave the OpenMP region
#pragma omp parallel for schedule(dynamic, 16)
  for (int k = 0; k < static_cast<int>(points.size()); ++k)
    carry.Run([&] {
      const bem::FieldSample f =
          bem::EvaluateField(mesh, m.last, Vec2(points[k].x(), points[k].y()));
      out[k] = {f.phi, Vec3(f.e.x(), f.e.y(), 0.0)};
    });
  carry.Rethrow();
  return out;
}

namespace {
std::vector<SceneOutline> OutlinesOf(const bem::Mesh& mesh) {
  std::vector<SceneOutline> out;
  for (int b = 0; b < static_cast<int>(mesh.boundaries.size()); ++b)
    out.push_back({mesh.boundaries[b].name, mesh.boundaries[b].outer, mesh.BoundaryVertices(b)});
  return out;
}
}  // namespace

std::vector<SceneOutline> Bem2dModel::Outlines() const {
  return OutlinesOf(impl_->scene);
}
std::vector<SceneOutline> Bem2dModel::LastOutlines() const {
  const bem::Mesh& last = impl_->Last();  // empty before the first solve
  return last.boundaries.empty() ? Outlines() : OutlinesOf(last);
}

const bem::Mesh& Bem2dModel::scene_mesh() const {
  return impl_->scene;
}
const bem::Mesh& Bem2dModel::last_mesh() const {
  return impl_->Last();
}
const bem::FastStepStats* Bem2dModel::fast_stats() const {
  return impl_->fast ? &impl_->fast->stats() : nullptr;
}

}  // namespace efish::electric
