// Scan readers: good files parse to known counts; truncated, garbled, NaN and
// empty files give clear errors.
#include "perception/scan_io.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "test/perception/real_scans.h"
#include "test/support/test_data.h"

namespace skygraph::perception {
namespace {

std::string TempPath(const std::string& name) {
  return std::string(::testing::TempDir()) + "/scan_io_" + std::to_string(::getpid()) + "_" + name;
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

const char* kHeader =
    "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\nWIDTH 3\n"
    "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n";

TEST(ScanIo, RealScansHaveTheirPointCounts) {
  for (const auto& s : skygraph::testing::RealScans()) {
    SKYGRAPH_REQUIRE_DATA(s.pcd);
    auto scan = ReadScan(skygraph::testing::SharedData(s.pcd));
    ASSERT_TRUE(scan.ok()) << scan.message();
    EXPECT_EQ(static_cast<int>(scan.value().points.size() + scan.value().nonfinite_dropped), s.points) << s.name;
    EXPECT_EQ(scan.value().intensity.size(), scan.value().points.size());
  }
}

TEST(ScanIo, AsciiRoundTrip) {
  const std::string path = TempPath("a.pcd");
  const Points pts = {{1.0f, 2.0f, 3.0f}, {-4.5f, 0.25f, -1.75f}};
  ASSERT_TRUE(WritePcdAscii(path, pts, {7.0f, 8.0f}).ok());
  auto scan = ReadScan(path);
  ASSERT_TRUE(scan.ok()) << scan.message();
  ASSERT_EQ(scan.value().points.size(), 2u);
  EXPECT_FLOAT_EQ(scan.value().points[1].x(), -4.5f);
  EXPECT_FLOAT_EQ(scan.value().points[1].z(), -1.75f);
  EXPECT_FLOAT_EQ(scan.value().intensity[1], 8.0f);
}

TEST(ScanIo, BinaryAndCompressedViaPcl) {
  pcl::PointCloud<pcl::PointXYZI> cloud;
  for (int i = 0; i < 100; ++i) {
    pcl::PointXYZI p;
    p.x = 0.1f * i;
    p.y = -0.2f * i;
    p.z = 1.0f;
    p.intensity = static_cast<float>(i);
    cloud.push_back(p);
  }
  cloud[5].x = std::numeric_limits<float>::quiet_NaN();
  for (bool compressed : {false, true}) {
    const std::string path = TempPath(compressed ? "c.pcd" : "b.pcd");
    pcl::PCDWriter writer;
    ASSERT_EQ(compressed ? writer.writeBinaryCompressed(path, cloud) : writer.writeBinary(path, cloud), 0);
    auto scan = ReadScan(path);
    ASSERT_TRUE(scan.ok()) << scan.message();
    EXPECT_EQ(scan.value().points.size(), 99u);
    EXPECT_EQ(scan.value().nonfinite_dropped, 1u);
    EXPECT_FLOAT_EQ(scan.value().points[50].y(), -0.2f * 51);
    EXPECT_FLOAT_EQ(scan.value().intensity[50], 51.0f);
  }
}

TEST(ScanIo, RingAndTimeFieldsRoundTripAndPclReadsOurBinary) {
  Scan scan;
  for (int i = 0; i < 50; ++i) {
    scan.points.emplace_back(0.5f * i, -0.25f * i, 0.01f * i);
    scan.intensity.push_back(static_cast<float>(2 * i));
    scan.ring.push_back(static_cast<uint16_t>(i % 32));
    scan.time_s.push_back(-0.05f + 0.002f * i);
  }
  const std::string path = TempPath("ring_time.pcd");
  ASSERT_TRUE(WritePcdBinary(path, scan).ok());
  auto back = ReadScan(path);
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->points.size(), 50u);
  ASSERT_EQ(back->ring.size(), 50u);
  ASSERT_EQ(back->time_s.size(), 50u);
  EXPECT_FLOAT_EQ(back->points[37].y(), -0.25f * 37);
  EXPECT_FLOAT_EQ(back->intensity[37], 74.0f);
  EXPECT_EQ(back->ring[37], 37 % 32);
  EXPECT_FLOAT_EQ(back->time_s[37], -0.05f + 0.002f * 37);
  // PCL's own reader takes the file: the header and the record layout are standard.
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  ASSERT_EQ(reader.read(path, blob), 0);
  EXPECT_EQ(blob.width * blob.height, 50u);
  ASSERT_EQ(blob.fields.size(), 6u);
  EXPECT_EQ(blob.fields[4].name, "ring");
  EXPECT_EQ(blob.fields[4].datatype, pcl::PCLPointField::UINT16);
  EXPECT_EQ(blob.fields[5].name, "time");
  EXPECT_EQ(blob.point_step, 22u);
  // Without the optional vectors only x y z is written.
  Scan plain;
  plain.points = scan.points;
  ASSERT_TRUE(WritePcdBinary(path, plain).ok());
  back = ReadScan(path);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_TRUE(back->intensity.empty());
  EXPECT_TRUE(back->ring.empty());
  EXPECT_TRUE(back->time_s.empty());
  // Mismatched sizes are refused.
  plain.time_s = {0.0f};
  EXPECT_FALSE(WritePcdBinary(path, plain).ok());
}

TEST(ScanIo, CompressedRingAndTimeFromPcl) {
  pcl::PointCloud<pcl::PointXYZI> xyzi;
  for (int i = 0; i < 64; ++i) {
    pcl::PointXYZI p;
    p.x = 1.0f + i;
    p.y = 2.0f;
    p.z = -1.0f;
    p.intensity = 3.0f;
    xyzi.push_back(p);
  }
  pcl::PCLPointCloud2 blob;
  pcl::toPCLPointCloud2(xyzi, blob);
  // Append ring (uint16) and time (float32) columns to the blob.
  const uint32_t old_step = blob.point_step;
  pcl::PCLPointField ring, time;
  ring.name = "ring";
  ring.offset = old_step;
  ring.datatype = pcl::PCLPointField::UINT16;
  ring.count = 1;
  time.name = "time";
  time.offset = old_step + 2;
  time.datatype = pcl::PCLPointField::FLOAT32;
  time.count = 1;
  blob.fields.push_back(ring);
  blob.fields.push_back(time);
  std::vector<uint8_t> data(64 * (old_step + 6));
  for (int i = 0; i < 64; ++i) {
    std::memcpy(&data[i * (old_step + 6)], &blob.data[i * old_step], old_step);
    const uint16_t r = static_cast<uint16_t>(31 - i % 32);
    const float t = 0.001f * i;
    std::memcpy(&data[i * (old_step + 6) + old_step], &r, 2);
    std::memcpy(&data[i * (old_step + 6) + old_step + 2], &t, 4);
  }
  blob.point_step = old_step + 6;
  blob.row_step = blob.point_step * blob.width;
  blob.data = data;
  const std::string path = TempPath("ring_time_c.pcd");
  pcl::PCDWriter writer;
  ASSERT_EQ(writer.writeBinaryCompressed(path, blob), 0);
  auto scan = ReadScan(path);
  ASSERT_TRUE(scan.ok()) << scan.message();
  ASSERT_EQ(scan->ring.size(), 64u);
  EXPECT_EQ(scan->ring[5], 26);
  EXPECT_FLOAT_EQ(scan->time_s[40], 0.040f);
  EXPECT_FLOAT_EQ(scan->points[40].x(), 41.0f);
}

TEST(ScanIo, BadRingAndNanTimeAreReported) {
  const std::string path = TempPath("bad_ring.pcd");
  const std::string header =
      "VERSION 0.7\nFIELDS x y z ring time\nSIZE 4 4 4 4 4\nTYPE F F F F F\nCOUNT 1 1 1 1 1\nWIDTH 3\n"
      "HEIGHT 1\nPOINTS 3\nDATA ascii\n";
  WriteText(path, header + "1 2 3 4 0.01\n1 2 3 5 nan\n1 2 3 -1 0.02\n");
  auto scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("bad_ring.pcd:12: ring -1 is not a beam number"), std::string::npos) << scan.message();
  WriteText(path, header + "1 2 3 4 0.01\n1 2 3 5 nan\n1 2 3 6 0.02\n");
  scan = ReadScan(path);
  ASSERT_TRUE(scan.ok()) << scan.message();
  EXPECT_EQ(scan->points.size(), 2u);
  EXPECT_EQ(scan->nonfinite_dropped, 1u);
  EXPECT_EQ(scan->ring[1], 6);
}

TEST(ScanIo, TruncatedBinaryIsAnError) {
  SKYGRAPH_REQUIRE_DATA(skygraph::testing::RealScans()[2].pcd);
  std::ifstream in(skygraph::testing::SharedData(skygraph::testing::RealScans()[2].pcd), std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string path = TempPath("t.pcd");
  WriteText(path, bytes.substr(0, bytes.size() / 2));
  auto scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("truncated"), std::string::npos) << scan.message();
  EXPECT_NE(scan.message().find(path), std::string::npos);
}

// A binary_compressed body that announces 0 compressed bytes for a
// non-empty cloud (fuzz_pcd: liblzf read its first control byte from a null
// buffer) is refused with a message, not handed to the decoder.
TEST(ScanIo, EmptyLzfBodyIsAnError) {
  const std::string path = TempPath("empty_lzf.pcd");
  std::string pcd =
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
      "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary_compressed\n";
  const uint32_t sizes[2] = {0, 24};
  pcd.append(reinterpret_cast<const char*>(sizes), sizeof(sizes));
  pcd.append(16, '\x01');
  WriteText(path, pcd);
  auto scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("no LZF data for 24 bytes"), std::string::npos) << scan.message();
  EXPECT_NE(scan.message().find(path), std::string::npos);
}

