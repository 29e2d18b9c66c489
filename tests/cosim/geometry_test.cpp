// Tests cosim/geometry.cpp: oriented boxes, separating-axis overlap, ray casting, angle wrapping.
#include "cosim/geometry.h"

#include <cmath>

#include <gtest/gtest.h>

namespace lidarad::cosim {
namespace {

constexpr double kPi = 3.14159265358979323846;

OrientedBox box(double x, double y, double heading, double length, double width) {
  return OrientedBox{Eigen::Vector2d(x, y), heading, length, width};
}

TEST(OrientedBoxTest, CornersAxisAlignedAreCounterClockwiseFromFrontLeft) {
  const auto c = box(1.0, 2.0, 0.0, 4.0, 2.0).corners();
  EXPECT_NEAR(c[0].x(), 3.0, 1e-12);
  EXPECT_NEAR(c[0].y(), 3.0, 1e-12);
  EXPECT_NEAR(c[1].x(), -1.0, 1e-12);
  EXPECT_NEAR(c[1].y(), 3.0, 1e-12);
  EXPECT_NEAR(c[2].x(), -1.0, 1e-12);
  EXPECT_NEAR(c[2].y(), 1.0, 1e-12);
  EXPECT_NEAR(c[3].x(), 3.0, 1e-12);
  EXPECT_NEAR(c[3].y(), 1.0, 1e-12);
}

TEST(OrientedBoxTest, CornersFollowTheHeading) {
  // heading +90 deg: the length axis points along +y, front-left corner is at (-w/2, +l/2)
  const auto c = box(0.0, 0.0, kPi / 2, 4.0, 2.0).corners();
  EXPECT_NEAR(c[0].x(), -1.0, 1e-12);
  EXPECT_NEAR(c[0].y(), 2.0, 1e-12);
  EXPECT_NEAR(c[2].x(), 1.0, 1e-12);
  EXPECT_NEAR(c[2].y(), -2.0, 1e-12);
}

TEST(OrientedBoxTest, ContainsInsideBoundaryAndOutside) {
  const OrientedBox b = box(0.0, 0.0, kPi / 4, 2.0 * std::sqrt(2.0), 2.0 * std::sqrt(2.0));
  // a square rotated 45 deg: a diamond with vertices at (+-2, 0), (0, +-2)
  EXPECT_TRUE(b.contains(Eigen::Vector2d(0.0, 0.0)));
  EXPECT_TRUE(b.contains(Eigen::Vector2d(1.9, 0.0)));
  EXPECT_TRUE(b.contains(Eigen::Vector2d(1.0, 1.0)));  // on an edge
  EXPECT_FALSE(b.contains(Eigen::Vector2d(1.5, 1.5)));
  EXPECT_FALSE(b.contains(Eigen::Vector2d(2.1, 0.0)));
}

TEST(BoxesOverlapTest, SeparatedOverlappingAndTouching) {
  const OrientedBox a = box(0.0, 0.0, 0.0, 4.0, 2.0);
  EXPECT_FALSE(boxes_overlap(a, box(5.0, 0.0, 0.0, 4.0, 2.0)));
  EXPECT_TRUE(boxes_overlap(a, box(3.0, 0.5, 0.0, 4.0, 2.0)));
  EXPECT_TRUE(boxes_overlap(a, box(4.0, 0.0, 0.0, 4.0, 2.0)));  // touching faces count
  EXPECT_TRUE(boxes_overlap(a, box(0.0, 0.0, 0.3, 1.0, 1.0)));  // containment
}

TEST(BoxesOverlapTest, RotatedBoxNearACornerNeedsTheSecondBoxAxes) {
  // The AABBs overlap and a's own axes do not separate them; only the diamond's axes do.
  const OrientedBox a = box(0.0, 0.0, 0.0, 2.0, 2.0);
  const OrientedBox diamond = box(2.3, 2.3, kPi / 4, 2.0, 2.0);
  EXPECT_FALSE(boxes_overlap(a, diamond));
  EXPECT_FALSE(boxes_overlap(diamond, a));
  const OrientedBox closer = box(1.6, 1.6, kPi / 4, 2.0, 2.0);
  EXPECT_TRUE(boxes_overlap(a, closer));
}

TEST(RayBoxDistanceTest, HitsTheNearFace) {
  const OrientedBox b = box(10.0, 0.0, 0.0, 2.0, 2.0);
  const auto d = ray_box_distance(Eigen::Vector2d::Zero(), Eigen::Vector2d::UnitX(), b, 50.0);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 9.0, 1e-12);
}

TEST(RayBoxDistanceTest, HitsARotatedBoxAtItsCorner) {
  const OrientedBox b = box(10.0, 0.0, kPi / 4, 2.0, 2.0);
  const auto d = ray_box_distance(Eigen::Vector2d::Zero(), Eigen::Vector2d::UnitX(), b, 50.0);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 10.0 - std::sqrt(2.0), 1e-12);
}

