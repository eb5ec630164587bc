// End-to-end checks of the efish tool's error handling (runs the built binary).
#include <gtest/gtest.h>

#include "efish_cli.h"

namespace {

using efish::testing::CountLines;
using efish::testing::RunEfish;
using efish::testing::WriteTempFile;

TEST(Cli, VersionAndHelp) {
  const efish::testing::CliResult v = RunEfish("--version");
  EXPECT_EQ(v.status, 0);
  EXPECT_EQ(v.output.rfind("efish 0.", 0), 0u) << v.output;
  const efish::testing::CliResult h = RunEfish("--help");
  EXPECT_EQ(h.status, 0);
  for (const char* sub : {"run", "currents", "convergence", "validate", "calibrate", "serve"}) {
    EXPECT_NE(h.output.find(sub), std::string::npos) << sub;
  }
}

TEST(Cli, MissingScenarioIsOneClearLine) {
  const efish::testing::CliResult r = RunEfish("run /nonexistent/missing.yaml");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/missing.yaml: cannot open file"), std::string::npos)
      << r.output;
}

TEST(Cli, BadScenarioIsOneClearLine) {
  const auto unknown =
      WriteTempFile("efish_cli_unknown.yaml", "schema_version: 1\nrobot: {colour: red}\n");
  efish::testing::CliResult r = RunEfish("run " + unknown.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("robot.colour: unknown key"), std::string::npos) << r.output;

  const auto type =
      WriteTempFile("efish_cli_type.yaml", "schema_version: 1\nsimulation: {dt_s: fast}\n");
  r = RunEfish("run " + type.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("simulation.dt_s: expected a number in"), std::string::npos) << r.output;
}

TEST(Cli, CheckPrintsResolvedScenario) {
  const auto ok = WriteTempFile("efish_cli_ok.yaml", "schema_version: 1\n");
  const efish::testing::CliResult r =
      RunEfish("run --check " + ok.string() + " --set robot.gait.amplitude_deg=30");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("amplitude_deg: 30"), std::string::npos) << r.output;
}

TEST(Cli, BadFlagIsAnError) {
  const efish::testing::CliResult r = RunEfish("run --no-such-flag x.yaml");
  EXPECT_NE(r.status, 0);
}

}  // namespace

namespace {

TEST(Cli, CurrentsPrintsJsonAndWritesTheField) {
  const auto scenario = efish::testing::WriteTempFile(
      "efish_cli_currents.yaml",
      "schema_version: 1\nobjects: [{name: A, center_m: [0.1, -0.12], radius_m: 0.05}]\n");
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_currents_out";
  std::filesystem::remove_all(out);
  const auto r = efish::testing::RunEfish("currents " + scenario.string() +
                                          " --field -0.5:0.5:11,-0.3:0.3:7 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* key : {"\"e1\"", "\"e5\"", "conservation_residual_A", "\"elements\""}) {
    EXPECT_NE(r.output.find(key), std::string::npos) << key << "\n" << r.output;
  }
  std::ifstream csv(out / "field.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "x_m,y_m,phi_V,Ex_V_m,Ey_V_m");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 77);
}

TEST(Cli, CurrentsRejectsImpossibleGeometry) {
  const auto scenario = efish::testing::WriteTempFile(
      "efish_cli_currents_bad.yaml",
      "schema_version: 1\nobjects: [{name: A, center_m: [-0.7, 0.0], radius_m: 0.05}]\n");
  auto r = efish::testing::RunEfish("currents " + scenario.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(efish::testing::CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("object 'A' and robot overlap"), std::string::npos) << r.output;
  r = efish::testing::RunEfish("currents " + scenario.string() +
                               " --set robot.start.position_m=[5,0]");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("robot lies outside the tank"), std::string::npos) << r.output;
}

}  // namespace

