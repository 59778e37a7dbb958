#include "apps/import/point_cloud2.h"

#include <cmath>
#include <cstring>

namespace skygraph::import {
namespace {

int TypeSize(uint8_t t) {
  switch (t) {
    case kInt8: case kUint8: return 1;
    case kInt16: case kUint16: return 2;
    case kInt32: case kUint32: case kFloat32: return 4;
    case kFloat64: return 8;
    default: return 0;
  }
}

bool IsInteger(uint8_t t) { return t != kFloat32 && t != kFloat64; }

// One field of one point, as a double, in the message's byte order.
class FieldReader {
 public:
  FieldReader(const CloudField* f, bool big_endian) : f_(f), swap_(big_endian) {}
  bool present() const { return f_ != nullptr; }
  double operator()(const uint8_t* point) const {
    uint8_t b[8];
    const int n = TypeSize(f_->datatype);
    std::memcpy(b, point + f_->offset, n);
    if (swap_) {
      for (int i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    }
    switch (f_->datatype) {
      case kInt8: return static_cast<int8_t>(b[0]);
      case kUint8: return b[0];
      case kInt16: return Get<int16_t>(b);
      case kUint16: return Get<uint16_t>(b);
      case kInt32: return Get<int32_t>(b);
      case kUint32: return Get<uint32_t>(b);
      case kFloat32: return Get<float>(b);
      default: return Get<double>(b);
    }
  }

 private:
  template <typename T>
  static double Get(const uint8_t* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return static_cast<double>(v);
  }
  const CloudField* f_;
  bool swap_;
};

const char* TypeName(uint8_t t) {
  static const char* names[] = {"?", "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  return t <= 8 ? names[t] : "?";
}

}  // namespace

Result<ConvertedCloud> ConvertPointCloud2(const CloudView& c) {
  using R = Result<ConvertedCloud>;
  const uint64_t n_points = static_cast<uint64_t>(c.width) * c.height;
  if (c.point_step == 0 && n_points > 0) return R::Error("point_step is 0");
  if (c.height > 1 || c.row_step != 0) {
    if (static_cast<uint64_t>(c.row_step) < static_cast<uint64_t>(c.width) * c.point_step) {
      return R::Error("row_step " + std::to_string(c.row_step) + " < width " + std::to_string(c.width) +
                      " * point_step " + std::to_string(c.point_step));
    }
  }
  const uint64_t row_bytes = c.height > 1 ? c.row_step : static_cast<uint64_t>(c.width) * c.point_step;
  const uint64_t needed = n_points == 0 ? 0 : (c.height - 1) * row_bytes + static_cast<uint64_t>(c.width) * c.point_step;
  if (c.data_size < needed) {
    return R::Error("data has " + std::to_string(c.data_size) + " bytes, width " + std::to_string(c.width) +
                    " x height " + std::to_string(c.height) + " x point_step " + std::to_string(c.point_step) +
                    " (row_step " + std::to_string(c.row_step) + ") needs " + std::to_string(needed));
  }
  auto find = [&](const std::string& name) -> const CloudField* {
    for (const CloudField& f : c.fields) {
      if (f.name == name) return &f;
    }
    return nullptr;
  };
  for (const CloudField& f : c.fields) {
    const int size = TypeSize(f.datatype);
    if (size == 0) return R::Error("field '" + f.name + "' has unknown datatype " + std::to_string(f.datatype));
    if (static_cast<uint64_t>(f.offset) + static_cast<uint64_t>(size) * std::max<uint32_t>(f.count, 1) > c.point_step) {
      return R::Error("field '" + f.name + "' (offset " + std::to_string(f.offset) + ", " + TypeName(f.datatype) +
                      " x " + std::to_string(f.count) + ") does not fit in point_step " + std::to_string(c.point_step));
    }
  }
  for (const char* name : {"x", "y", "z"}) {
    if (find(name) == nullptr) return R::Error(std::string("no field '") + name + "' (fields x, y and z are required)");
  }
  const CloudField* ring = find("ring");
  if (ring != nullptr && !IsInteger(ring->datatype)) {
    return R::Error(std::string("field 'ring' has type ") + TypeName(ring->datatype) + ": expected an integer type");
  }
  ConvertedCloud out;
  const CloudField* time = find("time");
  double time_scale = 1.0;
  if (time != nullptr) {
    if (IsInteger(time->datatype)) {
      return R::Error(std::string("field 'time' has type ") + TypeName(time->datatype) +
                      ": expected float32/float64 seconds (Velodyne)");
    }
    out.time_field = "time";
  } else if ((time = find("t")) != nullptr) {
    if (!IsInteger(time->datatype)) {
      return R::Error(std::string("field 't' has type ") + TypeName(time->datatype) +
                      ": expected integer nanoseconds (Ouster)");
    }
    out.time_field = "t";
    time_scale = 1e-9;
  }
  const FieldReader rx(find("x"), c.is_bigendian), ry(find("y"), c.is_bigendian), rz(find("z"), c.is_bigendian);
  const FieldReader ri(find("intensity"), c.is_bigendian), rr(ring, c.is_bigendian), rt(time, c.is_bigendian);
  perception::Scan& scan = out.scan;
  out.points_in_message = n_points;
  scan.points.reserve(n_points);
  for (uint32_t row = 0; row < c.height; ++row) {
    const uint8_t* row_data = c.data + row * row_bytes;
    for (uint32_t col = 0; col < c.width; ++col) {
      const uint8_t* p = row_data + static_cast<uint64_t>(col) * c.point_step;
      const double x = rx(p), y = ry(p), z = rz(p);
      const double t = rt.present() ? rt(p) * time_scale : 0.0;
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || !std::isfinite(t)) {
        ++scan.nonfinite_dropped;
        continue;
      }
      scan.points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
      if (ri.present()) scan.intensity.push_back(static_cast<float>(ri(p)));
      if (rr.present()) {
        const double v = rr(p);
        if (v < 0 || v > 65535) return R::Error("ring " + std::to_string(v) + " outside 0..65535");
        scan.ring.push_back(static_cast<uint16_t>(v));
      }
      if (rt.present()) out.point_time_s.push_back(t);
    }
  }
  return out;
}

}  // namespace skygraph::import
