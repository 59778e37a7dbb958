// apps/lidar_nlos on a tiny synthetic log written into the test's temp dir:
// two scans (PCD ascii), lidar/index.csv, rig.flags and optionally pose.csv.
// Scan 0 holds the side of a bus 3 m to the left of the LiDAR (the lower
// 2.4 m seen), scan 1 only the road. And on a simulated drive whose
// pose.csv is removed: the heading from the course of the velocity.
#include "apps/lidar_nlos.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "apps/log_reader.h"
#include "apps/sim/family.h"
#include "apps/solve_pipeline.h"
#include "apps/sim/scenario.h"
#include "apps/sim/simulator.h"
#include "core/geodesy.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/solution_io.h"
#include "perception/scan_io.h"
#include "test/support/synthetic_sky.h"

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

TEST(LidarNlos, RigFlagsGiveTheFootprintTheSensorAndItsTurn) {
  const std::string dir = MakeLog("rigkeys",
                                  "--antenna_in_lidar_m=0,0,0.35\n--lidar_model=VLP-16\n"
                                  "--ego_box_m=-2.4,-1.0,-2.0,2.4,1.0,-0.1   # the car\n--lidar_height_m=1.9\n"
                                  "--lidar_rate_hz=20\n--lidar_rotation=cw\n--lidar_scan_start_azimuth_deg=90\n"
                                  "--some_other_tool=1\n",
                                  "");
  auto rig = ReadRigFlags(dir + "/rig.flags");
  ASSERT_TRUE(rig.ok()) << rig.message();
  ASSERT_TRUE(rig->ego_box_m.has_value());
  EXPECT_FLOAT_EQ(rig->ego_box_m->min_m.x(), -2.4f);
  EXPECT_FLOAT_EQ(rig->ego_box_m->max_m.z(), -0.1f);
  EXPECT_EQ(rig->lidar_model, "VLP-16");
  EXPECT_DOUBLE_EQ(*rig->lidar_height_m, 1.9);
  ASSERT_TRUE(rig->lidar_turn.has_value());
  EXPECT_DOUBLE_EQ(rig->lidar_turn->rate_hz, 20.0);
  EXPECT_FALSE(rig->lidar_turn->ccw);
  EXPECT_NEAR(rig->lidar_turn->start_azimuth_rad, 90 * kDeg, 1e-12);
  // The marker's detector takes both from the rig ...
  LidarNlosOptions o;
  o.static_heading_deg = 0.0;
  auto marker = LidarNlosMarker::Open(Paths(dir), o);
  ASSERT_TRUE(marker.ok()) << marker.message();
  EXPECT_EQ(marker.value()->detector_options().lidar_model, "VLP-16");
  ASSERT_TRUE(marker.value()->detector_options().crop.ego_box.has_value());
  EXPECT_FLOAT_EQ(marker.value()->detector_options().crop.ego_box->max_m.x(), 2.4f);
  EXPECT_TRUE(marker.value()->warnings().empty());
  // ... unless the user gives them.
  o.detector.lidar_model = "HDL-32E";
  o.detector.crop.ego_box = perception::AxisBox{Eigen::Vector3f(-1, -1, -1), Eigen::Vector3f(1, 1, 1)};
  marker = LidarNlosMarker::Open(Paths(dir), o);
  ASSERT_TRUE(marker.ok());
  EXPECT_EQ(marker.value()->detector_options().lidar_model, "HDL-32E");
  EXPECT_FLOAT_EQ(marker.value()->detector_options().crop.ego_box->max_m.x(), 1.0f);
  // A static rig writes no footprint: only the blind radius is cropped.
  const std::string tripod = MakeLog("tripod", "--antenna_in_lidar_m=0,0,0.35\n--lidar_model=Pandar 40\n", "");
  marker = LidarNlosMarker::Open(Paths(tripod), LidarNlosOptions());
  ASSERT_TRUE(marker.ok());
  EXPECT_FALSE(marker.value()->detector_options().crop.ego_box.has_value());
  ASSERT_EQ(marker.value()->warnings().size(), 1u);  // an unknown model: the HDL-32E is assumed, and said so
  EXPECT_NE(marker.value()->warnings()[0].find("Pandar 40"), std::string::npos);
  // Bad values name the line.
  for (const auto& [text, expected] : std::vector<std::pair<std::string, std::string>>{
           {"--ego_box_m=1,2,3\n", "rig.flags:1: --ego_box_m expects"},
           {"# rig\n--ego_box_m=2,0,0,1,1,1\n", "rig.flags:2: --ego_box_m expects"},
           {"--lidar_rate_hz=0\n", "rig.flags:1: --lidar_rate_hz expects"},
           {"--lidar_rotation=left\n", "rig.flags:1: --lidar_rotation expects ccw or cw"},
           {"--lidar_scan_start_azimuth_deg=x\n", "rig.flags:1: --lidar_scan_start_azimuth_deg expects"}}) {
    std::ofstream(dir + "/rig.flags") << text;
    const auto r = ReadRigFlags(dir + "/rig.flags");
    EXPECT_NE(r.message().find(expected), std::string::npos) << text << " -> " << r.message();
  }
}

