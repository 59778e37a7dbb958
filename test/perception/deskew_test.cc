// Deskewing raw scans (perception/deskew.h): point times from the azimuth
// and the turn, and a wall seen from a moving, turning sensor, smeared in the
// raw scan and straight again after deskewing with the known motion.
#include "perception/deskew.h"

#include <cmath>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(Deskew, TimesFromTheAzimuth) {
  LidarTurn turn;  // 10 Hz, ccw, starting at azimuth 0
  EXPECT_EQ(turn.Validate(), "");
  std::vector<float> t;
  const Points p = {{1, 0.001f, 0}, {0, 1, 0}, {-1, 0, 0}, {0, -1, 0}, {1, -0.001f, 0}};
  PointTimesFromAzimuth(p, turn, &t);
  ASSERT_EQ(t.size(), 5u);
  EXPECT_NEAR(t[0], -0.05, 1e-4);   // the start of the turn: half a period before its middle
  EXPECT_NEAR(t[1], -0.025, 1e-6);
  EXPECT_NEAR(t[2], 0.0, 1e-6);     // the middle
  EXPECT_NEAR(t[3], 0.025, 1e-6);
  EXPECT_NEAR(t[4], 0.05, 1e-4);    // the end
  turn.ccw = false;                 // clockwise from azimuth 90 deg
  turn.start_azimuth_rad = 0.5 * kPi;
  turn.rate_hz = 20.0;
  PointTimesFromAzimuth(p, turn, &t);
  EXPECT_NEAR(t[0], -0.0125, 1e-4);  // azimuth 0: a quarter turn after the start
  EXPECT_NEAR(t[3], 0.0, 1e-6);      // -90 deg: half a turn
  EXPECT_NEAR(t[2], 0.0125, 1e-6);   // 180 deg: three quarters
  LidarTurn bad;
  bad.rate_hz = 0.0;
  EXPECT_NE(bad.Validate(), "");
}

// The sensor drives at 10 m/s along +x and turns left at 30 deg/s past a
// wall at y = 6 m. A raw point of the wall seen at time t is in the sensor's
// frame of t; deskewed to the middle of the turn, the wall is straight.
TEST(Deskew, WallFromAMovingCarIsStraightAgain) {
  const Eigen::Vector3d v(10.0, 0.0, 0.0), w(0.0, 0.0, 30.0 * kPi / 180.0);
  LidarTurn turn;
  Points raw;
  std::vector<float> times;
  for (double az = 0.2; az < kPi - 0.2; az += 0.002) {
    const double t = (az / (2 * kPi) - 0.5) / turn.rate_hz;  // ccw from 0: the wall is seen in the first half
    // Sensor pose at t (frame of t = 0): position v t, yaw w t.
    const Eigen::Matrix3d R = Eigen::AngleAxisd(w.z() * t, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d o = v * t;
    // The ray at azimuth az in the sensor's frame of t, hitting y = 6 in the frame of 0.
    const Eigen::Vector3d d = R * Eigen::Vector3d(std::cos(az), std::sin(az), 0.0);
    const double s = (6.0 - o.y()) / d.y();
    const Eigen::Vector3d hit = o + s * d;
    raw.push_back((R.transpose() * (hit - o)).cast<float>());
    times.push_back(static_cast<float>(t));
  }
  double raw_spread = 0.0;
  for (const Eigen::Vector3f& p : raw) raw_spread = std::max(raw_spread, std::abs(p.y() - 6.0));
  EXPECT_GT(raw_spread, 0.3);  // smeared by the motion during the turn
  Points out;
  ScanMotion m;
  m.velocity_mps = v;
  m.angular_rate_radps = w;
  Deskew(raw, times, m, 0.0, &out);
  ASSERT_EQ(out.size(), raw.size());
  for (const Eigen::Vector3f& p : out) EXPECT_NEAR(p.y(), 6.0, 0.01);
  // To another reference time: the wall as seen from where the sensor is 0.05 s later.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(w.z() * 0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  ScanMotion later = m;
  later.velocity_mps = R.transpose() * v;  // the velocity in the frame of the reference time
  Deskew(raw, times, later, 0.05, &out);
  for (const Eigen::Vector3f& p : out) {
    const Eigen::Vector3d back = R * p.cast<double>() + v * 0.05;  // into the frame of 0
    EXPECT_NEAR(back.y(), 6.0, 0.01);
  }
  EXPECT_TRUE(ScanMotion().IsZero());
  EXPECT_FALSE(m.IsZero());
}

}  // namespace
}  // namespace skygraph::perception
