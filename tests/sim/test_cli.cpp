// End-to-end checks of the efish tool's error handling (runs the built binary).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <utility>

#include <unistd.h>

#include "efish/core/io.h"
#include "efish/studies/paper_report.h"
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

// The calibration file and the sweep plan are checked and printed resolved as a scenario is:
// every default visible, nothing run, nothing written; a bad file is one line naming its key.
TEST(Cli, CheckPrintsResolvedCalibrationOptionsAndSweepPlans) {
  const auto cfg = WriteTempFile("efish_cli_check_calib.yaml", "loss: huber\neta_max_m: 0.5\n");
  efish::testing::CliResult r = RunEfish("calibrate --check --config " + cfg.string());
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* line :
       {"loss: huber", "eta_max_m: 0.5", "eta_law: one", "fit_eta: true", "robot_element_m: 0.006"})
    EXPECT_NE(r.output.find(line), std::string::npos) << line << "\n" << r.output;
  const auto bad = WriteTempFile("efish_cli_check_calib_bad.yaml", "fit_eta: true\nloss: l2\n");
  r = RunEfish("calibrate --check --config " + bad.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.output, "efish: " + bad.string() +
                          ":2: loss: expected one of {none, huber, cauchy}, got 'l2'\n");
  r = RunEfish("calibrate --check /nonexistent/lab.csv");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/lab.csv"), std::string::npos) << r.output;

  const std::string base = std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml";
  const auto plan = WriteTempFile("efish_cli_check_sweep.yaml",
                                  "sweep_version: 1\nbase: " + base +
                                      "\ngrid:\n  robot.gait.frequency_hz: [0.6, 0.8, 1.0]\n"
                                      "  control.kp: [10, 20]\n");
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_check_sweep_out";
  std::filesystem::remove_all(out);
  r = RunEfish("sweep --check " + plan.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  const YAML::Node printed = YAML::Load(r.output);
  ASSERT_TRUE(printed.IsMap()) << r.output;
  EXPECT_EQ(printed["kind"].as<std::string>(), "grid");
  EXPECT_EQ(printed["runs"].size(), 6u) << r.output;
  EXPECT_EQ(printed["runs"][5][0].as<std::string>(), "robot.gait.frequency_hz=1.0");
  EXPECT_EQ(printed["runs"][5][1].as<std::string>(), "control.kp=20");
  EXPECT_FALSE(std::filesystem::exists(out)) << "a check runs nothing";
  const auto typo = WriteTempFile("efish_cli_check_sweep_bad.yaml",
                                  "sweep_version: 1\nbase: " + base + "\nkeep_path: maybe\n");
  r = RunEfish("sweep --check " + typo.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.output,
            "efish: " + typo.string() + ":3: keep_path: expected true or false, got 'maybe'\n");
}

TEST(Cli, BadFlagIsOneLineAndExit1) {
  // CLI11's own codes (105-109) do not leak out: every argument error is one efish: line, exit 1.
  for (const char* args : {"run --no-such-flag x.yaml", "run", "convergence fem", "sweep",
                           "calibrate --configs abc x.csv", "no-such-command"}) {
    const efish::testing::CliResult r = RunEfish(args);
    EXPECT_EQ(r.status, 1) << args << ": " << r.output;
    EXPECT_EQ(CountLines(r.output), 1) << args << ": " << r.output;
    EXPECT_EQ(r.output.rfind("efish: ", 0), 0u) << args << ": " << r.output;
  }
  EXPECT_EQ(RunEfish("--help").status, 0);
  EXPECT_EQ(RunEfish("run --help").status, 0);
  const efish::testing::CliResult runs = RunEfish("paper --study survival --runs 0");
  EXPECT_EQ(runs.status, 1);
  EXPECT_NE(runs.output.find("efish: --runs: Value 0 not in range 1 to 10000 (see efish --help)"),
            std::string::npos)
      << runs.output;
  EXPECT_EQ(runs.output.find("17976931"), std::string::npos) << "no DBL_MAX in the message";
}

TEST(Cli, NonRegularFilesAndNoRobotAreRefused) {
  efish::testing::CliResult r = RunEfish("run --check /dev/zero");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(r.output,
            "efish: /dev/zero: not a regular file (a folder or a device cannot be read as text)\n");
  r = RunEfish("run --check /tmp");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("/tmp: not a regular file"), std::string::npos) << r.output;
  const auto ok = WriteTempFile("efish_cli_norobot.yaml", "schema_version: 1\n");
  r = RunEfish("run --check " + ok.string() + " --set robot.present=false");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(CountLines(r.output), 1) << r.output;
  EXPECT_NE(
      r.output.find("efish_cli_norobot.yaml: robot.present: false: a run simulates the robot"),
      std::string::npos)
      << r.output;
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

// `efish validate dynamics` writes its verdicts and exits 0 when every check meets its bound (a
// miss exits 2 naming the check: Dynamics.VerdictsPassAndABrokenValueFailsByName).
TEST(Cli, ValidateWritesItsVerdicts) {
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_validate_out";
  std::filesystem::remove_all(out);
  const auto r = efish::testing::RunEfish("validate dynamics --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream json(out / "dynamics_validation.json");
  const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"verdicts\""), std::string::npos);
  EXPECT_EQ(text.find("\"pass\": false"), std::string::npos) << text.substr(0, 400);
  std::ifstream md(out / "dynamics_validation.md");
  const std::string report((std::istreambuf_iterator<char>(md)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("All 21 checks meet their bounds."), std::string::npos) << report;
}

// `efish table free-space --alphas first:last:count`: each malformed or impossible grid is one
// line naming the flag and the rule, exit 1, and no table is written.
TEST(Cli, TableGridsThatCannotBeBuiltAreRefused) {
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_table.csv";
  const std::pair<const char*, const char*> cases[] = {
      {"10:-10:5", "last must exceed first when count > 1"},
      {"1:2:100000", "the count must be a whole number in [1, 1000]"},
      {"1:2:0", "the count must be a whole number in [1, 1000]"},
      {"-95:0:3", "curvatures must lie in [-90, 90] degrees"},
      {"1:2:3x", "expected first:last:count"},
      {"1:2:3.5", "expected first:last:count"},
      {"1:2", "expected first:last:count"},
      {"''", "the value is empty"}};
  for (const auto& [grid, rule] : cases) {
    std::filesystem::remove(out);
    const auto r =
        efish::testing::RunEfish("table free-space --out " + out.string() + " --alphas " + grid);
    EXPECT_EQ(r.status, 1) << grid << "\n" << r.output;
    EXPECT_EQ(efish::testing::CountLines(r.output), 1) << r.output;
    const std::string shown =
        std::string(grid) == "''" ? "--alphas: " : std::string("--alphas ") + grid + ": ";
    EXPECT_NE(r.output.find(shown + rule), std::string::npos) << r.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << grid;
  }
}

