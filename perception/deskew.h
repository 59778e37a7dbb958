// Deskewing a raw scan (issue 8, "moving scenes"): a spinning LiDAR
// measures each point at its own time, in the sensor's frame of that time,
// so a scan taken from a moving car is smeared by the car's motion during
// the turn (1 m at 10 m/s and 10 Hz). Each point is brought into the LiDAR
// frame of one reference time:
//
//   p_ref = Exp(w dt) p + v dt,   dt = t_point - t_ref
//
// with v the LiDAR's velocity and w its angular rate, both constant over the
// turn and expressed in the LiDAR frame at t_ref (v from the GNSS solution,
// w from pose.csv or the course of the velocity; apps/lidar_nlos.h).
//
// A point's time is the PCD's `time` field when the scan has one, else
// follows from its azimuth and the rig's turn (rig.flags --lidar_rate_hz,
// --lidar_rotation, --lidar_scan_start_azimuth_deg; docs/log_format.md):
// a turn starting at azimuth A and taking 1/rate seconds puts the point at
// fraction f = wrap(az - A) / 2 pi of the turn (ccw; wrap(A - az) for cw),
// i.e. (f - 1/2) / rate seconds from the scan's time (the middle of the turn).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "perception/point_cloud.h"

namespace skygraph::perception {

// The LiDAR's turn (rig.flags).
struct LidarTurn {
  double rate_hz = 10.0;           // turns per second
  bool ccw = true;                 // the azimuth atan2(y, x) grows with time
  double start_azimuth_rad = 0.0;  // where a turn starts, atan2(y, x)
  std::string Validate() const;
};

// Per-point time from the azimuth, seconds relative to the scan's time.
void PointTimesFromAzimuth(const Points& points, const LidarTurn& turn, std::vector<float>* time_s);

// The LiDAR's motion over one turn, in its frame at the reference time.
struct ScanMotion {
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();      // of the LiDAR's origin, m/s
  Eigen::Vector3d angular_rate_radps = Eigen::Vector3d::Zero();  // rad/s about x (roll), y, z (yaw, ccw from above)
  bool IsZero() const { return velocity_mps.isZero() && angular_rate_radps.isZero(); }
};

// *out = every point in the LiDAR frame at scan time + ref_offset_s
// (time_s: per point, seconds from the scan time). out may not alias raw.
void Deskew(const Points& raw, const std::vector<float>& time_s, const ScanMotion& motion, double ref_offset_s,
            Points* out);

}  // namespace skygraph::perception
