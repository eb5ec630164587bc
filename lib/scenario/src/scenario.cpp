#include "efish/scenario/scenario.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "efish/bem3d/meshes.h"
#include "efish/core/io.h"
#include "efish/core/polyline.h"
#include "efish/model/amphibot.h"
#include "efish/scenario/mapping.h"

namespace efish::scenario {

namespace {

double ShapePerimeter(const model::Shape& shape) {
  return shape.kind == model::Shape::Kind::kCircle ? 2 * kPi * shape.radius
                                                   : Perimeter(shape.vertices);
}

std::string Num(double x) {
  std::ostringstream os;
  os << x;
  return os.str();
}

// A sphere (object or electrode) must lie in the water: above the floor, below the free surface.
void CheckSphereInWater(const Scenario& s, const schema::Reader& r, const std::string& path,
                        double z, double radius) {
  if (s.tank.shape == TankShape::kNone) return;  // unbounded water
  const std::string what =
      "the sphere (radius " + Num(radius) + " m, centre at z = " + Num(z) + " m) crosses ";
  if (!(z - radius > 0))
    r.Fail(path + ".center_m", what + "the floor (z = 0): it must lie in the water", {});
  if (!(z + radius < s.tank.depth_m))
    r.Fail(path + ".center_m",
           what + "the free surface (tank.depth_m = " + Num(s.tank.depth_m) +
               " m): it must lie in the water",
           {});
}

// Which bodies each electric model holds: spheres ([x, y, z]) in 3-D only; in 3-D, columns
// through the water column are circles between a floor and a surface, not finite conductors.
void CheckBodiesIn3d(const Scenario& s, const schema::Reader& r) {
  const bool three = s.electric.model == ElectricModelKind::k3d;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectOptions& o = s.objects[i];
    const std::string path = "objects[" + std::to_string(i) + "]";
    if (o.shape == ObjectShape::kMesh) {
      if (!three) r.Fail(path + ".shape", "a mesh body needs electric.model: 3d", {});
      if (o.mesh_file.empty())
        r.Fail(path + ".mesh_file", "a mesh body needs its Gmsh file (MSH 4.1 ASCII)", {});
      if (o.mesh_group.empty())
        r.Fail(path + ".mesh_group", "a mesh body needs the name of its physical surface group",
               {});
      continue;
    }
    if (o.shape == ObjectShape::kSphere) {
      if (!three)
        r.Fail(path + ".shape",
               "a sphere needs electric.model: 3d (the 2-D model's bodies are vertical prisms: "
               "use circle)",
               {});
      if (!o.center_m.z)
        r.Fail(path + ".center_m",
               "a sphere needs [x, y, z] (z: the centre's height above the floor)", {});
      CheckSphereInWater(s, r, path, *o.center_m.z, o.radius_m);
      continue;
    }
    if (o.center_m.z)
      r.Fail(path + ".center_m",
             "a " + std::string(o.shape == ObjectShape::kCircle ? "circle" : "prism") +
                 " spans the whole water column: give [x, y] (only a sphere takes [x, y, z])",
             {});
    if (!three) continue;
    if (o.shape != ObjectShape::kCircle)
      r.Fail(path + ".shape",
             "electric.model 3d holds circle columns and spheres; rectangle and polygon columns "
             "are not modelled in 3-D yet",
             {});
    if (s.tank.shape == TankShape::kNone)
      r.Fail(path + ".shape",
             "a circle column spans the water from the floor to the free surface: in 3-D it "
             "needs a tank (tank.shape: rectangle); in unbounded water use a sphere",
             {});
    if (o.material == model::Material::kFiniteConductor)
      r.Fail(path + ".material",
             "a conductive (finite conductivity) column is not modelled in 3-D yet: use a "
             "sphere, or an insulating or conducting column",
             {});
  }
  for (std::size_t i = 0; i < s.electric.electrodes.size(); ++i) {
    const ElectrodeBodyOptions& e = s.electric.electrodes[i];
    const std::string path = "electric.electrodes[" + std::to_string(i) + "]";
    if (three && !e.center_m.z)
      r.Fail(path + ".center_m",
             "with electric.model 3d a free-standing electrode is a sphere: give [x, y, z] (z: "
             "its centre's height above the floor)",
             {});
    if (!three && e.center_m.z)
      r.Fail(path + ".center_m",
             "[x, y, z] is a sphere electrode, for electric.model 3d; the 2-D model takes [x, y]",
             {});
    if (three) CheckSphereInWater(s, r, path, *e.center_m.z, e.radius_m);
    // The outputs name each current by its electrode: a free-standing electrode named like one
    // of the robot's, or like another free-standing one, would replace it there.
    for (int k = 1; k <= 5 && s.robot.present; ++k) {
      if (e.name == "e" + std::to_string(k))
        r.Fail(path + ".name",
               "'" + e.name + "' is the name of the robot's electrode e" + std::to_string(k) +
                   " (the outputs name each current by its electrode): choose another name",
               {});
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (s.electric.electrodes[j].name == e.name)
        r.Fail(path + ".name",
               "'" + e.name + "' is also electric.electrodes[" + std::to_string(j) +
                   "]'s name (the outputs name each current by its electrode): choose another",
               {});
    }
  }
}

// The electric solves happen every round(1 / (rate_hz dt_s)) dynamics steps: a rate above one
// solve per step, or one that is not a whole number of steps, would run at another rate than the
// file says; a run shorter than one electric period senses nothing.
void CheckTiming(const Scenario& s, const schema::Reader& r) {
  const double rate = s.electric.rate_hz, dt = s.simulation.dt_s;
  const double steps = 1.0 / (rate * dt);
  if (steps < 1.0 - 1e-9)
    r.Fail("electric.rate_hz",
           Num(rate) + " Hz cannot be honoured with simulation.dt_s = " + Num(dt) +
               " s: at most one electric solve per dynamics step (rate_hz <= 1 / dt_s = " +
               Num(1.0 / dt) + " Hz)",
           {});
  if (std::abs(steps - std::round(steps)) > 1e-6 * steps)
    r.Fail("electric.rate_hz",
           Num(rate) + " Hz is not a whole number of dynamics steps (1 / (rate_hz dt_s) = " +
               Num(steps) + "): the solves would run at " + Num(1.0 / (std::round(steps) * dt)) +
               " Hz; choose rate_hz = 1 / (k dt_s) for a whole k",
           {});
  if (s.simulation.duration_s * rate < 1.0 - 1e-9)
    r.Fail("simulation.duration_s",
           Num(s.simulation.duration_s) + " s is shorter than one electric period (1 / rate_hz = " +
               Num(1.0 / rate) + " s): the run would sense nothing",
           {});
}

// tcp://host:port with a port from 1 to 65535 (a larger number would bind some other port).
void CheckEndpoints(const Scenario& s, const schema::Reader& r) {
  const std::pair<const char*, const std::string*> endpoints[] = {
      {"network.swim_endpoint", &s.network.swim_endpoint},
      {"network.electric_endpoint", &s.network.electric_endpoint},
      {"network.control_endpoint", &s.network.control_endpoint}};
  for (const auto& [key, value] : endpoints) {
    const std::string& e = *value;
    const auto colon = e.rfind(':');
    bool ok = e.rfind("tcp://", 0) == 0 && colon != std::string::npos && colon > 6 &&
              colon + 1 < e.size() && e.size() - colon - 1 <= 5;
    long port = 0;
    if (ok) {
      for (std::size_t i = colon + 1; i < e.size(); ++i) {
        if (e[i] < '0' || e[i] > '9') ok = false;
      }
      if (ok) port = std::stol(e.substr(colon + 1));
    }
    if (!ok || port < 1 || port > 65535)
      r.Fail(key, "expected tcp://HOST:PORT with a port from 1 to 65535, got '" + e + "'", {});
  }
}

// The mesh a scenario asks for must fit in memory: estimate its elements from the shapes'
// perimeters (2-D) or areas (3-D) over the element sizes, before anything is allocated, and
// refuse with the estimate and the limit when the dense matrices (the influence matrix and its
// factors, 16 bytes per pair of elements) would not fit in this machine's memory.
void CheckMeshSize(const Scenario& s, const schema::Reader& r) {
  const YAML::Node none;
  model::Scene scene;
  model::RobotGeometry g;
  try {
    scene = SceneOf(s);
    g = RobotGeometryOf(s);
  } catch (const InputError&) {
    return;  // an impossible shape: its own check names it
  }
  // Elements per kind of boundary, each with the key that sets its size (the message names the
  // key of the largest part).
  struct Part {
    double elements = 0.0;
    std::string key;
  };
  std::vector<Part> scene_parts;
  Part robot;
  if (s.electric.model == ElectricModelKind::k2d) {
    const electric::ElectricMeshing& m = s.electric.meshing;
    Part walls{0.0, "electric.element_size_m"};
    Part objects{0.0, m.object_element_m ? "electric.object_element_size_m" : walls.key};
    Part electrodes{0.0, m.electrode_element_m ? "electric.electrode_element_size_m" : walls.key};
    if (scene.tank) walls.elements = ShapePerimeter(*scene.tank) / m.scene_element_m;
    for (const model::SceneObject& o : scene.objects)
      objects.elements += ShapePerimeter(o.shape) / m.ObjectElement();
    for (const model::SceneElectrode& e : scene.electrodes)
      electrodes.elements += electric::CircleChords(e.radius_m, m.ElectrodeElement());
    scene_parts = {walls, objects, electrodes};
    robot.key = "electric.robot_element_size_m";
    if (s.robot.present && !m.robot_skin_element_m) {
      robot.elements = (2 * g.length_m + kPi * g.width_m / 2) / m.robot_element_m;
    } else if (s.robot.present) {
      // The electrodes and the nose arc at robot_element_size_m, the sides at the skin's size.
      double fine = kPi * g.width_m / 2;
      for (const model::ElectrodeSpec& e : g.electrodes) fine += e.size_m;
      const double coarse = 2 * g.length_m / *m.robot_skin_element_m;
      robot.elements = fine / m.robot_element_m + coarse;
      if (coarse > fine / m.robot_element_m) robot.key = "electric.robot_skin_element_size_m";
    }
  } else {
    const Mesh3dOptions& m = s.electric.mesh_3d;
    const double scale = m.SizeScale();
    auto triangles = [scale](double area, double h) {
      return area / (std::sqrt(3.0) / 4 * h * h * scale * scale);
    };
    // A sphere of n rings has about 2.5 n^2 triangles (8 rings: 160; 32 rings: 2604).
    const double accuracy = m.accuracy > 0 && m.accuracy < 1 ? m.accuracy : 0.01;  // else refused
    const double rings = bem3d::RingsForAccuracy(accuracy), sphere_min = 2.5 * rings * rings;
    Part tank{0.0, "electric.mesh_3d.tank_element_size_m"};
    Part objects{0.0, "electric.mesh_3d.object_element_size_m"};
    if (scene.tank) {
      const double p = ShapePerimeter(*scene.tank), d = s.tank.depth_m;
      // The walls, the floor and the free surface (twice the tank's plan area).
      const double a = std::abs(SignedArea(scene.tank->vertices));
      tank.elements = triangles(p * d + 2 * a, m.tank_element_size_m);
    }
    for (const model::SceneObject& o : scene.objects) {
      if (o.mesh) continue;  // read from its file
      const double area = o.sphere_z_m ? 4 * kPi * o.shape.radius * o.shape.radius
                                       : ShapePerimeter(o.shape) * s.tank.depth_m;
      objects.elements += o.sphere_z_m
                              ? std::max(sphere_min, triangles(area, m.object_element_size_m))
                              : triangles(area, m.object_element_size_m);
    }
    scene_parts = {tank, objects};
    robot.key = "electric.mesh_3d.robot_element_size_m";
    if (s.robot.present) {
      robot.elements = triangles(2 * (g.width_m + g.height_m) * g.length_m, m.robot_element_size_m);
    }
  }
  double scene_elements = 0.0;
  Part largest = robot;
  for (const Part& p : scene_parts) {
    scene_elements += p.elements;
    if (p.elements > largest.elements) largest = p;
  }
  const double robot_elements = robot.elements;
  const double elements = scene_elements + robot_elements;
  // Dense: the matrix and its LU. Compressed (3-D): both layers' blocks and the preconditioner,
  // about 27 kB a triangle (peak) at 1e5 triangles and the default tolerance, growing as log N
  // (bench_bem3d BM_Compressed3Solve, docs/bem3d.md).
  const bool compressed = s.electric.model == ElectricModelKind::k3d &&
                          s.electric.mesh_3d.solver == Solver3d::kCompressed;
  const double bytes = compressed
                           ? 27e3 * elements * std::max(1.0, std::log2(elements) / std::log2(1e5))
                           : 16.0 * elements * elements;
  const double limit = PhysicalMemoryBytes();
  if (limit > 0 && bytes > limit) {
    std::ostringstream os;
    os.precision(3);
    os << "the electric mesh would have about " << elements << " elements (scene " << scene_elements
       << ", robot " << robot_elements << ") and its " << (compressed ? "compressed" : "dense")
       << " matrices about " << bytes / 1e9 << " GB, more than this machine's " << limit / 1e9
       << " GB of memory: use larger element sizes";
    r.Fail(largest.key, os.str(), none);
  }
}

// " ('A')" for an object named A; nothing for one left at the default name.
std::string NameSuffix(const ObjectOptions& o) {
  return o.name.empty() || o.name == ObjectOptions{}.name ? std::string() : " ('" + o.name + "')";
}

// Two of the scene's shapes share some area (their contours cross, or one holds the other).
bool Overlap(const model::Shape& a, const model::Shape& b) {
  if (a.kind == model::Shape::Kind::kCircle && b.kind == model::Shape::Kind::kCircle)
    return (a.center - b.center).norm() < a.radius + b.radius;
  if (a.kind == model::Shape::Kind::kCircle) return Overlap(b, a);
  return b.Crosses(a.vertices) || b.Contains(a.vertices.front()) ||
         PointInPolygon(b.BoundaryPoint(), a.vertices);
}

// One shape lies inside the tank, clear of its wall.
bool InsideTank(const model::Shape& tank, const model::Shape& body) {
  if (body.kind == model::Shape::Kind::kCircle)
    return tank.Contains(body.center) && tank.DistanceToBoundary(body.center) > body.radius;
  return !tank.Crosses(body.vertices) && tank.Contains(body.vertices.front());
}

// The scene's geometry, at --check and with the key: polygons that cross themselves, objects
// outside the tank or overlapping one another. (The electric model checks the same at run time,
// by the objects' names; the robot's start body is CheckStartBody's.)
void CheckSceneGeometry(const Scenario& s, const schema::Reader& r) {
  const YAML::Node none;
  model::Scene scene;
  try {
    scene = SceneOf(s);
  } catch (const InputError&) {
    return;  // an object that cannot be built: its own check names it
  }
  auto key = [](std::size_t i) { return "objects[" + std::to_string(i) + "]"; };
  auto named = [&](std::size_t i) { return NameSuffix(s.objects[i]); };
  auto path = [&](std::size_t i) { return key(i) + named(i); };
  if (scene.tank && scene.tank->kind == model::Shape::Kind::kPolygon) {
    if (auto why = FindSelfIntersection(scene.tank->vertices))
      r.Fail("tank.vertices_m", "the tank's polygon crosses itself: " + *why, none);
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const model::Shape& shape = scene.objects[i].shape;
    if (s.objects[i].shape == ObjectShape::kPolygon) {
      if (auto why = FindSelfIntersection(shape.vertices))
        r.Fail(key(i) + ".vertices_m", "the polygon crosses itself: " + *why, none);
    }
    if (scene.tank && !InsideTank(*scene.tank, shape)) {
      r.Fail(key(i),
             "the object" + named(i) +
                 " is not inside the tank (it crosses the wall or lies "
                 "outside)",
             none);
    }
  }
  // Prisms through the water column can overlap; spheres and Gmsh bodies are checked by the 3-D
  // model in 3-D.
  auto prism = [&](std::size_t i) {
    return !scene.objects[i].sphere_z_m && !scene.objects[i].mesh;
  };
  for (std::size_t j = 0; j < scene.objects.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      if (prism(i) && prism(j) && Overlap(scene.objects[i].shape, scene.objects[j].shape))
        r.Fail(key(j), "the object" + named(j) + " overlaps " + path(i), none);
    }
  }
  // Gmsh bodies (3-D): each against every other body by its plan view's convex hull and its
  // height range, the rule contacts use (a sphere electrode inside one was solved and carried
  // current). Columns span the water, spheres [z - r, z + r].
  struct Extent {
    std::string key, label;
    model::Shape plan;
    double z0, z1;
  };
  std::vector<Extent> extents;
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const model::SceneObject& o = scene.objects[i];
    const double radius = o.shape.radius;
    if (o.mesh) {
      extents.push_back(
          {key(i), "the Gmsh body" + named(i), o.shape, o.mesh->z_min, o.mesh->z_max});
    } else if (o.sphere_z_m) {
      extents.push_back({key(i), "the sphere" + named(i), o.shape, *o.sphere_z_m - radius,
                         *o.sphere_z_m + radius});
    } else {
      extents.push_back({key(i), "the object" + named(i), o.shape, -inf, inf});
    }
  }
  for (std::size_t i = 0; i < scene.electrodes.size() && i < s.electric.electrodes.size(); ++i) {
    const model::SceneElectrode& e = scene.electrodes[i];
    const double z0 = e.z_m ? *e.z_m - e.radius_m : -inf, z1 = e.z_m ? *e.z_m + e.radius_m : inf;
    extents.push_back({"electric.electrodes[" + std::to_string(i) + "].center_m",
                       "the electrode '" + e.name + "'", model::Shape::Circle(e.center, e.radius_m),
                       z0, z1});
  }
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (!scene.objects[i].mesh) continue;
    for (std::size_t j = 0; j < extents.size(); ++j) {
      if (j == i || (j < scene.objects.size() && scene.objects[j].mesh && j < i)) continue;
      const Extent &m = extents[i], &b = extents[j];
      if (b.z0 < m.z1 && m.z0 < b.z1 && Overlap(m.plan, b.plan))
        r.Fail(j < i ? m.key : b.key,
               (j < i ? m.label : b.label) + " overlaps " + (j < i ? b.label : m.label) +
                   " (the Gmsh body by the convex hull of its plan view and its height range, "
                   "as contacts see it): bodies must not touch",
               none);
    }
  }
  // Free-standing electrodes: in the tank and clear of the prisms, and (2-D cylinders) of one
  // another, as the electric model requires when it is built (3-D spheres among themselves and
  // against columns: CheckBodiesApartIn3d).
  for (std::size_t j = 0; j < scene.electrodes.size() && j < s.electric.electrodes.size(); ++j) {
    const model::SceneElectrode& e = scene.electrodes[j];
    const model::Shape circle = model::Shape::Circle(e.center, e.radius_m);
    const std::string at = "electric.electrodes[" + std::to_string(j) + "]";
    const std::string label = "the electrode '" + e.name + "'";
    if (scene.tank && !InsideTank(*scene.tank, circle))
      r.Fail(at + ".center_m",
             label + " is not inside the tank (it crosses the wall or lies outside)", none);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
      if (!prism(i) || (e.z_m && scene.objects[i].shape.kind == model::Shape::Kind::kCircle))
        continue;
      if (Overlap(scene.objects[i].shape, circle))
        r.Fail(at + ".center_m",
               label + " overlaps " + path(i) + " (one lies inside or across the other)", none);
    }
    for (std::size_t i = 0; i < j && !e.z_m; ++i) {
      const model::SceneElectrode& o = scene.electrodes[i];
      if (!o.z_m && Overlap(model::Shape::Circle(o.center, o.radius_m), circle))
        r.Fail(
            at + ".center_m",
            label + " overlaps electric.electrodes[" + std::to_string(i) + "] ('" + o.name + "')",
            none);
    }
  }
}

