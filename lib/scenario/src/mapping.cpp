#include "efish/scenario/mapping.h"

#include <algorithm>
#include <cmath>

#include "efish/core/error.h"
#include "efish/dynamics/algorithms.h"
#include "efish/electric/bem2d_model.h"
#include "efish/electric/bem3d_model.h"
#include "efish/electric/mesh_body.h"
#include "efish/hydro/fluid.h"
#include "efish/model/amphibot.h"

namespace efish::scenario {

namespace {
int SideOf(ElectrodeSide side) {
  return side == ElectrodeSide::kLeft ? +1 : side == ElectrodeSide::kRight ? -1 : 0;
}
}  // namespace

model::RobotGeometry RobotGeometryOf(const Scenario& scenario) {
  const RobotOptions& r = scenario.robot;
  model::RobotGeometry g = r.body;  // the dimensions; the electrodes below
  if (r.electrodes.size() != g.electrodes.size())
    throw InputError("robot.electrodes: expected 5 electrodes, got " +
                     std::to_string(r.electrodes.size()));
  for (std::size_t i = 0; i < g.electrodes.size(); ++i) {
    const RobotElectrodeOptions& e = r.electrodes[i];
    g.electrodes[i] = {e.arclength_m, e.size_m, SideOf(e.side), e.potential_V};
  }
  g.Validate();
  return g;
}

model::Scene SceneOf(const Scenario& s) {
  model::Scene scene;
  scene.conductivity_S_m = s.water.conductivity_S_m;
  switch (s.tank.shape) {
    case TankShape::kRectangle:
      scene.tank = model::Shape::Rectangle(s.tank.center_m, s.tank.size_m);
      break;
    case TankShape::kPolygon:
      scene.tank = model::Shape::Polygon(s.tank.vertices_m);
      break;
    case TankShape::kNone:
      break;
  }
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectOptions& o = s.objects[i];
    model::SceneObject obj{o.name, {}, o.material, o.conductivity_S_m, {}, {}};
    switch (o.shape) {
      case ObjectShape::kMesh: {
        model::MeshBody body{
            o.mesh_file, o.mesh_group, o.mesh_scale,
            Vec3(o.center_m.xy.x(), o.center_m.xy.y(), o.center_m.z.value_or(0.0))};
        try {
          const bem3d::Mesh mesh = electric::ReadMeshBody(body, o.material, 1.0, o.name);
          obj.shape = electric::PlanHull(mesh);
          body.z_min = body.z_max = mesh.vertices[0].z();
          for (const Vec3& v : mesh.vertices) {
            body.z_min = std::min(body.z_min, v.z());
            body.z_max = std::max(body.z_max, v.z());
          }
        } catch (const InputError& e) {
          throw InputError("objects[" + std::to_string(i) + "].mesh_file: " + e.what());
        }
        obj.mesh = body;
        break;
      }
      case ObjectShape::kCircle:
        obj.shape = model::Shape::Circle(o.center_m.xy, o.radius_m);
        break;
      case ObjectShape::kSphere:
        obj.shape = model::Shape::Circle(o.center_m.xy, o.radius_m);
        obj.sphere_z_m = o.center_m.z;
        break;
      case ObjectShape::kRectangle:
        obj.shape = model::Shape::Rectangle(o.center_m.xy, o.size_m, DegToRad(o.angle_deg));
        break;
      case ObjectShape::kPolygon:
        obj.shape = model::Shape::Polygon(o.vertices_m);
        break;
    }
    scene.objects.push_back(std::move(obj));
  }
  for (const ElectrodeBodyOptions& e : s.electric.electrodes)
    scene.electrodes.push_back({e.name, e.center_m.xy, e.radius_m, e.potential_V, e.center_m.z});
  return scene;
}

electric::ElectricMeshing MeshingOf(const Scenario& s) {
  return s.electric.meshing;
}

Pose2 StartPoseOf(const Scenario& s) {
  return {s.robot.start.position_m, DegToRad(s.robot.start.heading_deg)};
}

std::array<double, 2> StartJointsOf(const Scenario& s) {
  return {DegToRad(s.robot.joints_deg[0]), DegToRad(s.robot.joints_deg[1])};
}

control::GaitCommand CommandOf(const GaitOptions& g) {
  return {DegToRad(g.amplitude_deg), g.frequency_hz, g.wave_number, DegToRad(g.curvature_deg)};
}

double AxisHeightOf(const Scenario& s) {
  return s.robot.start.depth_m.value_or(0.5 * s.tank.depth_m);
}

double FieldPlaneHeightOf(const Scenario& s, double z) {
  if (!std::isnan(z)) return z;
  return s.electric.model == ElectricModelKind::k3d ? AxisHeightOf(s) : 0.0;
}