// A bus that is gone in the next scan: with tracking, the road seen through
// where it was drops it at once (no ghost bus).
TEST(LidarNlos, TrackingDropsABusTheScanSeesThrough) {
  const std::string dir = MakeLog("track", kRig, "");
  LidarNlosOptions o;
  o.track = true;
  auto marker = LidarNlosMarker::Open(Paths(dir), o);
  ASSERT_TRUE(marker.ok()) << marker.message();
  MeasurementSet set = Epoch(100.0);
  ASSERT_TRUE(marker.value()->Mark(&set, nullptr).value());
  EXPECT_EQ(set.meas[0].los.state, LosState::kNlos);
  ASSERT_EQ(marker.value()->last().track_ids.size(), 1u);
  MeasurementSet next = Epoch(101.0);
  ASSERT_TRUE(marker.value()->Mark(&next, nullptr).value());
  EXPECT_EQ(next.meas[0].los.state, LosState::kLos) << next.meas[0].los.reason;
  EXPECT_TRUE(marker.value()->last().buses_enu.empty());
}

// Fixed-lag smoothing: a bus seen only in the scan after the epoch. Scan 0
// (the epoch's) has no return to the left, where the bus is (the car's own
// shadow), or the road seen there; scan 1, a second later, the bus. One
// detection is enough here (track_lag_min_detections = 1); with the
// default 2 a bus seen in one later scan only is not tracked back.
std::string MakeLaterBusLog(const std::string& name, bool road_seen_left) {
  const std::string dir = MakeLog(name, kRig, "");
  perception::Points first;
  for (const Eigen::Vector3f& p : Road()) {
    if (road_seen_left || p.y() < 0.5f) first.push_back(p);
  }
  EXPECT_TRUE(perception::WritePcdAscii(dir + "/lidar/000001.pcd", first).ok());
  std::ofstream(dir + "/lidar/index.csv") << "gps_week,gps_tow_s,file\n" << kWeek << ",100.000,000001.pcd\n"
                                          << kWeek << ",101.000,000000.pcd\n";
  return dir;
}

