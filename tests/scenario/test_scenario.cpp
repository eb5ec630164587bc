#include "efish/scenario/scenario.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "efish/core/error.h"
#include "efish/scenario/mapping.h"

namespace efish {
namespace {

std::string ErrorOf(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    scenario::ParseScenario(text, "scenario.yaml", overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Scenario, MinimalFileGetsDefaults) {
  const scenario::Scenario s = scenario::ParseScenario("schema_version: 1\n", "s.yaml");
  EXPECT_DOUBLE_EQ(s.water.conductivity_S_m, 0.04);
  EXPECT_DOUBLE_EQ(s.robot.gait.frequency_hz, 0.8);
  EXPECT_DOUBLE_EQ(s.electric.eta_m, 0.0165);
  EXPECT_EQ(s.tank.shape, scenario::TankShape::kRectangle);
}

TEST(Scenario, ReadsNestedValuesListsAndEnums) {
  const scenario::Scenario s = scenario::ParseScenario(R"(
schema_version: 1
tank: {shape: polygon, vertices_m: [[0, 0], [2, 0], [2, 1], [0, 1]]}
objects:
  - {name: A, shape: circle, center_m: [0.3, 0.2], radius_m: 0.04, material: conducting}
  - {name: B, shape: rectangle, center_m: [1.0, 0.5], size_m: [0.1, 0.05], material: conductive,
     conductivity_S_m: 0.4}
robot: {gait: {frequency_hz: 1.2}, joints_deg: [10, -5]}
)",
                                                       "s.yaml");
  ASSERT_EQ(s.tank.vertices_m.size(), 4u);
  EXPECT_EQ(s.tank.shape, scenario::TankShape::kPolygon);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].name, "A");
  EXPECT_EQ(s.objects[0].material, model::Material::kPerfectConductor);
  EXPECT_DOUBLE_EQ(s.objects[0].center_m.xy.y(), 0.2);
  EXPECT_EQ(s.objects[1].shape, scenario::ObjectShape::kRectangle);
  EXPECT_DOUBLE_EQ(s.objects[1].conductivity_S_m, 0.4);
  EXPECT_DOUBLE_EQ(s.robot.gait.frequency_hz, 1.2);
  EXPECT_DOUBLE_EQ(s.robot.joints_deg[1], -5.0);
}

TEST(Scenario, ErrorsNameFileKeyPathAndRule) {
  EXPECT_EQ(ErrorOf("schema_version: 1\nrobot:\n  gait:\n    frequency_hz: -1\n"),
            "scenario.yaml:4: robot.gait.frequency_hz: expected a positive number, got -1");
  EXPECT_EQ(ErrorOf("schema_version: 1\nwater: {conductivity_S_m: abc}\n"),
            "scenario.yaml:2: water.conductivity_S_m: expected a positive number, got 'abc'");
  EXPECT_EQ(ErrorOf("schema_version: 1\nwater: {conductivity_S_m: .nan}\n"),
            "scenario.yaml:2: water.conductivity_S_m: expected a positive number, got '.nan'");
  EXPECT_EQ(
      ErrorOf("schema_version: 1\ntank: {shape: hexagon}\n"),
      "scenario.yaml:2: tank.shape: expected one of {rectangle, polygon, none}, got 'hexagon'");
  EXPECT_EQ(ErrorOf("name: x\n"), "scenario.yaml: schema_version: is required but missing");
  EXPECT_EQ(ErrorOf("schema_version: 2\n"),
            "scenario.yaml:1: schema_version: expected a number in [1, 1], got 2");
  EXPECT_EQ(ErrorOf("schema_version: 1.5\n"),
            "scenario.yaml:1: schema_version: expected a number in [1, 1], got 1.5");
}

TEST(Scenario, RejectsUnknownKeysAtAnyDepth) {
  const std::string top = ErrorOf("schema_version: 1\nwatter: {}\n");
  EXPECT_NE(top.find("scenario.yaml:2: watter: unknown key"), std::string::npos) << top;
  const std::string deep = ErrorOf("schema_version: 1\nrobot: {gait: {frequncy_hz: 1}}\n");
  EXPECT_NE(deep.find("robot.gait.frequncy_hz: unknown key"), std::string::npos) << deep;
  EXPECT_NE(deep.find("frequency_hz"), std::string::npos) << "lists the known keys: " << deep;
  const std::string in_list = ErrorOf("schema_version: 1\nobjects: [{radius: 1}]\n");
  EXPECT_NE(in_list.find("objects[0].radius: unknown key"), std::string::npos) << in_list;
}

TEST(Scenario, RejectsWrongTypes) {
  EXPECT_NE(ErrorOf("schema_version: 1\nwater: 3\n").find("water: expected a map"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nobjects: {a: 1}\n").find("objects: expected a list"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nrobot: {start: {position_m: [1]}}\n")
                .find("robot.start.position_m: expected a pair [x, y]"),
            std::string::npos);
  EXPECT_NE(ErrorOf("[1, 2]\n").find("expected a map of keys at the top level"), std::string::npos);
  EXPECT_NE(ErrorOf("a: [1, 2\n").find("scenario.yaml:2: not valid YAML"), std::string::npos)
      << ErrorOf("a: [1, 2\n");
  EXPECT_EQ(ErrorOf(""), "scenario.yaml: the file is empty");
}