// In 3-D the spheres (objects and free-standing electrodes) and the circle columns through the
// water column must stay apart, as the 2-D model's bodies must: a sphere inside or across
// another body was meshed and solved (an electrode inside an insulating sphere carried current).
void CheckBodiesApartIn3d(const Scenario& s, const schema::Reader& r) {
  if (s.electric.model != ElectricModelKind::k3d) return;
  struct Body {
    std::string path, label;
    Vec2 xy;
    std::optional<double> z;  // a sphere's centre height; none: a column through the water
    double radius;
  };
  std::vector<Body> bodies;
  for (std::size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectOptions& o = s.objects[i];
    if (o.shape != ObjectShape::kSphere && o.shape != ObjectShape::kCircle) continue;
    if (o.shape == ObjectShape::kSphere && !o.center_m.z) continue;  // its own check names it
    bodies.push_back({"objects[" + std::to_string(i) + "]" + NameSuffix(o),
                      o.shape == ObjectShape::kSphere ? "sphere" : "column", o.center_m.xy,
                      o.shape == ObjectShape::kSphere ? o.center_m.z : std::nullopt, o.radius_m});
  }
  for (std::size_t i = 0; i < s.electric.electrodes.size(); ++i) {
    const ElectrodeBodyOptions& e = s.electric.electrodes[i];
    if (!e.center_m.z) continue;
    bodies.push_back({"electric.electrodes[" + std::to_string(i) + "] ('" + e.name + "')",
                      "sphere electrode", e.center_m.xy, e.center_m.z, e.radius_m});
  }
  for (std::size_t j = 0; j < bodies.size(); ++j) {
    for (std::size_t i = 0; i < j; ++i) {
      const Body &a = bodies[i], &b = bodies[j];
      if (!a.z && !b.z) continue;  // two columns: CheckSceneGeometry's
      // Two spheres: centres in 3-D; a sphere and a column: the column spans every height.
      const double gap =
          a.z && b.z ? std::hypot((a.xy - b.xy).norm(), *a.z - *b.z) : (a.xy - b.xy).norm();
      if (gap < a.radius + b.radius) {
        const std::string key = b.path.substr(0, b.path.find(" ("));
        r.Fail(key,
               "the " + b.label + " overlaps " + a.path + " (a " + a.label + "): their centres " +
                   (a.z && b.z ? "are " : "are, across, ") + Num(gap) +
                   " m apart, less than their radii's sum " + Num(a.radius + b.radius) +
                   " m; bodies must not touch",
               {});
      }
    }
  }
}

