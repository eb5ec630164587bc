#include "efish/sim/electric_scene.h"

#include <cmath>

#include "efish/core/error.h"

namespace efish {

namespace {
bem::ElementBc Insulating() {
  return {bem::Bc::kNeumann, 0.0, -1};
}

TaggedPolygon Rectangle(const Vec2& center, const Vec2& size, double angle) {
  const Pose2 pose{center, angle};
  const Vec2 h = 0.5 * size;
  return {{pose.Apply({-h.x(), -h.y()}), pose.Apply({h.x(), -h.y()}), pose.Apply({h.x(), h.y()}),
           pose.Apply({-h.x(), h.y()})},
          {0, 0, 0, 0},
          {}};
}
}  // namespace

std::string ElectrodeName(int index) {
  return "e" + std::to_string(index + 1);
}

bem::Mesh BuildSceneMesh(const Scenario& s, const ElectricMeshing& meshing) {
  bem::Mesh mesh;
  bem::Meshing m;
  m.element_size = meshing.scene_element_m;
  switch (s.tank.shape) {
    case TankShape::kRectangle:
      bem::AddPolygon(
          mesh, Rectangle(s.tank.center_m, s.tank.size_m, 0.0), true,
          [](int) { return Insulating(); }, m, "tank");
      break;
    case TankShape::kPolygon: {
      TaggedPolygon p{s.tank.vertices_m, std::vector<int>(s.tank.vertices_m.size(), 0), {}};
      if (auto why = FindSelfIntersection(p.vertices)) throw InputError("tank: " + *why);
      bem::AddPolygon(
          mesh, p, true, [](int) { return Insulating(); }, m, "tank");
      break;
    }
    case TankShape::kNone:
      break;
  }
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectOptions& o = s.objects[i];
    const std::string name = "object '" + o.name + "'";
    const bem::BoundaryKind kind = o.material == Material::kInsulating ? bem::BoundaryKind::kMixed
                                   : o.material == Material::kConducting
                                       ? bem::BoundaryKind::kFloating
                                       : bem::BoundaryKind::kTransmission;
    const double ratio =
        o.material == Material::kConductive ? o.conductivity_S_m / s.water.conductivity_S_m : 1.0;
    switch (o.shape) {
      case ObjectShape::kCircle: {
        const int n =
            std::max(12, static_cast<int>(std::ceil(2 * kPi * o.radius_m / m.element_size)));
        bem::AddCircle(
            mesh, o.center_m, o.radius_m, n, false, [](const Vec2&) { return Insulating(); }, name,
            kind, ratio);
        break;
      }
      case ObjectShape::kRectangle:
        bem::AddPolygon(
            mesh, Rectangle(o.center_m, o.size_m, DegToRad(o.angle_deg)), false,
            [](int) { return Insulating(); }, m, name, kind, ratio);
        break;
      case ObjectShape::kPolygon: {
        TaggedPolygon p{o.vertices_m, std::vector<int>(o.vertices_m.size(), 0), {}};
        if (auto why = FindSelfIntersection(p.vertices)) throw InputError(name + ": " + *why);
        bem::AddPolygon(
            mesh, p, false, [](int) { return Insulating(); }, m, name, kind, ratio);
        break;
      }
    }
  }
  const int first_id = static_cast<int>(RobotGeometry{}.electrodes.size());
  for (std::size_t i = 0; i < s.electric.electrodes.size(); ++i) {
    const auto& e = s.electric.electrodes[i];
    const int n = std::max(12, static_cast<int>(std::ceil(2 * kPi * e.radius_m / m.element_size)));
    const bem::ElementBc bc{bem::Bc::kDirichlet, e.potential_V, first_id + static_cast<int>(i)};
    bem::AddCircle(
        mesh, e.center_m, e.radius_m, n, false, [bc](const Vec2&) { return bc; },
        "electrode '" + e.name + "'");
  }
  return mesh;
}

bem::Mesh BuildRobotMesh(const RobotGeometry& g, const Pose2& nose,
                         const std::array<double, 2>& joints, const ElectricMeshing& meshing) {
  RobotGeometry geometry = g;
  geometry.arc_segment_m = std::min(g.arc_segment_m, meshing.robot_element_m);
  const TaggedPolygon outline = RobotOutline(geometry, nose, joints);
  bem::Meshing m;
  m.element_size = meshing.robot_element_m;
  m.grading = bem::Grading::kAlgebraic;
  m.graded_zone = 3.0 * meshing.robot_element_m;
  bem::Mesh mesh;
  bem::AddPolygon(
      mesh, outline, false,
      [&](int tag) {
        if (tag == kSkinTag) return Insulating();
        return bem::ElementBc{bem::Bc::kDirichlet, g.electrodes[tag - 1].potential_V, tag - 1};
      },
      m, "robot");
  return mesh;
}

void ValidateElectricScene(const bem::Mesh& scene, const bem::Mesh& robot) {
  bem::Mesh all = scene;
  bem::Append(all, robot);
  bem::ValidateMesh(all);
}

}  // namespace efish