TEST(LidarNlos, BackwardPassMarksABusSeenOnlyAfterTheEpoch) {
  for (const bool road_seen_left : {false, true}) {
    for (const double lag_s : {0.0, 1.0}) {
      SCOPED_TRACE(std::string(road_seen_left ? "road seen left" : "nothing seen left") + ", lag " + std::to_string(lag_s));
      LidarNlosOptions o;
      o.track = true;
      o.track_lag_s = lag_s;
      o.track_lag_min_detections = 1;
      ASSERT_EQ(o.Validate(), "");
      auto marker = LidarNlosMarker::Open(Paths(MakeLaterBusLog(std::string("lag") + (road_seen_left ? "r" : "h") +
                                                                std::to_string(int(lag_s)), road_seen_left)), o);
      ASSERT_TRUE(marker.ok()) << marker.message();
      MeasurementSet set = Epoch(100.0), later = Epoch(101.0);
      marker.value()->Observe(set.time, RigMotion());
      marker.value()->Observe(later.time, RigMotion());  // the caller reads a lag ahead
      ASSERT_TRUE(marker.value()->MarkObserved(&set, nullptr).value());
      const LidarEpochReport seen = marker.value()->last();
      if (lag_s > 0.0 && !road_seen_left) {
        // Tracked back from scan 1 to the epoch: the bus blocks satellite 10.
        EXPECT_EQ(set.meas[0].los.state, LosState::kNlos) << set.meas[0].los.reason;
        ASSERT_EQ(seen.track_ids.size(), 1u);
        EXPECT_GE(seen.track_ids[0], 1000000);
        ASSERT_EQ(seen.buses_enu.size(), 1u);
        EXPECT_NEAR(seen.buses_enu[0].center_m.y(), 3.0 + 1.25, 0.3);  // north, extended across the face
      } else {
        // Causal marks, or the scan sees the road through where the track would put the bus.
        EXPECT_EQ(set.meas[0].los.state, LosState::kLos) << set.meas[0].los.reason;
        EXPECT_TRUE(seen.buses_enu.empty());
      }
      EXPECT_EQ(set.meas[2].los.state, LosState::kLos);  // south
      // The later epoch: the forward track holds the bus, the backward pass adds no second box.
      ASSERT_TRUE(marker.value()->MarkObserved(&later, nullptr).value());
      EXPECT_EQ(later.meas[0].los.state, LosState::kNlos);
      EXPECT_EQ(marker.value()->last().buses_enu.size(), 1u);
    }
  }
  // The default: one later detection is not enough.
  LidarNlosOptions o;
  o.track_lag_s = 1.0;
  auto marker = LidarNlosMarker::Open(Paths(MakeLaterBusLog("lagdefault", false)), o);
  ASSERT_TRUE(marker.ok()) << marker.message();
  MeasurementSet set = Epoch(100.0);
  marker.value()->Observe(set.time, RigMotion());
  marker.value()->Observe(GpsTime(kWeek, 101.0), RigMotion());
  ASSERT_TRUE(marker.value()->MarkObserved(&set, nullptr).value());
  EXPECT_EQ(set.meas[0].los.state, LosState::kLos) << set.meas[0].los.reason;
}

// Receiver velocity from Dopplers: exact on noise-free Dopplers, a reflected
// satellite's Doppler is dropped.
TEST(LidarNlos, DopplerVelocity) {
  const Eigen::Vector3d rx = skygraph::testing::HongKongEcef();
  const Eigen::Matrix3d R = RotationEnuFromEcef(EcefToLlh(rx));
  const Eigen::Vector3d v_enu(8.0, -3.0, 0.2), v_ecef = R.transpose() * v_enu;
  const double drift_mps = 45.0;  // c * receiver clock drift
  MeasurementSet set;
  int prn = 1;
  for (const auto& [az, el] : std::vector<std::pair<double, double>>{
           {10, 70}, {80, 35}, {150, 50}, {220, 25}, {290, 40}, {340, 15}, {200, 60}, {30, 5}}) {
    Measurement m;
    m.sat = SatId(GnssSystem::kGps, prn++);
    m.frequency_hz = 1575.42e6;
    m.azel.azimuth_rad = az * kDeg;
    m.azel.elevation_rad = el * kDeg;
    const Eigen::Vector3d e_enu(std::cos(el * kDeg) * std::sin(az * kDeg), std::cos(el * kDeg) * std::cos(az * kDeg),
                                std::sin(el * kDeg));
    m.sat_pos_rx_frame_m = rx + 2.2e7 * (R.transpose() * e_enu);
    m.sat_vel_rx_frame_mps = R.transpose() * Eigen::Vector3d(1500.0, -700.0, 300.0 * prn);
    m.sat_state.clock_drift_sps = 1e-11 * prn;
    m.range_m = 2.2e7;
    const Eigen::Vector3d e = (m.sat_pos_rx_frame_m - rx).normalized();
    const double range_rate = e.dot(m.sat_vel_rx_frame_mps - v_ecef) + drift_mps - 299792458.0 * m.sat_state.clock_drift_sps;
    m.doppler_hz = -range_rate * m.frequency_hz / 299792458.0;
    set.meas.push_back(m);
  }
  set.meas[2].doppler_hz += 12.0 / 0.19;  // 12 m/s off: a reflection
  const auto v = DopplerVelocity(set, rx);
  ASSERT_TRUE(v.has_value());
  EXPECT_NEAR((R * *v - v_enu).norm(), 0.0, 1e-4);
  set.meas.resize(4);
  EXPECT_FALSE(DopplerVelocity(set, rx).has_value());  // too few (the 5 deg one is not used either)
}

