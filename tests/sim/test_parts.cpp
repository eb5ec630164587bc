// The sensorimotor part on synthetic currents: the lagged baseline (looming signal) and the
// latched turn. (The coupled loop itself is tested in test_simulator.cpp.)
#include "efish/sim/parts.h"
#include "efish/sim/mapping.h"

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

Scenario ClosedLoop(const std::string& extra) {
  return ParseScenario(
      "schema_version: 1\ncontrol: {mode: closed_loop, free_space_table: " + FlatTable() +
          ", front_term: contrast, baseline: lagged, " + extra + "}\n",
      "parts.yaml");
}

ElectricSample Sample(double t, double i1, double i2, double i3) {
  return {t, 0.0, {i1, i2, i3, -2.6e-3, -2.6e-3}, 0, 0.0};
}

ControlReport Feed(ControlPart& part, double t, double i1, double i2, double i3) {
  const ElectricSample e = Sample(t, i1, i2, i3);
  return part.Update(t, &e);
}

constexpr double kTick = 0.05;  // 20 Hz; the gait's period is 1.25 s = 25 ticks

TEST(ControlPart, LaggedBaselineSeesAChangeForOnePeriodOnly) {
  ControlPart part(ClosedLoop("beta_h: -7000, dead_zone: 0.05"));
  const double I = 1.7e-3, I2 = 1.8e-3;
  int n = 0;
  ControlReport r;
  for (; n < 100; ++n) r = Feed(part, n * kTick, I, I2, I);
  EXPECT_NEAR(r.c_h, 0.0, 1e-12);  // steady: nothing ahead
  EXPECT_EQ(r.command.curvature_rad, 0.0);
  // I2 drops by 2 % (something ahead) and stays there.
  double most = 0.0;
  for (; n < 130; ++n) {
    r = Feed(part, n * kTick, I, 0.98 * I2, I);
    most = std::min(most, r.c_h);
  }
  // Once the mean has taken the drop in, c_h = beta_h I2_ref (r_ref - r), with the reference
  // (the mean one period earlier) already holding half a sample interval of the new level:
  // 0.5 * 0.05 s / 1.25 s = 2 % of the drop.
  const double r_ref = 2 * I2 / (2 * I), r_now = 2 * 0.98 * I2 / (2 * I);
  EXPECT_NEAR(most, 0.98 * -7000 * I2 * (r_ref - r_now), 1e-9);
  // Two periods later the reference has caught up: a constant level is not an obstacle.
  for (; n < 180; ++n) r = Feed(part, n * kTick, I, 0.98 * I2, I);
  EXPECT_NEAR(r.c_h, 0.0, 1e-12);
  EXPECT_EQ(r.command.curvature_rad, 0.0);
}

TEST(ControlPart, HeldTurnKeepsItsDirectionAndOutlastsTheSignal) {
  for (const double hold : {0.0, 1.0}) {
    ControlPart part(
        ClosedLoop("beta_h: -7000, dead_zone: 0.02, hold_turn_periods: " + std::to_string(hold)));
    const double I = 1.7e-3, I2 = 1.8e-3;
    int n = 0;
    for (; n < 60; ++n) Feed(part, n * kTick, I, I2, I);
    // The right side drops, the left one rises as much (r = 2 I2 / (I1 + I3) unchanged, so
    // c_h = 0 and c_f alone steers): turn left, alpha = beta_alpha pi / 2 > 0 ...
    ControlReport r;
    for (; n < 90; ++n) r = Feed(part, n * kTick, 1.015 * I, I2, 0.985 * I);
    ASSERT_NEAR(r.c_h, 0.0, 1e-9);
    ASSERT_NEAR(r.command.curvature_rad, 0.25 * M_PI / 2, 1e-12);
    const double turning = r.command.curvature_rad;
    // ... then the other way round: the paper's law turns right at once, the held turn keeps
    // turning left.
    for (int k = 0; k < 30; ++k, ++n) r = Feed(part, n * kTick, 0.985 * I, I2, 1.015 * I);
    EXPECT_NEAR(r.command.curvature_rad, hold == 0.0 ? -turning : turning, 1e-12);
    // Symmetric again: the paper's law stops turning once the mean is back inside the dead
    // zone; the held turn keeps its curvature for one more period, then stops.
    for (int k = 0; k < 30; ++k, ++n) r = Feed(part, n * kTick, I, I2, I);
    EXPECT_NEAR(r.command.curvature_rad, hold == 0.0 ? 0.0 : turning, 1e-12) << "hold " << hold;
    for (int k = 0; k < 30; ++k, ++n) r = Feed(part, n * kTick, I, I2, I);
    EXPECT_EQ(r.command.curvature_rad, 0.0) << "hold " << hold;
  }
}

// The scenario's robot description reaches the electric solve: a longer left electrode e1
// collects more current, the right one stays (nearly) as it was.
// A table saved with this scenario's recipe loads; one built for another gait or robot is an
// InputError naming what differs; one that says nothing is used as it is.
TEST(ControlPart, LoadedTableMustBeBuiltForTheScenario) {
  const Scenario sc = ClosedLoop("beta_h: -7000");
  const auto path = std::filesystem::temp_directory_path() / "efish_parts_recipe_table.csv";
  control::FreeSpaceTable(std::vector<double>{-1.0, 1.0},
                          std::vector<control::Currents>(
                              2, control::Currents{1.7e-3, 1.8e-3, 1.7e-3, -2.6e-3, -2.6e-3}))
      .Save(path, "test\n" + FreeSpaceRecipe(RobotGeometryOf(sc), FreeSpaceOptionsOf(sc)));
  auto with = [&](const std::string& extra) {
    return ParseScenario("schema_version: 1\n" + extra +
                             "control: {mode: closed_loop, free_space_table: " + path.string() +
                             ", front_term: contrast, baseline: lagged}\n",
                         "parts.yaml");
  };
  EXPECT_NO_THROW(ControlPart{with("")});
  auto rejected = [&](const std::string& extra, const std::string& expect) {
    try {
      ControlPart part(with(extra));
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
  EXPECT_NO_THROW(ControlPart{ClosedLoop("")});  // FlatTable(): no recipe line
}

TEST(ElectricPart, SolvesTheScenariosElectrodes) {
  const std::string base = "schema_version: 1\ntank: {shape: none}\n";
  const BodySample body{0.0, Pose2{Vec2::Zero(), 0.0}, {0.0, 0.0}, 0.0};
  const ElectricSample ref = ElectricPart(ParseScenario(base, "a.yaml")).Solve(body);
  const ElectricSample big =
      ElectricPart(ParseScenario(base, "b.yaml",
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