TEST(Cli, CurrentsRejectsImpossibleGeometry) {
  const auto scenario = efish::testing::WriteTempFile(
      "efish_cli_currents_bad.yaml",
      "schema_version: 1\nobjects: [{name: A, center_m: [-0.7, 0.0], radius_m: 0.05}]\n");
  auto r = efish::testing::RunEfish("currents " + scenario.string());
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(efish::testing::CountLines(r.output), 1) << r.output;
  // Named by file and key, as efish run names them (the mesher's own "object 'A' and robot
  // overlap" named neither).
  EXPECT_NE(r.output.find(scenario.string() + ": robot.start.position_m: the robot's body at its "
                                              "start pose overlaps objects[0] ('A')"),
            std::string::npos)
      << r.output;
  r = efish::testing::RunEfish("currents " + scenario.string() +
                               " --set robot.start.position_m=[5,0]");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("robot.start.position_m: the robot's body at its start pose is not "
                          "inside the tank"),
            std::string::npos)
      << r.output;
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
  // The error estimate from the mesh at twice the accuracy: a few per cent at these sizes.
  const auto est = r.output.find("\"current_error_estimate_relative\": ");
  ASSERT_NE(est, std::string::npos) << r.output;
  EXPECT_GT(std::stod(r.output.substr(est + 35)), 1e-4) << r.output;
  EXPECT_LT(std::stod(r.output.substr(est + 35)), 0.1) << r.output;
  const auto at = r.output.find("\"conservation_residual_relative\": ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_LT(std::stod(r.output.substr(at + 34)), 1e-10) << r.output;
  for (const auto& [set, key] :
       {std::pair{"robot.start.depth_m=0.02", "robot.start.depth_m"},
        {"tank.depth_m=0.04", "robot.start.depth_m"},
        {"robot.start.depth_m=0.29", "robot.start.depth_m"},  // the body above the surface
        {"'objects=[{name: A, shape: sphere, center_m: [0.2, 0.1, 0.02], radius_m: 0.05}]'",
         "objects[0].center_m: the sphere (radius 0.05 m, centre at z = 0.02 m) crosses the floor"},
        {"'objects=[{name: A, shape: sphere, center_m: [0.2, 0.1], radius_m: 0.05}]'",
         "objects[0].center_m: a sphere needs [x, y, z]"},
        {"'objects=[{name: A, shape: rectangle, center_m: [0.2, 0.1]}]'", "objects[0].shape"},
        {"'objects=[{name: A, center_m: [0.2, 0.1, 0.1]}]'", "objects[0].center_m"},
        {"'electric.electrodes=[{name: a, center_m: [0.2, 0.1], radius_m: 0.01}]'",
         "electric.electrodes[0].center_m"},
        {"tank.shape=polygon --set 'tank.vertices_m=[[-1,-1],[1,-1],[0,1]]'", "tank.shape"},
        {"electric.mesh_3d.tolerance=0", "electric.mesh_3d.tolerance"},
        {"electric.mesh_3d.tolerance=1", "electric.mesh_3d.tolerance"},
        {"electric.mesh_3d.solver=lu", "electric.mesh_3d.solver"},
        {"electric.mesh_3d.accuracy=0", "electric.mesh_3d.accuracy"},
        {"electric.mesh_3d.accuracy=1", "electric.mesh_3d.accuracy"},
        {"electric.mesh_3d.accuracy=0.5", "electric.mesh_3d.accuracy"}}) {  // was exit 3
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
}

// A short open-loop run on the 3-D model with a sphere: its summary names the model and the
// currents' error estimate at the start pose; scene.json has the sphere in plan view (it was drawn
// through the 2-D mesher, which refuses a sphere: the run ended with no outputs).
TEST(Cli, RunInThreeDimensionsReportsTheErrorEstimate) {
  const std::string scenario = std::string(EFISH_SOURCE_DIR) + "/scenarios/currents_3d.yaml";
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_run3d_open";
  std::filesystem::remove_all(out);
  const efish::testing::CliResult r = RunEfish(
      "run " + scenario +
      " --set electric.mesh_3d.robot_element_size_m=0.02 --set "
      "electric.mesh_3d.electrode_element_size_m=0.008 --set electric.mesh_3d.accuracy=0.04 "
      "--set electric.mesh_3d.tank_element_size_m=0.3 --set simulation.duration_s=0.1 "
      "--set electric.rate_hz=20 --set 'objects=[{name: S, shape: sphere, center_m: [-0.3, "
      "0.2, 0.15], radius_m: 0.04}]' --no-plot --out " +
      out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream scene(out / "scene.json");
  const std::string drawn((std::istreambuf_iterator<char>(scene)),
                          std::istreambuf_iterator<char>());
  EXPECT_NE(drawn.find("object 'S'"), std::string::npos) << drawn;
  EXPECT_NE(drawn.find("\"tank\": true"), std::string::npos) << drawn;
  std::ifstream summary(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"model\": \"3d\""), std::string::npos) << text;
  const auto est = text.find("\"current_error_estimate_relative\": ");
  ASSERT_NE(est, std::string::npos) << text;
  EXPECT_GT(std::stod(text.substr(est + 35)), 0.0) << text;
}

// The closed loop on 3-D sensing: a free-space table built with the 3-D model in unbounded water
// (a coarse one: three curvatures, four phases), then a closed-loop run with the correction and a
// sphere that writes every output; a 2-D table given to the 3-D run (and the reverse) is refused
// by the key, naming what differs.
TEST(Cli, ClosedLoopOnThreeDimensionalSensing) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("efish_cli_loop3d_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string coarse =
      "  mesh_3d: {robot_element_size_m: 0.02, electrode_element_size_m: 0.008, accuracy: 0.04,\n"
      "            tank_element_size_m: 0.3}\n";
  const auto scenario = dir / "loop3d.yaml";
  std::ofstream(scenario)
      << "schema_version: 1\nname: loop3d\n"
         "tank: {shape: rectangle, center_m: [0.0, 0.0], size_m: [2.0, 1.5], depth_m: 0.3}\n"
         "robot:\n  start: {position_m: [-0.6, 0.0], heading_deg: 0.0, depth_m: 0.15}\n"
         "objects: [{name: S, shape: sphere, center_m: [-0.3, 0.12, 0.15], radius_m: 0.04}]\n"
         "electric:\n  model: 3d\n  rate_hz: 10\n"
      << coarse << "control: {mode: closed_loop, correction: true}\n"
      << "simulation: {duration_s: 1.5}\n";
  const std::string table = (dir / "table3d.csv").string();
  const efish::testing::CliResult t = RunEfish("table free-space --scenario " + scenario.string() +
                                               " --alphas -30:30:3 --samples 4 --out " + table);
  ASSERT_EQ(t.status, 0) << t.output;
  std::ifstream tin(table);
  const std::string tt((std::istreambuf_iterator<char>(tin)), std::istreambuf_iterator<char>());
  EXPECT_NE(tt.find("3-D model, compressed"), std::string::npos) << tt;
  EXPECT_EQ(tt.find("eta ="), std::string::npos) << tt;  // 3-D currents are amperes, no eta

  const auto out = dir / "run";
  const efish::testing::CliResult r =
      RunEfish("run " + scenario.string() + " --set control.free_space_table=" + table +
               " --no-plot --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"timeseries.csv", "summary.json", "scene.json", "scenario.resolved.yaml"})
    EXPECT_TRUE(std::filesystem::exists(out / f)) << f;
  std::ifstream scene(out / "scene.json");
  const std::string drawn((std::istreambuf_iterator<char>(scene)),
                          std::istreambuf_iterator<char>());
  EXPECT_NE(drawn.find("object 'S'"), std::string::npos) << drawn;
  // The loop read 3-D currents: the corrected changes c_f, c_h are finite and not all zero once
  // the first period-mean is in (the sphere is 0.12 m to the left of the robot's path).
  const efish::CsvData csv =
      efish::ParseCsv(efish::ReadTextFile(out / "timeseries.csv"), "timeseries.csv");
  const std::size_t i1 = csv.Column("I1_A", "timeseries.csv"),
                    cf = csv.Column("c_f", "timeseries.csv");
  ASSERT_GE(csv.cells.size(), 10u);
  double largest_cf = 0.0, i1_first = std::stod(csv.cells.front()[i1]);
  bool i1_moved = false;
  for (const auto& row : csv.cells) {
    const double c = std::stod(row[cf]);
    ASSERT_TRUE(std::isfinite(c));
    largest_cf = std::max(largest_cf, std::abs(c));
    i1_moved = i1_moved || std::stod(row[i1]) != i1_first;
  }
  EXPECT_TRUE(i1_moved);
  EXPECT_GT(largest_cf, 0.0);
  std::ifstream summary(out / "summary.json");
  const std::string text((std::istreambuf_iterator<char>(summary)),
                         std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"model\": \"3d\""), std::string::npos) << text;

  // The other model's table: one line naming the key and the difference.
  const std::string table2d = (dir / "table2d.csv").string();
  ASSERT_EQ(RunEfish("table free-space --alphas -30:30:3 --samples 4 --out " + table2d).status, 0);
  const efish::testing::CliResult wrong =
      RunEfish("run " + scenario.string() + " --set control.free_space_table=" + table2d +
               " --no-plot --out " + (dir / "wrong").string());
  EXPECT_EQ(wrong.status, 1) << wrong.output;
  EXPECT_EQ(CountLines(wrong.output), 1) << wrong.output;
  EXPECT_NE(wrong.output.find("control.free_space_table " + table2d), std::string::npos)
      << wrong.output;
  EXPECT_NE(wrong.output.find("3-D model"), std::string::npos) << wrong.output;
  // ... and --check says so too (it accepted the table that the run then refused).
  const efish::testing::CliResult check = RunEfish(
      "run " + scenario.string() + " --set control.free_space_table=" + table2d + " --check");
  EXPECT_EQ(check.status, 1) << check.output;
  EXPECT_EQ(check.output, wrong.output);
  const efish::testing::CliResult reverse = RunEfish(
      "run " + std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml --set " +
      "control.free_space_table=" + table + " --no-plot --out " + (dir / "reverse").string());
  EXPECT_EQ(reverse.status, 1) << reverse.output;
  EXPECT_NE(reverse.output.find("control.free_space_table " + table), std::string::npos)
      << reverse.output;
  std::filesystem::remove_all(dir);
}

// The other model's keys where a command solves with one model: a 3-D mesh key in a 2-D run, eta
// or a 2-D mesh size in a 3-D run, one line naming the key (they were ignored without a word).
// At their defaults they pass (scenario.resolved.yaml writes every key).
TEST(Cli, TheOtherElectricModelsKeysAreRefused) {
  const std::string two = std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml";
  const std::string three = std::string(EFISH_SOURCE_DIR) + "/scenarios/currents_3d.yaml";
  for (const auto& [args, key] :
       {std::pair<std::string, std::string>{"run " + two + " --set electric.mesh_3d.accuracy=0.02",
                                            "electric.mesh_3d.accuracy: a key of the 3-D model"},
        {"run " + two + " --set electric.mesh_3d.solver=dense", "electric.mesh_3d.solver"},
        {"run " + two + " --set electric.mesh_3d.robot_mesh=remesh", "electric.mesh_3d.robot_mesh"},
        {"currents " + two + " --set electric.mesh_3d.robot_element_size_m=0.01",
         "electric.mesh_3d.robot_element_size_m"},
        {"run " + three + " --set electric.eta_m=0.02", "electric.eta_m: a key of the 2-D model"},
        {"currents " + three + " --set electric.robot_element_size_m=0.003",
         "electric.robot_element_size_m: a key of the 2-D model"},
        // The heights: the 2-D model's bodies span the water column.
        {"run " + two + " --set robot.start.depth_m=0.1", "robot.start.depth_m: a key of the 3-D"},
        {"currents " + two + " --set tank.depth_m=0.2", "tank.depth_m: a key of the 3-D model"}}) {
    // (efish currents has no --check: the key is refused before its solve.)
    const efish::testing::CliResult r =
        RunEfish(args + (args.rfind("run ", 0) == 0 ? " --check" : ""));
    EXPECT_EQ(r.status, 1) << args << ": " << r.output;
    EXPECT_EQ(CountLines(r.output), 1) << r.output;
    EXPECT_NE(r.output.find(key), std::string::npos) << args << ": " << r.output;
  }
  // The defaults written out pass: a resolved scenario runs as its source.
  for (const std::string& args :
       {"run " + two + " --set electric.mesh_3d.accuracy=0.01 --set electric.eta_m=0.0165",
        "run " + three + " --set electric.eta_m=0.0165 --set electric.mesh_3d.accuracy=0.02"}) {
    const efish::testing::CliResult r = RunEfish(args + " --check");
    EXPECT_EQ(r.status, 0) << args << ": " << r.output;
  }
}

// What the run refuses as it starts, `efish run --check` refuses too, with the same line: bodies
// across one another, a Gmsh file that is not there, a robot mesh too coarse for its electrodes
// (before, --check accepted each and the run refused it, the last as an error of the mesher's
// without the file).
TEST(Cli, CheckRefusesWhatTheRunRefusesAtOnce) {
  const std::string two = std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml";
  const std::string three = std::string(EFISH_SOURCE_DIR) + "/scenarios/currents_3d.yaml";
  const auto dir = std::filesystem::temp_directory_path() / "efish_cli_check_agrees";
  std::filesystem::remove_all(dir);
  for (const auto& [args, why] : std::vector<std::pair<std::string, std::string>>{
           {two + " --set 'electric.electrodes=[{name: x, center_m: [0.3, 0.3]}]' --set "
                  "'objects=[{shape: circle, center_m: [0.3, 0.3], radius_m: 0.05}]'",
            "electric.electrodes[0].center_m: the electrode 'x' overlaps objects[0]"},
           {two + " --set 'electric.electrodes=[{name: x, center_m: [-0.7, 0.0]}]'",
            "robot.start.position_m: the robot's body at its start pose overlaps "
            "electric.electrodes[0] ('x')"},
           {three + " --set 'electric.electrodes=[{name: x, center_m: [-0.7, 0.0, 0.15]}]'",
            "robot.start.position_m: the robot's body at its start pose overlaps "
            "electric.electrodes[0] ('x')"},
           {three + " --set 'objects=[{shape: mesh, mesh_file: nope.msh, mesh_group: rock, "
                    "center_m: [0.3, 0.0, 0.15]}]'",
            "objects[0].mesh_file: "},
           {three + " --set electric.mesh_3d.robot_element_size_m=0.2",
            "robot: its 3-D mesh (robot element 0.2 m, electrode element 0.004 m) cannot be made: "
            "electrode e"}}) {
    const efish::testing::CliResult check = RunEfish("run " + args + " --check");
    EXPECT_EQ(check.status, 1) << args << ": " << check.output;
    EXPECT_EQ(CountLines(check.output), 1) << check.output;
    EXPECT_NE(check.output.find(why), std::string::npos) << args << ": " << check.output;
    // The run itself refuses it with the same line (naming the file), and writes nothing.
    const efish::testing::CliResult run = RunEfish(
        "run " + args + " --set simulation.duration_s=0.2 --no-plot --out " + dir.string());
    EXPECT_EQ(run.status, 1) << args << ": " << run.output;
    EXPECT_EQ(run.output, check.output) << args;
    EXPECT_FALSE(std::filesystem::exists(dir / "summary.json")) << args;
  }
}

// --jobs takes 1 to 1024 runs at a time; 0 and negative counts are refused alike (0 was taken as
// "the cores", its default).
// --field-z in 2-D names the rule (it needs the 3-D model), and an empty --out is refused.
TEST(Cli, FieldHeightIn2dAndAnEmptyOutputFolderAreRefused) {
  const std::string scenario = std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml";
  const efish::testing::CliResult z =
      RunEfish("currents " + scenario + " --field -0.1:0.1:2,-0.1:0.1:2 --field-z 0.1");
  EXPECT_EQ(z.status, 1) << z.output;
  EXPECT_EQ(CountLines(z.output), 1) << z.output;
  EXPECT_NE(z.output.find("--field-z: needs electric.model 3d"), std::string::npos) << z.output;
  const efish::testing::CliResult out =
      RunEfish("run " + scenario + " --set simulation.duration_s=0.1 --no-plot --out ''");
  EXPECT_EQ(out.status, 1) << out.output;
  EXPECT_EQ(CountLines(out.output), 1) << out.output;
  EXPECT_NE(out.output.find("the output folder is an empty path"), std::string::npos) << out.output;
}

// A run whose output folder holds its input as a file the run writes (the resolved scenario of
// an earlier run, run again into its own folder) is refused, and the input is kept: the folder
// was cleared first, and a SIGKILL during the run lost the file.
TEST(Cli, RunRefusesToWriteOverItsInput) {
  const auto dir = std::filesystem::temp_directory_path() / "efish_cli_own_input";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string text = "schema_version: 1\nname: own\nsimulation: {duration_s: 0.1}\n";
  std::ofstream(dir / "scenario.resolved.yaml") << text;
  for (const char* check : {"", " --check"}) {
    const efish::testing::CliResult r =
        RunEfish("run " + (dir / "scenario.resolved.yaml").string() + " --no-plot --out " +
                 dir.string() + check);
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_EQ(CountLines(r.output), 1) << r.output;
    EXPECT_NE(r.output.find("which the run would overwrite"), std::string::npos) << r.output;
    std::ifstream in(dir / "scenario.resolved.yaml");
    const std::string kept((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(kept, text);
  }
}

TEST(Cli, SweepJobsOutOfRangeAreRefused) {
  for (const char* jobs : {"0", "-1", "1025"}) {
    const efish::testing::CliResult r =
        RunEfish(std::string("sweep no_such_sweep.yaml --jobs ") + jobs + " --out /tmp/efish_jobs");
    EXPECT_EQ(r.status, 1) << jobs << ": " << r.output;
    EXPECT_EQ(CountLines(r.output), 1) << r.output;
    EXPECT_NE(r.output.find(std::string("--jobs ") + jobs + ": expected 1 to 1024"),
              std::string::npos)
        << r.output;
  }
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
  EXPECT_NE(r.output.find("efish_cli_run_outside.yaml: robot.start.position_m: the robot's body "
                          "at its start pose is not inside the tank"),
            std::string::npos)
      << r.output;
  // --check finds it too.
  r = efish::testing::RunEfish("run " + outside.string() + " --check");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("robot.start.position_m: the robot's body at its start pose"),
            std::string::npos)
      << r.output;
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
  EXPECT_NE(text.find("\"path_m\""), std::string::npos);         // the nose's path, for the figure
  EXPECT_NE(text.find("\"survived_ci95\""), std::string::npos);  // Wilson interval
  EXPECT_NE(text.find("\"mean_reach_m\""), std::string::npos);   // how far the nose got
  EXPECT_NE(text.find("\"scenes\""), std::string::npos);
  EXPECT_GT(std::filesystem::file_size(out / "survival.png"), 1000u);
  const auto bad = efish::testing::RunEfish("paper --study survival --condition neither");
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.output.find("--condition"), std::string::npos) << bad.output;
}

// Scenes as conditions: each scene file's tank and objects in its runs, named by the file's
// `name`, the runs on solid walls (slide); what cannot make a condition is one line naming it.
TEST(Cli, SurvivalStudyRunsTheScenesItIsGiven) {
  const auto out = std::filesystem::temp_directory_path() / "efish_cli_survival_scenes";
  std::filesystem::remove_all(out);
  const std::string src(EFISH_SOURCE_DIR), paper = " --scenarios " + src + "/paper";
  const auto r =
      efish::testing::RunEfish("paper --study survival --condition object --scene " + src +
                               "/scenarios/conductor.yaml --scene " + src +
                               "/scenarios/corridor.yaml --runs 2 --duration 0.3 --seed 5" + paper +
                               " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("[survival] conductor: 2 of 2 runs"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("[survival] corridor: 2 of 2 runs"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[survival] empty"), std::string::npos) << r.output;
  const nlohmann::json study = nlohmann::json::parse(efish::ReadTextFile(out / "survival.json"));
  EXPECT_EQ(study["conditions"], nlohmann::json({"object", "conductor", "corridor"}));
  ASSERT_EQ(study["runs"].size(), 6u);
  // The corridor's island is in its runs' scene, the conductor's metal cylinder in its own.
  EXPECT_EQ(study["scenes"]["corridor"]["boundaries"].size(), 2u);
  const std::string kept2 = efish::ReadTextFile(out / "survival_runs" / "runs" / "00002.json");
  EXPECT_NE(kept2.find("material: conducting"), std::string::npos) << kept2;
  EXPECT_NE(kept2.find("simulation.contact=slide"), std::string::npos) << kept2;
  const std::string kept4 = efish::ReadTextFile(out / "survival_runs" / "runs" / "00004.json");
  EXPECT_NE(kept4.find("name: island"), std::string::npos) << kept4;
  // The same draws in every condition: the conductor is the object's cylinder in metal, so
  // its runs start where the object's do.
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(study["runs"][i]["kind"], "object");
    EXPECT_EQ(study["runs"][2 + i]["kind"], "conductor");
    EXPECT_EQ(study["runs"][i]["start_m"], study["runs"][2 + i]["start_m"]);
  }

  const auto none = efish::testing::RunEfish("paper --study survival --condition none" + paper);
  EXPECT_NE(none.status, 0);
  EXPECT_NE(none.output.find("no condition to run"), std::string::npos) << none.output;
  const auto twice = efish::testing::RunEfish("paper --study survival --condition none --scene " +
                                              src + "/scenarios/corridor.yaml --scene " + src +
                                              "/scenarios/corridor.yaml" + paper);
  EXPECT_NE(twice.status, 0);
  EXPECT_NE(twice.output.find("corridor.yaml: name: the survival study has a condition named "
                              "'corridor' already"),
            std::string::npos)
      << twice.output;
  // A scene with no room for a start pose 0.15 m clear of everything.
  const auto small = std::filesystem::temp_directory_path() / "efish_cli_small_scene.yaml";
  efish::WriteFileAtomic(small,
                         "schema_version: 1\nname: small\ntank: {size_m: [0.5, 0.5]}\n"
                         "robot: {start: {position_m: [-0.2, 0.0]}}\n");
  const auto cramped = efish::testing::RunEfish(
      "paper --study survival --condition none --runs 1 --scene " + small.string() + paper);
  EXPECT_NE(cramped.status, 0);
  EXPECT_NE(cramped.output.find("survival: small: no start pose in 1000 draws"), std::string::npos)
      << cramped.output;
  const auto alone = efish::testing::RunEfish("paper --quick --scene " + src +
                                              "/scenarios/corridor.yaml --out " + out.string());
  EXPECT_NE(alone.status, 0);
  EXPECT_NE(alone.output.find("--scene is an option of --study survival"), std::string::npos)
      << alone.output;
  const auto missing =
      efish::testing::RunEfish("paper --study survival --scene /nonexistent/scene.yaml" + paper);
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.output.find("/nonexistent/scene.yaml"), std::string::npos) << missing.output;
}