// Without pose.csv and without a static heading, the heading is the course
// of the velocity the caller gives, held while the rig stands.
TEST(LidarNlos, HeadingFromTheCourseOfTheVelocity) {
  const std::string dir = MakeLog("course", "--antenna_in_lidar_m=0,0,0.35\n", "");
  LidarNlosOptions o;
  o.track = false;
  auto marker = LidarNlosMarker::Open(Paths(dir), o);
  ASSERT_TRUE(marker.ok()) << marker.message();
  const Eigen::Vector3d rx = skygraph::testing::HongKongEcef();
  const Eigen::Matrix3d R = RotationEnuFromEcef(EcefToLlh(rx));
  RigMotion east;
  east.position_ecef_m = rx;
  east.velocity_ecef_mps = R.transpose() * Eigen::Vector3d(6.0, 0.0, 0.0);
  MeasurementSet set = Epoch(100.0);
  ASSERT_TRUE(marker.value()->Mark(&set, nullptr, east).value());
  EXPECT_EQ(marker.value()->last().heading_source, "course");
  EXPECT_NEAR(marker.value()->last().attitude.heading_rad, 90 * kDeg, 1e-9);
  EXPECT_EQ(set.meas[0].los.state, LosState::kNlos);  // heading east: the bus on the left is north
  RigMotion stopped = east;
  stopped.velocity_ecef_mps = Eigen::Vector3d::Zero();
  MeasurementSet later = Epoch(101.0);
  ASSERT_TRUE(marker.value()->Mark(&later, nullptr, stopped).value());
  EXPECT_EQ(marker.value()->last().heading_source, "held course");
  EXPECT_NEAR(marker.value()->last().attitude.heading_rad, 90 * kDeg, 1e-9);
}