// The joints must stay in the range the outline is tested for (kOutlineJointRangeDeg): the
// start angles, and the CPG's set points, which reach at most amplitude + |curvature| (the
// CPG's amplitude and offset approach their commands critically damped, docs/control.md).
void CheckJointRange(const Scenario& s, const schema::Reader& r) {
  const YAML::Node none;
  const double limit = model::kOutlineJointRangeDeg;
  auto format = [](double x) {
    std::ostringstream m;
    m << x;
    return m.str();
  };
  if (s.robot.joints_deg.size() == 2) {
    const std::string why = model::JointRangeProblem(StartJointsOf(s));
    if (!why.empty()) r.Fail("robot.joints_deg", why, none);
  }
  if (!s.robot.present) return;
  std::string amplitude_key = "robot.gait.amplitude_deg",
              curvature_key = "robot.gait.curvature_deg";
  double amplitude = s.robot.gait.amplitude_deg, curvature = std::abs(s.robot.gait.curvature_deg);
  for (std::size_t i = 0; i < s.control.schedule.size(); ++i) {
    const ScheduleStep& st = s.control.schedule[i];
    const std::string at = "control.schedule[" + std::to_string(i) + "].";
    if (st.amplitude_deg && *st.amplitude_deg > amplitude) {
      amplitude = *st.amplitude_deg;
      amplitude_key = at + "amplitude_deg";
    }
    if (st.curvature_deg && std::abs(*st.curvature_deg) > curvature) {
      curvature = std::abs(*st.curvature_deg);
      curvature_key = at + "curvature_deg";
    }
  }
  if (s.control.mode == ControlMode::kClosedLoop &&
      s.control.avoidance.max_curvature_deg > curvature) {
    curvature = s.control.avoidance.max_curvature_deg;
    curvature_key = "control.max_curvature_deg";
  }
  if (amplitude + curvature > limit + 1e-9) {
    r.Fail(amplitude_key,
           "the joints' set points reach " + format(amplitude) + " + " + format(curvature) +
               " deg (with " + curvature_key + "), beyond the +-" + format(limit) +
               " deg the robot's outline is tested for: lower the amplitude or the curvature",
           none);
  }
}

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
    if (o.material == model::Material::kFiniteConductor && !(o.conductivity_S_m > 0.0)) {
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
  CheckJointRange(s, r);
  if (s.robot.electrodes.size() != model::RobotGeometry{}.electrodes.size()) {
    r.Fail("robot.electrodes",
           "expected 5 electrodes (e1 left, e2 front, e3 right, e4, e5), got " +
               std::to_string(s.robot.electrodes.size()),
           none);
  }
  CheckBodiesIn3d(s, r);
  CheckTiming(s, r);
  CheckSceneGeometry(s, r);
  CheckBodiesApartIn3d(s, r);
  CheckMeshSize(s, r);
  CheckEndpoints(s, r);
  if (s.electric.model == ElectricModelKind::k3d) {
    if (s.electric.step == ElectricStep::kFast)
      r.Fail("electric.step",
             "fast is the 2-D model's step: electric.model 3d takes reuse or auto (its own step "
             "solver)",
             none);
    if (s.tank.shape == TankShape::kPolygon)
      r.Fail("tank.shape", "electric.model 3d needs a rectangle tank (or none)", none);
    const double axis = s.robot.start.depth_m.value_or(0.5 * s.tank.depth_m);
    const double half = 0.5 * s.robot.body.height_m;
    if (s.robot.present && s.tank.shape != TankShape::kNone &&  // unbounded: no floor
        !(axis - half > 0 && axis + half < s.tank.depth_m)) {
      r.Fail("robot.start.depth_m",
             "the body (height " + std::to_string(s.robot.body.height_m) + " m) at " +
                 std::to_string(axis) +
                 " m must lie between the floor and the free surface "
                 "(tank.depth_m = " +
                 std::to_string(s.tank.depth_m) + " m)",
             none);
    }
    // The rounded edges must leave each module electrode its flat side about the axis: 1.5
    // radii for a hemisphere's square of skin, half the size for a patch (docs/bem3d.md).
    const model::RobotGeometry& body = s.robot.body;
    if (s.robot.present &&
        !(2 * body.edge_radius_m < body.width_m && 2 * body.edge_radius_m < body.height_m)) {
      r.Fail("robot.body.edge_radius_m",
             "the radius of the rounded edges must be less than half the width and half the "
             "height",
             none);
    }
    const bool hemispheres = s.electric.mesh_3d.electrode_shape == Electrode3dShape::kHemisphere;
    for (std::size_t i = 0; s.robot.present && i < s.robot.electrodes.size(); ++i) {
      const RobotElectrodeOptions& e = s.robot.electrodes[i];
      if (e.arclength_m > s.robot.body.fin_start_m) continue;  // the fin's edges stay square
      const double needs = (hemispheres ? 0.75 : 0.5) * e.size_m;
      const double leaves = half - s.robot.body.edge_radius_m;
      if (needs > leaves + 1e-12) {
        r.Fail("robot.body.edge_radius_m",
               "electrode e" + std::to_string(i + 1) + " (" +
                   (hemispheres ? "a hemisphere" : "a patch") + " of " + std::to_string(e.size_m) +
                   " m) needs " + std::to_string(needs) +
                   " m of flat side above and below the axis, and this radius leaves " +
                   std::to_string(leaves) + " m",
               none);
      }
    }
  }
  try {
    model::MassSegmentsOf(RobotGeometryOf(s));
  } catch (const InputError& e) {
    r.Fail("robot", e.what(), none);  // body and electrodes together
  }
  // The time step against the joints' PD loop: RK4 on its fast mode (kd over the joints'
  // inertia with the added mass) is stable below dt = 2.785 / rate and accurate below about
  // 2 / rate (docs/simulator.md: the time-step study).
  if (s.robot.present) {
    const double rate = JointLoopRate(s), dt = s.simulation.dt_s;
    if (dt * rate > 2.0) {
      r.Fail("simulation.dt_s",
             Num(dt) + " s is too long for the joints' PD loop (control.kp " +
                 Num(s.control.pd.kp) + ", kd " + Num(s.control.pd.kd) +
                 "): its fastest mode decays at " + Num(rate) +
                 " /s, and RK4 follows it only for dt_s <= 2 / rate = " + Num(2.0 / rate) +
                 " s; lower dt_s (or kd)",
             none);
    }
  }
  const SimulationOptions& sim = s.simulation;
  if (sim.contact == ContactMode::kSlide && s.robot.present) {
    const double rate = ContactRate(s), dt = sim.dt_s;
    if (dt * rate > 2.0) {
      r.Fail("simulation.dt_s",
             Num(dt) + " s is too long for the contact forces (simulation.contact_stiffness_N_m2 " +
                 Num(sim.contact_forces.stiffness_N_m2) + ", contact_damping_N_s_m2 " +
                 Num(sim.contact_forces.damping_N_s_m2) + ", contact_friction " +
                 Num(sim.contact_forces.friction) + "): with a side against a wall they act at " +
                 Num(rate) + " /s, and RK4 follows them only for dt_s <= 2 / rate = " +
                 Num(2.0 / rate) + " s; lower dt_s or the stiffness, damping and friction",
             none);
    }
  }
}

