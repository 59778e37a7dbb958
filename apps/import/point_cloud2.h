// A sensor_msgs/PointCloud2 in any layout -> one scan of the log
// (docs/skygraph_import.md "Point clouds"): fields found by name at their
// offsets, of any PointField datatype (int8..uint32, float32, float64),
// big- or little-endian, organized (height > 1, rows row_step apart) or not,
// with padding in point_step and row_step.
//   x y z      required, metres;
//   intensity  optional, any numeric type, kept as float32;
//   ring       optional, any integer type (0..65535), the laser number;
//   time       optional, float32/float64 seconds from the first point of the
//              turn (velodyne_pointcloud);
//   t          optional, integer nanoseconds from the first point of the turn
//              (Ouster), used when there is no `time`.
// Points with a non-finite coordinate or time are dropped and counted.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"
#include "perception/point_cloud.h"

namespace skygraph::import {

// sensor_msgs/PointField datatypes.
enum PointFieldType : uint8_t {
  kInt8 = 1, kUint8 = 2, kInt16 = 3, kUint16 = 4, kInt32 = 5, kUint32 = 6, kFloat32 = 7, kFloat64 = 8,
};

struct CloudField {
  std::string name;
  uint32_t offset = 0;   // bytes from the start of a point
  uint8_t datatype = kFloat32;
  uint32_t count = 1;
};

// The layout of one PointCloud2 and a view of its data (not owned).
struct CloudView {
  uint32_t height = 1, width = 0;
  std::vector<CloudField> fields;
  bool is_bigendian = false;
  uint32_t point_step = 0;  // bytes
  uint32_t row_step = 0;    // bytes
  const uint8_t* data = nullptr;
  size_t data_size = 0;     // bytes
};

struct ConvertedCloud {
  perception::Scan scan;    // points, intensity, ring; time_s left empty (the importer sets it)
  std::string time_field;   // "time", "t" or "" (no per-point time)
  std::vector<double> point_time_s;  // per kept point: the time field in seconds, as the message gives it
  size_t points_in_message = 0;  // width * height
};

// Errors say what is wrong with the layout (the caller adds bag, topic and index).
Result<ConvertedCloud> ConvertPointCloud2(const CloudView& cloud);

}  // namespace skygraph::import
