// The criterion of exploring safely (efish/sim/exploration.h) on constructed paths whose contacts
// and coverage are known by hand, and the baselines its threshold is chosen from.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "efish/sim/exploration.h"

namespace efish {
namespace {

// A 2 m x 1.5 m tank centred at the origin; with 5 cm cells: 40 x 30 cells, every centre
// strictly inside, 1200 free cells.
const model::Shape kTank = model::Shape::Rectangle(Vec2::Zero(), Vec2(2.0, 1.5));
constexpr double kCell = 0.05;

// Samples of a straight swim from a to b, `step` apart, at speed v from t = 0.
template <class F>
void Straight(const Vec2& a, const Vec2& b, double step, double v, F&& add, double t0 = 0.0) {
  const int n = static_cast<int>(std::ceil((b - a).norm() / step));
  for (int k = 0; k <= n; ++k) {
    const Vec2 p = a + (b - a) * (double(k) / n);
    add(t0 + (p - a).norm() / v, p);
  }
}

TEST(Exploration, AStraightLineCoversItsRowOfCells) {
  sim::ExplorationMeter m(kTank, {}, kCell);
  // y = 0.01 lies in row 15 (y from 0 to 0.05); x from -0.95 to 0.95 spans columns 1 to 39.
  Straight(Vec2(-0.95, 0.01), Vec2(0.95, 0.01), 0.004, 0.1,
           [&](double t, const Vec2& p) { m.Add(t, p, false); });
  const sim::Exploration e = m.Result();
  EXPECT_EQ(e.free_cells, 1200);
  EXPECT_EQ(e.visited_cells, 39);
  ASSERT_TRUE(e.coverage);
  EXPECT_DOUBLE_EQ(*e.coverage, 39.0 / 1200.0);
  EXPECT_NEAR(e.path_length_m, 1.9, 1e-12);
  EXPECT_NEAR(e.mean_speed_m_s, 0.1, 1e-12);
  EXPECT_EQ(e.contacts, 0);
  EXPECT_FALSE(e.first_contact_s);
  EXPECT_FALSE(e.safe_explore);  // 3.25 %: below the 5 % asked
}

TEST(Exploration, APathThroughAnObjectIsOneContactAndItsCellsAreNotFree) {
  // A circle of 0.1 m at (0.5, 0): the centres within it are (0.475 | 0.525, +-0.025) at
  // 0.035 m and the eight at 0.079 m: 12 cells; 1188 free.
  const model::Shape object = model::Shape::Circle(Vec2(0.5, 0.0), 0.1);
  sim::ExplorationMeter m(kTank, {object}, kCell);
  Straight(Vec2(-0.95, 0.01), Vec2(0.95, 0.01), 0.004, 0.1,
           [&](double t, const Vec2& p) { m.Add(t, p, object.Contains(p)); });
  const sim::Exploration e = m.Result();
  EXPECT_EQ(e.free_cells, 1188);
  // Row 15's centres at x = 0.425 ... 0.575 are inside the circle: 39 - 4 visited free cells.
  EXPECT_EQ(e.visited_cells, 35);
  EXPECT_EQ(e.contacts, 1);
  ASSERT_TRUE(e.first_contact_s);
  // The line enters the circle at x = 0.5 - sqrt(0.1^2 - 0.01^2) = 0.40050; sampled every
  // 4 mm from -0.95, the first sample inside is the one after it.
  EXPECT_GT(*e.first_contact_s, (0.5 - std::sqrt(0.01 - 0.0001) + 0.95) / 0.1);
  EXPECT_LT(*e.first_contact_s, (0.5 - std::sqrt(0.01 - 0.0001) + 0.95 + 0.004) / 0.1);
  ASSERT_EQ(e.contact_points_m.size(), 1u);  // where the nose was at the touch's first tick
  EXPECT_TRUE(object.Contains(e.contact_points_m[0]));
  EXPECT_NEAR(e.contact_points_m[0].x(), 0.4005, 0.004);
  EXPECT_FALSE(e.safe_explore);

  // Out and back through it: two distinct touches, the same cells.
  sim::ExplorationMeter back(kTank, {object}, kCell);
  auto add = [&](double t, const Vec2& p) { back.Add(t, p, object.Contains(p)); };
  Straight(Vec2(-0.95, 0.01), Vec2(0.95, 0.01), 0.004, 0.1, add);
  Straight(Vec2(0.95, 0.01), Vec2(-0.95, 0.01), 0.004, 0.1, add, 19.0);
  EXPECT_EQ(back.Result().contacts, 2);
  EXPECT_EQ(back.Result().visited_cells, 35);
}

TEST(Exploration, ACircleCoversTheCellsItsCurveCrosses) {
  // A circle of 0.25 m about the cell centre (0.025, 0.025) crosses the ten vertical grid lines
  // x = -0.20 ... 0.25 and the ten horizontal ones twice each, and no grid vertex (that would
  // need a^2 + b^2 = 100 with a, b odd): each crossing enters a new cell, 40 cells.
  sim::ExplorationMeter m(kTank, {}, kCell);
  const int n = 4000;
  for (int k = 0; k <= 3 * n; ++k) {  // three laps: circling adds no cell
    const double a = 2 * M_PI * k / n;
    m.Add(0.01 * k, Vec2(0.025 + 0.25 * std::cos(a), 0.025 + 0.25 * std::sin(a)), false);
  }
  const sim::Exploration e = m.Result();
  EXPECT_EQ(e.visited_cells, 40);
  EXPECT_NEAR(e.path_length_m, 3 * 2 * M_PI * 0.25, 1e-5);
  EXPECT_FALSE(e.safe_explore);
}

TEST(Exploration, UnboundedWaterHasNoCoverage) {
  sim::ExplorationMeter m(std::nullopt, {}, kCell);
  m.Add(0.0, Vec2(0, 0), false);
  m.Add(1.0, Vec2(1, 0), true);
  const sim::Exploration e = m.Result();
  EXPECT_FALSE(e.coverage);
  EXPECT_EQ(e.contacts, 1);
  EXPECT_FALSE(e.safe_explore);
}

// The threshold's baselines (docs/simulator.md): the default tank (2 m x 1.5 m, the 5 cm object
// A at (0.1, -0.12)), cells of the robot's width (4 cm), 120 s at 0.09 m/s (the default gait's
// free-swimming speed) sampled at 20 Hz. The circling that met the paper's criterion covers less
// than kSafeExploreCoverage; a wall follower and a random walk cover more.
TEST(Exploration, ThresholdLiesBetweenCirclingAndAWallFollowerOrARandomWalk) {
  const model::Shape object = model::Shape::Circle(Vec2(0.1, -0.12), 0.05);
  const double v = 0.09, dt = 0.05, T = 120.0, cell = 0.04;
  auto coverage_of = [&](auto&& path) {
    sim::ExplorationMeter m(kTank, {object}, cell);
    for (double t = 0; t <= T + 1e-9; t += dt) m.Add(t, path(t), false);
    return *m.Result().coverage;
  };
  // Circling: a 0.5 m circle (the clamped law's), about the tank's centre-left.
  const double circle = coverage_of([&](double t) {
    const double a = v * t / 0.25;
    return Vec2(-0.5 + 0.25 * std::cos(a), 0.1 + 0.25 * std::sin(a));
  });
  // A wall follower 0.15 m from the walls (the rectangle of 1.7 m x 1.2 m), counter-clockwise.
  const double wall = coverage_of([&](double t) {
    const double L = 2 * (1.7 + 1.2), s = std::fmod(v * t, L);
    if (s < 1.7) return Vec2(-0.85 + s, -0.6);
    if (s < 2.9) return Vec2(0.85, -0.6 + (s - 1.7));
    if (s < 4.6) return Vec2(0.85 - (s - 2.9), 0.6);
    return Vec2(-0.85, 0.6 - (s - 4.6));
  });
  // A random walk: the heading diffuses (0.5 rad per square root of a second) and reflects at
  // 0.1 m from the walls; the mean over ten seeds.
  double walk = 0.0;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> turn(0.0, 0.5 * std::sqrt(dt));
    Vec2 p(-0.6, 0.0);
    double h = 0.0;
    sim::ExplorationMeter m(kTank, {object}, cell);
    for (double t = 0; t <= T + 1e-9; t += dt) {
      m.Add(t, p, false);
      h += turn(rng);
      Vec2 next = p + v * dt * Vec2(std::cos(h), std::sin(h));
      if (std::abs(next.x()) > 0.9) h = M_PI - h;
      if (std::abs(next.y()) > 0.65) h = -h;
      p += v * dt * Vec2(std::cos(h), std::sin(h));
    }
    walk += *m.Result().coverage / 10;
  }
  std::printf("coverage in 120 s: circling %.3f, wall follower %.3f, random walk %.3f\n", circle,
              wall, walk);
  EXPECT_LT(circle, sim::kSafeExploreCoverage);
  EXPECT_GT(wall, sim::kSafeExploreCoverage);
  EXPECT_GT(walk, sim::kSafeExploreCoverage);
}

}  // namespace
}  // namespace efish
