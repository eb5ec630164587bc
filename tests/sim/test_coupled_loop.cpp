// The one coupled loop with stand-in links (to isolate the loop from the electric and control
// parts), and the swimming part's contact checks on the scene's exact shapes.
#include "efish/sim/coupled_loop.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include "efish/core/threads.h"
#include "efish/scenario/scenario.h"

namespace efish {
namespace {

// Records what the loop asks; answers with fixed currents.
class FakeElectric : public sim::ElectricLink {
 public:
  std::optional<sim::ElectricSample> Exchange(const sim::BodySample& body,
                                              const CoresFree&) override {
    asked.push_back(body.t_s);
    return sim::ElectricSample{body.t_s, 0.0, {1e-3, 1e-3, 1e-3, -1e-3, -1e-3}, 321, 0.25};
  }
  void Finish() override { ++finished; }
  std::vector<double> asked;
  int finished = 0;
};

class FakeControl : public sim::ControlLink {
 public:
  sim::ControlReport Update(const sim::BodySample& body, const control::GaitCommand& gait,
                            const sim::ElectricSample* solved) override {
    ticks.push_back(body.t_s);
    with_currents += solved ? 1 : 0;
    sim::ControlReport r;
    r.command = gait;
    r.command.curvature_rad = 0.1;  // the loop must hand this to the CPG
    return r;
  }
  std::vector<double> ticks;
  int with_currents = 0;
};

scenario::Scenario Open(const std::string& extra = "") {
  return scenario::ParseScenario("schema_version: 1\nsimulation: {duration_s: 0.5}\n" + extra,
                                 "loop.yaml");
}

TEST(CoupledLoop, TicksAtTheElectricRateAndCountsTheSolves) {
  sim::SwimPart swim(Open());
  FakeElectric electric;
  FakeControl control;
  sim::CoupledLoop loop(swim, electric, control);
  int after = 0;
  sim::LoopHooks hooks;
  hooks.after_tick = [&](const sim::TickInfo& t) {
    ++after;
    EXPECT_EQ(t.solve_s, 0.25);
  };
  loop.Run(hooks);
  // 0.5 s at 20 Hz: ticks at 0, 0.05, ..., 0.5.
  ASSERT_EQ(control.ticks.size(), 11u);
  EXPECT_DOUBLE_EQ(control.ticks.back(), 0.5);
  EXPECT_EQ(after, 11);
  EXPECT_EQ(control.with_currents, 11);
  EXPECT_EQ(electric.finished, 1);
  const sim::SimulationResult r = loop.Result();
  EXPECT_EQ(r.electric_solves, 11);
  EXPECT_EQ(r.elements, 321);
  EXPECT_DOUBLE_EQ(r.electric_time_s, 11 * 0.25);
  EXPECT_EQ(r.end_reason, "time limit");
  EXPECT_EQ(r.series.rows(), 11u);
  // The command reached the CPG.
  EXPECT_DOUBLE_EQ(swim.command().curvature_rad, 0.1);
}

TEST(CoupledLoop, BeforeTickCanStopTheRun) {
  sim::SwimPart swim(Open());
  FakeElectric electric;
  FakeControl control;
  sim::CoupledLoop loop(swim, electric, control);
  int calls = 0;
  sim::LoopHooks hooks;
  hooks.before_tick = [&] { return ++calls <= 3; };
  loop.Run(hooks);
  EXPECT_EQ(control.ticks.size(), 3u);
  EXPECT_EQ(loop.Result().series.rows(), 3u);
}

// Frees the cores partway through each solve, as the fast step does before GMRES, except at
// every third tick (a solve that never says so, like a tick without a solve).
class CoresFreeingElectric : public FakeElectric {
 public:
  std::optional<sim::ElectricSample> Exchange(const sim::BodySample& body,
                                              const CoresFree& cores_free) override {
    if (++n % 3 != 0) {
      if (cores_free) cores_free();
      freed.push_back(n);
    }
    return FakeElectric::Exchange(body, cores_free);
  }
  int n = 0;
  std::vector<int> freed;
};

// Turns one way and the other in runs of 4, 1, 3, 1, 1, 5, 2 ticks: the command stays at some
// ticks, changes at others, and comes back to the one before at the next.
class TurningControl : public sim::ControlLink {
 public:
  sim::ControlReport Update(const sim::BodySample&, const control::GaitCommand& gait,
                            const sim::ElectricSample*) override {
    static constexpr int kRuns[] = {4, 1, 3, 1, 1, 5, 2};
    if (left == 0) {
      left = kRuns[run++ % 7];
      left_turn = !left_turn;
    }
    --left;
    sim::ControlReport r;
    r.command = gait;
    r.command.curvature_rad = left_turn ? 0.2 : -0.1;
    changed.push_back(r.command.curvature_rad != gait.curvature_rad);
    return r;
  }
  int run = 0, left = 0;
  bool left_turn = false;
  std::vector<bool> changed;
};

// The periods integrated ahead on a shadow are the loop's own to the last bit, in every column
// of the series; waiting for them, the loop takes them exactly at the ticks whose solve freed the
// cores and whose command stayed. Then, as a run does, without waiting: the same series.
TEST(CoupledLoop, PeriodsIntegratedAheadAreTheLoopsOwnBitForBit) {
  const scenario::Scenario sc =
      scenario::ParseScenario("schema_version: 1\nsimulation: {duration_s: 3.0}\n", "loop.yaml");
  std::vector<sim::SimulationResult> runs;
  for (const bool with_shadow : {false, true}) {
    sim::SwimPart swim(sc), shadow(sc);
    CoresFreeingElectric electric;
    TurningControl control;
    sim::CoupledLoop loop(swim, electric, control, with_shadow ? &shadow : nullptr,
                          /*wait_for_shadow=*/true);
    loop.Run();
    runs.push_back(loop.Result());
    long expected = 0;
    for (const int n : electric.freed) expected += control.changed[n - 1] ? 0 : 1;
    EXPECT_EQ(loop.periods_ahead(), with_shadow ? expected : 0);
    if (with_shadow) {
      EXPECT_GT(expected, 10);  // both kinds of tick, many times
      EXPECT_LT(expected, 50);
    }
  }
  {
    sim::SwimPart swim(sc), shadow(sc);
    CoresFreeingElectric electric;
    TurningControl control;
    sim::CoupledLoop loop(swim, electric, control, &shadow);
    loop.Run();
    runs.push_back(loop.Result());
  }
  const CsvTable& a = runs[0].series;
  ASSERT_EQ(a.rows(), 61u);
  for (const std::size_t k : {1, 2}) {
    const CsvTable& b = runs[k].series;
    ASSERT_EQ(b.rows(), a.rows());
    for (std::size_t i = 0; i < a.rows(); ++i) {
      for (std::size_t j = 0; j < a.columns().size(); ++j) {
        ASSERT_EQ(std::bit_cast<std::uint64_t>(a.at(i, j)),
                  std::bit_cast<std::uint64_t>(b.at(i, j)))
            << "run " << k << " row " << i << " column " << a.columns()[j];
      }
    }
  }
}

// Contacts use the exact circle, not the chords of its mesh: a robot whose side enters the
// cylinder by 1 mm touches it whatever the element size. The robot heads 15 deg, so its side
// meets the circle at 105 deg, halfway between two vertices of the 12-chord mesh of a coarse
// element size (those chords stop 1.7 mm short of the circle there: they would miss it).
scenario::Scenario SideAgainstCylinder(double overlap_m, double element_m) {
  const double a = DegToRad(15.0), half_width = 0.02, radius = 0.05;
  const Vec2 t(std::cos(a), std::sin(a)), left(-std::sin(a), std::cos(a));
  const Vec2 c = -0.07 * t - (half_width + radius - overlap_m) * left;
  return Open(
      "robot: {start: {position_m: [0.0, 0.0], heading_deg: 15}}\n"
      "objects: [{name: A, shape: circle, center_m: [" +
      std::to_string(c.x()) + ", " + std::to_string(c.y()) +
      "], radius_m: 0.05}]\nelectric: {element_size_m: " + std::to_string(element_m) + "}\n");
}

TEST(SwimPart, ContactIsCheckedOnTheExactCircle) {
  for (const double h : {0.05, 0.002}) {
    sim::SwimPart swim(SideAgainstCylinder(1e-3, h));
    const sim::SwimPart::Tick tick = swim.BeginTick();
    EXPECT_TRUE(tick.run_ended);  // contact: stop: the first touch ends the run
    EXPECT_EQ(tick.contact, "object 'A'") << "element size " << h;
    EXPECT_EQ(swim.Result().end_reason, "contact with object 'A'");
    EXPECT_EQ(swim.Result().crossing_ticks, 1);
    sim::SwimPart clear(SideAgainstCylinder(-1e-3, h));  // 1 mm apart
    EXPECT_EQ(clear.BeginTick().contact, "") << "element size " << h;
  }
}

}  // namespace
}  // namespace efish
