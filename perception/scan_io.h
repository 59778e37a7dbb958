// Reading one LiDAR scan (step 1 of the pipeline, docs/perception.md):
//   .pcd  PCL PCD v0.7, DATA ascii | binary | binary_compressed, fields x y z
//         (float32 or float64) and optionally intensity;
//   .bin  KITTI Velodyne layout: float32 x, y, z, intensity per point.
// Points with a non-finite coordinate (or a float64 one beyond float32) are dropped and counted; a file without
// any finite point, a truncated body or a bad header is an error naming the
// file (and the line for ascii PCD).
#pragma once

#include <string>

#include "core/status.h"
#include "perception/point_cloud.h"

namespace skygraph::perception {

Result<Scan> ReadScan(const std::string& path);
Result<Scan> ReadPcd(const std::string& path);
Result<Scan> ReadKittiBin(const std::string& path);

// Writes an ascii PCD v0.7 (x y z intensity); for tests, tools and synthetic logs.
Status WritePcdAscii(const std::string& path, const Points& points, const std::vector<float>& intensity = {});

// Writes a PCD v0.7 `binary` scan: fields x y z (float32), then intensity
// (float32), ring (uint16) and time (float32, seconds from the scan time) for
// each of scan's per-point vectors that is not empty. Every non-empty vector
// must have one value per point.
Status WritePcdBinary(const std::string& path, const Scan& scan);

// True when the path names a scan file this module reads (.pcd or .bin).
bool IsScanFile(const std::string& path);

}  // namespace skygraph::perception