// A simulated drive (the overtaking scenario, 12 s: the car at 4 m/s along
// a street heading 130 deg) with its pose.csv removed: the
// heading from the course of the Doppler velocity agrees with the removed
// pose.csv while the car moves.
TEST(LidarNlos, DriveWithoutPoseCsvTakesTheCourse) {
  auto scenario = sim::ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/overtaking.flags");
  ASSERT_TRUE(scenario.ok()) << scenario.message();
  sim::ScenarioOptions so = scenario.value();
  so.duration_s = 12.0;
  so.lidar_keep_every = 10;
  const std::string dir = std::string(::testing::TempDir()) + "/lidar_nlos_drive_" + std::to_string(::getpid());
  ASSERT_TRUE(sim::SimulateLog(so, dir).ok());
  auto poses = ReadPoseCsv(dir + "/pose.csv");
  ASSERT_TRUE(poses.ok());
  ASSERT_EQ(std::remove((dir + "/pose.csv").c_str()), 0);
  // rig.flags keeps its --static_heading_deg: the course must win over it while the car moves.
  auto paths = LocateLog(dir);
  ASSERT_TRUE(paths.ok());
  EXPECT_TRUE(paths->pose.empty());
  LidarNlosOptions o;
  auto marker = LidarNlosMarker::Open(paths.value(), o);
  ASSERT_TRUE(marker.ok()) << marker.message();
  auto nav = ReadRinexNavFiles(paths->nav);
  ASSERT_TRUE(nav.ok());
  auto truth = Truth::ReadCsv(paths->truth);
  ASSERT_TRUE(truth.ok());
  auto obs = RinexObsReader::Open(paths->obs);
  ASSERT_TRUE(obs.ok());
  ObsEpoch epoch;
  std::vector<double> diffs_rad;
  while (obs.value()->Next(&epoch)) {
    MeasurementSet set = BuildMeasurementSet(epoch, nav.value(), MeasurementOptions());
    Eigen::Vector3d pos;
    ASSERT_TRUE(truth.value().At(epoch.time, &pos));
    UpdateGeometry(pos, nav.value(), MeasurementOptions(), &set);
    const RigMotion motion = MotionFromSet(set, pos);
    auto r = marker.value()->Mark(&set, nullptr, motion);
    ASSERT_TRUE(r.ok()) << r.message();
    const std::string& source = marker.value()->last().heading_source;
    double pose_heading = -1.0;
    for (const PoseRow& p : poses.value()) {
      if (std::abs(p.time - epoch.time) < 0.01) pose_heading = p.attitude.heading_rad;
    }
    if (source != "course" || pose_heading < 0.0) continue;
    const double diff = std::remainder(marker.value()->last().attitude.heading_rad - pose_heading, 2 * 3.14159265358979323846);
    diffs_rad.push_back(std::abs(diff));
    const double speed_mps = motion.velocity_ecef_mps ? motion.velocity_ecef_mps->norm() : 0.0;
    // Doppler velocity is good to ~0.2 m/s under NLOS multipath: 3 deg at 4 m/s.
    EXPECT_LT(std::abs(diff), 3.0 * kDeg) << epoch.time.ToString() << " at " << speed_mps << " m/s";
  }
  ASSERT_GE(diffs_rad.size(), 8u);  // every epoch after the first (the course needs a velocity)
  std::sort(diffs_rad.begin(), diffs_rad.end());
  EXPECT_LT(diffs_rad[diffs_rad.size() / 2], 1.0 * kDeg);  // median
}

// The solve run with --lidar_track_lag_s: scene 12 of the random street
// family, a car parked with its LiDAR on the front bumper (1.36 m), a bus
// overtaking it from behind at 6.9 m. The car hides the bus until its front
// passes, and the face it shows is a bus's only once 8.5 m of it is seen:
// the satellites it blocks before that are marked only by tracking the bus
// back from the later scans. Every epoch is still solved once, in order.
// (The face it shows before is a possible bus, step 5: with that path on,
// the real-time run marks some of them by their weak signal, no false one.)
// A scene of the random family, simulated into a temporary log.
void SimulateFamilySeed(uint64_t seed, const std::string& name, std::string* dir, LogPaths* paths) {
  auto family = sim::ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/random_street.flags");
  ASSERT_TRUE(family.ok()) << family.message();
  sim::ScenarioOptions seeded = family.value();
  seeded.seed = seed;
  auto scene = sim::DrawScenario(seeded);
  ASSERT_TRUE(scene.ok()) << scene.message();
  *dir = std::string(::testing::TempDir()) + "/lidar_nlos_" + name + "_" + std::to_string(::getpid());
  ASSERT_TRUE(sim::SimulateLog(scene.value(), *dir).ok());
  auto located = LocateLog(*dir);
  ASSERT_TRUE(located.ok()) << located.message();
  *paths = located.value();
}

