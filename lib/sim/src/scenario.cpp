#include "efish/sim/scenario.h"

#include <sstream>

#include "efish/core/io.h"
#include "efish/model/amphibot.h"
#include "efish/sim/mapping.h"

namespace efish {

namespace {

void CheckCrossFields(const Scenario& s, const schema::Reader& r) {
  const YAML::Node none;
  if (s.tank.shape == TankShape::kPolygon && s.tank.vertices_m.size() < 3) {
    r.Fail(
        "tank.vertices_m",
        "a polygon tank needs at least 3 vertices, got " + std::to_string(s.tank.vertices_m.size()),
        none);
  }
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const auto& o = s.objects[i];
    const std::string path = "objects[" + std::to_string(i) + "]";
    if (o.shape == ObjectShape::kPolygon && o.vertices_m.size() < 3) {
      r.Fail(
          path + ".vertices_m",
          "a polygon object needs at least 3 vertices, got " + std::to_string(o.vertices_m.size()),
          none);
    }
    if (o.material == Material::kFiniteConductor && !(o.conductivity_S_m > 0.0)) {
      r.Fail(path + ".conductivity_S_m", "a 'conductive' object needs a positive conductivity_S_m",
             none);
    }
  }
  for (std::size_t i = 1; i < s.control.schedule.size(); ++i) {
    if (!(s.control.schedule[i].t_s > s.control.schedule[i - 1].t_s)) {
      r.Fail("control.schedule[" + std::to_string(i) + "].t_s", "schedule times must increase",
             none);
    }
  }
  if (s.robot.joints_deg.size() != 2) {
    r.Fail("robot.joints_deg",
           "expected 2 joint angles (q1, q2), got " + std::to_string(s.robot.joints_deg.size()),
           none);
  }
  if (s.robot.electrodes.size() != RobotGeometry{}.electrodes.size()) {
    r.Fail("robot.electrodes",
           "expected 5 electrodes (e1 left, e2 front, e3 right, e4, e5), got " +
               std::to_string(s.robot.electrodes.size()),
           none);
  }
  if (s.electric.model == ElectricModelKind::k3d) {
    if (!s.objects.empty())
      r.Fail("objects", "objects are not modelled with electric.model 3d yet", none);
    if (!s.electric.electrodes.empty())
      r.Fail("electric.electrodes",
             "free-standing electrodes are not modelled with electric.model 3d yet", none);
    if (s.tank.shape == TankShape::kPolygon)
      r.Fail("tank.shape", "electric.model 3d needs a rectangle tank (or none)", none);
    const double axis = s.robot.start.depth_m.value_or(0.5 * s.tank.depth_m);
    const double half = 0.5 * s.robot.body.height_m;
    if (s.robot.present && !(axis - half > 0 && axis + half < s.tank.depth_m)) {
      r.Fail("robot.start.depth_m",
             "the body (height " + std::to_string(s.robot.body.height_m) + " m) at " +
                 std::to_string(axis) +
                 " m must lie between the floor and the free surface "
                 "(tank.depth_m = " +
                 std::to_string(s.tank.depth_m) + " m)",
             none);
    }
  }
  try {
    MassSegmentsOf(RobotGeometryOf(s));
  } catch (const InputError& e) {
    r.Fail("robot", e.what(), none);  // body and electrodes together
  }
}

}  // namespace

std::vector<RobotElectrodeOptions> DefaultRobotElectrodes() {
  std::vector<RobotElectrodeOptions> out;
  for (const ElectrodeSpec& e : RobotGeometry{}.electrodes) {
    out.push_back({e.arclength_m, e.size_m,
                   e.side > 0   ? ElectrodeSide::kLeft
                   : e.side < 0 ? ElectrodeSide::kRight
                                : ElectrodeSide::kNose,
                   e.potential_V});
  }
  return out;
}

Scenario ParseScenario(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root || root.IsNull()) throw InputError(source + ": the file is empty");
  if (!root.IsMap()) throw InputError(source + ": expected a map of keys at the top level");
  for (const auto& o : overrides) schema::ApplyOverride(root, o);

  Scenario s;
  schema::Reader reader(root, "", source);
  s.Visit(reader);
  reader.Finish();
  CheckCrossFields(s, reader);
  return s;
}

Scenario LoadScenario(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides) {
  return ParseScenario(ReadTextFile(path), path.string(), overrides);
}

std::string ScenarioToYaml(const Scenario& scenario) {
  return schema::EmitYaml(schema::Writer::ToNode(scenario));
}

}  // namespace efish
