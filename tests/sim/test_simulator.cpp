#include "efish/sim/simulator.h"

#include <gtest/gtest.h>

#include <cstdio>

#include <cmath>

#include "efish/core/error.h"

namespace efish {
namespace {

std::size_t Col(const CsvTable& t, const std::string& name) {
  for (std::size_t i = 0; i < t.columns().size(); ++i) {
    if (t.columns()[i] == name) return i;
  }
  ADD_FAILURE() << "no column " << name;
  return 0;
}

TEST(Simulator, OpenLoopSwimIsForwardAndRecordsEverything) {
  scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\ntank: {size_m: [3.0, 2.0]}\nrobot: {start: {position_m: [-0.8, 0.0]}}\n"
      "control: {mode: open_loop, correction: false}\nsimulation: {duration_s: 8.0}\n"
      "electric: {element_size_m: 0.03, robot_element_size_m: 0.008}\n",
      "t.yaml");
  sim::Simulator sim(s);
  const sim::SimulationResult r = sim.Run();
  EXPECT_EQ(r.end_reason, "time limit");
  EXPECT_NEAR(r.sim_time_s, 8.0, 1e-9);
  EXPECT_EQ(r.electric_solves, 161);  // 20 Hz, both ends included
  ASSERT_EQ(r.series.rows(), 161u);
  const auto& t = r.series;
  const std::size_t x = Col(t, "x_m"), i1 = Col(t, "I1_A"), i4 = Col(t, "I4_A"),
                    q1 = Col(t, "q1_deg");
  EXPECT_GT(t.at(t.rows() - 1, x) - t.at(0, x), 0.5);  // swam forward (+x) more than 0.5 m in 8 s
  EXPECT_GT(r.mean_speed_m_s, 0.05);
  double qmax = 0;
  for (std::size_t k = 0; k < t.rows(); ++k) {
    EXPECT_GT(t.at(k, i1), 0.0);  // head electrodes sink current, tail ones source it
    EXPECT_LT(t.at(k, i4), 0.0);
    if (t.at(k, 0) > 4.0) qmax = std::max(qmax, std::abs(t.at(k, q1)));
  }
  EXPECT_NEAR(qmax, 25.0, 3.0);  // the PD tracks the 25 deg gait within a few degrees
}

// The nose paths of a scenario run at each time step of `dts`, up to `until_s` (all the rows).
std::vector<std::vector<Vec2>> NosePathsOverDt(
    const std::string& yaml, const std::vector<double>& dts, double until_s = 1e300,
    std::vector<sim::SimulationResult>* results = nullptr) {
  std::vector<std::vector<Vec2>> paths;
  for (double dt : dts) {
    char set[64];
    std::snprintf(set, sizeof set, "simulation.dt_s=%.17g", dt);  // to_string keeps 6 decimals
    scenario::Scenario s = scenario::ParseScenario(yaml, "t.yaml", {set});
    const sim::SimulationResult r = sim::Simulator(s).Run();
    EXPECT_EQ(r.end_reason, "time limit") << dt;
    const std::size_t t = Col(r.series, "t_s"), x = Col(r.series, "x_m"), y = Col(r.series, "y_m");
    std::vector<Vec2> path;
    for (std::size_t k = 0; k < r.series.rows() && r.series.at(k, t) <= until_s + 1e-9; ++k)
      path.push_back(Vec2(r.series.at(k, x), r.series.at(k, y)));
    if (!paths.empty()) {
      EXPECT_EQ(path.size(), paths.back().size());
    }
    paths.push_back(path);
    if (results) results->push_back(r);
  }
  return paths;
}

// The largest nose distance between successive paths (dt and dt / 2), and the observed orders.
std::vector<double> SuccessiveDifferences(const std::vector<std::vector<Vec2>>& paths) {
  std::vector<double> diff;
  for (std::size_t i = 0; i + 1 < paths.size(); ++i) {
    double d = 0.0;
    const std::size_t n = std::min(paths[i].size(), paths[i + 1].size());
    for (std::size_t k = 0; k < n; ++k) d = std::max(d, (paths[i][k] - paths[i + 1][k]).norm());
    diff.push_back(d);
  }
  for (std::size_t i = 0; i + 1 < diff.size(); ++i)
    std::printf("dt halving %zu: nose path difference %.3e m, then %.3e m (order %.2f)\n", i,
                diff[i], diff[i + 1], std::log2(diff[i] / diff[i + 1]));
  return diff;
}

// The time-step study of the coupled swim (docs/simulator.md): the open-loop nose path over 5 s
// at dt = 1, 0.5, 0.25 and 0.125 ms. Successive differences fall at RK4's order 4 (measured 4.11,
// then 4.07; the 1 ms path is 1e-8 m from the finest) because the CPG hands the body its set points
// at each RK4 stage. Held over the step, as before, they gave orders 3.1 and 1.1 and 0.5 mm.
// dt = 2 ms, where RK4 cannot follow the PD loop's fast mode (1519 /s) and the robot swam
// backwards out of the tank, is refused by the scenario
// (Scenario.TimeStepsThePdLoopCannotFollowAreRefused).
TEST(Simulator, OpenLoopSwimConvergesInTheTimeStep) {
  const auto paths = NosePathsOverDt(
      "schema_version: 1\ncontrol: {mode: open_loop, correction: false}\n"
      "simulation: {duration_s: 5.0}\nelectric: {element_size_m: 0.03, "
      "robot_element_size_m: 0.008}\n",
      {1e-3, 5e-4, 2.5e-4, 1.25e-4});
  const std::vector<double> diff = SuccessiveDifferences(paths);
  for (std::size_t i = 0; i + 1 < diff.size(); ++i) {
    // Body and CPG advance as one RK4 step (the CPG's set points at the body's stages):
    // order 4. With the set points held over the step it was 3.1, then 1.1.
    EXPECT_GT(std::log2(diff[i] / diff[i + 1]), 4.0 - 0.1) << i;
  }
  EXPECT_LT(diff.front() + diff[1] + diff[2], 1e-6);
}

// The closed loop (the default scenario's looming law: turns latched from the sensed drop, a dead
// zone) converges at RK4's order too: its commands change only at electric ticks, and as long as
// no sensed value sits on a threshold at a tick the same ticks switch at every dt. Over 15 s past
// an object it senses and turns from (at 19 s it touches it, which ends a run with contact: stop;
// the object once 0.13 m nearer was touched at 7 s, and the run went on with held currents).
// The test asserts the law did switch, and no run touched.
TEST(Simulator, ClosedLoopSwimConvergesInTheTimeStep) {
  std::vector<sim::SimulationResult> runs;
  const auto paths = NosePathsOverDt(
      "schema_version: 1\nobjects: [{name: A, shape: circle, center_m: [0.2, -0.25], radius_m: "
      "0.05, material: insulating}]\n"
      "control: {mode: closed_loop, baseline: lagged, front_term: contrast, beta_h: -14000, "
      "max_curvature_deg: 60, hold_turn_periods: 1, dead_zone: 0.05}\n"
      "simulation: {duration_s: 15.0}\n"
      "electric: {element_size_m: 0.03, robot_element_size_m: 0.008}\n",
      {1e-3, 5e-4, 2.5e-4, 1.25e-4}, 1e300, &runs);
  // The law switched: alpha changed value at several ticks.
  const CsvTable& t = runs.front().series;
  const std::size_t alpha = Col(t, "alpha_deg");
  int switches = 0;
  for (std::size_t k = 1; k < t.rows(); ++k) switches += t.at(k, alpha) != t.at(k - 1, alpha);
  EXPECT_GE(switches, 4);
  const std::vector<double> diff = SuccessiveDifferences(paths);
  for (std::size_t i = 0; i + 1 < diff.size(); ++i)
    EXPECT_GT(std::log2(diff[i] / diff[i + 1]), 4.0 - 0.1) << i;
}

// contact: slide, the open-loop robot started 0.1 m from the right wall heading 20 degrees into
// it: before the wall the path converges at RK4's order 4; through the impact (its skin at 2.4 s)
// the contact forces are continuous but not smooth (the spring and the damper grow from zero at
// the skin's edge, with a kink there), so the order expected is 2: the least-squares order of the
// differences over six halvings of dt from 1 ms must exceed 1.9.
TEST(Simulator, SlideContactConvergesThroughAnImpact) {
  const std::string yaml =
      "schema_version: 1\nrobot: {start: {position_m: [0.9, 0.2], heading_deg: 20.0}}\n"
      "control: {mode: open_loop, correction: false}\n"
      "simulation: {duration_s: 3.0, contact: slide}\n"
      "electric: {element_size_m: 0.03, robot_element_size_m: 0.008}\n";
  std::vector<sim::SimulationResult> runs;
  const std::vector<double> dts = {1e-3, 5e-4, 2.5e-4, 1.25e-4};
  const std::vector<double> smooth = SuccessiveDifferences(NosePathsOverDt(yaml, dts, 2.0, &runs));
  for (const sim::SimulationResult& r : runs)  // the body came within the skin's reach of the wall
    EXPECT_LT(r.min_clearance_m, 0.004);
  for (std::size_t i = 0; i + 1 < smooth.size(); ++i)
    EXPECT_GT(std::log2(smooth[i] / smooth[i + 1]), 4.0 - 0.1) << i;
  const std::vector<double> through = SuccessiveDifferences(
      NosePathsOverDt(yaml, {1e-3, 5e-4, 2.5e-4, 1.25e-4, 6.25e-5, 3.125e-5, 1.5625e-5}, 3.0));
  EXPECT_GT(through[0], 100 * smooth[0]);  // the impact is in the window
  // Least squares of log2(difference) against the halving's index: minus the order.
  const double n = static_cast<double>(through.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < through.size(); ++i) {
    const double x = static_cast<double>(i), y = std::log2(through[i]);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double order = -(n * sxy - sx * sy) / (n * sxx - sx * sx);
  std::printf("through the impact: least-squares order %.2f over %zu halvings\n", order,
              through.size());
  EXPECT_GT(order, 2.0 - 0.1);
  EXPECT_LT(through[0], 1e-4);
}

TEST(Simulator, ScheduleChangesTheGaitAndStopsAtTheWall) {
  scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\ntank: {size_m: [1.2, 1.0]}\nrobot: {start: {position_m: [-0.2, 0.0]}}\n"
      "control: {mode: open_loop, correction: false, schedule: [{t_s: 1.0, frequency_hz: 1.5}]}\n"
      "simulation: {duration_s: 20.0}\nelectric: {element_size_m: 0.03, robot_element_size_m: "
      "0.008}\n",
      "t.yaml");
  const sim::SimulationResult r = sim::Simulator(s).Run();
  EXPECT_TRUE(r.end_reason == "contact with tank" || r.end_reason == "left the tank")
      << r.end_reason;
  EXPECT_LT(r.sim_time_s, 20.0);
  const std::size_t nu = Col(r.series, "nu_Hz");
  EXPECT_DOUBLE_EQ(r.series.at(5, nu), 0.8);
  EXPECT_DOUBLE_EQ(r.series.at(r.series.rows() - 1, nu), 1.5);
}

// Head first into an object, the nose can get inside between two ticks with no contact tick
// before: that end is a contact all the same, and a run that ends early never explores safely.
TEST(Simulator, TheHeadRunningIntoAnObjectIsAContact) {
  const scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\nrobot: {start: {position_m: [-0.5, 0.0]}}\n"
      "objects: [{shape: circle, center_m: [0.3, 0.0], radius_m: 0.05}]\n"
      "control: {mode: open_loop, correction: false}\n"
      "simulation: {duration_s: 20.0}\n"
      "electric: {element_size_m: 0.03, robot_element_size_m: 0.008}\n",
      "t.yaml");
  const sim::SimulationResult r = sim::Simulator(s).Run();
  ASSERT_EQ(r.end_reason, "head inside object 'object'");
  EXPECT_EQ(r.exploration.contacts, 1);
  ASSERT_TRUE(r.exploration.first_contact_s.has_value());
  EXPECT_LE(*r.exploration.first_contact_s, r.sim_time_s + 0.05 + 1e-9);
  EXPECT_LE(r.first_contact_s, r.sim_time_s + 0.05 + 1e-9);
  EXPECT_FALSE(r.exploration.safe_explore);
}