// The solve run of such a log with the geometric LiDAR marks, scored against its truth.
void SolveFamilyLog(const std::string& dir, const LogPaths& paths, std::vector<std::string> modes, double lag_s,
                    double possible_m, std::vector<RunSummary>* runs, bool pseudorange_check = true) {
  SolveConfig c;
  c.lidar.detector.bus.possible_min_length_m = possible_m;
  c.lidar.los.possible.pseudorange_check = pseudorange_check;
  c.obs_path = paths.obs;
  c.nav_paths = paths.nav;
  c.log_dir = dir;
  c.modes = std::move(modes);
  c.nlos_method = "geometric";
  c.lidar.track_lag_s = lag_s;
  c.progress.mode = ProgressMode::kOff;
  auto truth = Truth::ReadCsv(paths.truth);
  ASSERT_TRUE(truth.ok());
  c.truth = std::make_shared<Truth>(std::move(truth.value()));
  auto run = RunSolve(c);
  ASSERT_TRUE(run.ok()) << run.message();
  runs->push_back(run.value());
}

TEST(LidarNlos, SolveRunMarksFromLaterScansWithTheLag) {
  std::string dir;
  LogPaths paths;
  ASSERT_NO_FATAL_FAILURE(SimulateFamilySeed(12, "lag", &dir, &paths));
  std::vector<RunSummary> runs;
  for (const auto& [lag_s, possible_m] : std::vector<std::pair<double, double>>{{0.0, 0.0}, {4.0, 0.0}, {0.0, 3.5}}) {
    ASSERT_NO_FATAL_FAILURE(SolveFamilyLog(dir, paths, {"wls_esf", "wls_esf_ne"}, lag_s, possible_m, &runs));
  }
  const RunSummary &causal = runs[0], &lagged = runs[1];
  ASSERT_TRUE(lagged.has_nlos_score);
  EXPECT_EQ(lagged.epochs, causal.epochs);
  for (size_t k = 0; k < lagged.modes.size(); ++k) EXPECT_EQ(lagged.modes[k].solved, causal.modes[k].solved);
  EXPECT_EQ(lagged.lidar_epochs, causal.lidar_epochs);
  EXPECT_GE(lagged.nlos.blocked, 4);
  EXPECT_EQ(causal.nlos.true_positive, 0);  // the bus is never a bus while it blocks
  EXPECT_GE(lagged.nlos.true_positive, 3) << lagged.nlos.marked << " marked of " << lagged.nlos.blocked;
  EXPECT_EQ(lagged.nlos.marked, lagged.nlos.true_positive);  // no false mark
  const RunSummary& possible = runs[2];
  EXPECT_GE(possible.nlos.true_positive, 1) << possible.nlos.marked << " marked of " << possible.nlos.blocked;
  EXPECT_EQ(possible.nlos.marked, possible.nlos.true_positive);
  // Counted apart in summary.json: here every mark of the real-time run is a possible bus's.
  EXPECT_EQ(possible.nlos_marks_possible_bus, possible.nlos.marked);
  EXPECT_EQ(causal.nlos_marks_possible_bus, 0);
  EXPECT_EQ(lagged.nlos_marks_possible_bus, 0);
}

// A parked car with its LiDAR on the bumper beside a bus that only shows a
// possible bus's face (family seed 74): the first epochs' satellites behind
// it cannot be judged until their elevation's direct C/N0 is learned. With
// the fixed lag, the profile holds the C/N0 of the epochs read ahead too,
// so more of them are judged, and marked (20 s: 24 -> 30 marks, all true).
TEST(LidarNlos, PossibleBusesLearnTheCn0OfTheEpochsReadAhead) {
  std::string dir;
  LogPaths paths;
  ASSERT_NO_FATAL_FAILURE(SimulateFamilySeed(74, "profile", &dir, &paths));
  std::vector<RunSummary> runs;
  const double possible_m = perception::BusClassOptions().possible_min_length_m;  // the default
  for (double lag_s : {0.0, 3.0}) {
    ASSERT_NO_FATAL_FAILURE(SolveFamilyLog(dir, paths, {"wls_esf_ne"}, lag_s, possible_m, &runs));
  }
  const RunSummary &now = runs[0], &ahead = runs[1];
  EXPECT_GE(now.nlos_marks_possible_bus, 10);
  EXPECT_GE(ahead.nlos_marks_possible_bus, now.nlos_marks_possible_bus + 4);
  EXPECT_EQ(ahead.nlos.marked, ahead.nlos.true_positive);
  EXPECT_EQ(now.nlos.marked, now.nlos.true_positive);
}