namespace {

// The 3-D model through the same command: currents in amperes that sum to zero in the closed
// tank; what it does not hold yet is one clear line naming the key.
TEST(Cli, CurrentsInThreeDimensions) {
  const std::string scenario = std::string(EFISH_SOURCE_DIR) + "/scenarios/currents_3d.yaml";
  const efish::testing::CliResult r = RunEfish("currents " + scenario +
                                               " --set electric.mesh_3d.robot_element_size_m=0.012 "
                                               "--set electric.mesh_3d.tank_element_size_m=0.3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\"model\": \"3d\""), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("eta_m"), std::string::npos) << r.output;
  const auto at = r.output.find("\"conservation_residual_relative\": ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(std::stod(r.output.substr(at + 34)), 1e-10) << r.output;
  for (const auto& [set, key] :
       {std::pair{"robot.start.depth_m=0.02", "robot.start.depth_m"},
        {"tank.depth_m=0.04", "robot.start.depth_m"},
        {"'objects=[{name: A, center_m: [0.2, 0.1]}]'", "objects: objects are not modelled"},
        {"tank.shape=polygon --set 'tank.vertices_m=[[-1,-1],[1,-1],[0,1]]'", "tank.shape"}}) {
    const efish::testing::CliResult bad = RunEfish("currents " + scenario + " --set " + set);
    EXPECT_EQ(bad.status, 1) << set << ": " << bad.output;
    EXPECT_EQ(CountLines(bad.output), 1) << bad.output;
    EXPECT_NE(bad.output.find(key), std::string::npos) << bad.output;
  }
  // A field plane outside the water.
  const efish::testing::CliResult z = RunEfish("currents " + scenario +
                                               " --field -0.1:0.1:2,-0.1:0.1:2 --field-z 0.4 --out "
                                               "/tmp/efish_cli_field3d");
  EXPECT_EQ(z.status, 1) << z.output;
  EXPECT_NE(z.output.find("--field-z 0.400000: expected a height inside the water"),
            std::string::npos)
      << z.output;
  // efish run needs the free-space table, built in 2-D only so far.
  const efish::testing::CliResult run =
      RunEfish("run " + scenario + " --set control.mode=closed_loop --out /tmp/efish_cli_run3d");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("electric.model 3d"), std::string::npos) << run.output;
}

TEST(Cli, RunWritesItsOutputs) {
  const auto scenario = efish::testing::WriteTempFile(
      "efish_cli_run.yaml",
      "schema_version: 1\nname: cli_run\ncontrol: {mode: open_loop, correction: false}\n"
      "simulation: {duration_s: 2.0}\nelectric: {element_size_m: 0.04, robot_element_size_m: "
      "0.01}\n");
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_run_out";
  std::filesystem::remove_all(out);
  const auto r =
      efish::testing::RunEfish("run " + scenario.string() + " --no-plot --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"timeseries.csv", "summary.json", "scenario.resolved.yaml", "scene.json"}) {
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  }
  std::ifstream summary(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)),
                         std::istreambuf_iterator<char>());
  for (const char* key : {"end_reason", "sim_time_s", "mean_speed_m_s", "wall_time_s",
                          "realtime_factor", "elements"}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  std::ifstream csv(out / "timeseries.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,heading_deg", 0), 0u) << header;
}

TEST(Cli, RunRejectsBadScenarios) {
  const auto outside = efish::testing::WriteTempFile(
      "efish_cli_run_outside.yaml", "schema_version: 1\nrobot: {start: {position_m: [9, 0]}}\n");
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_run_bad";
  std::filesystem::remove_all(out);
  auto r = efish::testing::RunEfish("run " + outside.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(efish::testing::CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("robot lies outside the tank"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out / "timeseries.csv"));
  const auto negative = efish::testing::WriteTempFile(
      "efish_cli_run_neg.yaml", "schema_version: 1\nrobot: {gait: {frequency_hz: -0.8}}\n");
  r = efish::testing::RunEfish("run " + negative.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("robot.gait.frequency_hz: expected a positive number, got -0.8"),
            std::string::npos)
      << r.output;
}

}  // namespace

namespace {

// The survival study end to end, tiny: one condition only, its start poses, its JSON summary.
TEST(Cli, SurvivalStudyRunsTheChosenCondition) {
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_survival";
  std::filesystem::remove_all(out);
  const auto r = efish::testing::RunEfish(
      "paper --study survival --condition object --runs 2 --duration 0.3 --seed 5 --scenarios " +
      std::string(EFISH_SOURCE_DIR) + "/paper --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("[survival] object: 2 of 2 runs"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[survival] empty"), std::string::npos) << r.output;
  std::ifstream f(out / "survival.json");
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"object\""), std::string::npos);
  EXPECT_EQ(text.find("\"empty\""), std::string::npos);
  EXPECT_NE(text.find("\"seed\": 5"), std::string::npos) << text;
  EXPECT_NE(text.find("\"path_m\""), std::string::npos);  // the nose's path, for the figure
  EXPECT_NE(text.find("\"scenes\""), std::string::npos);
  EXPECT_GT(std::filesystem::file_size(out / "survival.png"), 1000u);
  const auto bad = efish::testing::RunEfish("paper --study survival --condition neither");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("--condition"), std::string::npos) << bad.output;
}

}  // namespace