// A key given for a shape that does not use it would be ignored without a word: the tank's and
// each object's keys must be the ones its shape reads (and conductivity_S_m needs a conductive
// material). A key that holds its default value passes, since a resolved scenario
// (scenario.resolved.yaml, ScenarioToYaml) writes every key. Checked on the document, so the
// error names the line or the --set.
void CheckShapeKeys(const Scenario& s, const YAML::Node& root, const schema::Reader& r) {
  using Keys = std::map<std::string, bool>;  // a key this shape ignores -> it holds its default
  auto check = [&r](const YAML::Node& map, const std::string& path, const std::string& what,
                    const Keys& ignored) {
    if (!map || !map.IsMap()) return;
    for (const auto& kv : map) {
      const auto it = ignored.find(kv.first.as<std::string>());
      if (it != ignored.end() && !it->second)
        r.Fail(path + "." + it->first, "does not apply to " + what, kv.first);
    }
  };
  const TankOptions tank0;
  if (s.tank.shape == TankShape::kRectangle) {
    check(root["tank"], "tank", "a rectangle tank (it has center_m and size_m)",
          {{"vertices_m", s.tank.vertices_m.empty()}});
  } else {
    const bool polygon = s.tank.shape == TankShape::kPolygon;
    check(root["tank"], "tank",
          polygon ? "a polygon tank (it has vertices_m)" : "tank shape none (unbounded water)",
          {{"center_m", s.tank.center_m == tank0.center_m},
           {"size_m", s.tank.size_m == tank0.size_m},
           {"vertices_m", polygon || s.tank.vertices_m.empty()}});
  }
  const ObjectOptions o0;
  const YAML::Node objects = root["objects"];
  for (std::size_t i = 0; objects && objects.IsSequence() && i < s.objects.size(); ++i) {
    const ObjectOptions& o = s.objects[i];
    Keys ignored = {
        {"center_m", o.center_m == o0.center_m}, {"radius_m", o.radius_m == o0.radius_m},
        {"size_m", o.size_m == o0.size_m},       {"angle_deg", o.angle_deg == o0.angle_deg},
        {"vertices_m", o.vertices_m.empty()},    {"mesh_file", o.mesh_file.empty()},
        {"mesh_group", o.mesh_group.empty()},    {"mesh_scale", o.mesh_scale == o0.mesh_scale}};
    std::string what;
    switch (o.shape) {
      case ObjectShape::kCircle:
      case ObjectShape::kSphere:
        what = o.shape == ObjectShape::kCircle ? "a circle" : "a sphere";
        what += " (it has center_m and radius_m)";
        ignored.erase("center_m");
        ignored.erase("radius_m");
        break;
      case ObjectShape::kRectangle:
        what = "a rectangle (it has center_m, size_m and angle_deg)";
        ignored.erase("center_m");
        ignored.erase("size_m");
        ignored.erase("angle_deg");
        break;
      case ObjectShape::kPolygon:
        what = "a polygon (it has vertices_m)";
        ignored.erase("vertices_m");
        break;
      case ObjectShape::kMesh:
        what = "a mesh body (it has mesh_file, mesh_group, mesh_scale and center_m)";
        for (const char* k : {"center_m", "mesh_file", "mesh_group", "mesh_scale"})
          ignored.erase(k);
        break;
    }
    const std::string path = "objects[" + std::to_string(i) + "]";
    check(objects[i], path, what, ignored);
    if (o.material != model::Material::kFiniteConductor)
      check(objects[i], path, "this material (conductivity_S_m needs material: conductive)",
            {{"conductivity_S_m", o.conductivity_S_m == o0.conductivity_S_m}});
  }
}

}  // namespace