electric::Bem3dModel::Options Bem3dOptionsOf(const Scenario& s, bool dense) {
  electric::Bem3dModel::Options o;
  o.meshing.electrodes = s.electric.mesh_3d.electrode_shape == Electrode3dShape::kPatch
                             ? electric::ElectrodeShape3::kPatch
                             : electric::ElectrodeShape3::kHemisphere;
  const Mesh3dOptions& m = s.electric.mesh_3d;
  const double scale = m.SizeScale();
  o.meshing.robot_element_m = scale * m.robot_element_size_m;
  o.meshing.electrode_element_m = scale * m.electrode_element_size_m;
  o.meshing.tank_element_m = scale * m.tank_element_size_m;
  o.meshing.tank_focus_element_m = scale * m.tank_focus_element_size_m;
  o.meshing.object_element_m = scale * m.object_element_size_m;
  o.meshing.accuracy = m.accuracy;
  o.bent_robot = m.robot_mesh == Robot3dMesh::kBent;
  o.depth_m = s.tank.depth_m;
  o.axis_height_m = AxisHeightOf(s);
  if (s.electric.mesh_3d.solver == Solver3d::kCompressed) {
    o.method = electric::Bem3dModel::Method::kCompressed;
    o.compress.hmatrix.tolerance = s.electric.mesh_3d.tolerance;
  } else {
    o.method = dense ? electric::Bem3dModel::Method::kDense : electric::Bem3dModel::Method::kStep;
  }
  return o;
}

std::unique_ptr<electric::ElectricModel> ElectricModelOf(const Scenario& s, bool dense) {
  std::optional<model::RobotGeometry> robot;
  if (s.robot.present) robot = RobotGeometryOf(s);
  if (s.electric.model == ElectricModelKind::k3d)
    return std::make_unique<electric::Bem3dModel>(SceneOf(s), robot, Bem3dOptionsOf(s, dense));
  return std::make_unique<electric::Bem2dModel>(
      SceneOf(s), robot,
      electric::Bem2dModel::Options{MeshingOf(s), s.electric.eta_m,
                                    dense ? electric::Bem2dModel::Method::kDense
                                    : s.electric.step == ElectricStep::kReuse
                                        ? electric::Bem2dModel::Method::kStep
                                        : electric::Bem2dModel::Method::kFast});
}

electric::FreeSpaceOptions FreeSpaceOptionsOf(const Scenario& sc) {
  electric::FreeSpaceOptions fo;
  fo.gait = CommandOf(sc.robot.gait);
  fo.gait.curvature_rad = 0.0;  // swept
  fo.meshing = MeshingOf(sc);
  fo.conductivity_S_m = sc.water.conductivity_S_m;
  fo.eta_m = sc.electric.eta_m;
  // In 3-D the table is solved as the run senses (its meshing and solver; a dense scenario's
  // step solver is its dense solve: in unbounded water there is no scene to factor).
  if (sc.electric.model == ElectricModelKind::k3d) fo.model_3d = Bem3dOptionsOf(sc, true);
  return fo;
}

double JointLoopRate(const Scenario& s) {
  const model::RobotGeometry g = RobotGeometryOf(s);
  dynamics::Model model = model::AmphiBotChain(g, s.water.density_kg_m3);
  hydro::Options ho = s.hydro;
  ho.density = s.water.density_kg_m3;
  hydro::Fluid(model::AmphiBotHydro(g), ho).FoldAddedMass(model);
  dynamics::State st = dynamics::State::Zero(model);
  st.q << DegToRad(s.robot.joints_deg[0]), DegToRad(s.robot.joints_deg[1]);
  return dynamics::JointLoopRate(model, st, s.control.pd.kp, s.control.pd.kd);
}

double ContactRate(const Scenario& s) {
  const model::RobotGeometry g = RobotGeometryOf(s);
  const dynamics::Model model = model::AmphiBotChain(g, s.water.density_kg_m3);
  const double mass = dynamics::TotalMass(model);
  const contact::Options& c = s.simulation.contact_forces;
  // The friction's stiffness mu F_n / v_s on the slide of the rigid mass, at the normal force of
  // a body held against a wall for long (by its thrust, about 0.05 N: taken at 1 N). An impact's
  // force is larger only for its few milliseconds, in which the friction saturates at mu F_n
  // (docs/contact.md: RK4 at 1 ms follows side impacts to several times the swimming speed).
  constexpr double kSustainedPush_N = 1.0;
  return std::max({std::sqrt(c.stiffness_N_m2 * g.length_m / mass),
                   c.damping_N_s_m2 * g.length_m / mass,
                   c.friction * kSustainedPush_N / (c.slip_speed_m_s * mass)});
}

}  // namespace efish::scenario