// The sensorimotor loop end to end: swimming at a wall 0.7 m ahead, the open-loop robot's head
// touches the wall (which ends a run with contact: stop); with the looming law (as in
// paper/fig16_*.yaml) it turns away and stays in.
TEST(Simulator, ClosedLoopTurnsAwayFromAWallTheOpenLoopHits) {
  const std::string base =
      "schema_version: 1\nrobot: {start: {position_m: [0.3, -0.1], heading_deg: 10}}\n"
      "simulation: {duration_s: 20.0}\n";
  const sim::SimulationResult open =
      sim::Simulator(scenario::ParseScenario(
                         base + "control: {mode: open_loop, correction: false}\n", "open.yaml"))
          .Run();
  EXPECT_EQ(open.end_reason, "contact with tank");  // the body touches before the head leaves
  EXPECT_LT(open.sim_time_s, 8.0);
  const sim::SimulationResult closed =
      sim::Simulator(scenario::ParseScenario(
                         base + "control: {mode: closed_loop, baseline: lagged, front_term: "
                                "contrast, beta_h: -14000, "
                                "max_curvature_deg: 60, hold_turn_periods: 1, dead_zone: 0.05}\n",
                         "closed.yaml"))
          .Run();
  EXPECT_EQ(closed.end_reason, "time limit");
  const auto& t = closed.series;
  const std::size_t x = Col(t, "x_m"), h = Col(t, "heading_deg"), a = Col(t, "alpha_cmd_deg");
  double x_max = -1, turned = 0, alpha_max = 0;
  for (std::size_t k = 0; k < t.rows(); ++k) {
    x_max = std::max(x_max, t.at(k, x));
    turned = std::max(turned, std::abs(std::remainder(t.at(k, h) - 10.0, 360.0)));
    alpha_max = std::max(alpha_max, std::abs(t.at(k, a)));
  }
  EXPECT_LT(x_max, 1.0);       // the head never reached the wall at x = 1
  EXPECT_GT(turned, 90.0);     // it turned away
  EXPECT_GT(alpha_max, 20.0);  // by steering (the gait's own curvature is 0)
}

