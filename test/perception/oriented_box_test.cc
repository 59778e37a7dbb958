// Oriented boxes on partial views and the extension of Fig. 2.
#include "perception/oriented_box.h"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The faces of a box (centre c, yaw, l x w, 0..h) that a sensor at the origin sees.
Points VisibleFaces(const Eigen::Vector2d& c, double yaw, double l, double w, double h, bool both = true) {
  const Eigen::Vector2d u(std::cos(yaw), std::sin(yaw)), v(-std::sin(yaw), std::cos(yaw));
  const double su = (-c).dot(u) >= 0 ? 1 : -1, sv = (-c).dot(v) >= 0 ? 1 : -1;
  Points p;
  for (double z = 0.3; z <= h; z += 0.2) {
    for (double t = -0.5 * l; t <= 0.5 * l; t += 0.05) {  // long face towards the sensor
      const Eigen::Vector2d q = c + u * t + v * sv * 0.5 * w;
      p.emplace_back(q.x(), q.y(), z);
    }
    if (!both) continue;
    for (double t = -0.5 * w; t <= 0.5 * w; t += 0.05) {  // end face towards the sensor
      const Eigen::Vector2d q = c + u * su * 0.5 * l + v * t;
      p.emplace_back(q.x(), q.y(), z);
    }
  }
  return p;
}

