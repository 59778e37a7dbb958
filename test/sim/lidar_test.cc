// The LiDAR model (apps/sim/lidar.h): the 2.5-D column cast returns exactly
// what a brute-force 3-D ray cast of every beam returns; a point's time is
// that of its column's azimuth in the turn; a static wall seen from a moving
// car is smeared by v * dt in the raw scan and straight again after ideal
// deskewing with the known motion; silhouettes and visible counts of
// vehicles follow occlusion; the returns of the rig's own car are exactly
// those inside rig.flags' ego box; a scene where nothing moves gives the
// same scan with and without distortion.
#include "apps/sim/lidar.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "core/constants.h"

namespace skygraph::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A straight street to the east with buildings, traffic, pedestrians and poles.
ScenarioOptions Street() {
  ScenarioOptions o;
  o.route = {{-200.0, 0.0}, {400.0, 0.0}};
  o.rig_along_m = 200.0;
  o.rig_lateral_m = 2.0;
  o.duration_s = 5.0;
  o.buildings_left.enabled = true;
  o.buildings_left.facade_m = 14.0;
  o.buildings_left.min_height_m = 10.0;
  o.buildings_left.max_height_m = 40.0;
  o.buildings_left.gap_m = 6.0;
  o.buildings_right = o.buildings_left;
  o.buildings_right.facade_m = 12.0;
  o.vehicles.push_back(VehicleSpec{VehicleType::kBus, 204.0, 5.9, 0.0, {}, 0});
  o.vehicles.push_back(VehicleSpec{VehicleType::kTruck, 225.0, -3.0, 0.0, {}, 0});
  o.vehicles.push_back(VehicleSpec{VehicleType::kCar, 180.0, 2.0, 0.0, {}, 0});
  o.vehicles.push_back(VehicleSpec{VehicleType::kVan, 185.0, -6.0, 0.0, {}, 0});
  o.pedestrians.push_back(PointSpec{198.0, 4.0, 0});
  o.pedestrians.push_back(PointSpec{210.0, -9.0, 0});
  o.poles.push_back(PointSpec{206.0, 4.2, 0});
  o.poles.push_back(PointSpec{190.0, -10.0, 0});
  o.lidar_azimuth_step_deg = 1.0;
  o.lidar_noise_m = 0.0;
  return o;
}