// Header combinations the binary decoder cannot read are refused before the
// body is touched (fuzz_pcd: TYPE F with SIZE 2 read 4 bytes past the body).
TEST(ScanIo, ImpossibleFieldLayoutsAreErrors) {
  const std::string path = TempPath("layout.pcd");
  const std::string tail = "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n" + std::string(64, '\0');
  for (const auto& [fields, message] : std::vector<std::pair<std::string, std::string>>{
           {"FIELDS x y z intensity\nSIZE 4 4 4 2\nTYPE F F F F\nCOUNT 1 1 1 1\n", "TYPE F needs SIZE 4 or 8"},
           {"FIELDS x y z\nSIZE 4 4 1\nTYPE F F F\nCOUNT 1 1 1\n", "TYPE F needs SIZE 4 or 8"},
           {"FIELDS x y z d\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 99999999999\n", "bad COUNT"}}) {
    WriteText(path, "VERSION 0.7\n" + fields + tail);
    auto scan = ReadScan(path);
    ASSERT_FALSE(scan.ok()) << fields;
    EXPECT_NE(scan.message().find(message), std::string::npos) << scan.message();
  }
  WriteText(path, "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nWIDTH 9223372036854775807\nHEIGHT 4\nDATA binary\n");
  EXPECT_NE(ReadScan(path).message().find("WIDTH x HEIGHT overflows"), std::string::npos);
}

