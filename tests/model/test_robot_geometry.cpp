// Body coordinates of the robot's outline: a point rigid with a link keeps its link and its
// coordinates in the link's frame, whatever the nose pose and the joint angles.
#include "efish/model/robot_geometry.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

namespace efish {
namespace {

struct Case {
  Pose2 nose;
  std::array<double, 2> q;
};
std::vector<Case> Cases() {
  return {{Pose2{Vec2(0.0, 0.0), 0.0}, {0.0, 0.0}},
          {Pose2{Vec2(0.3, -0.2), 0.7}, {0.4, -0.3}},
          {Pose2{Vec2(-0.5, 0.1), -2.5}, {-1.2, 1.4}}};
}

// Built from the description (backbone along each link's heading, lateral to its left).
TEST(ToBody, APointBesideALinkKeepsItsLinkAndItsCoordinates) {
  const model::RobotGeometry g;
  const std::array<Vec2, 3> local = {Vec2(0.08, 0.02), Vec2(0.2, -0.015), Vec2(0.36, 0.002)};
  for (const Case& c : Cases()) {
    const std::array<double, 3> th = {c.nose.theta, c.nose.theta + c.q[0],
                                      c.nose.theta + c.q[0] + c.q[1]};
    auto h = [&](int i) { return Vec2(std::cos(th[i]), std::sin(th[i])); };
    const Vec2 j1 = c.nose.position - g.joint1_m * h(0);
    const Vec2 j2 = j1 - (g.joint2_m - g.joint1_m) * h(1);
    const std::array<Vec2, 3> p = {
        c.nose.position - local[0].x() * h(0) + local[0].y() * Perp(h(0)),
        j1 - (local[1].x() - g.joint1_m) * h(1) + local[1].y() * Perp(h(1)),
        j2 - (local[2].x() - g.joint2_m) * h(2) + local[2].y() * Perp(h(2))};
    const std::vector<model::BodyPoint> all = model::ToBody(g, c.nose, c.q, p);  // the frames once
    ASSERT_EQ(all.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      const model::BodyPoint b = model::ToBody(g, c.nose, c.q, p[i]);
      EXPECT_EQ(b.link, i);
      EXPECT_NEAR(b.local.x(), local[i].x(), 1e-12) << i;
      EXPECT_NEAR(b.local.y(), local[i].y(), 1e-12) << i;
      EXPECT_EQ(all[i].link, b.link);
      EXPECT_EQ(all[i].local, b.local);
    }
  }
}

// The outline's fin step and tail end are corners of the tail module: every pose has outline
// vertices at their body coordinates.
TEST(ToBody, TheOutlinesTailCornersSitAtTheSameBodyCoordinatesInEveryPose) {
  const model::RobotGeometry g;
  const double r = g.width_m / 2, f = g.fin_thickness_m / 2;
  const std::vector<Vec2> corners = {{g.fin_start_m, r}, {g.fin_start_m, f},  {g.length_m, f},
                                     {g.length_m, -f},   {g.fin_start_m, -f}, {g.fin_start_m, -r}};
  for (const Case& c : Cases()) {
    const TaggedPolygon outline = model::RobotOutline(g, c.nose, c.q);
    for (const Vec2& corner : corners) {
      bool found = false;
      for (const Vec2& v : outline.vertices) {
        const model::BodyPoint b = model::ToBody(g, c.nose, c.q, v);
        found = found || (b.link == 2 && (b.local - corner).norm() < 1e-12);
      }
      EXPECT_TRUE(found) << corner.transpose();
    }
  }
}

}  // namespace
}  // namespace efish
