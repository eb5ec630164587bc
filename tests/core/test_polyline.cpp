#include "efish/core/polyline.h"

#include <gtest/gtest.h>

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

TEST(Pose2, ComposeAndInverse) {
  Pose2 a{{1.0, 2.0}, 0.3}, b{{-0.5, 0.7}, -1.1};
  const Vec2 x(0.2, -0.4);
  EXPECT_NEAR((a.Compose(b).Apply(x) - a.Apply(b.Apply(x))).norm(), 0.0, 1e-15);
  EXPECT_NEAR((a.Inverse().Apply(a.Apply(x)) - x).norm(), 0.0, 1e-15);
}

}  // namespace
}  // namespace efish
