#include "apps/import/point_cloud2.h"

#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>

namespace skygraph::import {
namespace {

template <typename T>
void Store(std::vector<uint8_t>* buf, size_t at, T v, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  std::memcpy(buf->data() + at, b, sizeof(T));
}

TEST(PointCloud2, VelodyneLayoutWithPaddingBothEndians) {
  for (bool big : {false, true}) {
    CloudView c;
    c.width = 3;
    c.point_step = 32;
    c.row_step = 96;
    c.is_bigendian = big;
    c.fields = {{"x", 0, kFloat32, 1}, {"y", 4, kFloat32, 1}, {"z", 8, kFloat32, 1},
                {"intensity", 16, kFloat32, 1}, {"ring", 20, kUint16, 1}, {"time", 24, kFloat32, 1}};
    std::vector<uint8_t> data(96, 0xAB);  // padding bytes are garbage
    const float xs[3] = {1.5f, std::numeric_limits<float>::quiet_NaN(), -3.25f};
    for (int i = 0; i < 3; ++i) {
      Store<float>(&data, i * 32 + 0, xs[i], big);
      Store<float>(&data, i * 32 + 4, 10.0f + i, big);
      Store<float>(&data, i * 32 + 8, -1.0f * i, big);
      Store<float>(&data, i * 32 + 16, 100.0f + i, big);
      Store<uint16_t>(&data, i * 32 + 20, static_cast<uint16_t>(31 - i), big);
      Store<float>(&data, i * 32 + 24, 0.001f * i, big);
    }
    c.data = data.data();
    c.data_size = data.size();
    auto r = ConvertPointCloud2(c);
    ASSERT_TRUE(r.ok()) << r.message();
    const perception::Scan& s = r->scan;
    ASSERT_EQ(s.points.size(), 2u);
    EXPECT_EQ(s.nonfinite_dropped, 1u);
    EXPECT_EQ(r->points_in_message, 3u);
    EXPECT_EQ(s.points[1].x(), -3.25f);
    EXPECT_EQ(s.points[1].y(), 12.0f);
    EXPECT_EQ(s.points[1].z(), -2.0f);
    EXPECT_EQ(s.intensity[1], 102.0f);
    EXPECT_EQ(s.ring[0], 31);
    EXPECT_EQ(s.ring[1], 29);
    EXPECT_EQ(r->time_field, "time");
    ASSERT_EQ(r->point_time_s.size(), 2u);
    EXPECT_DOUBLE_EQ(r->point_time_s[1], static_cast<double>(0.002f));
  }
}

TEST(PointCloud2, OrganizedFloat64AndOusterNanoseconds) {
  CloudView c;
  c.height = 2;
  c.width = 2;
  c.point_step = 40;
  c.row_step = 2 * 40 + 8;  // padded rows
  c.fields = {{"x", 0, kFloat64, 1}, {"y", 8, kFloat64, 1}, {"z", 16, kFloat64, 1},
              {"t", 24, kUint32, 1}, {"intensity", 28, kUint16, 1}, {"ring", 30, kUint8, 1}};
  std::vector<uint8_t> data(2 * c.row_step, 0);
  for (int row = 0; row < 2; ++row) {
    for (int col = 0; col < 2; ++col) {
      const size_t at = row * c.row_step + col * 40;
      Store<double>(&data, at, row * 10.0 + col, false);
      Store<double>(&data, at + 8, 0.5, false);
      Store<double>(&data, at + 16, -0.5, false);
      Store<uint32_t>(&data, at + 24, 1000000u * (row * 2 + col), false);
      Store<uint16_t>(&data, at + 28, 300, false);
      data[at + 30] = static_cast<uint8_t>(row);
    }
  }
  c.data = data.data();
  c.data_size = data.size() - 8;  // the last row's padding may be missing
  auto r = ConvertPointCloud2(c);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->scan.points.size(), 4u);
  EXPECT_EQ(r->scan.points[2].x(), 10.0f);  // row 1, column 0
  EXPECT_EQ(r->scan.ring[2], 1);
  EXPECT_EQ(r->scan.intensity[3], 300.0f);
  EXPECT_EQ(r->time_field, "t");
  EXPECT_DOUBLE_EQ(r->point_time_s[3], 0.003);
}

TEST(PointCloud2, MalformedLayoutsAreErrors) {
  CloudView c;
  c.width = 10;
  c.point_step = 16;
  c.row_step = 160;
  c.fields = {{"x", 0, kFloat32, 1}, {"y", 4, kFloat32, 1}, {"z", 8, kFloat32, 1}};
  std::vector<uint8_t> data(150, 0);
  c.data = data.data();
  c.data_size = data.size();
  auto shortd = ConvertPointCloud2(c);
  ASSERT_FALSE(shortd.ok());
  EXPECT_NE(shortd.message().find("data has 150 bytes"), std::string::npos) << shortd.message();
  EXPECT_NE(shortd.message().find("needs 160"), std::string::npos) << shortd.message();

  data.resize(160);
  c.data = data.data();
  c.data_size = data.size();
  CloudView no_z = c;
  no_z.fields.pop_back();
  EXPECT_NE(ConvertPointCloud2(no_z).message().find("no field 'z'"), std::string::npos);
  CloudView outside = c;
  outside.fields.push_back({"intensity", 14, kFloat32, 1});
  EXPECT_NE(ConvertPointCloud2(outside).message().find("does not fit in point_step"), std::string::npos);
  CloudView bad_type = c;
  bad_type.fields[0].datatype = 9;
  EXPECT_NE(ConvertPointCloud2(bad_type).message().find("unknown datatype 9"), std::string::npos);
  CloudView float_ring = c;
  float_ring.point_step = 16;
  float_ring.fields.push_back({"ring", 12, kFloat32, 1});
  EXPECT_NE(ConvertPointCloud2(float_ring).message().find("expected an integer type"), std::string::npos);
  CloudView int_time = c;
  int_time.fields.push_back({"time", 12, kUint32, 1});
  EXPECT_NE(ConvertPointCloud2(int_time).message().find("float32/float64 seconds"), std::string::npos);
  CloudView short_rows = c;
  short_rows.height = 2;
  short_rows.width = 5;
  short_rows.row_step = 40;  // < width * point_step
  EXPECT_NE(ConvertPointCloud2(short_rows).message().find("row_step 40"), std::string::npos);
  EXPECT_TRUE(ConvertPointCloud2(c).ok());
}

}  // namespace
}  // namespace skygraph::import