TEST(RayBoxDistanceTest, MissesBehindBesideAndBeyondRange) {
  const OrientedBox b = box(10.0, 0.0, 0.0, 2.0, 2.0);
  const Eigen::Vector2d o = Eigen::Vector2d::Zero();
  EXPECT_FALSE(ray_box_distance(o, -Eigen::Vector2d::UnitX(), b, 50.0).has_value());
  EXPECT_FALSE(ray_box_distance(o, Eigen::Vector2d::UnitY(), b, 50.0).has_value());
  EXPECT_FALSE(ray_box_distance(o, Eigen::Vector2d::UnitX(), b, 8.5).has_value());
  const auto at_limit = ray_box_distance(o, Eigen::Vector2d::UnitX(), b, 9.0);
  ASSERT_TRUE(at_limit.has_value());
  EXPECT_NEAR(*at_limit, 9.0, 1e-12);
}

TEST(RayBoxDistanceTest, OriginInsideGivesZero) {
  const OrientedBox b = box(0.5, 0.0, 0.2, 4.0, 2.0);
  const auto d = ray_box_distance(Eigen::Vector2d::Zero(), Eigen::Vector2d(0.6, 0.8), b, 50.0);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(*d, 0.0);
}

TEST(RayBoxDistanceTest, ObliqueRayMatchesHandComputation) {
  // ray at 45 deg from the origin towards an axis-aligned box spanning x, y in [4, 6]
  const OrientedBox b = box(5.0, 5.0, 0.0, 2.0, 2.0);
  const Eigen::Vector2d dir = Eigen::Vector2d(1.0, 1.0).normalized();
  const auto d = ray_box_distance(Eigen::Vector2d::Zero(), dir, b, 50.0);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 4.0 * std::sqrt(2.0), 1e-12);
  // a ray just grazing above the box top-left corner (4, 6) misses it
  const Eigen::Vector2d steep = Eigen::Vector2d(4.0, 6.05).normalized();
  EXPECT_FALSE(ray_box_distance(Eigen::Vector2d::Zero(), steep, b, 50.0).has_value());
}

TEST(WrapAngleTest, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(0.0), 0.0, 1e-15);
  EXPECT_NEAR(wrap_angle(kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(-1.5 * kPi), 0.5 * kPi, 1e-12);
  EXPECT_NEAR(wrap_angle(2.0 * kPi), 0.0, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.25), -0.25, 1e-15);
  EXPECT_NEAR(wrap_angle(100.0), 100.0 - 32.0 * kPi, 1e-9);
  for (double a = -20.0; a < 20.0; a += 0.37) {
    const double w = wrap_angle(a);
    EXPECT_GT(w, -kPi);
    EXPECT_LE(w, kPi);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-9);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-9);
  }
}

}  // namespace
}  // namespace lidarad::cosim
