// The scene's exact shapes: inside/outside, distance to the boundary, crossing an outline.
#include "efish/model/scene.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace efish {
namespace {

// A small square outline centred at c, of half side h.
std::vector<Vec2> Square(const Vec2& c, double h) {
  return {c + Vec2(-h, -h), c + Vec2(h, -h), c + Vec2(h, h), c + Vec2(-h, h)};
}

// The nearest boundary point and the normal leaving the shape, for points inside, outside and on
// the boundary, for a polygon of either orientation and a circle.
TEST(Shape, NearestBoundaryPointAndOutwardNormal) {
  for (bool ccw : {true, false}) {
    std::vector<Vec2> v = Square(Vec2(0.0, 0.0), 1.0);
    if (!ccw) std::reverse(v.begin(), v.end());
    const model::Shape sq = model::Shape::Polygon(v);
    auto near = sq.NearestBoundary(Vec2(0.9, 0.2));  // inside, near the right side
    EXPECT_NEAR((near.point - Vec2(1.0, 0.2)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((near.outward - Vec2(1.0, 0.0)).norm(), 0.0, 1e-15);
    near = sq.NearestBoundary(Vec2(0.3, -1.2));  // outside, below
    EXPECT_NEAR((near.point - Vec2(0.3, -1.0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((near.outward - Vec2(0.0, -1.0)).norm(), 0.0, 1e-15);
    near = sq.NearestBoundary(Vec2(-1.0, 0.5));  // on the left side
    EXPECT_NEAR((near.outward - Vec2(-1.0, 0.0)).norm(), 0.0, 1e-15) << ccw;
    near = sq.NearestBoundary(Vec2(1.3, 1.4));  // outside, nearest the corner
    EXPECT_NEAR((near.point - Vec2(1.0, 1.0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((near.outward - Vec2(0.3, 0.4).normalized()).norm(), 0.0, 1e-15);
  }
  const model::Shape c = model::Shape::Circle(Vec2(1.0, 2.0), 0.5);
  for (const Vec2& p : {Vec2(1.0, 2.1), Vec2(1.0, 3.0), Vec2(1.0, 2.5)}) {
    const auto near = c.NearestBoundary(p);
    EXPECT_NEAR((near.point - Vec2(1.0, 2.5)).norm(), 0.0, 1e-15);
    EXPECT_NEAR((near.outward - Vec2(0.0, 1.0)).norm(), 0.0, 1e-15);
  }
}

TEST(Shape, CircleIsExact) {
  const model::Shape c = model::Shape::Circle(Vec2(1.0, 2.0), 0.5);
  EXPECT_TRUE(c.Contains(Vec2(1.0, 2.499)));
  EXPECT_FALSE(c.Contains(Vec2(1.0, 2.501)));
  EXPECT_NEAR(c.DistanceToBoundary(Vec2(1.0, 3.0)), 0.5, 1e-15);
  EXPECT_NEAR(c.DistanceToBoundary(Vec2(1.0, 2.0)), 0.5, 1e-15);
  // A square whose corner pokes 1 mm into the circle crosses it; 1 mm short, it does not.
  const double h = 0.05, reach = std::sqrt(2.0) * h;
  const Vec2 dir = Vec2(1, 1).normalized();
  EXPECT_TRUE(c.Crosses(Square(Vec2(1.0, 2.0) + (0.5 + reach - 1e-3) * dir, h)));
  EXPECT_FALSE(c.Crosses(Square(Vec2(1.0, 2.0) + (0.5 + reach + 1e-3) * dir, h)));
  // An edge that cuts a cap off the circle with both ends outside crosses it too.
  const std::vector<Vec2> thin = {Vec2(0.0, 2.49), Vec2(2.0, 2.49), Vec2(2.0, 2.6), Vec2(0.0, 2.6)};
  EXPECT_TRUE(c.Crosses(thin));
  // An outline inside the circle does not cross its boundary.
  EXPECT_FALSE(c.Crosses(Square(Vec2(1.0, 2.0), 0.1)));
}

TEST(Shape, RectangleIsRotatedAboutItsCentre) {
  const model::Shape r = model::Shape::Rectangle(Vec2(0.0, 0.0), Vec2(2.0, 1.0), kPi / 2);
  EXPECT_TRUE(r.Contains(Vec2(0.0, 0.9)));   // the long side is along y now
  EXPECT_FALSE(r.Contains(Vec2(0.9, 0.0)));  // and the short one along x
  EXPECT_NEAR(r.DistanceToBoundary(Vec2(0.0, 0.0)), 0.5, 1e-12);
  EXPECT_TRUE(r.Crosses(Square(Vec2(0.5, 0.0), 0.1)));
  EXPECT_FALSE(r.Crosses(Square(Vec2(0.0, 0.0), 0.1)));
}

}  // namespace
}  // namespace efish
