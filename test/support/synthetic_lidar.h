// Named synthetic fixture: a spinning LiDAR (the beams of a sensor model,
// a full turn at a fixed azimuth step) in a street made of axis-aligned
// boxes standing on a flat road, ray-cast exactly (nearest hit). Scenes
// are in the LiDAR frame (x forward, y left, z up, the sensor at the
// origin, the road at z = -lidar height). For the perception tests:
// truncation by the top beam, occluders in front, ends hidden, walls.
#pragma once

#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "perception/point_cloud.h"
#include "perception/sensor_model.h"

namespace skygraph::testing {

struct StreetBox {
  Eigen::Vector3d min_m, max_m;  // LiDAR frame
};

struct SyntheticStreet {
  double lidar_height_m = 1.9;
  std::vector<StreetBox> boxes;
  // A box of the given footprint standing on the road (bottom `clearance_m`
  // above it: 0.3 m for a bus on wheels, 0 for a wall), height above the road.
  void Add(double x0, double x1, double y0, double y1, double height_m, double clearance_m = 0.0) {
    boxes.push_back({Eigen::Vector3d(x0, y0, -lidar_height_m + clearance_m), Eigen::Vector3d(x1, y1, -lidar_height_m + height_m)});
  }
};

// Range along a unit ray from the origin to the box, +inf when it misses.
inline double RayBox(const Eigen::Vector3d& d, const StreetBox& b) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-12) {
      if (0.0 < b.min_m[k] || 0.0 > b.max_m[k]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = b.min_m[k] / d[k], tb = b.max_m[k] / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

// One turn: every beam of the model at every azimuth step; returns within
// [min_range_m, max_range_m]. ring (optional) gets each point's beam.
inline perception::Points CastStreet(const SyntheticStreet& street, const perception::SensorModel& model,
                                     double azimuth_step_deg = 0.2, std::vector<uint16_t>* ring = nullptr,
                                     double min_range_m = 1.0, double max_range_m = 70.0) {
  perception::Points out;
  if (ring != nullptr) ring->clear();
  const double kPi = 3.14159265358979323846;
  const int columns = static_cast<int>(std::lround(360.0 / azimuth_step_deg));
  for (int c = 0; c < columns; ++c) {
    const double az = 2.0 * kPi * c / columns;
    for (int b = 0; b < model.beams(); ++b) {
      const double el = model.beam_elevation_rad[b];
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      double r = d.z() < 0.0 ? street.lidar_height_m / -d.z() : std::numeric_limits<double>::infinity();
      for (const StreetBox& box : street.boxes) r = std::min(r, RayBox(d, box));
      if (!(r >= min_range_m && r <= max_range_m)) continue;
      out.push_back((r * d).cast<float>());
      if (ring != nullptr) ring->push_back(static_cast<uint16_t>(b));
    }
  }
  return out;
}

}  // namespace skygraph::testing