TEST(Simulator, RobotOutsideTheTankIsAClearError) {
  const scenario::Scenario s = scenario::ParseScenario(
      "schema_version: 1\nrobot: {start: {position_m: [5.0, 0.0]}}\n", "t.yaml");
  try {
    sim::Simulator sim(s);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "robot lies outside the tank");
  }
}

}  // namespace
}  // namespace efish

namespace efish {
namespace {

TEST(Simulator, PipelinedElectricSolveDelaysTheCurrentsByOnePeriodExactly) {
  const std::string text =
      "schema_version: 1\ntank: {size_m: [3.0, 2.0]}\nrobot: {start: {position_m: [-0.8, 0.0]}}\n"
      "control: {mode: open_loop, correction: false}\nsimulation: {duration_s: 3.0}\n"
      "electric: {element_size_m: 0.03, robot_element_size_m: 0.008}\n";
  const sim::SimulationResult seq = sim::Simulator(scenario::ParseScenario(text, "t.yaml")).Run();
  const sim::SimulationResult par =
      sim::Simulator(scenario::ParseScenario(text, "t.yaml", {"electric.pipeline_depth=1"})).Run();
  ASSERT_EQ(seq.series.rows(), par.series.rows());
  const std::size_t x = Col(seq.series, "x_m"), i2 = Col(seq.series, "I2_A"),
                    ib = Col(seq.series, "Ibar3_A");
  for (std::size_t k = 0; k < seq.series.rows(); ++k) {
    // Open loop: the currents do not act on the motion, so the trajectories are the same...
    EXPECT_EQ(par.series.at(k, x), seq.series.at(k, x));
    // ... and the pipelined currents are the sequential ones of the previous electric tick.
    if (k > 0) {
      EXPECT_EQ(par.series.at(k, i2), seq.series.at(k - 1, i2)) << k;
      EXPECT_EQ(par.series.at(k, ib), seq.series.at(k - 1, ib)) << k;
    }
  }
  EXPECT_EQ(par.electric_solves + 1, seq.electric_solves);  // the last solve is not used
}

}  // namespace
}  // namespace efish

