// LiDAR frame -> antenna ENU: heading, roll/pitch signs, antenna offset.
#include "perception/rig.h"

#include <cmath>

#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(Rig, HeadingIsClockwiseFromNorth) {
  RigAttitude a;
  a.heading_rad = 0.0;
  Eigen::Matrix3d R = RotationEnuFromLidar(a);
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));   // x -> north
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitX(), 1e-12));  // left -> west
  a.heading_rad = 90 * kDeg;
  R = RotationEnuFromLidar(a);
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitX(), 1e-12));  // x -> east
  EXPECT_TRUE((R * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));  // left -> north
  a.heading_rad = 225 * kDeg;  // south-west
  EXPECT_TRUE((RotationEnuFromLidar(a) * Eigen::Vector3d::UnitX())
                  .isApprox(Eigen::Vector3d(-std::sqrt(0.5), -std::sqrt(0.5), 0), 1e-12));
}

TEST(Rig, PitchNoseUpRollRightDown) {
  RigAttitude a;
  a.pitch_rad = 10 * kDeg;
  EXPECT_NEAR((RotationEnuFromLidar(a) * Eigen::Vector3d::UnitX()).z(), std::sin(10 * kDeg), 1e-12);
  a = RigAttitude();
  a.roll_rad = 5 * kDeg;
  EXPECT_NEAR((RotationEnuFromLidar(a) * Eigen::Vector3d::UnitY()).z(), std::sin(5 * kDeg), 1e-12);
}

TEST(Rig, BoxToEnuUsesTheAntennaOffset) {
  OrientedBox b;
  b.center_m = Eigen::Vector3d(10.0, -3.0, 1.0);  // 10 m ahead, 3 m to the right
  b.yaw_rad = 0.0;
  b.length_m = 12.8;
  b.width_m = 2.5;
  b.height_m = 4.4;
  const Eigen::Vector3d antenna(0.5, 0.0, 0.8);
  RigAttitude a;
  a.heading_rad = 90 * kDeg;  // driving east: ahead = east, right = south
  const Box3 e = BoxToEnu(b, antenna, RotationEnuFromLidar(a));
  EXPECT_TRUE(e.center_m.isApprox(Eigen::Vector3d(9.5, -3.0, 0.2), 1e-12));
  EXPECT_TRUE(e.axes.col(0).isApprox(Eigen::Vector3d::UnitX(), 1e-12));
  EXPECT_TRUE(e.half_extent_m.isApprox(Eigen::Vector3d(6.4, 1.25, 2.2), 1e-12));
  // Heights are from the antenna: the top is 2.2 + 0.2 m above it.
  double top = -1e9;
  for (const auto& c : e.Corners()) top = std::max(top, c.z());
  EXPECT_NEAR(top, 2.4, 1e-12);
}

TEST(Rig, BoxFromEnuUndoesBoxToEnu) {
  const Eigen::Vector3d antenna(0.1, -0.2, 0.35);
  for (double heading_deg : {0.0, 37.0, 135.0, 241.9, 359.0}) {
    for (double yaw_deg : {-89.0, -20.0, 0.0, 45.0, 90.0}) {
      OrientedBox b;
      b.center_m = Eigen::Vector3d(-4.2, 7.3, 0.6);
      b.yaw_rad = yaw_deg * kDeg;
      b.length_m = 12.8;
      b.width_m = 2.5;
      b.height_m = 4.4;
      RigAttitude a;
      a.heading_rad = heading_deg * kDeg;
      const Eigen::Matrix3d R = RotationEnuFromLidar(a);
      const OrientedBox back = BoxFromEnu(BoxToEnu(b, antenna, R), antenna, R);
      EXPECT_TRUE(back.center_m.isApprox(b.center_m, 1e-12)) << heading_deg << " " << yaw_deg;
      EXPECT_NEAR(back.yaw_rad, b.yaw_rad, 1e-12) << heading_deg << " " << yaw_deg;  // in (-90, 90] deg
      EXPECT_NEAR(back.length_m, 12.8, 1e-12);
      EXPECT_NEAR(back.width_m, 2.5, 1e-12);
      EXPECT_NEAR(back.height_m, 4.4, 1e-12);
    }
  }
  // A box whose length axis points backwards comes back with the yaw folded into (-90, 90] deg.
  Box3 e;
  e.axes.col(0) = -Eigen::Vector3d::UnitY();  // south
  e.axes.col(1) = Eigen::Vector3d::UnitX();
  e.half_extent_m = Eigen::Vector3d(6.4, 1.25, 2.2);
  RigAttitude north;
  const OrientedBox folded = BoxFromEnu(e, Eigen::Vector3d::Zero(), RotationEnuFromLidar(north));
  EXPECT_NEAR(folded.yaw_rad, 0.0, 1e-12);  // along the LiDAR's x axis, facing north
}

TEST(Rig, RayBoxIntersection) {
  Box3 b;
  b.center_m = Eigen::Vector3d(0, 5, 0);
  b.half_extent_m = Eigen::Vector3d(1, 1, 1);
  double t = 0;
  EXPECT_TRUE(b.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitY(), &t));
  EXPECT_NEAR(t, 4.0, 1e-12);
  EXPECT_FALSE(b.Intersect(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitY()));  // behind
  EXPECT_FALSE(b.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 1).normalized()));
  EXPECT_TRUE(b.Intersect(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 1, 0.2).normalized()));
}

}  // namespace
}  // namespace skygraph::perception