TEST(ScanIo, AsciiErrorsNameTheLine) {
  const std::string path = TempPath("e.pcd");
  WriteText(path, std::string(kHeader) + "1 2 3 4\n1 2 x 4\n5 6 7 8\n");
  auto scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find(path + ":13:"), std::string::npos) << scan.message();
  WriteText(path, std::string(kHeader) + "1 2 3 4\n1 2 3\n");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find(":13: expected 4 numbers, found 3"), std::string::npos) << scan.message();
  WriteText(path, std::string(kHeader) + "1 2 3 4\n");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("truncated: header announces 3 points, file has 1"), std::string::npos) << scan.message();
  WriteText(path, "VERSION 0.7\nFIELDS x y\nBOGUS 1\n");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find(path + ":3: unknown PCD header entry 'BOGUS'"), std::string::npos) << scan.message();
}

// Lines are bounded (a file of zeros or random bytes is not read into
// memory): a header line or an ascii point line over 1 MiB is an error with
// its line; a long unknown key is quoted short.
TEST(ScanIo, OverlongLinesAreRefused) {
  const std::string path = TempPath("long.pcd");
  WriteText(path, std::string(3 << 20, '\0'));
  auto scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find(path + ":1: header line longer than 1048576 bytes"), std::string::npos) << scan.message();
  EXPECT_LT(scan.message().size(), 200u);
  WriteText(path, std::string(kHeader) + "1 2 3 4\n" + std::string(2 << 20, '1') + "\n1 2 3 4\n");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find(path + ":13: line longer than 1048576 bytes"), std::string::npos) << scan.message();
  WriteText(path, "VERSION 0.7\n" + std::string(5000, 'K') + " 1\n");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find(path + ":2: unknown PCD header entry '" + std::string(40, 'K') + "...'"),
            std::string::npos)
      << scan.message().substr(0, 300);
}

