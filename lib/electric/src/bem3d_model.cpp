#include "efish/electric/bem3d_model.h"

#include <cmath>
#include <sstream>

#include "efish/bem3d/compressed_step.h"
#include "efish/bem3d/meshes.h"
#include "efish/bem3d/solver.h"
#include "efish/bem3d/step_solver.h"
#include "efish/core/error.h"
#include "efish/core/parallel.h"
#include "efish/core/polyline.h"
#include "efish/electric/mesh_body.h"
#include "efish/electric/robot3d_bent.h"

namespace efish::electric {

struct Bem3dModel::Impl {
  double gamma = 0.0;
  std::vector<SceneOutline> outlines;
  std::optional<RobotPose> last_pose;  // of the last solve
  std::optional<model::RobotGeometry> robot;
  std::optional<BentRobotMesh3> bent;  // options.bent_robot
  Options options;
  bem3d::Mesh RobotAt(const RobotPose& pose) const {
    if (!bent)
      return BuildRobotMesh3(*robot, pose.nose, pose.joints_rad, options.axis_height_m,
                             options.meshing);
    try {
      return bent->At(pose.nose, pose.joints_rad);
    } catch (const InputError& e) {
      throw InputError(BentError(e));
    }
  }
  // The robot's mesh cannot be made: its sizes and why.
  std::string MeshError(const InputError& e) const {
    std::ostringstream os;
    os << "robot: its 3-D mesh (robot element " << options.meshing.robot_element_m
       << " m, electrode element " << options.meshing.electrode_element_m
       << " m) cannot be made: " << e.what();
    return os.str();
  }
  // A bent robot's error, with the key that chose it and the other choice.
  static std::string BentError(const InputError& e) {
    return std::string("electric.mesh_3d.robot_mesh = bent: ") + e.what() +
           " (electric.mesh_3d.robot_mesh: remesh meshes every pose anew)";
  }
  std::optional<model::Shape> tank;
  std::vector<model::NamedShape> bodies;  // their sections within the robot's height (Check)
  bem3d::Mesh scene;
  std::unique_ptr<bem3d::StepSolver> step;
  std::unique_ptr<bem3d::CompressedStep> compressed;
  bem3d::Mesh dense_mesh;  // kDense: the last solve's mesh (else the step solver's)
  const bem3d::Mesh& Last() const {
    return step ? step->combined() : compressed ? compressed->combined() : dense_mesh;
  }
  bem3d::Solution solution;
  bem3d::CompressedStats compressed_stats;
};

Bem3dModel::Bem3dModel(const model::Scene& scene, std::optional<model::RobotGeometry> robot,
                       const Options& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.gamma = scene.conductivity_S_m;
  m.robot = std::move(robot);
  m.options = options;
  m.tank = scene.tank;
  // The plan view for figures: circles as 64-gons.
  const auto polygon = [](const model::Shape& shape) {
    if (shape.kind != model::Shape::Kind::kCircle) return shape.vertices;
    std::vector<Vec2> v;
    for (int k = 0; k < 64; ++k)
      v.push_back(shape.center +
                  shape.radius * Vec2(std::cos(2 * kPi * k / 64), std::sin(2 * kPi * k / 64)));
    return v;
  };
  if (scene.tank) m.outlines.push_back({"tank", true, polygon(*scene.tank)});
  for (const model::SceneObject& o : scene.objects)
    m.outlines.push_back({"object '" + o.name + "'", false, polygon(o.shape)});
  for (const model::SceneElectrode& e : scene.electrodes)
    m.outlines.push_back(
        {"electrode '" + e.name + "'", false, polygon(model::Shape::Circle(e.center, e.radius_m))});
  if (!(options.depth_m > 0)) throw InputError("tank.depth_m: expected a positive number");
  const double h_object = options.meshing.object_element_m;
  if (!(h_object > 0))
    throw InputError("electric.mesh_3d.object_element_size_m: expected a positive number");
  const bem3d::ElementBc insulating{bem3d::Bc::kNeumann, 0.0, -1};
  // A sphere of the scene: it must lie in the water (bounded: between floor and surface).
  auto sphere = [&](const std::string& name, const Vec2& c, double z, double r) {
    if (m.tank && !(z - r > 0 && z + r < options.depth_m)) {
      std::ostringstream os;
      os << name << ": the sphere (radius " << r << " m, centre at z = " << z
         << " m) crosses the floor or the free surface (tank.depth_m = " << options.depth_m
         << " m)";
      throw InputError(os.str());
    }
    if (m.tank && !m.tank->Contains(c))
      throw InputError(name + ": the sphere's centre is not inside the tank");
    // Rings from the element size, and enough for the curvature at the accuracy.
    const int least =
        options.meshing.accuracy > 0 ? bem3d::RingsForAccuracy(options.meshing.accuracy) : 4;
    const int rings = std::max(least, static_cast<int>(std::ceil(kPi * r / h_object - 1e-9)));
    bem3d::RingSurface s = bem3d::Sphere(Vec3(c.x(), c.y(), z), r, rings);
    s.name = name;
    return s;
  };
  std::vector<bem3d::RingSurface> spheres;
  std::vector<bem3d::BoxSurface::Column> columns;
  std::vector<bem3d::Mesh> bodies;
  for (const model::SceneObject& o : scene.objects) {
    const std::string name = "object '" + o.name + "'";
    if (o.mesh) {
      bodies.push_back(
          ReadMeshBody(*o.mesh, o.material, o.conductivity_S_m / scene.conductivity_S_m, name));
      for (const Vec3& v : bodies.back().vertices) {
        const bool in_water =
            !m.tank || (v.z() > 0 && v.z() < options.depth_m && m.tank->Contains(v.head<2>()));
        if (!in_water) {
          std::ostringstream os;
          os << name << " (" << o.mesh->file << "): the vertex (" << v.x() << ", " << v.y() << ", "
             << v.z() << ") m is not in the water (inside the tank, 0 < z < " << options.depth_m
             << " m)";
          throw InputError(os.str());
        }
      }
      continue;
    }
    if (o.sphere_z_m) {
      bem3d::RingSurface s = sphere(name, o.shape.center, *o.sphere_z_m, o.shape.radius);
      if (o.material == model::Material::kInsulating) {
        s.bc = [insulating](const Vec3&, double) { return insulating; };
      } else if (o.material == model::Material::kPerfectConductor) {
        s.kind = bem3d::BoundaryKind::kFloating;
      } else {
        s.kind = bem3d::BoundaryKind::kTransmission;
        s.conductivity_ratio = o.conductivity_S_m / scene.conductivity_S_m;
      }
      spheres.push_back(std::move(s));
      continue;
    }
    if (o.shape.kind != model::Shape::Kind::kCircle)
      throw InputError(name +
                       ": electric.model 3d holds circle columns and spheres; rectangle and "
                       "polygon columns are not modelled in 3-D yet");
    if (!m.tank)
      throw InputError(name +
                       ": a circle column spans the water from the floor to the free surface; in "
                       "unbounded water use a sphere");
    if (o.material == model::Material::kFiniteConductor)
      throw InputError(name +
                       ": a conductive (finite conductivity) column is not modelled in 3-D "
                       "yet: use a sphere, or an insulating or conducting column");
    bem3d::BoxSurface::Column c;
    c.center = o.shape.center;
    c.radius = o.shape.radius;
    c.element_m = h_object;
    c.name = name;
    if (o.material == model::Material::kPerfectConductor)
      c.kind = bem3d::BoundaryKind::kFloating;
    else
      c.bc = insulating;
    columns.push_back(c);
  }
  // Free-standing electrodes are spheres, numbered after the robot's (as in 2-D).
  const int first_id = static_cast<int>(model::RobotGeometry{}.electrodes.size());
  for (std::size_t i = 0; i < scene.electrodes.size(); ++i) {
    const model::SceneElectrode& e = scene.electrodes[i];
    const std::string name = "electrode '" + e.name + "'";
    if (!e.z_m)
      throw InputError(name +
                       ": with electric.model 3d a free-standing electrode is a sphere: "
                       "give center_m [x, y, z]");
    bem3d::RingSurface s = sphere(name, e.center, *e.z_m, e.radius_m);
    const bem3d::ElementBc bc{bem3d::Bc::kDirichlet, e.potential_V, first_id + static_cast<int>(i)};
    s.bc = [bc](const Vec3&, double) { return bc; };
    spheres.push_back(std::move(s));
  }
  if (m.robot && m.tank) {  // unbounded water has no floor and no surface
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
    const bool box = m.tank->kind == model::Shape::Kind::kPolygon && v.size() == 4 &&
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
    b.columns = columns;
    bem3d::AddBox(m.scene, b);
  }
  for (const bem3d::RingSurface& s : spheres) bem3d::AddRingSurface(m.scene, s);
  for (const bem3d::Mesh& body : bodies) bem3d::Append(m.scene, body);
  bem3d::ValidateMesh(m.scene);
  if (m.robot) {
    const double z0 = options.axis_height_m - 0.5 * m.robot->height_m;
    m.bodies = scene.SectionsBetween(z0, z0 + m.robot->height_m);
    if (options.bent_robot) {
      // The straight robot must mesh (a robot too coarse for its electrodes is the mesh's error,
      // as at Check), then bend (the zones' errors are the bent mesh's).
      bem3d::Mesh straight;
      try {
        straight = BuildRobotMesh3(*m.robot, Pose2{Vec2::Zero(), 0.0}, {0.0, 0.0},
                                   options.axis_height_m, options.meshing);
      } catch (const InputError& e) {
        throw InputError(m.MeshError(e));
      }
      try {
        m.bent.emplace(*m.robot, std::move(straight));
      } catch (const InputError& e) {
        throw InputError(Impl::BentError(e));
      }
    }
  }
}

Bem3dModel::~Bem3dModel() = default;

void Bem3dModel::Check(const std::optional<RobotPose>& pose) const {
  const Impl& m = *impl_;
  if (!pose || !m.robot) return;
  const TaggedPolygon outline = model::RobotOutline(*m.robot, pose->nose, pose->joints_rad);
  if (m.tank) {
    for (const Vec2& p : outline.vertices) {
      if (!m.tank->Contains(p)) throw InputError("robot: the body is not inside the tank");
    }
    if (m.tank->Crosses(outline.vertices))
      throw InputError("robot: the body crosses the tank's wall");
  }
  for (const model::NamedShape& b : m.bodies) {
    if (b.shape.Crosses(outline.vertices) ||
        PointInPolygon(b.shape.BoundaryPoint(), outline.vertices) ||
        b.shape.Contains(outline.vertices[0]))
      throw InputError("robot: the body overlaps " + b.name);
  }
  // The hemispherical electrodes stand out of the skin by their radius.
  if (m.options.meshing.electrodes == ElectrodeShape3::kHemisphere) {
    const auto domes = HemisphereSections(*m.robot, pose->nose, pose->joints_rad);
    for (int e = 0; e < 5; ++e) {
      const std::string name = "robot: electrode e" + std::to_string(e + 1) + " (a hemisphere)";
      for (const Vec2& p : domes[e]) {
        if (m.tank && !m.tank->Contains(p)) throw InputError(name + " reaches out of the tank");
        for (const model::NamedShape& b : m.bodies) {
          if (b.shape.Contains(p)) throw InputError(name + " overlaps " + b.name);
        }
      }
    }
  }
  // The robot's mesh at this pose, as Solve makes it: its electrodes must fit on the skin that
  // the robot's element size leaves smooth (a few milliseconds; the solve's own mesh is made
  // again there).
  try {
    m.RobotAt(*pose);
  } catch (const InputError& e) {
    throw InputError(m.MeshError(e));
  }
}

ElectricSolution Bem3dModel::Solve(const std::optional<RobotPose>& pose, const CoresFree&) {
  Impl& m = *impl_;
  m.last_pose.reset();
  bem3d::Mesh robot;
  if (pose) {
    if (!m.robot) throw InternalError("Bem3dModel: a robot pose for a scene without the robot");
    robot = m.RobotAt(*pose);
  }
  if (m.options.method == Method::kStep) {
    if (!m.step) m.step = std::make_unique<bem3d::StepSolver>(m.scene);
    m.solution = m.step->Solve(robot);
  } else if (m.options.method == Method::kCompressed) {
    if (!m.compressed)
      m.compressed = std::make_unique<bem3d::CompressedStep>(m.scene, bem3d::SolveOptions{},
                                                             m.options.compress);
    bem3d::StepStats st;
    m.solution = m.compressed->Solve(
        robot, m.bent && pose ? std::span<const int>(m.bent->rigid_link()) : std::span<const int>(),
        &st);
    m.compressed_stats = st.solve;
  } else {
    m.dense_mesh = m.scene;
    bem3d::Append(m.dense_mesh, robot);
    m.solution = bem3d::SolveDense(m.dense_mesh);
  }
  m.last_pose = pose;
  ElectricSolution out;
  const bem3d::Mesh& mesh = m.Last();
  out.currents_A = bem3d::ElectrodeCurrents(mesh, m.solution, m.gamma);
  out.conservation_residual_A = bem3d::ConservationResidual(mesh, m.solution, m.gamma);
  out.elements = mesh.size();
  if (m.options.method == Method::kCompressed) {
    const bem3d::CompressedStats& st = m.compressed_stats;
    out.iterative = ElectricSolution::Iterative{
        st.iterations, st.residual, static_cast<double>(st.bytes + st.preconditioner_bytes)};
  }
  return out;
}

std::vector<FieldValue> Bem3dModel::Field(const std::vector<Vec3>& points) const {
  const Impl& m = *impl_;
  std::vector<FieldValue> out(points.size());
  const double h = 1e-4;
  ExceptionCarrier carry;  // an exception must not leave the OpenMP region
#pragma omp parallel for schedule(dynamic, 4)
  for (int k = 0; k < static_cast<int>(points.size()); ++k)
    carry.Run([&] {
      auto phi = [&](const Vec3& x) { return bem3d::PotentialInWater(m.Last(), m.solution, x); };
      const Vec3& x = points[k];
      Vec3 e;
      for (int a = 0; a < 3; ++a) {
        Vec3 d = Vec3::Zero();
        d[a] = h;
        e[a] = -(phi(x + d) - phi(x - d)) / (2 * h);
      }
      out[k] = {phi(x), e};
    });
  carry.Rethrow();
  return out;
}

std::vector<SceneOutline> Bem3dModel::Outlines() const {
  return impl_->outlines;
}
std::vector<SceneOutline> Bem3dModel::LastOutlines() const {
  const Impl& m = *impl_;
  std::vector<SceneOutline> out = m.outlines;
  if (m.last_pose && m.robot)  // the 2-D outline the 3-D robot is extruded or bent from
    out.push_back(
        {"robot", false,
         model::RobotOutline(*m.robot, m.last_pose->nose, m.last_pose->joints_rad).vertices});
  return out;
}

const bem3d::Mesh& Bem3dModel::last_mesh() const {
  return impl_->Last();
}

const bem3d::CompressedStats& Bem3dModel::last_compressed_stats() const {
  return impl_->compressed_stats;
}

}  // namespace efish::electric