std::vector<RobotElectrodeOptions> DefaultRobotElectrodes() {
  std::vector<RobotElectrodeOptions> out;
  for (const model::ElectrodeSpec& e : model::RobotGeometry{}.electrodes) {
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
  reader.SetOverrides(overrides);
  // The retired simulation.stop_on_contact: simulation.contact alone says what a touch does.
  // Older files (and the runs' scenario.resolved.yaml) have it; where it says what the contact
  // mode does anyway (true with stop, false with slide) it is taken out, else refused.
  std::optional<YAML::Node> retired;  // (const lookups: the non-const operator[] adds the key)
  if (const YAML::Node sim = std::as_const(root)["simulation"];
      sim && sim.IsMap() && std::as_const(sim)["stop_on_contact"]) {
    retired = std::as_const(sim)["stop_on_contact"];
    YAML::Node(sim).remove("stop_on_contact");
  }
  s.Visit(reader);
  if (retired) {
    const bool stop = s.simulation.contact == ContactMode::kStop;
    if (!retired->IsScalar() || retired->Scalar() != (stop ? "true" : "false")) {
      reader.Fail("simulation.stop_on_contact",
                  "no longer a key: simulation.contact alone says what a touch does (stop: the "
                  "run ends at the first touch, since a body across a wall or an object has no "
                  "electric solution; slide: walls and objects are solid and the run goes on): "
                  "remove it",
                  *retired);
    }
  }
  reader.Finish();
  // Files the scenario names are relative to its folder (`source`'s), resolved before the
  // checks that read them (a Gmsh body's hull against the other bodies).
  const std::filesystem::path folder = std::filesystem::path(source).parent_path();
  for (ObjectOptions& o : s.objects) {
    if (!o.mesh_file.empty() && std::filesystem::path(o.mesh_file).is_relative())
      o.mesh_file = (folder / o.mesh_file).lexically_normal().string();
  }
  CheckShapeKeys(s, root, reader);
  CheckCrossFields(s, reader);
  return s;
}

Scenario LoadScenario(const std::filesystem::path& path,
                      const std::vector<std::string>& overrides) {
  return ParseScenario(ReadTextFile(path), path.string(), overrides);
}

std::string BodyPlacementProblem(const Scenario& s, const Pose2& nose,
                                 const std::array<double, 2>& q_rad) {
  model::Scene scene;
  TaggedPolygon outline;
  model::RobotGeometry g;
  try {
    scene = SceneOf(s);
    g = RobotGeometryOf(s);
    outline = model::RobotOutline(g, nose, q_rad);
  } catch (const InputError&) {
    return "";  // an object or a robot that cannot be built: their own checks name them
  }
  if (scene.tank &&
      (scene.tank->Crosses(outline.vertices) || !scene.tank->Contains(outline.vertices.front()))) {
    return "is not inside the tank (it crosses the wall or lies outside)";
  }
  const double z0 = AxisHeightOf(s) - 0.5 * g.height_m;
  auto overlaps = [&](const std::optional<model::Shape>& section) {
    return section &&
           (section->Crosses(outline.vertices) || section->Contains(outline.vertices.front()) ||
            PointInPolygon(section->BoundaryPoint(), outline.vertices));
  };
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (overlaps(scene.objects[i].SectionBetween(z0, z0 + g.height_m)))
      return "overlaps objects[" + std::to_string(i) + "]" + NameSuffix(s.objects[i]);
  }
  for (std::size_t i = 0; i < scene.electrodes.size(); ++i) {
    if (overlaps(scene.electrodes[i].SectionBetween(z0, z0 + g.height_m)))
      return "overlaps electric.electrodes[" + std::to_string(i) + "] ('" +
             scene.electrodes[i].name + "')";
  }
  return "";
}