namespace efish {
namespace {

// Solid walls (scenarios/wall_slide.yaml, docs/contact.md): started 0.1 m from the right wall and
// heading into it, the closed-loop robot meets the wall. With contact: slide it stays whole in the
// tank for 60 s: no tick with the outline across the wall, its distance to the walls never below
// zero, the electric solve at every tick (touching ones too) with finite currents. With the
// paper's contact: stop the same start leaves the tank in a few seconds (the check can fail).
TEST(Simulator, SlidingContactKeepsTheBodyInTheTank) {
  const std::string file = std::string(EFISH_SOURCE_DIR) + "/scenarios/wall_slide.yaml";
  const std::vector<std::string> coarse = {"electric.element_size_m=0.03",
                                           "electric.robot_element_size_m=0.008"};
  const sim::SimulationResult r = sim::Simulator(scenario::LoadScenario(file, coarse)).Run();
  std::printf(
      "slide: %s after %.1f s, %ld contact ticks (first at %.2f s), %ld crossing, "
      "clearance >= %.2f mm, %d solves\n",
      r.end_reason.c_str(), r.sim_time_s, r.contact_ticks, r.first_contact_s, r.crossing_ticks,
      1e3 * r.min_clearance_m, r.electric_solves);
  EXPECT_EQ(r.end_reason, "time limit");
  EXPECT_DOUBLE_EQ(r.sim_time_s, 60.0);
  EXPECT_GT(r.contact_ticks, 0);  // it did meet the wall
  EXPECT_EQ(r.crossing_ticks, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_EQ(r.electric_solves, static_cast<int>(r.series.rows()));
  const std::size_t i1 = Col(r.series, "I1_A");
  for (std::size_t k = 0; k < r.series.rows(); ++k)
    for (std::size_t j = 0; j < 5; ++j) ASSERT_TRUE(std::isfinite(r.series.at(k, i1 + j))) << k;
  std::vector<std::string> stop = coarse;
  stop.push_back("simulation.contact=stop");
  const sim::SimulationResult passes = sim::Simulator(scenario::LoadScenario(file, stop)).Run();
  EXPECT_EQ(passes.end_reason, "contact with tank");  // at the first touch
  EXPECT_EQ(passes.crossing_ticks, 1);
  EXPECT_LT(passes.sim_time_s, 10.0);
}

// The default scenario's currents are solved at every electric tick, touching ones included: no
// two consecutive ticks with the same currents while the robot swims. With contact: stop (the
// paper's) the run ends at the first touch, with no row for it: the ticks with the outline across
// the object held the last currents when the run went on through them. A brush shorter than a
// tick's period counts as a contact.
TEST(Simulator, TheDefaultRunSolvesItsCurrentsAtEveryTick) {
  const std::string file = std::string(EFISH_SOURCE_DIR) + "/scenarios/default.yaml";
  auto held = [](const sim::SimulationResult& r) {
    const std::size_t i1 = Col(r.series, "I1_A");
    int repeated = 0;
    for (std::size_t k = 1; k < r.series.rows(); ++k) {
      bool same = true;
      for (std::size_t j = 0; j < 5; ++j)
        same = same && r.series.at(k, i1 + j) == r.series.at(k - 1, i1 + j);
      repeated += same ? 1 : 0;
    }
    return repeated;
  };
  const sim::SimulationResult r = sim::Simulator(scenario::LoadScenario(file)).Run();
  EXPECT_EQ(r.end_reason, "time limit");
  EXPECT_EQ(r.crossing_ticks, 0);
  EXPECT_EQ(r.electric_solves, static_cast<int>(r.series.rows()));
  EXPECT_EQ(held(r), 0);
  const sim::SimulationResult stop =
      sim::Simulator(scenario::LoadScenario(file, {"simulation.contact=stop"})).Run();
  EXPECT_EQ(stop.end_reason.rfind("contact with ", 0), 0u) << stop.end_reason;
  EXPECT_EQ(stop.crossing_ticks, 1);
  EXPECT_LT(stop.sim_time_s, 60.0);
  EXPECT_EQ(stop.electric_solves, static_cast<int>(stop.series.rows()));
  EXPECT_EQ(held(stop), 0);
  // Up to that touch both runs are the same; on solid walls the body brushes the object there
  // for less than a tick's period, and the touch counts (sampled at the ticks alone, the first
  // contact was at 43.2 s).
  EXPECT_LE(r.first_contact_s, stop.sim_time_s + 0.05 + 1e-9);
  EXPECT_EQ(r.contact_times_s.size(), static_cast<std::size_t>(r.contact_ticks));
  ASSERT_FALSE(r.contact_times_s.empty());
  EXPECT_EQ(r.contact_times_s.front(), r.first_contact_s);
}

}  // namespace
}  // namespace efish
