// Sweeps: the plan a sweep file makes (grid product, seeded samples, refusals naming the file,
// line and key), a failing run as a row, the rows independent of the thread count, and the
// resume that reuses exactly the runs of the same plan.
#include "efish/studies/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "efish/core/error.h"
#include "efish/core/io.h"

namespace efish::studies {
namespace {

namespace fs = std::filesystem;

// A small, fast base: a short open-loop run in a small tank with one object.
fs::path Base() {
  const fs::path dir = fs::temp_directory_path() / "efish_test_sweep";
  fs::create_directories(dir);
  WriteFileAtomic(dir / "base.yaml",
                  "schema_version: 1\ntank: {size_m: [1.4, 0.8]}\nobjects: [{name: A, center_m: "
                  "[0.5, -0.25], radius_m: 0.03}]\nrobot: {start: {position_m: [0.0, 0.0]}}\n"
                  "electric: {element_size_m: 0.03, robot_element_size_m: 0.012}\n"
                  "simulation: {duration_s: 0.2}\ncontrol: {mode: open_loop}\n");
  return dir;
}

std::string ErrorOf(const std::string& text) {
  try {
    ParseSweep(text, "s.yaml", Base());
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(SweepPlan, AGridIsTheProductWithTheFirstKeySlowest) {
  const SweepPlan p = ParseSweep(
      "sweep_version: 1\nbase: base.yaml\nset: [simulation.duration_s=0.1]\ngrid:\n"
      "  robot.gait.frequency_hz: [0.8, 1.0, 1.2]\n  objects[0].center_m: [[0.3, -0.25], [0.4, "
      "-0.25]]\n",
      "s.yaml", Base());
  ASSERT_EQ(p.points.size(), 6u);
  EXPECT_EQ(p.parameters,
            (std::vector<std::string>{"robot.gait.frequency_hz", "objects[0].center_m"}));
  EXPECT_EQ(p.points[0].overrides, (std::vector<std::string>{"robot.gait.frequency_hz=0.8",
                                                             "objects[0].center_m=[0.3, -0.25]"}));
  EXPECT_EQ(p.points[1].values[1], "[0.4, -0.25]");
  EXPECT_EQ(p.points[2].values[0], "1.0");
  EXPECT_EQ(p.points[5].values, (std::vector<std::string>{"1.2", "[0.4, -0.25]"}));
  EXPECT_EQ(p.set, (std::vector<std::string>{"simulation.duration_s=0.1"}));
}

TEST(SweepPlan, RandomSamplesFollowTheSeedAndStayInTheirRanges) {
  const std::string text =
      "sweep_version: 1\nbase: base.yaml\nrandom:\n  samples: 50\n  seed: 3\n  uniform:\n"
      "    robot.start.heading_deg: [-30, 30]\n    robot.start.position_m: [[-0.3, -0.1], [-0.1, "
      "0.1]]\n";
  const SweepPlan a = ParseSweep(text, "s.yaml", Base()), b = ParseSweep(text, "s.yaml", Base());
  ASSERT_EQ(a.points.size(), 50u);
  double lo = 1e9, hi = -1e9;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].overrides, b.points[i].overrides) << "the same seed, the same samples";
    const double h = std::stod(a.points[i].values[0]);
    lo = std::min(lo, h);
    hi = std::max(hi, h);
    EXPECT_EQ(a.points[i].values[1].front(), '[');
  }
  EXPECT_GE(lo, -30.0);
  EXPECT_LE(hi, 30.0);
  EXPECT_GT(hi - lo, 40.0) << "50 samples spread over the range";
  std::string other = text;
  other.replace(other.find("seed: 3"), 7, "seed: 4");
  EXPECT_NE(ParseSweep(other, "s.yaml", Base()).points[0].overrides, a.points[0].overrides);
}

TEST(SweepPlan, BadFilesAreRefusedNamingTheLineAndKey) {
  const std::string head = "sweep_version: 1\nbase: base.yaml\n";
  EXPECT_EQ(ErrorOf(head), "s.yaml:1: grid: give exactly one of grid and random");
  EXPECT_EQ(ErrorOf(head + "grid: {robot.gait.frequency_hz: []}\n"),
            "s.yaml:3: grid.robot.gait.frequency_hz: expected a non-empty list of values");
  EXPECT_NE(ErrorOf(head + "grid: {robot.gait.freqency_hz: [1]}\n")
                .find("s.yaml:3: robot.gait.freqency_hz: not a key of the base scenario"),
            std::string::npos);
  EXPECT_NE(ErrorOf(head + "grid:\n  objects[3].radius_m: [0.1]\n")
                .find("s.yaml:4: objects[3].radius_m: not a key of the base scenario: --set "
                      "objects[3].radius_m=0.1: 'objects' has 1 elements: there is no [3]"),
            std::string::npos);
  EXPECT_EQ(
      ErrorOf(head + "grid:\n  robot.gait.frequency_hz: [1]\n  robot.gait.frequency_hz: [2]\n"),
      "s.yaml:5: grid.robot.gait.frequency_hz: duplicate key (first at line 4)");
  EXPECT_NE(ErrorOf(head + "gird: {}\n").find("s.yaml:3: gird: unknown key"), std::string::npos);
  EXPECT_NE(ErrorOf("sweep_version: 1\nbase: nothere.yaml\ngrid: {name: [a]}\n")
                .find("s.yaml:2: base: no such file"),
            std::string::npos);
  EXPECT_EQ(ErrorOf("sweep_version: 2\nbase: base.yaml\n"),
            "s.yaml:1: sweep_version: this efish reads version 1");
  EXPECT_NE(ErrorOf(head + "set: [tank.size_m=-1]\ngrid: {name: [a]}\n")
                .find("s.yaml:3: set: the base scenario with these overrides is refused"),
            std::string::npos);
  // The other electric model's key, as efish run refuses it (the runs went ahead with it).
  EXPECT_NE(ErrorOf(head + "set: [electric.mesh_3d.accuracy=0.02]\ngrid: {name: [a]}\n")
                .find("s.yaml:3: set: the base scenario with these overrides is refused: " +
                      (Base() / "base.yaml").string() +
                      ": electric.mesh_3d.accuracy: a key of the 3-D model"),
            std::string::npos)
      << ErrorOf(head + "set: [electric.mesh_3d.accuracy=0.02]\ngrid: {name: [a]}\n");
  EXPECT_EQ(ErrorOf(head + "random: {samples: 0, uniform: {robot.start.heading_deg: [0, 1]}}\n"),
            "s.yaml:3: random.samples: expected a number in [1, 100000], got 0");
  EXPECT_EQ(ErrorOf(head + "random: {samples: 2, uniform: {robot.start.heading_deg: [1, 0]}}\n"),
            "s.yaml:3: random.uniform.robot.start.heading_deg: expected low <= high");
  EXPECT_EQ(
      ErrorOf(head + "random: {samples: 2, uniform: {robot.start.position_m: [[0, 0], 1]}}\n"),
      "s.yaml:3: random.uniform.robot.start.position_m: low and high must have the same shape");
  // Every key of the plan, read by the scenario's schema reader: its kind of line.
  EXPECT_EQ(ErrorOf("base: base.yaml\ngrid: {name: [a]}\n"),
            "s.yaml: sweep_version: is required but missing");
  EXPECT_EQ(ErrorOf("sweep_version: one\nbase: base.yaml\n"),
            "s.yaml:1: sweep_version: expected a positive number, got 'one'");
  EXPECT_EQ(ErrorOf("sweep_version: 1\ngrid: {name: [a]}\n"),
            "s.yaml: base: is required but missing");
  EXPECT_EQ(ErrorOf("sweep_version: 1\nbase: [a, b]\n"),
            "s.yaml:2: base: expected a string, got a list");
  EXPECT_EQ(ErrorOf(head + "set: tank.size_m=1\ngrid: {name: [a]}\n"),
            "s.yaml:3: set: expected a list, got 'tank.size_m=1'");
  EXPECT_EQ(ErrorOf(head + "set: [[a]]\ngrid: {name: [a]}\n"),
            "s.yaml:3: set[0]: expected a string, got a list");
  EXPECT_EQ(ErrorOf(head + "keep_path: sometimes\ngrid: {name: [a]}\n"),
            "s.yaml:3: keep_path: expected true or false, got 'sometimes'");
  EXPECT_EQ(ErrorOf(head + "grid: [a, b]\n"),
            "s.yaml:3: grid: expected a map: scenario key -> list of values");
  EXPECT_EQ(ErrorOf(head + "random: [a]\n"), "s.yaml:3: random: expected a map of keys");
  EXPECT_EQ(ErrorOf(head + "random: {seed: 1, uniform: {robot.start.heading_deg: [0, 1]}}\n"),
            "s.yaml: random.samples: is required but missing");
  EXPECT_EQ(ErrorOf(head + "random: {samples: 2, seed: -1, uniform: {robot.start.heading_deg: [0, "
                           "1]}}\n"),
            "s.yaml:3: random.seed: expected a number >= 0, got -1");
  EXPECT_EQ(ErrorOf(head + "random: {samples: 2, seed: 4294967296, uniform: "
                           "{robot.start.heading_deg: [0, 1]}}\n"),
            "s.yaml:3: random.seed: expected an integer from 0 to 4294967295");
  EXPECT_EQ(ErrorOf(head + "random: {samples: 2}\n"),
            "s.yaml:3: random.uniform: expected a map: scenario key -> [low, high] (numbers, or "
            "lists of one length)");
  EXPECT_EQ(ErrorOf(head + "random: {samples: 2, uniform: {robot.start.heading_deg: [0, x]}}\n"),
            "s.yaml:3: random.uniform.robot.start.heading_deg[1]: expected a finite number");
  EXPECT_NE(
      ErrorOf(head + "random: {samples: 2, sed: 1, uniform: {robot.start.heading_deg: [0, "
                     "1]}}\n")
          .find("s.yaml:3: random.sed: unknown key (known keys here: samples, seed, uniform)"),
      std::string::npos);
  EXPECT_EQ(
      ErrorOf(head + "random:\n  samples: 2\n  uniform:\n    robot.start.heading_deg: [0, 1]\n"
                     "    robot.start.heading_deg: [1, 2]\n"),
      "s.yaml:7: random.uniform.robot.start.heading_deg: duplicate key (first at line 6)");
  EXPECT_EQ(ErrorOf(head + "base: base.yaml\ngrid: {name: [a]}\n"),
            "s.yaml:3: base: duplicate key (first at line 2)");
  // Keys that set one value: a key and its part, a swept key also fixed in `set` (the later
  // override won in silence; the table showed a value the run did not use).
  EXPECT_EQ(ErrorOf(head + "grid:\n  objects[0].center_m: [[0.5, 0.2]]\n"
                           "  objects[0].center_m[0]: [0.4, 0.5]\n"),
            "s.yaml:5: grid.objects[0].center_m[0]: overlaps grid.objects[0].center_m (both set "
            "the same value): sweep each value by one key");
  EXPECT_EQ(ErrorOf(head + "set: [robot.gait.frequency_hz=1.0]\n"
                           "random: {samples: 2, uniform: {robot.gait.frequency_hz: [0.5, 1]}}\n"),
            "s.yaml:4: random.uniform.robot.gait.frequency_hz: overlaps set[0] "
            "('robot.gait.frequency_hz=1.0'): a key is either fixed in set or swept, not both");
  EXPECT_EQ(ErrorOf(head + "set: ['robot.start={position_m: [0.1, 0.0]}']\n"
                           "grid: {robot.start.heading_deg: [0, 10]}\n"),
            "s.yaml:4: grid.robot.start.heading_deg: overlaps set[0] ('robot.start={position_m: "
            "[0.1, 0.0]}'): a key is either fixed in set or swept, not both");
  // Keys that share a prefix only are apart.
  EXPECT_EQ(ErrorOf(head + "grid: {robot.start.heading_deg: [0], robot.start.heading: [0]}\n")
                .find("overlaps"),
            std::string::npos);
}

TEST(SweepRun, AFailingRunIsARowWithItsError) {
  const SweepPlan p = ParseSweep(
      "sweep_version: 1\nbase: base.yaml\ngrid: {robot.start.position_m: [[5.0, 0.0]], "
      "robot.gait.frequency_hz: [-1]}\n",
      "s.yaml", Base());
  const auto row = RunSweepPoint(p, p.points[0]);
  EXPECT_EQ(row["status"], "error");
  EXPECT_NE(row["error"].get<std::string>().find("robot.gait.frequency_hz"), std::string::npos)
      << row["error"];
  EXPECT_TRUE(row["sim_time_s"].is_null());
  // A swept key of the other electric model: the run's row refuses it, as efish run does.
  const SweepPlan other =
      ParseSweep("sweep_version: 1\nbase: base.yaml\ngrid: {electric.mesh_3d.accuracy: [0.02]}\n",
                 "s.yaml", Base());
  const auto refused = RunSweepPoint(other, other.points[0]);
  EXPECT_EQ(refused["status"], "error");
  EXPECT_NE(refused["error"].get<std::string>().find("electric.mesh_3d.accuracy: a key of the 3-D"),
            std::string::npos)
      << refused["error"];
}

// Each row names the electric model its run sensed with (the element counts of 2-D and 3-D
// mean different things): a 2-D base, and a 3-D one at a coarse mesh.
TEST(SweepRun, RowsNameTheElectricModel) {
  WriteFileAtomic(Base() / "base3d.yaml",
                  "schema_version: 1\ntank: {size_m: [1.0, 0.6], depth_m: 0.2}\n"
                  "robot: {start: {position_m: [0.0, 0.0], depth_m: 0.08}}\n"
                  "electric: {model: 3d, mesh_3d: {robot_element_size_m: 0.03, "
                  "electrode_element_size_m: 0.01, accuracy: 0.05, tank_element_size_m: 0.3}}\n"
                  "simulation: {duration_s: 0.1}\ncontrol: {mode: open_loop}\n");
  for (const auto& [base, model] :
       {std::pair<std::string, std::string>{"base.yaml", "2d"}, {"base3d.yaml", "3d"}}) {
    const SweepPlan p =
        ParseSweep("sweep_version: 1\nbase: " + base + "\ngrid: {robot.gait.frequency_hz: [0.8]}\n",
                   "s.yaml", Base());
    const auto row = RunSweepPoint(p, p.points[0]);
    ASSERT_EQ(row["status"], "ok") << base << ": " << row["error"];
    EXPECT_EQ(row["electric_model"], model) << base;
    EXPECT_GT(row["elements"].get<int>(), 0) << base;
  }
}

TEST(SweepRun, RowsDoNotDependOnTheThreadsAndResumeReusesOnlyTheSamePlan) {
  const SweepPlan p = ParseSweep(
      "sweep_version: 1\nbase: base.yaml\ngrid: {robot.gait.frequency_hz: [0.8, 1.2], "
      "robot.start.heading_deg: [0, 10], robot.start.position_m: [[0.0, 0.0], [3.0, 0.0]]}\n",
      "s.yaml", Base());
  ASSERT_EQ(p.points.size(), 8u);
  const fs::path one = Base() / "one", two = Base() / "two";
  fs::remove_all(one);
  fs::remove_all(two);
  const SweepOptions quiet{false, false};
  const SweepOutcome a = RunSweep(p, one, ThreadExecutor(1), quiet);
  EXPECT_EQ(a.computed, 8);
  EXPECT_EQ(a.failed, 4) << "the robot outside the tank: four rows with the error";
  RunSweep(p, two, ThreadExecutor(2), quiet);
  const std::string csv = ReadTextFile(one / "sweep.csv");
  EXPECT_EQ(csv, ReadTextFile(two / "sweep.csv"));
  EXPECT_NE(csv.find("ok,time limit"), std::string::npos);
  // A second sweep of the same plan reuses every run and writes the same file.
  EXPECT_EQ(RunSweep(p, one, ThreadExecutor(1), quiet).reused, 8);
  EXPECT_EQ(ReadTextFile(one / "sweep.csv"), csv);
  // A run lost (an interrupted sweep) is redone; a run of another plan is not reused.
  fs::remove(one / "runs" / "00003.json");
  const SweepOutcome resumed = RunSweep(p, one, ThreadExecutor(1), quiet);
  EXPECT_EQ(resumed.reused, 7);
  EXPECT_EQ(resumed.computed, 1);
  EXPECT_EQ(ReadTextFile(one / "sweep.csv"), csv);
  // A kept run whose row lacks a column (written by an older efish): sweep.csv keeps the column,
  // with an empty cell in that row.
  {
    const fs::path first = one / "runs" / "00000.json";
    nlohmann::ordered_json kept = nlohmann::ordered_json::parse(ReadTextFile(first));
    kept["row"].erase("electric_model");
    WriteFileAtomic(first, kept.dump(2) + "\n");
    EXPECT_EQ(RunSweep(p, one, ThreadExecutor(1), quiet).reused, 8);
    const std::string old_row = ReadTextFile(one / "sweep.csv");
    EXPECT_EQ(old_row.substr(0, old_row.find('\n')), csv.substr(0, csv.find('\n')));
    EXPECT_NE(old_row.find(",,\n"), std::string::npos) << old_row;  // the empty cell, then error
    fs::remove(first);
    RunSweep(p, one, ThreadExecutor(1), quiet);
    EXPECT_EQ(ReadTextFile(one / "sweep.csv"), csv);
  }
  SweepPlan changed = p;
  changed.set.push_back("simulation.duration_s=0.1");
  EXPECT_EQ(RunSweep(changed, one, ThreadExecutor(2), quiet).reused, 0);
  EXPECT_NE(ReadTextFile(one / "sweep.csv"), csv);
  EXPECT_EQ(RunSweep(p, one, ThreadExecutor(2), {true, false}).computed, 8) << "--fresh";
  EXPECT_EQ(ReadTextFile(one / "sweep.csv"), csv);
  // The base file edited between two sweeps of one plan (same path, same overrides): its runs
  // are redone, not reused (they were matched on path and overrides only).
  const std::string base = ReadTextFile(Base() / "base.yaml");
  WriteFileAtomic(Base() / "base.yaml", base + "hydro: {skin_friction: 0.02}\n");
  const SweepOutcome edited = RunSweep(p, one, ThreadExecutor(2), quiet);
  WriteFileAtomic(Base() / "base.yaml", base);
  EXPECT_EQ(edited.reused, 0);
  EXPECT_EQ(edited.computed, 8);
  EXPECT_NE(ReadTextFile(one / "sweep.csv"), csv);
  EXPECT_EQ(RunSweep(p, one, ThreadExecutor(2), quiet).computed, 8) << "the base restored";
  EXPECT_EQ(ReadTextFile(one / "sweep.csv"), csv);
}

}  // namespace
}  // namespace efish::studies