TEST(Scenario, CrossFieldRules) {
  EXPECT_NE(ErrorOf("schema_version: 1\ntank: {shape: polygon}\n")
                .find("tank.vertices_m: a polygon tank needs at least 3 vertices"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nobjects: [{material: conductive}]\n")
                .find("objects[0].conductivity_S_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nrobot: {joints_deg: [1, 2, 3]}\n").find("expected 2 joint"),
            std::string::npos);
}

TEST(Scenario, RobotDescriptionDefaultsToTheElectroAmphiBot) {
  const scenario::Scenario s = scenario::ParseScenario("schema_version: 1\n", "s.yaml");
  const model::RobotGeometry g = scenario::RobotGeometryOf(s), d;
  EXPECT_EQ(g.length_m, d.length_m);
  EXPECT_EQ(g.joint2_m, d.joint2_m);
  ASSERT_EQ(s.robot.electrodes.size(), d.electrodes.size());
  for (std::size_t i = 0; i < d.electrodes.size(); ++i) {
    EXPECT_EQ(g.electrodes[i].arclength_m, d.electrodes[i].arclength_m);
    EXPECT_EQ(g.electrodes[i].size_m, d.electrodes[i].size_m);
    EXPECT_EQ(g.electrodes[i].side, d.electrodes[i].side);
    EXPECT_EQ(g.electrodes[i].potential_V, d.electrodes[i].potential_V);
  }
}

TEST(Scenario, RobotDescriptionIsRead) {
  const scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\nrobot:\n  body: {length_m: 0.45, fin_start_m: 0.36}\n"
      "  electrodes:\n"
      "    - {arclength_m: 0.06, size_m: 0.02, side: left, potential_V: -4}\n"
      "    - {side: nose, size_m: 0.01}\n"
      "    - {arclength_m: 0.06, size_m: 0.02, side: right, potential_V: -4}\n"
      "    - {arclength_m: 0.40, side: left, potential_V: 5}\n"
      "    - {arclength_m: 0.40, side: right, potential_V: 5}\n",
      "s.yaml");
  const model::RobotGeometry g = scenario::RobotGeometryOf(s);
  EXPECT_DOUBLE_EQ(g.length_m, 0.45);
  EXPECT_DOUBLE_EQ(g.fin_start_m, 0.36);
  EXPECT_DOUBLE_EQ(g.width_m,
                   model::RobotGeometry{}.width_m);  // unchanged keys keep their defaults
  EXPECT_EQ(g.electrodes[0].side, +1);
  EXPECT_EQ(g.electrodes[1].side, 0);
  EXPECT_EQ(g.electrodes[2].side, -1);
  EXPECT_DOUBLE_EQ(g.electrodes[0].potential_V, -4.0);
  EXPECT_DOUBLE_EQ(g.electrodes[1].potential_V, -5.0);  // the entry's default
  EXPECT_DOUBLE_EQ(g.electrodes[3].arclength_m, 0.40);
  // The outline follows: the tail tip is 0.45 m behind the nose.
  double tail = 0;
  for (const Vec2& v : model::RobotOutline(g, Pose2{Vec2::Zero(), 0.0}, {0, 0}).vertices)
    tail = std::max(tail, -v.x());
  EXPECT_NEAR(tail, 0.45, 1e-9);
}