// `efish paper --set` reaches every study's runs (the 3-D run of them: test_paper_report.py,
// label validation): a key no scenario has is one line naming it before any run; --set with
// --report-only (which runs nothing) is refused.
TEST(Cli, PaperSetsAKeyOfEveryRun) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("efish_cli_paper_set_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const auto bad = efish::testing::RunEfish("paper --quick --out " + out.string() +
                                            " --set electric.no_such_key=1");
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_NE(bad.output.find("electric.no_such_key"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(out / "straight" / "summary.json"));
  const auto report = efish::testing::RunEfish("paper --report-only --out " + out.string() +
                                               " --set simulation.duration_s=1");
  EXPECT_NE(report.status, 0);
  EXPECT_NE(report.output.find("--report-only excludes --set"), std::string::npos) << report.output;
  std::filesystem::remove_all(out);
}

// `efish paper --study models`: the open-loop runs of figs. 7-13 on both models (coarse and
// short here; the drops' physics at 3.5 s: test_paper_report.py ModelsSideBySide), the table of
// the two and the three figures; a key the 3-D model refuses stops it before any run, and a
// folder whose runs are not both models' is refused, never compared.
TEST(Cli, ModelsStudyPutsBothElectricModelsSideBySide) {
  const auto out =
      std::filesystem::temp_directory_path() / ("efish_cli_models_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string src(EFISH_SOURCE_DIR), paper = " --scenarios " + src + "/paper";
  std::string coarse;
  for (const char* kv : {"robot_element_size_m=0.02", "electrode_element_size_m=0.008",
                         "accuracy=0.04", "tank_element_size_m=0.1"})
    coarse += std::string(" --set-3d electric.mesh_3d.") + kv;
  // Without the correction: the 3-D corner turn would build a free-space table first (most of
  // the time; the correction in 3-D: PaperIn3d and paper_models, label validation).
  const auto r = efish::testing::RunEfish(
      "paper --study models --set simulation.duration_s=0.3 --set control.correction=false" +
      coarse + paper + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* model : {"2d", "3d"})
    for (const char* run : {"straight", "straight_free", "corner_turn", "corner_turn_free"}) {
      const nlohmann::json s =
          nlohmann::json::parse(efish::ReadTextFile(out / model / run / "summary.json"));
      EXPECT_EQ(s["model"], model) << run;
      EXPECT_NEAR(s["sim_time_s"].get<double>(), 0.3, 1e-9) << run;
    }
  const nlohmann::json j = nlohmann::json::parse(efish::ReadTextFile(out / "models.json"));
  const auto open_loop = efish::studies::MeasureOpenLoopReport(out / "2d");
  ASSERT_EQ(j["rows"].size(), open_loop.size());
  for (std::size_t k = 0; k < open_loop.size(); ++k) {  // the 2-D column: the report's measure
    EXPECT_EQ(j["rows"][k]["quantity"], open_loop[k].quantity);
    EXPECT_EQ(j["rows"][k]["2d"].is_null(), !open_loop[k].ours) << open_loop[k].quantity;
    if (open_loop[k].ours) {
      EXPECT_EQ(j["rows"][k]["2d"].get<double>(), *open_loop[k].ours);
    }
  }
  EXPECT_EQ(j["rows"][0]["quantity"], "I1 drop near B (left), mean currents");
  EXPECT_TRUE(j["rows"][0]["3d"].is_null());  // 0.3 s reaches neither object: n/a, not a number
  EXPECT_GT(j["models"]["3d"]["straight"]["elements"].get<int>(),
            j["models"]["2d"]["straight"]["elements"].get<int>());
  const std::string md = efish::ReadTextFile(out / "models.md");
  EXPECT_NE(md.find("| quantity | 2-D | 3-D | 3-D / 2-D | paper | unit |"), std::string::npos);
  for (const char* fig : {"models_fig09.png", "models_fig11.png", "models_fig13.png"})
    EXPECT_GT(std::filesystem::file_size(out / fig), 1000u) << fig;

  // A key the 3-D runs refuse: one line naming it, before the 2-D runs.
  const auto fresh = out.string() + "_bad";
  std::filesystem::remove_all(fresh);
  const auto bad = efish::testing::RunEfish(
      "paper --study models --set-3d electric.mesh_3d.no_such_key=1" + paper + " --out " + fresh);
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_EQ(CountLines(bad.output), 1) << bad.output;
  EXPECT_NE(bad.output.find("electric.mesh_3d.no_such_key"), std::string::npos) << bad.output;
  EXPECT_FALSE(std::filesystem::exists(fresh + "/2d"));
  // The other model's key in one model's runs, as efish run refuses it (it was accepted).
  const auto other_key = efish::testing::RunEfish(
      "paper --study models --set-2d electric.mesh_3d.accuracy=0.02" + paper + " --out " + fresh);
  EXPECT_EQ(other_key.status, 1) << other_key.output;
  EXPECT_EQ(CountLines(other_key.output), 1) << other_key.output;
  EXPECT_NE(other_key.output.find("electric.mesh_3d.accuracy: a key of the 3-D model"),
            std::string::npos)
      << other_key.output;
  EXPECT_FALSE(std::filesystem::exists(fresh + "/2d"));
  const auto elsewhere = efish::testing::RunEfish("paper --quick --set-3d x=1" + paper);
  EXPECT_EQ(elsewhere.status, 1);
  EXPECT_NE(elsewhere.output.find("--set-2d and --set-3d are options of --study models"),
            std::string::npos)
      << elsewhere.output;
  const auto model = efish::testing::RunEfish("paper --study models --set electric.model=3d" +
                                              paper + " --out " + fresh);
  EXPECT_EQ(model.status, 1);
  EXPECT_NE(model.output.find("electric.model is the study's own"), std::string::npos)
      << model.output;
  EXPECT_FALSE(std::filesystem::exists(fresh + "/2d"));
  // Another study's options are refused, never ignored.
  const auto runs = efish::testing::RunEfish("paper --study models --runs 3" + paper);
  EXPECT_EQ(runs.status, 1);
  EXPECT_NE(runs.output.find("--runs is an option of --study survival"), std::string::npos)
      << runs.output;
  const auto quick = efish::testing::RunEfish("paper --study survival --quick" + paper);
  EXPECT_EQ(quick.status, 1);
  EXPECT_NE(quick.output.find("--quick is an option of the paper's sequence"), std::string::npos)
      << quick.output;
  // The report of folders that are not both models' runs.
  const auto missing =
      efish::testing::RunEfish("paper --study models --report-only --out " + (out / "3d").string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find((out / "3d" / "2d" / "straight" / "summary.json").string()),
            std::string::npos)
      << missing.output;
  const auto swapped = out.string() + "_swapped";
  std::filesystem::remove_all(swapped);
  std::filesystem::create_directories(swapped);
  std::filesystem::create_directory_symlink(out / "3d", swapped + "/2d");
  std::filesystem::create_directory_symlink(out / "2d", swapped + "/3d");
  const auto other =
      efish::testing::RunEfish("paper --study models --report-only --out " + swapped);
  EXPECT_EQ(other.status, 1);
  EXPECT_NE(other.output.find("2d/straight/summary.json: model: '3d', expected '2d'"),
            std::string::npos)
      << other.output;
  EXPECT_FALSE(std::filesystem::exists(swapped + "/models.json"));
  for (const auto& d : {out.string(), fresh, swapped}) std::filesystem::remove_all(d);
}

// A user's objects (or tank) in the study's runs never reach the reference runs the drops are
// measured against: straight_free has no objects and corner_turn_free no tank whatever --set
// says (the user's override came after the reference's and put them back).
TEST(Cli, ModelsStudyKeepsItsReferenceRunsFree) {
  const auto out = std::filesystem::temp_directory_path() /
                   ("efish_cli_models_free_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  const std::string src(EFISH_SOURCE_DIR);
  const auto r = efish::testing::RunEfish(
      "paper --study models --set simulation.duration_s=0.05 --set control.correction=false "
      "--set-2d 'objects=[{name: A, shape: circle, center_m: [0.6, -0.5], radius_m: 0.03}, "
      "{name: B, shape: circle, center_m: [0.6, 0.5], radius_m: 0.03}]' "
      "--set-3d 'objects=[{name: A, shape: sphere, center_m: [0.6, -0.5, 0.15], radius_m: 0.03}, "
      "{name: B, shape: sphere, center_m: [0.6, 0.5, 0.15], radius_m: 0.03}]' "
      "--set tank.shape=rectangle --set-3d electric.mesh_3d.robot_element_size_m=0.02 "
      "--set-3d electric.mesh_3d.electrode_element_size_m=0.008 --set-3d "
      "electric.mesh_3d.accuracy=0.04 --set-3d electric.mesh_3d.tank_element_size_m=0.1 "
      "--scenarios " +
      src + "/paper --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* model : {"2d", "3d"}) {
    auto resolved = [&](const char* run) {
      return YAML::LoadFile((out / model / run / "scenario.resolved.yaml").string());
    };
    EXPECT_EQ(resolved("straight")["objects"].size(), 2u) << model;
    EXPECT_EQ(resolved("straight")["objects"][0]["center_m"][1].as<double>(), -0.5) << model;
    EXPECT_EQ(resolved("straight_free")["objects"].size(), 0u) << model;
    EXPECT_EQ(resolved("corner_turn")["tank"]["shape"].as<std::string>(), "rectangle") << model;
    EXPECT_EQ(resolved("corner_turn_free")["tank"]["shape"].as<std::string>(), "none") << model;
  }
  std::filesystem::remove_all(out);
}

// A CAD body from a Gmsh file next to the scenario (an octahedron of 40 mm in millimetres): the
// 3-D currents see it; a bad surface is one line naming the key and the file's problem, exit 1,
// and no output folder.
std::string OctahedronMsh(const std::string& faces, int count = 8,
                          const std::string& group = "rock") {
  return "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 5 \"" + group +
         "\"\n$EndPhysicalNames\n$Entities\n0 0 1 0\n1 -40 -40 -40 40 40 40 1 5 0\n$EndEntities\n"
         "$Nodes\n1 6 1 6\n2 1 0 6\n1\n2\n3\n4\n5\n6\n"
         "40 0 0\n-40 0 0\n0 40 0\n0 -40 0\n0 0 40\n0 0 -40\n$EndNodes\n$Elements\n1 " +
         std::to_string(count) + " 1 " + std::to_string(count) + "\n2 1 2 " +
         std::to_string(count) + "\n" + faces + "$EndElements\n";
}

TEST(Cli, CurrentsWithAGmshBodyInThreeDimensions) {
  const std::string faces =
      "1 1 3 5\n2 3 2 5\n3 2 4 5\n4 4 1 5\n5 3 1 6\n6 2 3 6\n7 4 2 6\n8 1 4 6\n";
  const std::string scenario =
      "schema_version: 1\ntank: {size_m: [1.0, 0.6], depth_m: 0.2}\n"
      "robot: {start: {position_m: [0.1, 0.0], depth_m: 0.1}}\n"
      "objects: [{name: rock, shape: mesh, mesh_file: rock.msh, mesh_group: rock, mesh_scale: "
      "0.001, center_m: [0.0, 0.1, 0.1], material: conducting}]\n"
      "electric: {model: 3d, mesh_3d: {robot_element_size_m: 0.012, tank_element_size_m: 0.25, "
      "tank_focus_element_size_m: 0.06}}\n";
  const auto dir = std::filesystem::temp_directory_path() / "efish_cli_gmsh";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::string yaml = write("scene.yaml", scenario);
  write("rock.msh", OctahedronMsh(faces));
  const auto out = dir / "out";
  const efish::testing::CliResult ok = RunEfish("currents " + yaml + " --out " + out.string());
  ASSERT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("\"elements\": "), std::string::npos) << ok.output;
  const efish::testing::CliResult no_rock =
      RunEfish("currents " + yaml + " --set 'objects=[]' --out " + (dir / "out0").string());
  ASSERT_EQ(no_rock.status, 0) << no_rock.output;
  auto e1 = [](const std::string& o) { return std::stod(o.substr(o.find("\"e1\": ") + 6)); };
  EXPECT_GT(e1(ok.output), e1(no_rock.output));  // a conductor beside e1 draws more current
  std::string flipped = faces;
  flipped.replace(flipped.find("1 1 3 5"), 7, "1 3 1 5");
  for (const auto& [msh, why] :
       {std::pair{OctahedronMsh(faces.substr(0, faces.rfind("8 ")), 7), "open"},
        {OctahedronMsh(flipped), "same direction"},
        {OctahedronMsh(faces, 8, "stone"),
         "no physical surface group named 'rock' in the file (its surface groups: 'stone')"}}) {
    write("rock.msh", msh);
    const auto bad_out = dir / "bad_out";
    const efish::testing::CliResult bad =
        RunEfish("currents " + yaml + " --out " + bad_out.string());
    EXPECT_EQ(bad.status, 1) << bad.output;
    EXPECT_EQ(CountLines(bad.output), 1) << bad.output;
    EXPECT_NE(bad.output.find("objects[0].mesh_file: "), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find("rock.msh"), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find(why), std::string::npos) << bad.output;
    EXPECT_FALSE(std::filesystem::exists(bad_out)) << bad.output;
  }
  // A body sticking out of the water, and a mesh body in 2-D.
  write("rock.msh", OctahedronMsh(faces));
  std::string high_text = scenario;
  high_text.replace(high_text.find("[0.0, 0.1, 0.1]"), 15, "[0.0, 0.1, 0.18]");
  const efish::testing::CliResult high = RunEfish("currents " + write("high.yaml", high_text));
  EXPECT_EQ(high.status, 1) << high.output;
  EXPECT_NE(high.output.find("is not in the water"), std::string::npos) << high.output;
  const efish::testing::CliResult flat = RunEfish("currents " + yaml + " --set electric.model=2d");
  EXPECT_EQ(flat.status, 1) << flat.output;
  EXPECT_NE(flat.output.find("objects[0].shape: a mesh body needs electric.model: 3d"),
            std::string::npos)
      << flat.output;
  // A sphere electrode inside the body is refused, by the hull and height range contacts use
  // (it was solved and carried -1.6e-7 A); above the body it is accepted.
  const std::string inside =
      " --set 'electric.electrodes=[{name: x, center_m: [0.0, 0.1, 0.1], radius_m: 0.0005}]'";
  const efish::testing::CliResult in = RunEfish("currents " + yaml + inside);
  EXPECT_EQ(in.status, 1) << in.output;
  EXPECT_NE(in.output.find("electric.electrodes[0].center_m: the electrode 'x' overlaps the Gmsh "
                           "body ('rock')"),
            std::string::npos)
      << in.output;
  const efish::testing::CliResult above = RunEfish(
      "run " + yaml +
      " --set 'electric.electrodes=[{name: x, center_m: [0.0, 0.1, 0.15], radius_m: 0.0005}]' "
      "--set control.mode=open_loop --set control.correction=false --check");
  EXPECT_EQ(above.status, 0) << above.output;
}

// efish eta: the fit's files, and a body without a 2-D counterpart refused before anything is
// written.
TEST(Cli, EtaWritesItsFitAndRefusesWhatHasNo2dCounterpart) {
  const auto dir = std::filesystem::temp_directory_path() / "efish_cli_eta";
  std::filesystem::remove_all(dir);
  const std::string coarse =
      " --set tank.size_m=[1.0,0.6] --set tank.depth_m=0.2 --set robot.start.position_m=[0.2,0] "
      "--set electric.mesh_3d.robot_element_size_m=0.012 --set "
      "electric.mesh_3d.tank_element_size_m=0.25 --set "
      "electric.mesh_3d.tank_focus_element_size_m=0.06 --set 'objects=[]'";
  const std::string scenario = std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml";
  const efish::testing::CliResult ok =
      RunEfish("eta " + scenario + coarse + " --out " + (dir / "ok").string());
  ASSERT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("\"eta_m\": "), std::string::npos) << ok.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "ok" / "eta.json"));
  EXPECT_TRUE(std::filesystem::exists(dir / "ok" / "eta.md"));
  const efish::testing::CliResult bad = RunEfish(
      "eta " + scenario + coarse +
      " --set electric.model=3d --set 'objects=[{name: S, shape: sphere, center_m: [-0.3, 0.2, "
      "0.1], radius_m: 0.03}]' --out " +
      (dir / "bad").string());
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_EQ(CountLines(bad.output), 1) << bad.output;
  EXPECT_NE(bad.output.find("objects[0].shape: eta compares like for like"), std::string::npos)
      << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

