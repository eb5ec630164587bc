#include "efish/electric/meshing.h"

#include <cmath>

#include "efish/core/error.h"

namespace efish::electric {

namespace {
bem::ElementBc Insulating() {
  return {bem::Bc::kNeumann, 0.0, -1};
}

// Appends a closed shape of the scene as one boundary (a circle as chords of about the element
// size, at least 12; a polygon's segments cut to the element size).
void AddShape(bem::Mesh& mesh, const model::Shape& shape, bool water_inside, const bem::TagBc& bc,
              const bem::Meshing& m, const std::string& name,
              bem::BoundaryKind kind = bem::BoundaryKind::kMixed, double ratio = 1.0) {
  if (shape.kind == model::Shape::Kind::kCircle) {
    const int n = CircleChords(shape.radius, m.element_size);
    bem::AddCircle(
        mesh, shape.center, shape.radius, n, water_inside, [&](const Vec2&) { return bc(0); }, name,
        kind, ratio);
    return;
  }
  if (auto why = FindSelfIntersection(shape.vertices)) throw InputError(name + ": " + *why);
  const TaggedPolygon p{shape.vertices, std::vector<int>(shape.vertices.size(), 0), {}};
  bem::AddPolygon(mesh, p, water_inside, bc, m, name, kind, ratio);
}
}  // namespace

int CircleChords(double radius, double element_size) {
  return std::max(12, static_cast<int>(std::ceil(2 * kPi * radius / element_size)));
}

std::string ElectrodeName(int index) {
  return "e" + std::to_string(index + 1);
}

bem::Mesh BuildSceneMesh(const model::Scene& s, const ElectricMeshing& meshing) {
  bem::Mesh mesh;
  bem::Meshing m;
  m.element_size = meshing.scene_element_m;
  bem::Meshing objects = m, electrodes = m;
  objects.element_size = meshing.ObjectElement();
  electrodes.element_size = meshing.ElectrodeElement();
  if (s.tank) {
    AddShape(
        mesh, *s.tank, true, [](int) { return Insulating(); }, m, "tank");
  }
  for (const model::SceneObject& o : s.objects) {
    if (o.mesh)
      throw InputError("object '" + o.name +
                       "': a mesh body needs the 3-D model (electric.model: 3d)");
    if (o.sphere_z_m)
      throw InputError("object '" + o.name +
                       "': a sphere needs the 3-D model (electric.model: 3d); the 2-D model's "
                       "bodies are vertical prisms (shape: circle)");
    const bem::BoundaryKind kind =
        o.material == model::Material::kInsulating         ? bem::BoundaryKind::kMixed
        : o.material == model::Material::kPerfectConductor ? bem::BoundaryKind::kFloating
                                                           : bem::BoundaryKind::kTransmission;
    const double ratio = o.material == model::Material::kFiniteConductor
                             ? o.conductivity_S_m / s.conductivity_S_m
                             : 1.0;
    AddShape(
        mesh, o.shape, false, [](int) { return Insulating(); }, objects, "object '" + o.name + "'",
        kind, ratio);
  }
  const int first_id = static_cast<int>(model::RobotGeometry{}.electrodes.size());
  for (std::size_t i = 0; i < s.electrodes.size(); ++i) {
    const model::SceneElectrode& e = s.electrodes[i];
    if (e.z_m)
      throw InputError("electrode '" + e.name +
                       "': center_m [x, y, z] is a sphere, for the 3-D model (electric.model: "
                       "3d); the 2-D model takes [x, y]");
    const bem::ElementBc bc{bem::Bc::kDirichlet, e.potential_V, first_id + static_cast<int>(i)};
    AddShape(
        mesh, model::Shape::Circle(e.center, e.radius_m), false, [bc](int) { return bc; },
        electrodes, "electrode '" + e.name + "'");
  }
  return mesh;
}

bem::Mesh BuildRobotMesh(const model::RobotGeometry& g, const Pose2& nose,
                         const std::array<double, 2>& joints, const ElectricMeshing& meshing) {
  model::RobotGeometry geometry = g;
  geometry.arc_segment_m = std::min(g.arc_segment_m, meshing.robot_element_m);
  const TaggedPolygon outline = model::RobotOutline(geometry, nose, joints);
  bem::Meshing m;
  m.element_size = meshing.robot_element_m;
  m.grading = bem::Grading::kAlgebraic;
  m.graded_zone = 3.0 * meshing.robot_element_m;
  if (meshing.robot_skin_element_m) {
    const double skin = *meshing.robot_skin_element_m, fine = meshing.robot_element_m;
    m.size_of_tag = [skin, fine](int tag) { return tag == model::kSkinTag ? skin : fine; };
  }
  bem::Mesh mesh;
  bem::AddPolygon(
      mesh, outline, false,
      [&](int tag) {
        if (tag == model::kSkinTag) return Insulating();
        return bem::ElementBc{bem::Bc::kDirichlet, g.electrodes[tag - 1].potential_V, tag - 1};
      },
      m, "robot");
  return mesh;
}

std::vector<bem::BodyKey> RobotBodyKeys(const model::RobotGeometry& geometry, const Pose2& nose,
                                        const std::array<double, 2>& joints,
                                        const bem::Mesh& robot) {
  std::vector<Vec2> points;  // per element: midpoint, a, b
  points.reserve(3 * robot.elements.size());
  for (const bem::Element& e : robot.elements) {
    points.push_back(e.Midpoint());
    points.push_back(e.a);
    points.push_back(e.b);
  }
  const std::vector<model::BodyPoint> body = model::ToBody(geometry, nose, joints, points);
  std::vector<bem::BodyKey> keys(robot.elements.size());
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const model::BodyPoint &mid = body[3 * i], &a = body[3 * i + 1], &b = body[3 * i + 2];
    // The ends count only when the whole element lies beside one link.
    keys[i] = {mid.link, mid.local, a.link == mid.link && b.link == mid.link, a.local, b.local};
  }
  return keys;
}

void ValidateElectricScene(const bem::Mesh& scene, const bem::Mesh& robot) {
  bem::Mesh all = scene;
  bem::Append(all, robot);
  bem::ValidateMesh(all);
}

}  // namespace efish::electric