TEST(Scenario, ImpossibleRobotDescriptionIsOneClearError) {
  EXPECT_NE(ErrorOf("schema_version: 1\nrobot: {electrodes: [{side: nose}]}\n")
                .find("robot.electrodes: expected 5 electrodes"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nrobot: {body: {joint1_m: 0.3}}\n")
                .find("need width < joint1 < joint2"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\n", {"robot.electrodes=[{side: up}, {}, {}, {}, {}]"})
                .find("robot.electrodes[0].side: expected one of {left, nose, right}"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\n", {"robot.body.fin_start_m=0.2"})
                .find("need width < joint1 < joint2 < fin_start"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nrobot: {body: {width_m: 0.01, joint1_m: 0.015}}\n")
                .find("joint1_m must exceed the modules' 0.02 m overhang"),
            std::string::npos);
  // An electrode over a joint region.
  const std::string over_joint =
      "schema_version: 1\nrobot:\n  electrodes:\n    - {arclength_m: 0.15, side: left}\n"
      "    - {side: nose}\n    - {arclength_m: 0.065, side: right}\n"
      "    - {arclength_m: 0.35, side: left, potential_V: 5}\n"
      "    - {arclength_m: 0.35, side: right, potential_V: 5}\n";
  EXPECT_NE(ErrorOf(over_joint).find("electrode e1"), std::string::npos) << ErrorOf(over_joint);
}

// electric.step: auto (the default) is the fast step in 2-D and the 3-D model's own step in 3-D;
// fast with the 3-D model is refused with the key, an unknown step with the choices.
TEST(Scenario, TheElectricStepFitsTheModel) {
  const std::string two_d = "schema_version: 1\n", three_d = two_d + "electric: {model: 3d}\n";
  EXPECT_EQ(scenario::ParseScenario(two_d, "s.yaml").electric.step, scenario::ElectricStep::kAuto);
  EXPECT_EQ(scenario::ParseScenario(two_d, "s.yaml", {"electric.step=reuse"}).electric.step,
            scenario::ElectricStep::kReuse);
  EXPECT_NO_THROW(scenario::ParseScenario(three_d, "s.yaml", {"electric.step=reuse"}));
  EXPECT_NO_THROW(scenario::ParseScenario(three_d, "s.yaml"));
  const std::string fast3d = ErrorOf(three_d, {"electric.step=fast"});
  EXPECT_NE(fast3d.find("electric.step: fast is the 2-D model's step"), std::string::npos)
      << fast3d;
  const std::string bogus = ErrorOf(two_d, {"electric.step=quick"});
  EXPECT_NE(bogus.find("electric.step"), std::string::npos) << bogus;
  EXPECT_NE(bogus.find("reuse"), std::string::npos) << bogus;
}

// The 3-D robot's mesh: bent by default, re-made at every pose on request (the model's option),
// any other word refused with the key and the choices.
TEST(Scenario, TheThreeDRobotMeshIsRemeshedOrBent) {
  const std::string three_d = "schema_version: 1\nelectric: {model: 3d}\n";
  EXPECT_TRUE(
      scenario::Bem3dOptionsOf(scenario::ParseScenario(three_d, "s.yaml"), false).bent_robot);
  EXPECT_FALSE(
      scenario::Bem3dOptionsOf(
          scenario::ParseScenario(three_d, "s.yaml", {"electric.mesh_3d.robot_mesh=remesh"}), false)
          .bent_robot);
  const std::string bogus = ErrorOf(three_d, {"electric.mesh_3d.robot_mesh=bend"});
  EXPECT_NE(bogus.find("electric.mesh_3d.robot_mesh"), std::string::npos) << bogus;
  EXPECT_NE(bogus.find("remesh"), std::string::npos) << bogus;
}

// The 3-D body's rounded edges: a negative radius, and in 3-D one of half the width or height or
// one that leaves a module electrode less flat side than it stands on, are refused with the key.
TEST(Scenario, RoundedEdgesLeaveTheElectrodesTheirFlatSide) {
  const std::string three_d = "schema_version: 1\nelectric: {model: 3d}\n";
  EXPECT_DOUBLE_EQ(scenario::ParseScenario(three_d, "s.yaml").robot.body.edge_radius_m, 0.01);
  EXPECT_NE(ErrorOf(three_d, {"robot.body.edge_radius_m=0.02", "robot.body.height_m=0.1"})
                .find("robot.body.edge_radius_m: the radius of the rounded edges must be less "
                      "than half the width"),
            std::string::npos);
  EXPECT_NE(ErrorOf(three_d, {"robot.body.edge_radius_m=-0.001"}).find(">= 0"), std::string::npos)
      << ErrorOf(three_d, {"robot.body.edge_radius_m=-0.001"});
  // Hemispheres of 15 mm stand on 11.25 mm of flat skin above and below the axis; the body's
  // half height 28.5 mm less 18 mm leaves 10.5 mm.
  const std::string tight = ErrorOf(three_d, {"robot.body.edge_radius_m=0.018"});
  EXPECT_NE(
      tight.find("scenario.yaml: --set robot.body.edge_radius_m=0.018: robot.body.edge_radius_m: "
                 "electrode e1 (a hemisphere of 0.015000 m) needs 0.011250 m"),
      std::string::npos)
      << tight;
  EXPECT_NO_THROW(scenario::ParseScenario(three_d, "s.yaml", {"robot.body.edge_radius_m=0.017"}));
  // A 15 mm patch needs only 7.5 mm; in 2-D the radius plays no part (a narrow 2-D body keeps the
  // default).
  EXPECT_NO_THROW(scenario::ParseScenario(
      three_d, "s.yaml",
      {"robot.body.edge_radius_m=0.018", "electric.mesh_3d.electrode_shape=patch"}));
  EXPECT_NO_THROW(
      scenario::ParseScenario("schema_version: 1\n", "s.yaml", {"robot.body.edge_radius_m=0.03"}));
}

TEST(Scenario, OverridesApplyBeforeValidation) {
  const scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\n", "s.yaml", {"robot.gait.frequency_hz=1.5", "tank.size_m=[3, 2]"});
  EXPECT_DOUBLE_EQ(s.robot.gait.frequency_hz, 1.5);
  EXPECT_DOUBLE_EQ(s.tank.size_m.x(), 3.0);
  EXPECT_NE(ErrorOf("schema_version: 1\n", {"robot.gait.frequency_hz=-2"}).find("positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\n", {"novalue"}).find("expected key.path=value"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\n", {"robot.gaitt.x=1"}).find("unknown key"),
            std::string::npos);
}

TEST(Scenario, OverridesReachListElements) {
  const std::string two =
      "schema_version: 1\nobjects: [{name: A, center_m: [0.1, 0.2]}, {name: B, center_m: [0.5, "
      "0.2]}]\n";
  const scenario::Scenario s = scenario::ParseScenario(
      two, "s.yaml", {"objects[1].radius_m=0.03", "objects[0].center_m[1]=-0.25"});
  EXPECT_DOUBLE_EQ(s.objects[1].radius_m, 0.03);
  EXPECT_DOUBLE_EQ(s.objects[0].center_m.xy.y(), -0.25);
  EXPECT_DOUBLE_EQ(s.objects[0].center_m.xy.x(), 0.1);
  EXPECT_NE(s.objects[0].radius_m, 0.03) << "only the named element changes";
  // Each refusal names the --set argument and the rule.
  auto error = [&](const std::string& set) { return ErrorOf(two, {set}); };
  EXPECT_NE(error("objects[2].radius_m=0.03")
                .find("--set objects[2].radius_m=0.03: 'objects' has "
                      "2 elements: there is no [2]"),
            std::string::npos);
  EXPECT_NE(error("tank[0]=1").find("'tank' is not a list"), std::string::npos);
  EXPECT_NE(error("objects[x].radius_m=1").find("non-negative integer"), std::string::npos);
  EXPECT_NE(error("objects[0.radius_m=1").find("without ']'"), std::string::npos);
  EXPECT_NE(error("objects[0]radius_m=1").find("expected '.' or '['"), std::string::npos);
  EXPECT_NE(error("robot..gait=1").find("empty key"), std::string::npos);
  EXPECT_NE(error("robot.gait.frequency_hz=").find("the value is empty"), std::string::npos);
  EXPECT_NE(error("robot.gait.frequency_hz=  ").find("the value is empty"), std::string::npos);
  EXPECT_NE(error("objects[0].name.x=1").find("'objects[0].name' is not a map of keys"),
            std::string::npos);
}

// RK4 follows the joints' PD loop only for dt below 2 / its fastest rate (1519 /s with the
// default gains in water, the sections' added mass folded in: 1.32 ms). 2 ms is refused naming the
// gains and the limit; a softer kd moves the limit up, 1 ms passes.
TEST(Scenario, TimeStepsThePdLoopCannotFollowAreRefused) {
  const std::string base = "schema_version: 1\n";
  const std::string e = ErrorOf(base, {"simulation.dt_s=0.002", "electric.rate_hz=10"});
  EXPECT_NE(e.find("scenario.yaml: --set simulation.dt_s=0.002: simulation.dt_s: 0.002 s is too "
                   "long for the joints' PD loop (control.kp 20, kd 0.5): its fastest mode "
                   "decays at 1519"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("dt_s <= 2 / rate = 0.0013"), std::string::npos) << e;
  EXPECT_NO_THROW(scenario::ParseScenario(
      base, "s.yaml", {"simulation.dt_s=0.002", "electric.rate_hz=10", "control.kd=0.1"}));
  EXPECT_NO_THROW(scenario::ParseScenario(base, "s.yaml", {"simulation.dt_s=0.001"}));
  // The same rule holds whatever the scenario's robot: a heavier fin (thicker) is slower.
  EXPECT_GT(scenario::JointLoopRate(scenario::ParseScenario(base, "s.yaml")),
            scenario::JointLoopRate(
                scenario::ParseScenario(base, "s.yaml", {"robot.body.fin_thickness_m=0.02"})));
}

// simulation.contact alone says what a touch does: the retired stop_on_contact (which let a stop
// run go on with the body across an object, its currents held) is one line saying so, from the
// file or from --set, unless it says what the mode does anyway (older files and runs' resolved
// scenarios); a time step the contact springs cannot be followed at is refused like the PD
// loop's; the keys are checked.
TEST(Scenario, SlidingContactIsChecked) {
  const std::string base = "schema_version: 1\n";
  EXPECT_EQ(ErrorOf(base + "simulation: {contact: stop, stop_on_contact: false}\n").substr(0, 54),
            "scenario.yaml:2: simulation.stop_on_contact: no longer");
  const std::string set =
      ErrorOf(base, {"simulation.contact=slide", "simulation.stop_on_contact=true"});
  EXPECT_NE(set.find("scenario.yaml: --set simulation.stop_on_contact=true: "
                     "simulation.stop_on_contact: no longer a key: simulation.contact alone says "
                     "what a touch does"),
            std::string::npos)
      << set;
  EXPECT_NE(ErrorOf(base, {"simulation.stop_on_contact=yes"}).find("no longer a key"),
            std::string::npos);
  for (const char* same : {"simulation: {contact: stop, stop_on_contact: true}\n",
                           "simulation: {contact: slide, stop_on_contact: false}\n"})
    EXPECT_EQ(ErrorOf(base + same), "(no error)") << same;
  const scenario::Scenario ok =
      scenario::ParseScenario(base, "s.yaml", {"simulation.contact=slide"});
  EXPECT_EQ(ok.simulation.contact, scenario::ContactMode::kSlide);
  EXPECT_LT(scenario::ContactRate(ok) * ok.simulation.dt_s, 2.0);
  // Too stiff a spring, or (its stiffness counts too) a friction of mu 3 at a slip speed of
  // 1 mm/s: 4100 /s on a body held against a wall.
  const auto slide_error = [&](const std::string& key) {
    return ErrorOf(base, {"simulation.contact=slide", key});
  };
  const std::string rough = slide_error("simulation.contact_friction=3");
  for (const std::string& e : {slide_error("simulation.contact_stiffness_N_m2=1e8"), rough})
    EXPECT_NE(e.find("simulation.dt_s: 0.001 s is too long for the contact forces"),
              std::string::npos)
        << e;
  EXPECT_NE(rough.find("contact_friction 3"), std::string::npos) << rough;
  EXPECT_NE(ErrorOf(base, {"simulation.contact=bounce"}).find("simulation.contact"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base, {"simulation.contact_friction=-1"}).find("simulation.contact_friction"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base, {"simulation.contact_skin_m=0"}).find("simulation.contact_skin_m"),
            std::string::npos);
  // stop (the default) is as before.
  EXPECT_NO_THROW(scenario::ParseScenario(base, "s.yaml"));
}

// The scene's geometry is checked with the scenario (so at --check), naming the key: a polygon
// crossing itself, an object outside the tank or overlapping another (unnamed ones by index), the
// robot's start body across a wall or an object.
TEST(Scenario, SceneGeometryIsCheckedWithTheKey) {
  const std::string base = "schema_version: 1\n";
  EXPECT_EQ(ErrorOf(base + "objects:\n  - {center_m: [0.3, 0.3], radius_m: 0.1}\n"
                           "  - {center_m: [0.35, 0.3], radius_m: 0.1}\n"),
            "scenario.yaml: objects[1]: the object overlaps objects[0]");
  EXPECT_EQ(ErrorOf(base + "objects:\n  - {name: A, center_m: [0.3, 0.3], radius_m: 0.1}\n"
                           "  - {name: B, shape: rectangle, center_m: [0.3, 0.43], size_m: "
                           "[0.1, 0.1]}\n"),
            "scenario.yaml: objects[1]: the object ('B') overlaps objects[0] ('A')");
  EXPECT_EQ(ErrorOf(base + "objects: [{shape: polygon, vertices_m: [[0.2, 0.2], [0.4, 0.4], "
                           "[0.4, 0.2], [0.2, 0.4]]}]\n"),
            "scenario.yaml: objects[0].vertices_m: the polygon crosses itself: segments 0 and 2 "
            "intersect (near (0.2, 0.2))");
  EXPECT_EQ(ErrorOf(base, {"objects=[{center_m: [0.97, 0.0], radius_m: 0.05}]"}),
            "scenario.yaml: --set objects=[{center_m: [0.97, 0.0], radius_m: 0.05}]: objects[0]: "
            "the object is not inside the tank (it crosses the wall or lies outside)");
  // The robot's start body (efish run, at --check too).
  auto start_error = [&](const std::vector<std::string>& sets) {
    try {
      scenario::CheckStartBody(scenario::ParseScenario(base, "s.yaml", sets), "s.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(start_error({"robot.start.position_m=[1.1, 0.0]"}),
            "s.yaml: robot.start.position_m: the robot's body at its start pose is not inside the "
            "tank (it crosses the wall or lies outside)");
  EXPECT_EQ(start_error({"objects=[{name: A, center_m: [-0.7, 0.0], radius_m: 0.03}]"}),
            "s.yaml: robot.start.position_m: the robot's body at its start pose overlaps "
            "objects[0] ('A')");
  // Touching nothing: the default scene, and a column beside the robot.
  EXPECT_EQ(start_error({}), "(no error)");
  EXPECT_EQ(start_error({"objects=[{center_m: [-0.7, 0.1], radius_m: 0.03}]"}), "(no error)");
}

// The 3-D model's bodies under the 2-D model's rule: spheres (objects, free-standing electrodes)
// and circle columns must not touch (an electrode inside an insulating sphere was solved and
// carried 6.3 mA); a free-standing electrode may not take a robot electrode's name, nor another
// one's (it replaced e3's current in the outputs). Clear bodies are accepted.
// Unbounded water has no floor and no free surface: the robot's depth is only where it sits
// among the spheres (it was refused for "the floor" of a tank that is not there). In a tank the
// rule holds.
TEST(Scenario, UnboundedWaterHasNoFloor) {
  const std::string unbounded =
      "schema_version: 1\ntank: {shape: none}\nelectric: {model: 3d}\n"
      "robot: {start: {position_m: [0.0, 0.0], depth_m: 0.01}}\n";
  EXPECT_EQ(ErrorOf(unbounded), "(no error)");
  EXPECT_NE(ErrorOf(unbounded, {"tank={shape: rectangle, size_m: [2.0, 1.5]}"})
                .find("robot.start.depth_m: the body (height 0.057000 m) at 0.010000 m must lie "
                      "between the floor and the free surface"),
            std::string::npos);
}

TEST(Scenario, BodiesThatTouchAndElectrodesNamedTwiceAreRefusedInBothModels) {
  const std::string base =
      "schema_version: 1\ntank: {size_m: [2.0, 1.5], depth_m: 0.3}\nelectric: {model: 3d}\n"
      "objects:\n  - {name: A, shape: sphere, center_m: [0.3, 0.3, 0.15], radius_m: 0.05}\n";
  EXPECT_EQ(ErrorOf(base, {"electric.electrodes=[{name: in, center_m: [0.31, 0.3, 0.15], "
                           "radius_m: 0.01}]"}),
            "scenario.yaml: --set electric.electrodes=[{name: in, center_m: [0.31, 0.3, 0.15], "
            "radius_m: 0.01}]: electric.electrodes[0]: the sphere electrode overlaps objects[0] "
            "('A') (a sphere): their centres are 0.01 m apart, less than their radii's sum 0.06 "
            "m; bodies must not touch");
  auto with = [&](const std::string& second) { return ErrorOf(base + "  - " + second + "\n"); };
  EXPECT_EQ(with("{name: B, shape: sphere, center_m: [0.3, 0.37, 0.12], radius_m: 0.04}"),
            "scenario.yaml: objects[1]: the sphere overlaps objects[0] ('A') (a sphere): their "
            "centres are 0.0761577 m apart, less than their radii's sum 0.09 m; bodies must not "
            "touch");
  EXPECT_EQ(with("{name: C, center_m: [0.3, 0.39], radius_m: 0.05}"),
            "scenario.yaml: objects[1]: the column overlaps objects[0] ('A') (a sphere): their "
            "centres are, across, 0.09 m apart, less than their radii's sum 0.1 m; bodies must "
            "not touch");
  EXPECT_EQ(ErrorOf(base + "  - {name: B, shape: sphere, center_m: [0.3, 0.45, 0.15], radius_m: "
                           "0.04}\n",
                    {"electric.electrodes=[{name: E, center_m: [0.6, 0.3, 0.15]}]"}),
            "(no error)");
  // Names, in both models.
  for (const std::string model : {"2d", "3d"}) {
    const std::string at = model == "3d" ? "[0.6, 0.3, 0.15]" : "[0.6, 0.3]";
    EXPECT_NE(
        ErrorOf("schema_version: 1\n", {"electric.model=" + model,
                                        "electric.electrodes=[{name: e3, center_m: " + at + "}]"})
            .find("electric.electrodes[0].name: 'e3' is the name of the robot's electrode "
                  "e3"),
        std::string::npos)
        << model;
    EXPECT_NE(ErrorOf("schema_version: 1\n",
                      {"electric.model=" + model, "electric.electrodes=[{name: E, center_m: " + at +
                                                      "}, {name: E, center_m: " + at + "}]"})
                  .find("electric.electrodes[1].name: 'E' is also electric.electrodes[0]'s name"),
              std::string::npos)
        << model;
  }
  // Without the robot, e1 is a free name.
  EXPECT_EQ(ErrorOf("schema_version: 1\nrobot: {present: false}\n",
                    {"electric.electrodes=[{name: e1, center_m: [0.6, 0.3], potential_V: 1}, "
                     "{name: e2, center_m: [-0.6, 0.3], potential_V: -1}]"}),
            "(no error)");
}

// With contact: slide the robot may not start inside a wall's contact skin: it was thrown off the
// wall at once (the nose at 0.59 m/s in the first half second, 4x its swimming speed).
TEST(Scenario, ASlidingStartInsideTheContactSkinIsRefused) {
  auto start_error = [](const std::vector<std::string>& sets) {
    try {
      scenario::CheckStartBody(
          scenario::ParseScenario("schema_version: 1\nsimulation: {contact: slide}\n", "s.yaml",
                                  sets),
          "s.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // The body's side 1 mm from the wall at y = 0.75 (half width 0.02 m).
  EXPECT_EQ(start_error({"robot.start.position_m=[0.0, 0.729]"}),
            "s.yaml: robot.start.position_m: with simulation.contact: slide the body at its start "
            "pose is 0.001 m from the tank's wall, inside the contact skin "
            "(simulation.contact_skin_m = 0.003 m): the contact would throw it off at t = 0; start "
            "it farther away");
  EXPECT_NE(start_error({"robot.start.position_m=[0.0, 0.0]",
                         "objects=[{name: A, center_m: [-0.2, 0.071], radius_m: 0.05}]"})
                .find("from objects[0] ('A'), inside the contact skin"),
            std::string::npos);
  EXPECT_EQ(start_error({"robot.start.position_m=[0.0, 0.725]"}), "(no error)");
  EXPECT_EQ(start_error({"simulation.contact=stop", "robot.start.position_m=[0.0, 0.729]"}),
            "(no error)");  // stop: the skin is not used
}

// A key that is a list or a map (found by the fuzz target: it escaped as yaml-cpp's
// TypedBadConversion, exit 3) is refused with its line.
TEST(Scenario, KeysThatAreNotNamesAreRefused) {
  EXPECT_EQ(ErrorOf("schema_version: 1\ntank:\n  [0.1, 0.2]: rectangle\n"),
            "scenario.yaml:3: tank: a key must be a name, got a list");
  EXPECT_EQ(ErrorOf("schema_version: 1\n{a: 1}: 2\n"),
            "scenario.yaml:2: the top level: a key must be a name, got a map");
}

// The joints stay in the range the outline is tested for (+-90 deg): the set points reach
// amplitude + |curvature|, from the gait, the schedule or the closed loop's saturation.
TEST(Scenario, JointSetPointsBeyondTheOutlinesTestedRangeAreRefused) {
  const std::string base = "schema_version: 1\n";
  EXPECT_EQ(ErrorOf(base, {"robot.gait.amplitude_deg=50", "robot.gait.curvature_deg=-45"}),
            "scenario.yaml: --set robot.gait.amplitude_deg=50: robot.gait.amplitude_deg: the "
            "joints' set points reach 50 + 45 deg (with robot.gait.curvature_deg), beyond the "
            "+-90 deg the robot's outline is tested for: lower the amplitude or the curvature");
  const std::string closed = base + "control: {mode: closed_loop, max_curvature_deg: 70}\n";
  EXPECT_NE(ErrorOf(closed).find("robot.gait.amplitude_deg: the joints' set points reach 25 + "
                                 "70 deg (with control.max_curvature_deg)"),
            std::string::npos)
      << ErrorOf(closed);
  const std::string schedule = base +
                               "control:\n  schedule:\n    - {t_s: 0, amplitude_deg: 30}\n"
                               "    - {t_s: 2, amplitude_deg: 88, curvature_deg: 5}\n";
  EXPECT_NE(ErrorOf(schedule).find("control.schedule[1].amplitude_deg: the joints' set points "
                                   "reach 88 + 5 deg"),
            std::string::npos)
      << ErrorOf(schedule);
  EXPECT_EQ(ErrorOf(base, {"robot.gait.amplitude_deg=45", "robot.gait.curvature_deg=45"}),
            "(no error)");
  EXPECT_EQ(model::JointRangeProblem({0.0, DegToRad(-95.0)}),
            "joint angle q2 = -95 deg is outside the +-90 deg the robot's outline is tested for");
  EXPECT_EQ(model::JointRangeProblem({DegToRad(90.0), DegToRad(-90.0)}), "");
}

// A mesh that cannot fit in memory is refused before anything is allocated (it ended in
// bad_alloc), naming the size key that makes most of it, with the estimate and the limit.
TEST(Scenario, MeshesThatCannotFitInMemoryAreRefused) {
  const std::string base = "schema_version: 1\n";
  const std::string scene = ErrorOf(base, {"electric.element_size_m=1e-6"});
  EXPECT_NE(scene.find("electric.element_size_m: the electric mesh would have about 7e+06 "
                       "elements (scene 7e+06, robot 211)"),
            std::string::npos)
      << scene;
  EXPECT_NE(scene.find("GB of memory: use larger element sizes"), std::string::npos) << scene;
  EXPECT_NE(ErrorOf(base, {"electric.robot_element_size_m=1e-7"})
                .find("electric.robot_element_size_m: the electric mesh would have"),
            std::string::npos);
  // A skin of its own size is most of the robot: the estimate and the key are the skin's.
  EXPECT_NE(ErrorOf(base, {"electric.robot_element_size_m=1e-7",
                           "electric.robot_skin_element_size_m=1e-7"})
                .find("electric.robot_skin_element_size_m: the electric mesh would have"),
            std::string::npos);
  // The electrodes and the nose stay at robot_element_size_m: a fine one is still counted.
  EXPECT_NE(ErrorOf(base, {"electric.robot_element_size_m=1e-7",
                           "electric.robot_skin_element_size_m=0.004"})
                .find("electric.robot_element_size_m: the electric mesh would have"),
            std::string::npos);
  EXPECT_NO_THROW(
      scenario::ParseScenario(base, "s.yaml", {"electric.robot_skin_element_size_m=0.008"}));
  EXPECT_NE(ErrorOf(base, {"electric.model=3d", "electric.mesh_3d.tank_element_size_m=1e-4"})
                .find("electric.mesh_3d.tank_element_size_m: the electric mesh would have"),
            std::string::npos);
  // About 2e5 triangles: the compressed 3-D solver's ~5 GB fit, the dense solver's 6e11 do not.
  const std::vector<std::string> fine = {"electric.model=3d",
                                         "electric.mesh_3d.tank_element_size_m=0.01"};
  EXPECT_EQ(ErrorOf(base, fine).find("the electric mesh would have"), std::string::npos)
      << ErrorOf(base, fine);
  std::vector<std::string> fine_dense = fine;
  fine_dense.push_back("electric.mesh_3d.solver=dense");
  EXPECT_NE(ErrorOf(base, fine_dense).find("and its dense matrices about"), std::string::npos)
      << ErrorOf(base, fine_dense);
  // The key named is the one that sets the size of the largest part of the mesh.
  EXPECT_NE(ErrorOf(base, {"objects=[{}]", "electric.object_element_size_m=1e-8"})
                .find("electric.object_element_size_m: the electric mesh would have"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base, {"electric.electrodes=[{center_m: [0.2, 0.2], radius_m: 0.01}]",
                           "electric.electrode_element_size_m=1e-8"})
                .find("electric.electrode_element_size_m: the electric mesh would have"),
            std::string::npos);
  EXPECT_NO_THROW(scenario::ParseScenario(base, "s.yaml", {"electric.element_size_m=0.0025"}));
}

// A key the shape does not read is refused with its path (it would be ignored); the same key at
// its default value passes, so that a resolved scenario, which writes every key, reads back.
TEST(Scenario, KeysTheShapeDoesNotUseAreRefused) {
  const std::string base = "schema_version: 1\n";
  EXPECT_EQ(ErrorOf(base + "objects: [{shape: rectangle, radius_m: 0.07}]\n"),
            "scenario.yaml:2: objects[0].radius_m: does not apply to a rectangle (it has "
            "center_m, size_m and angle_deg)");
  EXPECT_NE(ErrorOf(base, {"objects=[{size_m: [0.1, 0.2]}]"})
                .find("objects[0].size_m: does not apply to a circle"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base, {"objects=[{conductivity_S_m: 2}]"})
                .find("objects[0].conductivity_S_m: does not apply to this material "
                      "(conductivity_S_m needs material: conductive)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base + "tank: {shape: none, size_m: [3, 2]}\n")
                .find("tank.size_m: does not apply to tank shape none"),
            std::string::npos);
  EXPECT_NE(ErrorOf(base + "tank: {vertices_m: [[0, 0], [1, 0], [0, 1]]}\n")
                .find("tank.vertices_m: does not apply to a rectangle tank"),
            std::string::npos);
  EXPECT_NO_THROW(scenario::ParseScenario(
      base + "objects: [{material: conductive, conductivity_S_m: 2, center_m: [0.1, 0.2]}]\n",
      "s.yaml"));
  // Every key written: the resolved form of a scenario with each object shape reads back.
  const scenario::Scenario s = scenario::ParseScenario(
      base +
          "objects:\n  - {shape: rectangle, center_m: [0.3, 0.3], size_m: [0.1, 0.2]}\n"
          "  - {shape: polygon, vertices_m: [[-0.5, -0.5], [-0.4, -0.5], [-0.4, -0.4]]}\n",
      "s.yaml");
  EXPECT_NO_THROW(scenario::ParseScenario(scenario::ScenarioToYaml(s), "resolved.yaml"));
}

TEST(Scenario, RatesThatCannotBeHonouredAreRefused) {
  const std::string base = "schema_version: 1\n";
  EXPECT_EQ(ErrorOf(base, {"electric.rate_hz=5000"}),
            "scenario.yaml: --set electric.rate_hz=5000: electric.rate_hz: 5000 Hz cannot be "
            "honoured with simulation.dt_s = "
            "0.001 s: at "
            "most one electric solve per dynamics step (rate_hz <= 1 / dt_s = 1000 Hz)");
  EXPECT_EQ(
      ErrorOf(base, {"electric.rate_hz=30"}),
      "scenario.yaml: --set electric.rate_hz=30: electric.rate_hz: 30 Hz is not a whole number of "
      "dynamics steps (1 / "
      "(rate_hz "
      "dt_s) = 33.3333): the solves would run at 30.303 Hz; choose rate_hz = 1 / (k dt_s) for "
      "a whole k");
  EXPECT_EQ(ErrorOf(base, {"electric.rate_hz=0.01", "simulation.duration_s=2"}),
            "scenario.yaml: --set simulation.duration_s=2: simulation.duration_s: 2 s is shorter "
            "than one electric period (1 / "
            "rate_hz = "
            "100 s): the run would sense nothing");
  EXPECT_NE(
      ErrorOf(base, {"simulation.duration_s=0.0001"}).find("shorter than one electric period"),
      std::string::npos);
  // What divides exactly is accepted: 1000, 40, 25 and 20 Hz at 1 ms; 50 Hz at 0.5 ms.
  for (const char* rate : {"1000", "40", "25", "20"})
    EXPECT_NO_THROW(
        scenario::ParseScenario(base, "s.yaml", {std::string("electric.rate_hz=") + rate}));
  EXPECT_NO_THROW(
      scenario::ParseScenario(base, "s.yaml", {"electric.rate_hz=50", "simulation.dt_s=0.0005"}));
}

TEST(Scenario, EndpointsNeedAPortThatExists) {
  const std::string base = "schema_version: 1\n";
  EXPECT_EQ(ErrorOf(base, {"network.electric_endpoint=tcp://127.0.0.1:99999"}),
            "scenario.yaml: --set network.electric_endpoint=tcp://127.0.0.1:99999: "
            "network.electric_endpoint: expected tcp://HOST:PORT with a port from 1 to "
            "65535, got 'tcp://127.0.0.1:99999'");
  for (const char* bad : {"tcp://127.0.0.1:0", "tcp://127.0.0.1", "127.0.0.1:5600",
                          "tcp://127.0.0.1:56x0", "tcp://:5600"})
    EXPECT_NE(ErrorOf(base, {std::string("network.swim_endpoint=") + bad}).find("expected tcp://"),
              std::string::npos)
        << bad;
  EXPECT_NO_THROW(
      scenario::ParseScenario(base, "s.yaml", {"network.control_endpoint=tcp://localhost:65535"}));
}

TEST(Scenario, SetErrorsNameTheAssignment) {
  EXPECT_EQ(ErrorOf("schema_version: 1\n", {"robot.gait.frequency_hz=-2"}),
            "scenario.yaml: --set robot.gait.frequency_hz=-2: robot.gait.frequency_hz: expected a "
            "positive number, got -2");
  // A key inside what the assignment set; the last assignment of a key is the one named.
  EXPECT_NE(
      ErrorOf("schema_version: 1\nobjects: [{name: A, center_m: [0.1, 0.2]}]\n",
              {"objects[0].radius_m=1", "objects[0]={name: A, radius_m: -1}"})
          .find("scenario.yaml: --set objects[0]={name: A, radius_m: -1}: objects[0].radius_m: "
                "expected"),
      std::string::npos);
  // An error in the file itself still names its line, with overrides elsewhere.
  EXPECT_EQ(ErrorOf("schema_version: 1\nrobot: {gait: {amplitude_deg: -3}}\n",
                    {"robot.gait.frequency_hz=1"})
                .substr(0, 17),
            "scenario.yaml:2: ");
  // A cross-field rule broken by an assignment names it too.
  EXPECT_EQ(ErrorOf("schema_version: 1\n", {"electric.rate_hz=30"}).substr(0, 43),
            "scenario.yaml: --set electric.rate_hz=30: e");
}

TEST(Scenario, DuplicateKeysAndQuotedNumbersAreRefused) {
  EXPECT_EQ(ErrorOf("schema_version: 1\nrobot:\n  gait: {frequency_hz: 1}\nrobot: {}\n"),
            "scenario.yaml:4: robot: duplicate key (first at line 2)");
  EXPECT_EQ(ErrorOf("schema_version: 1\nwater: {density_kg_m3: 1000, density_kg_m3: 998}\n"),
            "scenario.yaml:2: water.density_kg_m3: duplicate key (first at line 2)");
  EXPECT_EQ(ErrorOf("schema_version: 1\nobjects:\n  - {name: A, name: B}\n"),
            "scenario.yaml:3: objects[0].name: duplicate key (first at line 3)");
  EXPECT_NE(ErrorOf("schema_version: \"1\"\n").find("schema_version: expected"), std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: \"1\"\n").find("got the quoted string '1'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("schema_version: 1\nwater: {density_kg_m3: '998'}\n")
                .find("scenario.yaml:2: water.density_kg_m3: expected a positive number, got the "
                      "quoted string '998'"),
            std::string::npos);
}

TEST(Scenario, ResolvedYamlRoundTrips) {
  scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\nobjects: [{name: A, center_m: [0.1, 0.2]}]\nwater: {conductivity_S_m: "
      "0.0412345678901234}\n",
      "s.yaml");
  const std::string yaml = scenario::ScenarioToYaml(s);
  EXPECT_NE(yaml.find("kinematic_viscosity_m2_s"), std::string::npos) << "defaults visible";
  const scenario::Scenario t = scenario::ParseScenario(yaml, "resolved.yaml");
  EXPECT_EQ(scenario::ScenarioToYaml(t), yaml);
  EXPECT_EQ(t.water.conductivity_S_m, s.water.conductivity_S_m);
  EXPECT_EQ(t.objects[0].center_m, s.objects[0].center_m);
  EXPECT_FALSE(t.objects[0].center_m.z);
  // A sphere's third coordinate survives the round trip.
  const scenario::Scenario sphere = scenario::ParseScenario(
      "schema_version: 1\nelectric: {model: 3d}\nobjects: [{name: S, shape: sphere, center_m: "
      "[0.1, 0.2, 0.12], radius_m: 0.03}]\n",
      "s.yaml");
  const scenario::Scenario back =
      scenario::ParseScenario(scenario::ScenarioToYaml(sphere), "resolved.yaml");
  ASSERT_TRUE(back.objects[0].center_m.z);
  EXPECT_EQ(*back.objects[0].center_m.z, 0.12);
  EXPECT_EQ(back.objects[0].shape, scenario::ObjectShape::kSphere);
}

// What each electric model holds: spheres only in 3-D, in the water; centres of the right size.
TEST(Scenario, SpheresAndColumnsPerElectricModel) {
  auto error = [](const std::string& body) {
    try {
      scenario::ParseScenario("schema_version: 1\n" + body, "s.yaml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("objects: [{shape: sphere, center_m: [0, 0.3, 0.1]}]")
                .find("objects[0].shape: a sphere needs electric.model: 3d"),
            std::string::npos);
  EXPECT_NE(error("electric: {model: 3d}\nobjects: [{shape: sphere, center_m: [0, 0.3, 0.29]}]")
                .find("crosses the free surface"),
            std::string::npos);
  EXPECT_NE(error("objects: [{center_m: [0, 0.3, 0.1]}]").find("objects[0].center_m: a circle"),
            std::string::npos);
  EXPECT_NE(error("objects: [{center_m: [0, 0.3, 0.1, 4]}]").find("expected [x, y] or [x, y, z]"),
            std::string::npos);
  EXPECT_NE(error("electric: {model: 3d, electrodes: [{center_m: [0, 0.3]}]}")
                .find("electric.electrodes[0].center_m"),
            std::string::npos);
  EXPECT_NE(error("electric: {model: 3d}\nobjects: [{center_m: [0, 0.3], material: conductive, "
                  "conductivity_S_m: 1}]")
                .find("objects[0].material"),
            std::string::npos);
  EXPECT_NE(error("objects: [{shape: mesh, mesh_file: a.msh, mesh_group: a}]").find("3d"),
            std::string::npos);
  EXPECT_EQ(error("electric: {model: 3d}\nobjects: [{shape: sphere, center_m: [0, 0.3, 0.1]}, "
                  "{center_m: [0.3, 0.3], material: conducting}]"),
            "");
}

}  // namespace
}  // namespace efish