// The calibration file chooses what eta depends on; a law the data cannot fit is one line
// naming the file and the key, exit 1, nothing written; the report compares the laws.
TEST(Cli, CalibrateFitsTheChosenEtaLawAndComparesThem) {
  const auto dir = std::filesystem::temp_directory_path() / "efish_cli_calibrate";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string data = (dir / "lab.csv").string();
  const efish::testing::CliResult synth =
      RunEfish("calibrate --synthesize " + data + " --configs 6 --seed 2");
  ASSERT_EQ(synth.status, 0) << synth.output;
  const auto depth = WriteTempFile("efish_cli_law_depth.yaml", "eta_law: linear_in_depth\n");
  const efish::testing::CliResult bad =
      RunEfish("calibrate " + data + " --no-plot --config " + depth.string() + " --out " +
               (dir / "bad").string());
  EXPECT_EQ(bad.status, 1) << bad.output;
  EXPECT_EQ(CountLines(bad.output), 1) << bad.output;
  EXPECT_NE(bad.output.find(depth.string() + ": eta_law: linear_in_depth: the data has one water "
                                             "depth (0.3 m)"),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  const auto per = WriteTempFile("efish_cli_law_per.yaml", "eta_law: per_electrode\n");
  const efish::testing::CliResult ok = RunEfish("calibrate " + data + " --no-plot --config " +
                                                per.string() + " --out " + (dir / "ok").string());
  ASSERT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("eta per electrode = "), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("eta laws, held-out rms error: one "), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("linear_in_depth n/a; preferred: one"), std::string::npos) << ok.output;
  std::ifstream json(dir / "ok" / "calibration.json");
  const std::string text((std::istreambuf_iterator<char>(json)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"eta_law\": \"per_electrode\""), std::string::npos);
  EXPECT_NE(text.find("\"eta_per_electrode_m\""), std::string::npos);
  EXPECT_NE(text.find("\"preferred_eta_law\": \"one\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "ok" / "measured_vs_fitted.png"));
  for (const char* value : {"-1", "nan", "0.1,0"}) {
    const std::string to = (dir / "deep.csv").string();
    const efish::testing::CliResult r =
        RunEfish("calibrate --synthesize " + to + " --model 3d --depth " + value);
    EXPECT_EQ(r.status, 1) << value << ": " << r.output;
    EXPECT_EQ(r.output, "efish: calibrate --depth: expected positive water depths [m]\n") << value;
    EXPECT_FALSE(std::filesystem::exists(to)) << value;
  }
  // --depth without --model 3d (it was ignored), a folder as the file to write (it said "cannot
  // move the finished file into place"): one line each, nothing written.
  const std::string two_d = (dir / "two_d.csv").string();
  const efish::testing::CliResult ignored =
      RunEfish("calibrate --synthesize " + two_d + " --configs 2 --depth 0.2");
  EXPECT_EQ(ignored.status, 1) << ignored.output;
  EXPECT_NE(ignored.output.find("efish: calibrate --depth: the water's depth is --model 3d's"),
            std::string::npos)
      << ignored.output;
  EXPECT_FALSE(std::filesystem::exists(two_d));
  const efish::testing::CliResult lab_2d =
      RunEfish("calibrate --synthesize " + two_d + " --configs 2 --lab-error");
  EXPECT_EQ(lab_2d.status, 1) << lab_2d.output;
  EXPECT_NE(lab_2d.output.find("efish: calibrate --lab-error: the lab's own deviations are "
                               "--model 3d's"),
            std::string::npos)
      << lab_2d.output;
  EXPECT_FALSE(std::filesystem::exists(two_d));
  EXPECT_FALSE(std::filesystem::exists(dir / "two_d.deviation.json"));
  const efish::testing::CliResult folder =
      RunEfish("calibrate --synthesize " + dir.string() + " --configs 2");
  EXPECT_EQ(folder.status, 1) << folder.output;
  EXPECT_EQ(folder.output, "efish: " + dir.string() + ": is a folder: name the file to write\n");
  // A fit the data cannot determine (eta and the offsets from one measurement) is a failure:
  // the report says so, exit 2, no estimate printed (it printed "eta = ... +- 0", exit 0).
  std::ifstream lab(data);
  std::string header, first;
  std::getline(lab, header);
  std::getline(lab, first);
  const auto single = WriteTempFile("efish_cli_single.csv", header + "\n" + first + "\n");
  const auto offsets =
      WriteTempFile("efish_cli_offsets.yaml", "fit_offsets: true\ncompare_eta_laws: false\n");
  const efish::testing::CliResult failed =
      RunEfish("calibrate " + single.string() + " --no-plot --config " + offsets.string() +
               " --out " + (dir / "failed").string());
  EXPECT_EQ(failed.status, 2) << failed.output;
  EXPECT_EQ(CountLines(failed.output), 1) << failed.output;
  EXPECT_NE(failed.output.find("efish: calibrate: the fit failed: the covariance of the free "
                               "parameters cannot be computed"),
            std::string::npos)
      << failed.output;
  std::ifstream report(dir / "failed" / "calibration.md");
  const std::string md((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("**The fit failed: "), std::string::npos) << md;
}

// Text that is not UTF-8 (a Latin-1 scenario name, a --set typed in a Latin-1 terminal, a lab file
// saved by a Latin-1 spreadsheet) is one line naming the file and line, exit 1, before any work:
// `run` failed after the whole run with an internal JSON error (exit 3). A byte-order mark at the
// start of a lab CSV is dropped (it was part of the first column's name: "missing column").
TEST(Cli, TextThatIsNotUtf8IsOneLineBeforeAnyWork) {
  const auto dir = std::filesystem::temp_directory_path() / "efish_cli_utf8";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto latin1 = WriteTempFile("efish_cli_latin1.yaml", "schema_version: 1\nname: caf\xE9\n");
  const efish::testing::CliResult run =
      RunEfish("run " + latin1.string() + " --no-plot --out " + (dir / "run").string());
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_EQ(CountLines(run.output), 1) << run.output;
  EXPECT_NE(run.output.find("efish_cli_latin1.yaml:2: not UTF-8 text (byte 0xE9 at column 10"),
            std::string::npos)
      << run.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "run"));
  const efish::testing::CliResult set = RunEfish("currents " + std::string(EFISH_SOURCE_DIR) +
                                                 "/scenarios/default.yaml --set 'name=caf\xE9'");
  EXPECT_EQ(set.status, 1) << set.output;
  EXPECT_NE(set.output.find(": not UTF-8 text (byte 0xE9 at column 9"), std::string::npos)
      << set.output;

  const std::string data = (dir / "lab.csv").string();
  ASSERT_EQ(RunEfish("calibrate --synthesize " + data + " --configs 4 --seed 3").status, 0);
  std::ifstream in(data);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::ofstream(dir / "bom.csv") << "\xEF\xBB\xBF" << text;
  const efish::testing::CliResult bom = RunEfish("calibrate " + (dir / "bom.csv").string() +
                                                 " --no-plot --out " + (dir / "bom").string());
  EXPECT_EQ(bom.status, 0) << bom.output;
  std::ofstream(dir / "latin1.csv") << text << "# mesur\xE9 le 3 mai\n";
  const efish::testing::CliResult lab = RunEfish("calibrate " + (dir / "latin1.csv").string() +
                                                 " --no-plot --out " + (dir / "lab").string());
  EXPECT_EQ(lab.status, 1) << lab.output;
  EXPECT_NE(lab.output.find("latin1.csv:" + std::to_string(efish::testing::CountLines(text) + 1) +
                            ": not UTF-8 text"),
            std::string::npos)
      << lab.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "lab"));
}

}  // namespace
