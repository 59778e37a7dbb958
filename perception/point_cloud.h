// The point cloud type of perception/: a plain array of float32 points in
// the scan's own (LiDAR) frame, metres. PCL types appear only where PCL is
// called (the PCD reader and the reference clusterer).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace skygraph::perception {

using Points = std::vector<Eigen::Vector3f>;  // p_lidar, metres

// One scan as read from (or written to) a file. The optional per-point
// fields follow docs/log_format.md: `ring` is the laser (beam) number, `time`
// the point's time in seconds relative to the scan's time in lidar/index.csv
// (the middle of the turn; negative for the first half), so that a raw,
// motion-distorted scan can be deskewed.
struct Scan {
  std::string path;
  Points points;                 // finite points only
  std::vector<float> intensity;  // per point, empty when the file has none
  std::vector<uint16_t> ring;    // per point, empty when the file has no `ring` field
  std::vector<float> time_s;     // per point, seconds from the scan time, empty when the file has no `time` field
  size_t nonfinite_dropped = 0;  // points with a NaN or infinite coordinate (or time), removed
};

}  // namespace skygraph::perception
