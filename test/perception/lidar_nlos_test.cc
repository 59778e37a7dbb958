// apps/lidar_nlos on a tiny synthetic log written into the test's temp dir:
// two scans (PCD ascii), lidar/index.csv, rig.flags and optionally pose.csv.
// Scan 0 holds the side of a bus 3 m to the left of the LiDAR (the lower
// 2.4 m seen), scan 1 only the road.
#include "apps/lidar_nlos.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "perception/scan_io.h"

namespace skygraph {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kWeek = 2100;

perception::Points Road() {
  perception::Points p;
  for (float x = -20; x <= 20; x += 0.5f) {
    for (float y = -20; y <= 20; y += 0.5f) p.emplace_back(x, y, -1.9f);
  }
  return p;
}

std::string MakeLog(const std::string& name, const std::string& rig, const std::string& pose) {
  const std::string dir = std::string(::testing::TempDir()) + "/lidar_nlos_" + std::to_string(::getpid()) + "_" + name;
  ::mkdir(dir.c_str(), 0755);
  ::mkdir((dir + "/lidar").c_str(), 0755);
  perception::Points bus = Road();
  for (int i = 0; i <= 120; ++i) {
    for (int k = 0; k <= 24; ++k) bus.emplace_back(-6.0f + 0.1f * i, 3.0f, -1.6f + 0.1f * k);  // 12 m x 2.4 m side
  }
  EXPECT_TRUE(perception::WritePcdAscii(dir + "/lidar/000000.pcd", bus).ok());
  EXPECT_TRUE(perception::WritePcdAscii(dir + "/lidar/000001.pcd", Road()).ok());
  std::ofstream(dir + "/lidar/index.csv") << "gps_week,gps_tow_s,file\n" << kWeek << ",100.000,000000.pcd\n"
                                          << kWeek << ",101.000,000001.pcd\n";
  if (!rig.empty()) std::ofstream(dir + "/rig.flags") << rig;
  if (!pose.empty()) std::ofstream(dir + "/pose.csv") << "gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg\n" << pose;
  return dir;
}

LogPaths Paths(const std::string& dir) {
  LogPaths p;
  p.dir = dir;
  p.lidar_index = dir + "/lidar/index.csv";
  struct stat st;
  if (::stat((dir + "/rig.flags").c_str(), &st) == 0) p.rig_flags = dir + "/rig.flags";
  if (::stat((dir + "/pose.csv").c_str(), &st) == 0) p.pose = dir + "/pose.csv";
  return p;
}

Measurement Meas(int prn, double az_deg, double el_deg, double cn0 = 35.0, bool current = true) {
  Measurement m;
  m.sat = SatId(GnssSystem::kGps, prn);
  m.azel.azimuth_rad = az_deg * kDeg;
  m.azel.elevation_rad = el_deg * kDeg;
  m.cn0_dbhz = cn0;
  m.range_m = current ? 2.2e7 : 0.0;
  return m;
}

// North el 30 (behind the bus when it is north), north el 60, south el 30, and one without geometry.
MeasurementSet Epoch(double tow) {
  MeasurementSet set;
  set.time = GpsTime(kWeek, tow);
  set.meas = {Meas(10, 0, 30), Meas(11, 0, 60), Meas(12, 180, 30), Meas(13, 0, 30, 35.0, false)};
  return set;
}

const char* kRig = "# test rig\n--antenna_in_lidar_m=0.0,0.0,0.35   # above the LiDAR\n--static_heading_deg=90\n--lidar_model=HDL-32E\n";

TEST(LidarNlos, MarksTheSatelliteBehindTheBus) {
  for (const char* method : {"geometric", "paper"}) {
    const std::string dir = MakeLog(std::string("a") + method, kRig, "");
    LidarNlosOptions o;
    o.method = method;
    o.track = false;  // one scan per epoch: the road-only scan has no bus
    ASSERT_EQ(o.Validate(), "");
    auto marker = LidarNlosMarker::Open(Paths(dir), o);
    ASSERT_TRUE(marker.ok()) << marker.message();
    MeasurementSet set = Epoch(100.02);
    std::vector<LosMark> marks;
    auto r = marker.value()->Mark(&set, &marks);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_TRUE(r.value());
    // Heading 90: LiDAR left = north, so the bus is north of the antenna.
    EXPECT_EQ(set.meas[0].los.state, LosState::kNlos) << method << ": " << set.meas[0].los.reason;
    EXPECT_EQ(set.meas[1].los.state, LosState::kLos) << method << ": " << set.meas[1].los.reason;
    EXPECT_EQ(set.meas[2].los.state, LosState::kLos) << method;
    EXPECT_EQ(set.meas[3].los.state, LosState::kUnknown);  // geometry not current
    ASSERT_EQ(marks.size(), 3u);
    EXPECT_EQ(marks[0].sat, SatId(GnssSystem::kGps, 10));
    EXPECT_EQ(marks[0].state, LosState::kNlos);
    EXPECT_EQ(marker.value()->last().buses_enu.size(), 1u);
    EXPECT_NEAR(marker.value()->last().scan_offset_s, -0.02, 1e-9);
    // The same scan serves a second epoch without being detected again.
    MeasurementSet again = Epoch(99.97);
    ASSERT_TRUE(marker.value()->Mark(&again, nullptr).value());
    EXPECT_EQ(marker.value()->scans_detected(), 1);
    EXPECT_EQ(again.meas[0].los.state, LosState::kNlos);
    // Between scans: nothing matches, states stay unknown.
    MeasurementSet gap = Epoch(100.5);
    auto g = marker.value()->Mark(&gap, &marks);
    ASSERT_TRUE(g.ok());
    EXPECT_FALSE(g.value());
    for (const Measurement& m : gap.meas) EXPECT_EQ(m.los.state, LosState::kUnknown);
    EXPECT_EQ(marks.size(), 3u);
    // The road-only scan: everything LOS.
    MeasurementSet clear = Epoch(101.0);
    ASSERT_TRUE(marker.value()->Mark(&clear, nullptr).value());
    EXPECT_EQ(clear.meas[0].los.state, LosState::kLos);
    EXPECT_EQ(clear.meas[0].los.reason, "no bus");
    EXPECT_EQ(marker.value()->scans_detected(), 2);
  }
}

TEST(LidarNlos, PoseHeadingTurnsTheBus) {
  // Heading 270 (driving west): LiDAR left = south.
  const std::string dir = MakeLog("pose", "--antenna_in_lidar_m=0,0,0.35\n",
                                  std::to_string(kWeek) + ",99.0,0,0,270\n" + std::to_string(kWeek) + ",101.0,0,0,270\n");
  auto marker = LidarNlosMarker::Open(Paths(dir), LidarNlosOptions());
  ASSERT_TRUE(marker.ok()) << marker.message();
  MeasurementSet set = Epoch(100.0);
  ASSERT_TRUE(marker.value()->Mark(&set, nullptr).value());
  EXPECT_EQ(set.meas[0].los.state, LosState::kLos);
  EXPECT_EQ(set.meas[2].los.state, LosState::kNlos) << set.meas[2].los.reason;
  auto att = marker.value()->AttitudeAt(GpsTime(kWeek, 100.0));
  ASSERT_TRUE(att.ok());
  EXPECT_NEAR(att.value().heading_rad, 270 * kDeg, 1e-9);
}

TEST(LidarNlos, HeadingInterpolatesAcrossNorth) {
  const std::string dir = MakeLog("wrap", "--antenna_in_lidar_m=0,0,0\n",
                                  std::to_string(kWeek) + ",99.0,0,0,350\n" + std::to_string(kWeek) + ",100.0,2,0,10\n");
  auto marker = LidarNlosMarker::Open(Paths(dir), LidarNlosOptions());
  ASSERT_TRUE(marker.ok()) << marker.message();
  auto att = marker.value()->AttitudeAt(GpsTime(kWeek, 99.75));
  ASSERT_TRUE(att.ok());
  EXPECT_NEAR(att.value().heading_rad, 365 * kDeg, 1e-9);  // 5 deg east of north
  EXPECT_NEAR(att.value().roll_rad, 1.5 * kDeg, 1e-9);
  EXPECT_FALSE(marker.value()->AttitudeAt(GpsTime(kWeek, 200.0)).ok());  // no pose, no static heading
}

TEST(LidarNlos, OpenErrorsNameTheFile) {
  LidarNlosOptions o;
  LogPaths none;
  none.dir = "/nonexistent";
  EXPECT_NE(LidarNlosMarker::Open(none, o).message().find("lidar/index.csv: missing"), std::string::npos);
  const std::string no_antenna = MakeLog("noant", "--static_heading_deg=10\n", "");
  EXPECT_NE(LidarNlosMarker::Open(Paths(no_antenna), o).message().find("no --antenna_in_lidar_m"), std::string::npos);
  // Neither pose.csv nor a static heading: the heading comes from the course of the
  // caller's velocity; a static rig's epochs stay unmarked, and are counted.
  const std::string no_heading = MakeLog("nohead", "--antenna_in_lidar_m=0,0,0\n", "");
  auto unknown = LidarNlosMarker::Open(Paths(no_heading), o);
  ASSERT_TRUE(unknown.ok()) << unknown.message();
  MeasurementSet still = Epoch(100.0);
  auto r0 = unknown.value()->Mark(&still, nullptr);
  ASSERT_TRUE(r0.ok()) << r0.message();
  EXPECT_FALSE(r0.value());
  EXPECT_EQ(unknown.value()->epochs_without_heading(), 1);
  EXPECT_EQ(still.meas[0].los.state, LosState::kUnknown);
  o.static_heading_deg = 45.0;  // a command-line override
  EXPECT_TRUE(LidarNlosMarker::Open(Paths(no_heading), o).ok());
  const std::string bad = MakeLog("bad", "--antenna_in_lidar_m=0,0\n", "");
  const auto r = LidarNlosMarker::Open(Paths(bad), LidarNlosOptions());
  EXPECT_NE(r.message().find("rig.flags:1: --antenna_in_lidar_m expects x,y,z"), std::string::npos) << r.message();
  std::ofstream(bad + "/lidar/index.csv") << "gps_week,gps_tow_s,file\n2100,abc,x.pcd\n";
  o = LidarNlosOptions();
  o.antenna_in_lidar_m = Eigen::Vector3d::Zero();
  o.static_heading_deg = 0.0;
  EXPECT_NE(LidarNlosMarker::Open(Paths(bad), o).message().find("index.csv:2: expected gps_week,gps_tow_s,file"),
            std::string::npos);
  o.method = "magic";
  EXPECT_NE(o.Validate().find("unknown method"), std::string::npos);
}

TEST(LidarNlos, MissingScanFileIsAnErrorAtMark) {
  const std::string dir = MakeLog("missing", kRig, "");
  std::ofstream(dir + "/lidar/index.csv") << "gps_week,gps_tow_s,file\n" << kWeek << ",100.0,gone.pcd\n";
  auto marker = LidarNlosMarker::Open(Paths(dir), LidarNlosOptions());
  ASSERT_TRUE(marker.ok());
  MeasurementSet set = Epoch(100.0);
  const auto r = marker.value()->Mark(&set, nullptr);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("gone.pcd"), std::string::npos);
}

}  // namespace
}  // namespace skygraph