// A van parked beside the bumper LiDAR of a parked car (family seed 8139,
// LiDAR 1.02 m, the van's near side 1.7 m away, its rear hidden by the car,
// its top by the top beam): a possible bus, extended to 12.8 x 4.4 m, so it
// hides sky the van does not. The receiver fades (its direct signals spread
// by several dB), so the C/N0 rule calls many direct signals behind it
// weak: 75 marks, 9 true. Their pseudoranges are not late against the fix
// of the others, so the pseudorange check keeps them LOS (22 marks, the 9
// true ones kept), and the fix that drops the marked satellites improves.
TEST(LidarNlos, PossibleBusMarksNeedALatePseudorange) {
  std::string dir;
  LogPaths paths;
  ASSERT_NO_FATAL_FAILURE(SimulateFamilySeed(8139, "van", &dir, &paths));
  std::vector<RunSummary> runs;
  const double possible_m = perception::BusClassOptions().possible_min_length_m;  // the default
  for (bool check : {false, true}) {
    ASSERT_NO_FATAL_FAILURE(SolveFamilyLog(dir, paths, {"wls_esf_ne"}, 6.0, possible_m, &runs, check));
  }
  const RunSummary &cn0 = runs[0], &both = runs[1];
  ASSERT_TRUE(cn0.has_nlos_score && both.has_nlos_score);
  EXPECT_GE(cn0.nlos.blocked, 5);
  EXPECT_EQ(cn0.nlos.true_positive, cn0.nlos.blocked);
  EXPECT_GE(cn0.nlos.marked - cn0.nlos.true_positive, 40);  // the van's false marks
  EXPECT_EQ(cn0.nlos_possible_kept_by_pseudorange, 0);
  EXPECT_EQ(both.nlos.true_positive, cn0.nlos.true_positive);
  EXPECT_LE(both.nlos.marked - both.nlos.true_positive, (cn0.nlos.marked - cn0.nlos.true_positive) / 2);
  EXPECT_EQ(both.nlos_possible_kept_by_pseudorange, cn0.nlos.marked - both.nlos.marked);
  EXPECT_EQ(both.nlos_marks_possible_bus, both.nlos.marked);  // every mark here is a possible bus's
  EXPECT_EQ(both.nlos_possible_untested, 0);
  ASSERT_EQ(both.modes.size(), 1u);
  EXPECT_LT(both.modes[0].error_3d_m.mean, cn0.modes[0].error_3d_m.mean);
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


TEST(LidarNlos, IndexAndPoseTimesOutOfRangeNameTheLine) {
  const std::string dir = ::testing::TempDir() + "/lidar_nlos_range";
  ::mkdir(dir.c_str(), 0755);
  std::ofstream(dir + "/index.csv") << "gps_week,gps_tow_s,file\n2051,1e18,a.pcd\n";
  const std::string index = ReadLidarIndex(dir + "/index.csv").message();
  EXPECT_NE(index.find("index.csv:2: expected a whole GPS week"), std::string::npos) << index;
  std::ofstream(dir + "/pose.csv") << "gps_week,gps_tow_s,roll_deg,pitch_deg,heading_deg\n2051,1,0,0,0\n1e12,2,0,0,0\n";
  const std::string pose = ReadPoseCsv(dir + "/pose.csv").message();
  EXPECT_NE(pose.find("pose.csv:3: expected a whole GPS week"), std::string::npos) << pose;
}

}  // namespace
}  // namespace skygraph
