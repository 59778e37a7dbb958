// Step 7: from the LiDAR frame into the local east-north-up frame centred at
// the GNSS antenna (../shared/docs/log_format.md, docs/perception.md "frames").
//
//   LiDAR frame = vehicle frame: x forward, y left, z up.
//   R_enu_lidar = Rz(pi/2 - heading) * Ry(-pitch) * Rx(roll)
//     heading: clockwise from north (0: x points north, 90 deg: east);
//     pitch:   positive nose up;  roll: positive right side down.
//   p_enu = R_enu_lidar * (p_lidar - antenna_in_lidar_m)
// so that the antenna is the origin and heights are measured from it.
#pragma once

#include <Eigen/Core>

#include "perception/oriented_box.h"

namespace skygraph::perception {

struct RigAttitude {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double heading_rad = 0.0;  // clockwise from north
};

Eigen::Matrix3d RotationEnuFromLidar(const RigAttitude& attitude);

// A box of any orientation (after roll and pitch a LiDAR-upright box is tilted in ENU).
struct Box3 {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  // columns: length, width, up axis, unit
  Eigen::Vector3d half_extent_m = Eigen::Vector3d::Zero();
  // Distance along the ray origin + t * dir (dir unit) where it enters the box;
  // returns false when it misses (or the box is behind).
  bool Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* t_enter = nullptr) const;
  std::vector<Eigen::Vector3d> Corners() const;
};

// T_enu_lidar applied to a box: the box in the antenna's ENU frame.
Box3 BoxToEnu(const OrientedBox& box_lidar, const Eigen::Vector3d& antenna_in_lidar_m, const Eigen::Matrix3d& R_enu_lidar);
// Its inverse: a box of the antenna's ENU frame back in the LiDAR frame (the
// yaw of its length axis projected on the LiDAR's x-y plane).
OrientedBox BoxFromEnu(const Box3& box_enu, const Eigen::Vector3d& antenna_in_lidar_m, const Eigen::Matrix3d& R_enu_lidar);

}  // namespace skygraph::perception