double YawDiff(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

std::vector<int> All(const Points& p) {
  std::vector<int> i(p.size());
  std::iota(i.begin(), i.end(), 0);
  return i;
}

TEST(OrientedBox, LShapeGivesYawCentreAndSize) {
  for (double yaw : {0.0, 0.3, -0.7, 1.2, 1.57}) {
    const Eigen::Vector2d c(12.0 * std::cos(yaw + 0.8), 12.0 * std::sin(yaw + 0.8));
    const Points p = VisibleFaces(c, yaw, 11.6, 2.5, 3.0);
    const OrientedBox b = FitOrientedBox(p, All(p), BoxFitOptions());
    EXPECT_LT(YawDiff(b.yaw_rad, yaw), 0.5 * kPi / 180) << yaw;
    EXPECT_NEAR(b.length_m, 11.6, 0.1);
    EXPECT_NEAR(b.width_m, 2.5, 0.1);
    EXPECT_LT((b.center_m.head<2>() - c).norm(), 0.1);
    EXPECT_NEAR(b.BottomZ(), 0.3, 1e-6);
    EXPECT_GT(b.yaw_rad, -kPi / 2);
    EXPECT_LE(b.yaw_rad, kPi / 2);
  }
}

TEST(OrientedBox, OneFaceGivesItsDirection) {
  const Points p = VisibleFaces(Eigen::Vector2d(2.0, -6.0), 0.2, 12.0, 2.5, 2.4, false);
  const OrientedBox b = FitOrientedBox(p, All(p), BoxFitOptions());
  EXPECT_LT(YawDiff(b.yaw_rad, 0.2), 0.5 * kPi / 180);
  EXPECT_LT(b.width_m, 0.05);
  EXPECT_NEAR(b.length_m, 12.0, 0.1);
}

// The side of a bus 3 m to the right, x from 5.5 to 16.5 (11 m seen), the
// lower 2.2 m above a road at -0.2.
OrientedBox SeenSide() {
  OrientedBox seen;
  seen.center_m = Eigen::Vector3d(11.0, -3.0, 1.2);
  seen.yaw_rad = 0.0;
  seen.length_m = 11.0;
  seen.width_m = 0.4;
  seen.height_m = 2.2;  // 0.1 .. 2.3
  return seen;
}

TEST(OrientedBox, ExtensionGrowsTowardsTheCutEndOnly) {
  const OrientedBox seen = SeenSide();
  CutExtents cut;
  cut.top = true;
  cut.end_max = true;  // the far end (x = 16.5) is hidden
  const OrientedBox e = ExtendBox(seen, BusSize(), Eigen::Vector3d::Zero(), -0.2, cut);
  EXPECT_NEAR(e.length_m, 12.8, 1e-12);
  EXPECT_NEAR(e.width_m, 2.5, 1e-12);
  EXPECT_NEAR(e.BottomZ(), -0.2, 1e-12);
  EXPECT_NEAR(e.TopZ(), 4.2, 1e-12);
  // The seen end (x = 5.5) stays, the box grows to x = 18.3; across, the
  // seen side (y = -2.8) stays and the box grows away from the sensor.
  EXPECT_NEAR(e.center_m.x() - 0.5 * e.length_m, 5.5, 1e-12);
  EXPECT_NEAR(e.center_m.x() + 0.5 * e.length_m, 18.3, 1e-12);
  EXPECT_NEAR(e.center_m.y() + 0.5 * e.width_m, -2.8, 1e-12);
  // The near end cut instead: the far end stays.
  cut.end_max = false;
  cut.end_min = true;
  const OrientedBox f = ExtendBox(seen, BusSize(), Eigen::Vector3d::Zero(), -0.2, cut);
  EXPECT_NEAR(f.center_m.x() + 0.5 * f.length_m, 16.5, 1e-12);
  EXPECT_NEAR(f.center_m.x() - 0.5 * f.length_m, 3.7, 1e-12);
  // Both cut: about the centre.
  cut.end_max = true;
  EXPECT_NEAR(ExtendBox(seen, BusSize(), Eigen::Vector3d::Zero(), -0.2, cut).center_m.x(), 11.0, 1e-12);
}

TEST(OrientedBox, ExtensionKeepsSeenEndsAndTop) {
  const OrientedBox seen = SeenSide();
  CutExtents cut;  // both ends seen, the top seen 0.3 m below the next beam
  cut.top_gap_m = 0.3;
  const OrientedBox e = ExtendBox(seen, BusSize(), Eigen::Vector3d::Zero(), -0.2, cut);
  EXPECT_NEAR(e.length_m, 11.0, 1e-12);  // a shorter bus stays as seen
  EXPECT_NEAR(e.center_m.x(), 11.0, 1e-12);
  EXPECT_NEAR(e.width_m, 2.5, 1e-12);
  EXPECT_NEAR(e.BottomZ(), -0.2, 1e-12);
  EXPECT_NEAR(e.TopZ(), 2.3 + 0.15, 1e-12);  // half-way to the next beam
  // A box larger than the bus is not shrunk.
  OrientedBox big = seen;
  big.length_m = 14.0;
  cut.end_max = true;
  EXPECT_NEAR(ExtendBox(big, BusSize(), Eigen::Vector3d::Zero(), -0.2, cut).length_m, 14.0, 1e-12);
  EXPECT_EQ(BoxFitOptions().Validate(), "");
  BusSize bad;
  bad.height_m = 0;
  EXPECT_NE(bad.Validate(), "");
}

TEST(OrientedBox, ExtensionOfAnEndFace) {
  // The rear face of a bus straight ahead: 2.5 m across (the box's length
  // axis, y), seen at x = 8; the bus goes on away from the sensor (+x).
  OrientedBox rear;
  rear.center_m = Eigen::Vector3d(8.0, 0.0, 2.0);
  rear.yaw_rad = kPi / 2;
  rear.length_m = 2.5;
  rear.width_m = 0.2;
  rear.height_m = 3.8;
  CutExtents cut;
  cut.end_face = true;
  cut.top = true;
  const OrientedBox e = ExtendBox(rear, BusSize(), Eigen::Vector3d::Zero(), 0.0, cut);
  EXPECT_NEAR(e.length_m, 2.5, 1e-12);   // across the bus
  EXPECT_NEAR(e.width_m, 12.8, 1e-12);  // along it
  EXPECT_NEAR(e.center_m.x() - 0.5 * e.width_m, 8.0 - 0.1, 1e-12);
}

TEST(OrientedBox, Corners) {
  OrientedBox b;
  b.center_m = Eigen::Vector3d(1, 2, 3);
  b.yaw_rad = kPi / 2;
  b.length_m = 4;
  b.width_m = 2;
  b.height_m = 2;
  const auto c = b.Corners();
  ASSERT_EQ(c.size(), 8u);
  EXPECT_NEAR(c[0].x(), 0.0, 1e-12);  // u = (0, 2), v = (-1, 0): u + v
  EXPECT_NEAR(c[0].y(), 4.0, 1e-12);
  EXPECT_NEAR(c[0].z(), 2.0, 1e-12);
  EXPECT_NEAR(c[4].z(), 4.0, 1e-12);
}

}  // namespace
}  // namespace skygraph::perception
