#include "efish/core/polyline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace efish {
namespace {

std::vector<Vec2> Square() {
  return {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
}

TEST(Polyline, SignedAreaAndOrientation) {
  EXPECT_DOUBLE_EQ(SignedArea(Square()), 1.0);
  auto cw = Square();
  std::reverse(cw.begin(), cw.end());
  EXPECT_DOUBLE_EQ(SignedArea(cw), -1.0);
  EXPECT_DOUBLE_EQ(Perimeter(Square()), 4.0);
}

TEST(Polyline, ReversedKeepsTagsOnTheirSegments) {
  TaggedPolygon p{Square(), {10, 11, 12, 13}, {}};
  const TaggedPolygon r = Reversed(p);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_LT(SignedArea(r.vertices), 0.0);
  // Each reversed segment must join the same two points as the original with the same tag.
  for (std::size_t i = 0; i < r.size(); ++i) {
    bool found = false;
    for (std::size_t j = 0; j < p.size(); ++j) {
      if (r.Start(i) == p.End(j) && r.End(i) == p.Start(j)) {
        EXPECT_EQ(r.tags[i], p.tags[j]);
        found = true;
      }
    }
    EXPECT_TRUE(found) << "segment " << i;
  }
}

TEST(Polyline, DetectsSelfIntersection) {
  EXPECT_FALSE(FindSelfIntersection(Square()).has_value());
  const std::vector<Vec2> bowtie{{0, 0}, {1, 1}, {1, 0}, {0, 1}};
  EXPECT_TRUE(FindSelfIntersection(bowtie).has_value());
  const std::vector<Vec2> repeated{{0, 0}, {1, 0}, {1, 0}, {0, 1}};
  EXPECT_TRUE(FindSelfIntersection(repeated).has_value());
  EXPECT_TRUE(FindSelfIntersection({{0, 0}, {1, 0}}).has_value());
}

TEST(Polyline, PointInPolygonAndDistance) {
  EXPECT_TRUE(PointInPolygon({0.5, 0.5}, Square()));
  EXPECT_FALSE(PointInPolygon({1.5, 0.5}, Square()));
  EXPECT_NEAR(DistanceToPolygon({0.5, 0.2}, Square()), 0.2, 1e-15);
  EXPECT_NEAR(DistanceToPolygon({2.0, 2.0}, Square()), std::sqrt(2.0), 1e-15);
}

TEST(Polyline, PolygonsCross) {
  std::vector<Vec2> b{{0.5, 0.5}, {2, 0.5}, {2, 2}, {0.5, 2}};
  EXPECT_TRUE(PolygonsCross(Square(), b));
  std::vector<Vec2> c{{3, 3}, {4, 3}, {4, 4}};
  EXPECT_FALSE(PolygonsCross(Square(), c));
}

// The grid-accelerated checks against every pair (the obviously correct loop): random contours
// (most cross themselves), fine circles that do not, touching and collinear cases; the same
// verdict and, for a contour, the same first pair.
std::optional<std::pair<std::size_t, std::size_t>> FirstCrossingBySlowLoop(
    const std::vector<Vec2>& v) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;
      if (SegmentsIntersect(v[i], v[(i + 1) % n], v[j], v[(j + 1) % n])) return std::pair(i, j);
    }
  return std::nullopt;
}

bool CrossBySlowLoop(const std::vector<Vec2>& a, const std::vector<Vec2>& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j)
      if (SegmentsIntersect(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  return false;
}

std::vector<Vec2> Circle(Vec2 c, double r, int n, double wobble, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-wobble, wobble);
  std::vector<Vec2> v;
  for (int k = 0; k < n; ++k) {
    const double t = 2 * kPi * k / n, rr = r * (1 + u(rng));
    v.push_back(c + rr * Vec2(std::cos(t), std::sin(t)));
  }
  return v;
}

TEST(Polyline, GridChecksAgreeWithEveryPair) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int crossing = 0, apart = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::vector<Vec2> v;
    const int n = 3 + trial % 40;
    if (trial % 2 == 0) {
      for (int k = 0; k < n; ++k) v.emplace_back(u(rng), u(rng) * (trial % 3 ? 1.0 : 1e-3));
    } else {
      v = Circle({u(rng), u(rng)}, 0.3, n, trial % 4 == 1 ? 0.0 : 0.9, rng);
    }
    const auto slow = FirstCrossingBySlowLoop(v);
    const auto fast = FindSelfIntersection(v);
    ASSERT_EQ(fast.has_value(), slow.has_value()) << "trial " << trial;
    if (slow) {
      ++crossing;
      EXPECT_EQ(fast->rfind("segments " + std::to_string(slow->first) + " and " +
                                std::to_string(slow->second) + " ",
                            0),
                0u)
          << *fast;
    } else {
      ++apart;
    }
    const std::vector<Vec2> w =
        Circle({u(rng), u(rng)}, 0.1 + 0.3 * u(rng), 5 + trial % 60, 0.2, rng);
    EXPECT_EQ(PolygonsCross(v, w), CrossBySlowLoop(v, w)) << "trial " << trial;
  }
  EXPECT_GT(crossing, 50);
  EXPECT_GT(apart, 50);
  // Touching at a vertex, a T on a side, collinear overlap: each a crossing for both.
  const std::vector<Vec2> sq = Square();
  for (const std::vector<Vec2>& t :
       {std::vector<Vec2>{{1, 1}, {2, 1}, {2, 2}}, std::vector<Vec2>{{0.5, 1}, {0.7, 2}, {0.3, 2}},
        std::vector<Vec2>{{0.2, 1}, {0.8, 1}, {0.5, 2}}}) {
    EXPECT_TRUE(PolygonsCross(sq, t));
    EXPECT_TRUE(CrossBySlowLoop(sq, t));
  }
  // A fine contour (2e5 segments, a loop over every pair: 2e10 tests) checks in well under a
  // second; its one planted crossing is found.
  std::vector<Vec2> fine = Circle({0, 0}, 1.0, 200000, 0.0, rng);
  EXPECT_FALSE(FindSelfIntersection(fine).has_value());
  std::swap(fine[1000], fine[1001]);
  const auto why = FindSelfIntersection(fine);
  ASSERT_TRUE(why.has_value());
  EXPECT_EQ(why->rfind("segments 999 and 1001 ", 0), 0u) << *why;
}

TEST(Pose2, ComposeAndInverse) {
  Pose2 a{{1.0, 2.0}, 0.3}, b{{-0.5, 0.7}, -1.1};
  const Vec2 x(0.2, -0.4);
  EXPECT_NEAR((a.Compose(b).Apply(x) - a.Apply(b.Apply(x))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((a.Inverse().Apply(a.Apply(x)) - x).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace efish