TEST(ScanIo, NanAndEmptyFiles) {
  const std::string path = TempPath("n.pcd");
  WriteText(path, std::string(kHeader) + "nan 2 3 4\n1 2 3 4\ninf 0 0 0\n");
  auto scan = ReadScan(path);
  ASSERT_TRUE(scan.ok()) << scan.message();
  EXPECT_EQ(scan.value().points.size(), 1u);
  EXPECT_EQ(scan.value().nonfinite_dropped, 2u);
  WriteText(path, std::string(kHeader) + "nan 2 3 4\nnan 2 3 4\nnan 0 0 0\n");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("no finite point (3 points"), std::string::npos) << scan.message();
  WriteText(path, "");
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("no DATA line"), std::string::npos) << scan.message();
  ASSERT_TRUE(WritePcdAscii(path, {}).ok());
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("empty scan (0 points)"), std::string::npos) << scan.message();
}

TEST(ScanIo, KittiBin) {
  const std::string path = TempPath("k.bin");
  const float data[] = {1, 2, 3, 0.5f, 4, 5, 6, 0.25f, NAN, 0, 0, 0};
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), sizeof(data));
  }
  auto scan = ReadScan(path);
  ASSERT_TRUE(scan.ok()) << scan.message();
  ASSERT_EQ(scan.value().points.size(), 2u);
  EXPECT_EQ(scan.value().nonfinite_dropped, 1u);
  EXPECT_FLOAT_EQ(scan.value().points[1].y(), 5.0f);
  EXPECT_FLOAT_EQ(scan.value().intensity[0], 0.5f);
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), 20);
  }
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("not a multiple of 16"), std::string::npos) << scan.message();
  { std::ofstream out(path, std::ios::binary); }
  scan = ReadScan(path);
  ASSERT_FALSE(scan.ok());
  EXPECT_NE(scan.message().find("empty scan"), std::string::npos) << scan.message();
  EXPECT_FALSE(ReadScan(TempPath("missing.pcd")).ok());
  EXPECT_NE(ReadScan("x.las").message().find("unknown scan format"), std::string::npos);
}


// A float64 coordinate beyond the float32 range of Scan is dropped and counted
// (fuzz_pcd: it became an infinite point).
TEST(ScanIo, Float64BeyondFloat32IsDroppedAndCounted) {
  const std::string path = TempPath("f64.pcd");
  const std::string header =
      "VERSION 0.7\nFIELDS x y z\nSIZE 8 8 8\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA binary\n";
  const double xyz[9] = {1.0, 2.0, 3.0, 1e300, 2.0, 3.0, 4.0, 5.0, -1e39};
  std::string body(reinterpret_cast<const char*>(xyz), sizeof(xyz));
  WriteText(path, header + body);
  auto scan = ReadScan(path);
  ASSERT_TRUE(scan.ok()) << scan.message();
  ASSERT_EQ(scan->points.size(), 1u);
  EXPECT_EQ(scan->points[0], Eigen::Vector3f(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(scan->nonfinite_dropped, 2u);
}

}  // namespace
}  // namespace skygraph::perception
