#include "perception/rig.h"

#include <cmath>
#include <limits>

#include <Eigen/Geometry>

namespace skygraph::perception {

Eigen::Matrix3d RotationEnuFromLidar(const RigAttitude& a) {
  constexpr double kHalfPi = 1.57079632679489661923;
  return (Eigen::AngleAxisd(kHalfPi - a.heading_rad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(-a.pitch_rad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.roll_rad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

bool Box3::Intersect(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double* t_enter) const {
  // Slab test in the box's own axes.
  const Eigen::Vector3d o = axes.transpose() * (origin - center_m);
  const Eigen::Vector3d d = axes.transpose() * dir;
  double t0 = 0.0, t1 = std::numeric_limits<double>::max();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12) {
      if (std::abs(o[i]) > half_extent_m[i]) return false;
      continue;
    }
    double ta = (-half_extent_m[i] - o[i]) / d[i], tb = (half_extent_m[i] - o[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  if (t_enter != nullptr) *t_enter = t0;
  return true;
}

std::vector<Eigen::Vector3d> Box3::Corners() const {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d s((k & 1) ? 1 : -1, (k & 2) ? 1 : -1, (k & 4) ? 1 : -1);
    out.push_back(center_m + axes * s.cwiseProduct(half_extent_m));
  }
  return out;
}

Box3 BoxToEnu(const OrientedBox& b, const Eigen::Vector3d& antenna_in_lidar_m, const Eigen::Matrix3d& R_enu_lidar) {
  Box3 out;
  out.center_m = R_enu_lidar * (b.center_m - antenna_in_lidar_m);
  Eigen::Matrix3d axes_lidar;
  axes_lidar.col(0) << std::cos(b.yaw_rad), std::sin(b.yaw_rad), 0.0;
  axes_lidar.col(1) << -std::sin(b.yaw_rad), std::cos(b.yaw_rad), 0.0;
  axes_lidar.col(2) << 0.0, 0.0, 1.0;
  out.axes = R_enu_lidar * axes_lidar;
  out.half_extent_m = 0.5 * Eigen::Vector3d(b.length_m, b.width_m, b.height_m);
  return out;
}

OrientedBox BoxFromEnu(const Box3& b, const Eigen::Vector3d& antenna_in_lidar_m, const Eigen::Matrix3d& R_enu_lidar) {
  constexpr double kPi = 3.14159265358979323846;
  OrientedBox out;
  out.center_m = R_enu_lidar.transpose() * b.center_m + antenna_in_lidar_m;
  const Eigen::Vector3d u = R_enu_lidar.transpose() * b.axes.col(0);
  double yaw = std::atan2(u.y(), u.x());
  if (yaw > 0.5 * kPi) yaw -= kPi;
  if (yaw <= -0.5 * kPi) yaw += kPi;
  out.yaw_rad = yaw;
  out.length_m = 2.0 * b.half_extent_m.x();
  out.width_m = 2.0 * b.half_extent_m.y();
  out.height_m = 2.0 * b.half_extent_m.z();
  return out;
}

}  // namespace skygraph::perception