void CheckModelKeys(const Scenario& s, const std::string& source) {
  // Each key of `group` (a schema struct) that differs from its default, as "path.key".
  auto changed = [](const auto& value, const auto& defaults, const std::string& path) {
    const YAML::Node a = schema::Writer::ToNode(value), b = schema::Writer::ToNode(defaults);
    std::vector<std::string> keys;
    for (const auto& kv : a) {
      const std::string key = kv.first.as<std::string>();
      if (schema::EmitYaml(kv.second) != schema::EmitYaml(b[key])) keys.push_back(path + key);
    }
    return keys;
  };
  const ElectricOptions defaults;
  if (s.electric.model == ElectricModelKind::k2d) {
    std::vector<std::string> keys =
        changed(s.electric.mesh_3d, defaults.mesh_3d, "electric.mesh_3d.");
    // The heights: the 2-D model's bodies span the water column, its currents are per metre.
    if (s.tank.depth_m != TankOptions{}.depth_m) keys.insert(keys.begin(), "tank.depth_m");
    if (s.robot.start.depth_m) keys.insert(keys.begin(), "robot.start.depth_m");
    if (!keys.empty())
      throw InputError(source + ": " + keys.front() +
                       ": a key of the 3-D model, and this run's electric.model is 2d (set "
                       "electric.model: 3d, or leave the key out)");
    return;
  }
  std::vector<std::string> keys = changed(s.electric.meshing, defaults.meshing, "electric.");
  if (s.electric.eta_m != defaults.eta_m) keys.insert(keys.begin(), "electric.eta_m");
  if (!keys.empty())
    throw InputError(source + ": " + keys.front() +
                     ": a key of the 2-D model, and this run's electric.model is 3d (its currents "
                     "are amperes without eta; its mesh sizes are electric.mesh_3d's): set "
                     "electric.model: 2d, or leave the key out");
}