TEST(Lidar, ColumnCastEqualsBruteForceRayCast) {
  for (const bool moving_traffic : {false, true}) {
    ScenarioOptions o = Street();
    if (moving_traffic) o.vehicles[0].speed_mps = 7.0;  // the bus drives: the scanner's moving pass
    LidarOptions lo = LidarOptionsOf(o);
    lo.distortion = false;  // frozen at t: the reference casts one snapshot
    const Scene scene(o);
    LidarScanner scanner(scene, lo);
    const double t = 0.6;
    const LidarReturns& r = scanner.Scan(t);
    const SceneSnapshot snap = scene.At(t);
    const RigState rig = scene.Rig(t);
    size_t k = 0;
    int mismatches = 0;
    for (int c = 0; c < lo.Columns(); ++c) {
      const double az = lo.ColumnAzimuth_rad(c);
      for (int b = 0; b < kHdl32Beams; ++b) {
        const double el = Hdl32BeamElevation_rad(b);
        const Eigen::Vector3d d_lidar(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        // The reference: every box and cylinder tested in 3-D (SceneSnapshot::Cast3d).
        const auto hit = snap.Cast3d(rig.lidar_enu_m, rig.R_enu_lidar * d_lidar, lo.max_range_m, lo.min_range_m);
        if (!hit) continue;
        const SceneSnapshot::Hit& ref = *hit;
        ASSERT_LT(k, r.range_m.size());
        const bool same = std::abs(r.range_m[k] - ref.range_m) < 1e-3 && r.kind[k] == ref.kind && r.id[k] == ref.id &&
                          r.ring[k] == b && (r.dir_lidar[k].cast<double>() - d_lidar).norm() < 1e-6;
        mismatches += !same;
        EXPECT_TRUE(same) << "column " << c << " beam " << b << ": scanner " << r.range_m[k] << " m on "
                          << ObjectKindName(r.kind[k]) << " " << r.id[k] << ", reference " << ref.range_m << " m on "
                          << ObjectKindName(ref.kind) << " " << ref.id;
        ++k;
        if (mismatches > 5) return;
      }
    }
    EXPECT_EQ(k, r.range_m.size());
    // Every kind of surface is in the scan.
    for (ObjectKind kind : {ObjectKind::kGround, ObjectKind::kBuilding, ObjectKind::kBus, ObjectKind::kTruck,
                            ObjectKind::kCar, ObjectKind::kVan, ObjectKind::kPedestrian, ObjectKind::kPole}) {
      EXPECT_NE(std::find(r.kind.begin(), r.kind.end(), kind), r.kind.end()) << ObjectKindName(kind);
    }
  }
}

TEST(Lidar, PointTimeFollowsItsAzimuth) {
  for (const bool clockwise : {true, false}) {
    ScenarioOptions o = Street();
    o.rig_speed_mps = 8.0;
    o.lidar_clockwise = clockwise;
    o.lidar_scan_start_azimuth_deg = 37.0;
    o.lidar_azimuth_step_deg = 0.4;
    const Scene scene(o);
    LidarScanner scanner(scene, LidarOptionsOf(o));
    const LidarReturns& r = scanner.Scan(1.0);
    ASSERT_GT(r.range_m.size(), 10000u);
    double max_error_s = 0.0, t_min = kInf, t_max = -kInf;
    for (size_t i = 0; i < r.range_m.size(); ++i) {
      const double az = std::atan2(r.dir_lidar[i].y(), r.dir_lidar[i].x()) * kRadToDeg;
      double turned = clockwise ? 37.0 - az : az - 37.0;  // degrees turned since the start of the turn
      turned = std::fmod(turned + 720.0, 360.0);
      if (turned > 359.9) turned -= 360.0;                 // the start column itself
      const double expected = (turned / 360.0 - 0.5) / o.lidar_rate_hz;
      max_error_s = std::max(max_error_s, std::abs(r.time_s[i] - expected));
      t_min = std::min<double>(t_min, r.time_s[i]);
      t_max = std::max<double>(t_max, r.time_s[i]);
    }
    EXPECT_LT(max_error_s, 1e-6) << (clockwise ? "cw" : "ccw");
    EXPECT_NEAR(t_min, -0.05, 1e-3);  // the turn spans the scan time +-50 ms
    EXPECT_NEAR(t_max, 0.05, 1e-3);
  }
}

TEST(Lidar, StaticWallFromAMovingCarIsSmearedAndStraightAfterDeskewing) {
  // A parked box truck 25 m ahead in the lane: its rear face is a wall
  // across the car's path; the car drives at 10 m/s towards it.
  ScenarioOptions o;
  o.route = {{0.0, 0.0}, {500.0, 0.0}};
  o.rig_along_m = 100.0;
  o.rig_speed_mps = 10.0;
  o.duration_s = 3.0;
  o.lidar_azimuth_step_deg = 0.2;
  o.lidar_noise_m = 0.0;
  o.lidar_scan_start_azimuth_deg = 0.0;  // the seam straight ahead: the wall's two halves are 0.1 s apart
  o.vehicles.push_back(VehicleSpec{VehicleType::kTruck, 148.75, 0.0, 0.0, {}, 0});  // rear face at along 145
  ASSERT_EQ(o.Validate(), "");
  const Scene scene(o);
  LidarScanner scanner(scene, LidarOptionsOf(o));
  const double t_mid = 2.0;
  const RigState mid = scene.Rig(t_mid);
  ASSERT_NEAR(mid.speed_mps, 10.0, 1e-9);  // cruising
  const double wall_x = 145.0 - mid.lidar_enu_m.x();  // the wall's face in the LiDAR frame at the scan time
  const LidarReturns& r = scanner.Scan(t_mid);
  double raw_min = kInf, raw_max = -kInf, deskewed_max_error = 0.0, model_max_error = 0.0;
  double left_x = 0.0, right_x = 0.0;  // mean x just left (end of the turn) and just right (start) of the seam
  int left = 0, right = 0, wall = 0;
  for (size_t i = 0; i < r.range_m.size(); ++i) {
    if (r.kind[i] != ObjectKind::kTruck) continue;
    const Eigen::Vector3f p = r.range_m[i] * r.dir_lidar[i];
    ++wall;
    raw_min = std::min<double>(raw_min, p.x());
    raw_max = std::max<double>(raw_max, p.x());
    // The car moved v t since the scan time: the wall is v t nearer.
    model_max_error = std::max(model_max_error, std::abs(p.x() - (wall_x - 10.0 * r.time_s[i])));
    // Ideal deskewing: into the LiDAR frame at the scan time with the known motion.
    deskewed_max_error = std::max(deskewed_max_error, std::abs(p.x() + 10.0 * r.time_s[i] - wall_x));
    const double az_deg = std::atan2(p.y(), p.x()) * kRadToDeg;
    if (az_deg > 0.0 && az_deg < 5.0) left_x += p.x(), ++left;
    if (az_deg < 0.0 && az_deg > -5.0) right_x += p.x(), ++right;
  }
  ASSERT_GT(wall, 100);
  ASSERT_GT(left, 10);
  ASSERT_GT(right, 10);
  std::cout << "wall_raw_spread_m: " << raw_max - raw_min << "\nwall_deskewed_max_error_m: " << deskewed_max_error
            << "\n";
  EXPECT_NEAR(raw_max - raw_min, 10.0 * 0.1, 0.02);                  // smeared by v * (one turn)
  EXPECT_NEAR(right_x / right - left_x / left, 10.0 * 0.1, 0.02);    // the step at the seam
  EXPECT_LT(model_max_error, 1e-3);
  EXPECT_LT(deskewed_max_error, 1e-3);                               // straight again
}

TEST(Lidar, SilhouetteAndVisiblePointsFollowOcclusion) {
  ScenarioOptions o = Street();
  o.buildings_left.enabled = false;
  o.buildings_right.enabled = false;
  o.vehicles.resize(1);  // the bus alone, its near face 2.65 m from the LiDAR
  o.pedestrians.clear();
  o.poles.clear();
  {
    const Scene scene(o);
    LidarScanner scanner(scene, LidarOptionsOf(o));
    const LidarReturns& r = scanner.Scan(0.0);
    ASSERT_EQ(r.vehicle_points.size(), 1u);
    EXPECT_GT(r.vehicle_points[0], 300);
    EXPECT_EQ(r.vehicle_points[0], r.vehicle_silhouette[0]);  // nothing hides it
  }
  o.pedestrians.push_back(PointSpec{204.0, 3.6, 0});  // between the sensor and the bus
  o.poles.push_back(PointSpec{200.0, 3.8, 0});
  const Scene scene(o);
  LidarScanner scanner(scene, LidarOptionsOf(o));
  const LidarReturns& r = scanner.Scan(0.0);
  int on_bus = 0;
  for (ObjectKind k : r.kind) on_bus += k == ObjectKind::kBus;
  EXPECT_EQ(on_bus, r.vehicle_points[0]);
  EXPECT_LT(r.vehicle_points[0], r.vehicle_silhouette[0]);
  const double hidden = 1.0 - static_cast<double>(r.vehicle_points[0]) / r.vehicle_silhouette[0];
  EXPECT_GT(hidden, 0.03);
  EXPECT_LT(hidden, 0.5);
}

TEST(Lidar, TheRigsOwnCarIsExactlyWhatTheEgoBoxHolds) {
  for (const double mount_x : {0.0, 2.45}) {  // on the roof, on the front bumper
    ScenarioOptions o = Street();
    o.lidar_mount_x_m = mount_x;
    o.lidar_height_m = mount_x > 0.0 ? 0.9 : 1.95;
    o.rig_speed_mps = 6.0;
    const Scene scene(o);
    const auto box = scene.EgoBoxInLidar(0.1);
    ASSERT_TRUE(box.has_value());
    LidarScanner scanner(scene, LidarOptionsOf(o));
    const LidarReturns& r = scanner.Scan(1.0);
    int ego = 0, others_inside = 0;
    for (size_t i = 0; i < r.range_m.size(); ++i) {
      const Eigen::Vector3d p = (r.range_m[i] * r.dir_lidar[i]).cast<double>();
      const bool inside = (p.array() >= box->first.array()).all() && (p.array() <= box->second.array()).all();
      if (r.kind[i] == ObjectKind::kEgoCar) {
        ++ego;
        EXPECT_TRUE(inside) << p.transpose();
      } else {
        others_inside += inside;
      }
    }
    // On the roof the LiDAR sees the back of the roof beyond its 1 m blind
    // radius; on the bumper the car's front is within it and its sides face away.
    if (mount_x == 0.0) {
      EXPECT_GT(ego, 100);
    }
    EXPECT_EQ(others_inside, 0) << "mount " << mount_x;
  }
}

TEST(Lidar, NothingMovesSameScanWithAndWithoutDistortion) {
  ScenarioOptions o = Street();
  const Scene scene(o);
  LidarOptions lo = LidarOptionsOf(o);
  LidarScanner raw(scene, lo);
  lo.distortion = false;
  LidarScanner frozen(scene, lo);
  const LidarReturns& a = raw.Scan(0.3);
  const LidarReturns& b = frozen.Scan(0.3);
  ASSERT_EQ(a.range_m.size(), b.range_m.size());
  EXPECT_EQ(a.range_m, b.range_m);
  EXPECT_EQ(a.id, b.id);
  EXPECT_NE(a.time_s, b.time_s);  // a raw scan still says when each column was fired
  for (float t : b.time_s) EXPECT_EQ(t, 0.0f);
  // Cast once: the next scan is the same.
  const std::vector<float> first = a.range_m;
  EXPECT_EQ(raw.Scan(2.0).range_m, first);
}

TEST(Lidar, NoisyScanCarriesRingAndTime) {
  const ScenarioOptions o = Street();
  const Scene scene(o);
  LidarScanner scanner(scene, LidarOptionsOf(o));
  const LidarReturns& r = scanner.Scan(0.0);
  Rng rng(1, 2);
  perception::Scan with;
  NoisyScan(r, 0.02, true, &rng, &with);
  ASSERT_EQ(with.points.size(), r.range_m.size());
  EXPECT_EQ(with.ring, r.ring);
  EXPECT_EQ(with.time_s, r.time_s);
  double max_noise = 0.0;
  for (size_t i = 0; i < with.points.size(); ++i) max_noise = std::max<double>(max_noise, std::abs(with.points[i].norm() - r.range_m[i]));
  EXPECT_GT(max_noise, 0.02);
  EXPECT_LT(max_noise, 0.2);
  perception::Scan without = with;
  NoisyScan(r, 0.02, false, &rng, &without);
  EXPECT_TRUE(without.time_s.empty());
  EXPECT_EQ(without.ring.size(), r.range_m.size());
}

}  // namespace
}  // namespace skygraph::sim
