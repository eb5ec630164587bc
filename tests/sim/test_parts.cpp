// The parts built from a scenario: the sensorimotor part's free-space table must be this
// scenario's, the electric part solves the scenario's electrodes. (The controller's logic is
// tested in tests/control/test_sensorimotor.cpp, the coupled loop in test_simulator.cpp and
// test_coupled_loop.cpp.)
#include "efish/scenario/mapping.h"
#include "efish/sim/parts.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace efish {
namespace {

// A flat free-space table: the correction is the identity.
std::string FlatTable() {
  const auto p = std::filesystem::temp_directory_path() / "efish_parts_flat_table.csv";
  std::ofstream(p) << "alpha_deg,I1_A,I2_A,I3_A,I4_A,I5_A\n"
                      "-60,1.7e-3,1.8e-3,1.7e-3,-2.6e-3,-2.6e-3\n"
                      "60,1.7e-3,1.8e-3,1.7e-3,-2.6e-3,-2.6e-3\n";
  return p.string();
}

scenario::Scenario ClosedLoop(const std::string& extra) {
  return scenario::ParseScenario(
      "schema_version: 1\ncontrol: {mode: closed_loop, free_space_table: " + FlatTable() +
          ", front_term: contrast, baseline: lagged, " + extra + "}\n",
      "parts.yaml");
}

// The scenario's robot description reaches the electric solve: a longer left electrode e1
// collects more current, the right one stays (nearly) as it was.
// A table saved with this scenario's recipe loads; one built for another gait or robot is an
// InputError naming what differs; one that says nothing is used as it is.
TEST(ControlPart, LoadedTableMustBeBuiltForTheScenario) {
  const scenario::Scenario sc = ClosedLoop("beta_h: -7000");
  const auto path = std::filesystem::temp_directory_path() / "efish_parts_recipe_table.csv";
  control::FreeSpaceTable(std::vector<double>{-1.0, 1.0},
                          std::vector<control::Currents>(
                              2, control::Currents{1.7e-3, 1.8e-3, 1.7e-3, -2.6e-3, -2.6e-3}))
      .Save(path, "test\n" + electric::FreeSpaceRecipe(scenario::RobotGeometryOf(sc),
                                                       scenario::FreeSpaceOptionsOf(sc)));
  auto with = [&](const std::string& extra) {
    return scenario::ParseScenario(
        "schema_version: 1\n" + extra + "control: {mode: closed_loop, free_space_table: " +
            path.string() + ", front_term: contrast, baseline: lagged}\n",
        "parts.yaml");
  };
  EXPECT_NO_THROW(sim::ControlPart{with("")});
  auto rejected = [&](const std::string& extra, const std::string& expect) {
    try {
      sim::ControlPart part(with(extra));
      ADD_FAILURE() << "no error for " << extra;
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(expect), std::string::npos) << what;
      EXPECT_NE(what.find("control.free_space_table"), std::string::npos) << what;
    }
  };
  rejected("robot: {gait: {frequency_hz: 1.0}}\n",
           "'gait A 25 deg nu 0.8 Hz k 0.5' where this run has 'gait A 25 deg nu 1 Hz k 0.5'");
  rejected("robot: {body: {length_m: 0.45}}\n", "robot length 0.39");
  rejected("water: {conductivity_S_m: 0.05}\n", "where this run has 'gamma 0.05 S/m'");
  EXPECT_NO_THROW(sim::ControlPart{ClosedLoop("")});  // FlatTable(): no recipe line
}

// A 3-D table's recipe names the robot's mesh: a table of the bent robot is not one of the
// re-meshed robot (their joints differ), so a run with the other mesh refuses it.
TEST(ControlPart, TheThreeDTablesRecipeNamesTheRobotMesh) {
  const auto recipe = [](const std::string& mesh) {
    const scenario::Scenario sc = scenario::ParseScenario(
        "schema_version: 1\nelectric: {model: 3d, mesh_3d: {robot_mesh: " + mesh + "}}\n",
        "parts.yaml");
    return electric::FreeSpaceRecipe(scenario::RobotGeometryOf(sc),
                                     scenario::FreeSpaceOptionsOf(sc));
  };
  EXPECT_NE(recipe("bent").find("robot mesh bent"), std::string::npos) << recipe("bent");
  EXPECT_NE(recipe("remesh").find("robot mesh remesh"), std::string::npos) << recipe("remesh");
}

// A loaded table must span the curvatures the run can command (control.max_curvature_deg):
// beyond its ends the correction would hold the end values without a word.
TEST(ControlPart, LoadedTableMustSpanTheCommandedCurvature) {
  const scenario::Scenario sc = ClosedLoop("beta_h: -7000");
  const auto path = std::filesystem::temp_directory_path() / "efish_parts_narrow_table.csv";
  const double ten = 10.0 * 3.14159265358979323846 / 180.0;
  control::FreeSpaceTable(std::vector<double>{-ten, ten},
                          std::vector<control::Currents>(
                              2, control::Currents{1.7e-3, 1.8e-3, 1.7e-3, -2.6e-3, -2.6e-3}))
      .Save(path, "test\n" + electric::FreeSpaceRecipe(scenario::RobotGeometryOf(sc),
                                                       scenario::FreeSpaceOptionsOf(sc)));
  auto with = [&](const std::string& extra) {
    return scenario::ParseScenario(
        "schema_version: 1\ncontrol: {mode: closed_loop, free_space_table: " + path.string() +
            ", front_term: contrast, baseline: lagged" + extra + "}\n",
        "parts.yaml");
  };
  try {
    sim::ControlPart part(with(""));
    ADD_FAILURE() << "a table of +-10 deg was accepted for +-30 deg of command";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("its curvatures span [-10, 10] deg, and the run can "
                                         "command +-30 deg (control.max_curvature_deg)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(sim::ControlPart{with(", max_curvature_deg: 10")});
}

TEST(ElectricPart, SolvesTheScenariosElectrodes) {
  const std::string base = "schema_version: 1\ntank: {shape: none}\n";
  const sim::BodySample body{0.0, Pose2{Vec2::Zero(), 0.0}, {0.0, 0.0}, 0.0};
  const sim::ElectricSample ref =
      sim::ElectricPart(scenario::ParseScenario(base, "a.yaml")).Solve(body);
  const sim::ElectricSample big =
      sim::ElectricPart(scenario::ParseScenario(base, "b.yaml",
                                                {"robot.electrodes=[{arclength_m: 0.065, "
                                                 "size_m: 0.03, side: left}, {side: nose}, "
                                                 "{arclength_m: 0.065, side: right}, "
                                                 "{arclength_m: 0.35, side: left, potential_V: "
                                                 "5}, {arclength_m: 0.35, side: right, "
                                                 "potential_V: 5}]"}))
          .Solve(body);
  EXPECT_NEAR(ref.I[0], ref.I[2], 1e-3 * std::abs(ref.I[0]));  // symmetric robot
  EXPECT_GT(big.I[0], 1.1 * ref.I[0]);                         // twice the size: +17 %
  EXPECT_NEAR(big.I[2], ref.I[2], 0.05 * std::abs(ref.I[2]));
}

}  // namespace
}  // namespace efish