void CheckStartBody(const Scenario& s, const std::string& source) {
  if (!s.robot.present) return;
  std::string problem;
  try {
    const std::array<double, 2> q = StartJointsOf(s);
    if (!model::JointRangeProblem(q).empty()) return;  // robot.joints_deg's own check names it
    problem = BodyPlacementProblem(s, StartPoseOf(s), q);
  } catch (const InputError&) {
    return;  // the start pose's or the joints' own check names it
  }
  if (!problem.empty()) {
    throw InputError(source + ": robot.start.position_m: the robot's body at its start pose " +
                     problem);
  }
  // contact: slide: a body that starts inside a wall's skin is pushed off it at once (2 mm into
  // the default skin: the nose at 0.59 m/s in the first half second, 4x its swimming speed).
  if (s.simulation.contact != ContactMode::kSlide) return;
  const double skin = s.simulation.contact_forces.skin_m;
  const model::Scene scene = SceneOf(s);
  const model::RobotGeometry g = RobotGeometryOf(s);
  const TaggedPolygon outline = model::RobotOutline(g, StartPoseOf(s), StartJointsOf(s));
  const double z0 = AxisHeightOf(s) - 0.5 * g.height_m;
  double nearest = std::numeric_limits<double>::infinity();
  std::string what;
  // The outline's points at most a tenth of the skin apart (its vertices alone miss a straight
  // side's middle).
  std::vector<Vec2> points;
  const std::size_t n = outline.vertices.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &a = outline.vertices[i], &b = outline.vertices[(i + 1) % n];
    const int parts = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.1 * skin))));
    for (int k = 0; k < parts; ++k) points.push_back(a + (b - a) * (double(k) / parts));
  }
  auto consider = [&](const model::Shape& shape, const std::string& name) {
    for (const Vec2& p : points) {
      const double d = shape.DistanceToBoundary(p);
      if (d < nearest) {
        nearest = d;
        what = name;
      }
    }
  };
  if (scene.tank) consider(*scene.tank, "the tank's wall");
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    if (const auto section = scene.objects[i].SectionBetween(z0, z0 + g.height_m))
      consider(*section, "objects[" + std::to_string(i) + "]" + NameSuffix(s.objects[i]));
  }
  if (nearest < skin)
    throw InputError(source + ": robot.start.position_m: with simulation.contact: slide the body " +
                     "at its start pose is " + Num(nearest) + " m from " + what +
                     ", inside the contact skin (simulation.contact_skin_m = " + Num(skin) +
                     " m): the contact would throw it off at t = 0; start it farther away");
}

std::string ScenarioToYaml(const Scenario& scenario) {
  return schema::EmitYaml(schema::Writer::ToNode(scenario));
}

std::string ScenarioDigest(const Scenario& s) {
  // The network section itself (endpoints, clock) may differ between the services.
  Scenario copy = s;
  copy.network = NetworkOptions{};
  const std::string text = ScenarioToYaml(copy);
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace efish::scenario
