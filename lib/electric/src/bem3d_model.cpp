#include "efish/electric/bem3d_model.h"

#include <cmath>
#include <sstream>

#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"
#include "efish/bem3d/step_solver.h"
#include "efish/core/error.h"
#include "efish/core/polyline.h"

namespace efish {

struct Bem3dModel::Impl {
  double gamma = 0.0;
  std::optional<RobotGeometry> robot;
  Options options;
  std::optional<Shape> tank;
  bem3d::Mesh scene;
  std::unique_ptr<bem3d::StepSolver3> step;
  bem3d::Mesh dense_mesh;  // kDense: the last solve's mesh (kStep: the step solver's)
  const bem3d::Mesh& Last() const { return step ? step->combined() : dense_mesh; }
  bem3d::Solution3 solution;
};

Bem3dModel::Bem3dModel(const Scene& scene, std::optional<RobotGeometry> robot,
                       const Options& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.gamma = scene.conductivity_S_m;
  m.robot = std::move(robot);
  m.options = options;
  m.tank = scene.tank;
  if (!scene.objects.empty())
    throw InputError("electric.model 3d: objects are not modelled in 3-D yet (objects[0] '" +
                     scene.objects[0].name + "'); remove them or use electric.model 2d");
  if (!scene.electrodes.empty())
    throw InputError("electric.model 3d: free-standing electrodes are not modelled in 3-D yet");
  if (!(options.depth_m > 0)) throw InputError("tank.depth_m: expected a positive number");
  if (m.robot) {
    const double h = m.robot->height_m;
    if (!(options.axis_height_m - 0.5 * h > 0 &&
          options.axis_height_m + 0.5 * h < options.depth_m)) {
      std::ostringstream os;
      os << "robot.start.depth_m: the body (height " << h << " m) at " << options.axis_height_m
         << " m must lie between the floor (0) and the free surface (tank.depth_m = "
         << options.depth_m << " m)";
      throw InputError(os.str());
    }
  }
  if (m.tank) {
    const auto& v = m.tank->vertices;
    const bool box = m.tank->kind == Shape::Kind::kPolygon && v.size() == 4 &&
                     v[0].y() == v[1].y() && v[1].x() == v[2].x() && v[2].y() == v[3].y() &&
                     v[3].x() == v[0].x();
    if (!box)
      throw InputError(
          "electric.model 3d: the tank must be a rectangle (tank.shape: rectangle) "
          "or none");
    bem3d::BoxSurface b;
    b.lo = Vec3(std::min(v[0].x(), v[2].x()), std::min(v[0].y(), v[2].y()), 0.0);
    b.hi = Vec3(std::max(v[0].x(), v[2].x()), std::max(v[0].y(), v[2].y()), options.depth_m);
    b.element_m = options.meshing.tank_element_m;
    b.focus_element_m = options.meshing.tank_focus_element_m;
    b.focus = Vec3(0.5 * (b.lo.x() + b.hi.x()), 0.5 * (b.lo.y() + b.hi.y()), options.axis_height_m);
    bem3d::AddBox(m.scene, b);
  }
}

Bem3dModel::~Bem3dModel() = default;

void Bem3dModel::Check(const std::optional<RobotPose>& pose) const {
  const Impl& m = *impl_;
  if (!pose || !m.tank || !m.robot) return;
  const TaggedPolygon outline = RobotOutline(*m.robot, pose->nose, pose->joints_rad);
  for (const Vec2& p : outline.vertices) {
    if (!m.tank->Contains(p)) throw InputError("robot: the body is not inside the tank");
  }
  if (m.tank->Crosses(outline.vertices))
    throw InputError("robot: the body crosses the tank's wall");
}

ElectricSolution Bem3dModel::Solve(const std::optional<RobotPose>& pose) {
  Impl& m = *impl_;
  bem3d::Mesh robot;
  if (pose) {
    if (!m.robot) throw InternalError("Bem3dModel: a robot pose for a scene without the robot");
    robot = BuildRobotMesh3(*m.robot, pose->nose, pose->joints_rad, m.options.axis_height_m,
                            m.options.meshing);
  }
  if (m.options.method == Method::kStep) {
    if (!m.step) m.step = std::make_unique<bem3d::StepSolver3>(m.scene);
    m.solution = m.step->Solve(robot);
  } else {
    m.dense_mesh = m.scene;
    bem3d::Append(m.dense_mesh, robot);
    m.solution = bem3d::SolveDense(m.dense_mesh);
  }
  ElectricSolution out;
  const bem3d::Mesh& mesh = m.Last();
  out.currents_A = bem3d::ElectrodeCurrents(mesh, m.solution, m.gamma);
  out.conservation_residual_A = bem3d::ConservationResidual(mesh, m.solution, m.gamma);
  out.elements = mesh.size();
  return out;
}

std::vector<FieldValue> Bem3dModel::Field(const std::vector<Vec3>& points) const {
  const Impl& m = *impl_;
  std::vector<FieldValue> out(points.size());
  const double h = 1e-4;
#pragma omp parallel for schedule(dynamic, 4)
  for (int k = 0; k < static_cast<int>(points.size()); ++k) {
    auto phi = [&](const Vec3& x) { return bem3d::PotentialInWater(m.Last(), m.solution, x); };
    const Vec3& x = points[k];
    Vec3 e;
    for (int a = 0; a < 3; ++a) {
      Vec3 d = Vec3::Zero();
      d[a] = h;
      e[a] = -(phi(x + d) - phi(x - d)) / (2 * h);
    }
    out[k] = {phi(x), e};
  }
  return out;
}

const bem3d::Mesh& Bem3dModel::last_mesh() const {
  return impl_->Last();
}

}  // namespace efish
