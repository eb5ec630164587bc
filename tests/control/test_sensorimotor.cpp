// The sensorimotor controller on synthetic currents: the lagged reference (a looming signal),
// the latched turn, the open-loop schedule.
#include "efish/control/sensorimotor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "efish/core/types.h"

namespace efish::control {
namespace {

// A flat free-space table: the correction is the identity.
FreeSpaceTable FlatTable() {
  const Currents I{1.7e-3, 1.8e-3, 1.7e-3, -2.6e-3, -2.6e-3};
  return FreeSpaceTable({-1.0, 1.0}, {I, I});
}

// The looming law of the closed-loop scenarios with beta_h = -7000 (beta_f 1000, beta_alpha
// 0.25, up to 30 deg), sampled at 20 Hz.
Sensorimotor Looming(double dead_zone, double hold_turn_periods) {
  SensorimotorOptions o;
  o.closed_loop = true;
  o.baseline = Baseline::kLagged;
  o.hold_turn_periods = hold_turn_periods;
  o.avoidance.beta_f = 1000.0;
  o.avoidance.beta_h = -7000.0;
  o.avoidance.beta_alpha = 0.25;
  o.avoidance.dead_zone = dead_zone;
  o.avoidance.max_curvature_deg = 30.0;
  o.avoidance.front = FrontTerm::kContrast;
  o.capacity = 20 * 20 + 16;
  return Sensorimotor(o, FlatTable(), GaitCommand{});
}

SensorimotorReport Feed(Sensorimotor& part, double t, double i1, double i2, double i3) {
  const SensedCurrents e{t, 0.0, {i1, i2, i3, -2.6e-3, -2.6e-3}};
  return part.Update(t, &e);
}

constexpr double kTick = 0.05;  // 20 Hz; the gait's period is 1.25 s = 25 ticks

TEST(Sensorimotor, LaggedBaselineSeesAChangeForOnePeriodOnly) {
  Sensorimotor part = Looming(0.05, 0.0);
  const double I = 1.7e-3, I2 = 1.8e-3;
  int n = 0;
  SensorimotorReport r;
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

TEST(Sensorimotor, HeldTurnKeepsItsDirectionAndOutlastsTheSignal) {
  for (const double hold : {0.0, 1.0}) {
    Sensorimotor part = Looming(0.02, hold);
    const double I = 1.7e-3, I2 = 1.8e-3;
    int n = 0;
    for (; n < 60; ++n) Feed(part, n * kTick, I, I2, I);
    // The right side drops, the left one rises as much (r = 2 I2 / (I1 + I3) unchanged, so
    // c_h = 0 and c_f alone steers): turn left, alpha = beta_alpha pi / 2 > 0 ...
    SensorimotorReport r;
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

TEST(Sensorimotor, ScheduleChangesTheGaitAtItsTimesOnly) {
  SensorimotorOptions o;  // open loop
  o.schedule = {{1.0, {}, 1.5, {}, {}}, {2.0, 0.2, {}, {}, -0.3}};
  Sensorimotor part(o, FreeSpaceTable{}, GaitCommand{});
  EXPECT_EQ(part.Update(0.95, nullptr).command.frequency_hz, GaitCommand{}.frequency_hz);
  SensorimotorReport r = part.Update(1.0, nullptr);
  EXPECT_EQ(r.command.frequency_hz, 1.5);
  EXPECT_EQ(r.command.amplitude_rad, GaitCommand{}.amplitude_rad);
  r = part.Update(2.5, nullptr);
  EXPECT_EQ(r.command.amplitude_rad, 0.2);
  EXPECT_EQ(r.command.curvature_rad, -0.3);
  EXPECT_EQ(r.command.frequency_hz, 1.5);  // absent = unchanged
  // Open loop: currents do not steer.
  r = Feed(part, 3.0, 1.0e-3, 1.0e-3, 2.0e-3);
  EXPECT_EQ(r.command.curvature_rad, -0.3);
  part.Reset();
  EXPECT_EQ(part.Update(0.0, nullptr).command.frequency_hz, GaitCommand{}.frequency_hz);
}

}  // namespace
}  // namespace efish::control
