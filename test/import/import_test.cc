// skygraph_import end to end: bags written in the test by make_test_bags.py
// (Debian python3-rosbag) from the real shared LiDAR scans and the real SPAN
// truth of UrbanNav, imported by the program, read back and compared with
// the source field by field; time conversion; errors and exit codes; the
// imported log solved and detected.
#include "apps/import/importer.h"

#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "apps/lidar_nlos.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/file_util.h"
#include "perception/rig.h"
#include "perception/scan_io.h"
#include "test/support/test_data.h"

namespace skygraph::import {
namespace {

using skygraph::testing::SharedData;

const std::string kPython = SKYGRAPH_ROS_PYTHON;
const std::string kScript = SKYGRAPH_IMPORT_SCRIPT;
const std::string kUbxScript = SKYGRAPH_UBX_SCRIPT;
const std::string kPlainPython = SKYGRAPH_PYTHON3;
const std::string kImporter = std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_import";
const std::string kTst = "gnss/hk_tst_ublox_m8t_20190428";
constexpr double kScanMiddleTow0 = 46710.0;  // make_test_bags.py SCAN_MIDDLE_TOW0
constexpr double kOusterMiddleTow = 46720.25;
constexpr int kTruthRows = 20;

struct RunResult {
  int rc = -1;
  std::string output;
};

RunResult Shell(const std::string& command) {
  RunResult r;
  std::FILE* p = ::popen((command + " 2>&1").c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), p)) > 0) r.output.append(buf, n);
  const int status = ::pclose(p);
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }
double Deg(double rad) { return rad * 180.0 / M_PI; }

std::vector<std::vector<std::string>> ReadCsv(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) rows.push_back(SplitFields(line, ','));
  return rows;
}

std::vector<uint8_t> ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

// Per-point time of a spinning LiDAR from the azimuth (clockwise turn from the
// first point), for the test scans that carry none.
std::vector<float> TimesFromAzimuth(const perception::Points& p, double period_s) {
  std::vector<float> t;
  const double a0 = std::atan2(p[0].y(), p[0].x());
  for (const Eigen::Vector3f& q : p) {
    double d = a0 - std::atan2(q.y(), q.x());
    d = std::fmod(d + 4 * M_PI, 2 * M_PI);
    t.push_back(static_cast<float>(d / (2 * M_PI) * period_s));
  }
  return t;
}

class ImportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (kPython.empty()) {
      skip_ = "no python3 with rosbag (install python3-rosbag python3-sensor-msgs python3-nav-msgs)";
      return;
    }
    for (const char* rel : {"lidar/nuscenes_demo_hdl32e/LIDAR_TOP_1532402927647951.pcd",
                            "lidar/av2_adcf7d18_bus/315973157959879000.pcd", "lidar/kitti_000008_reduced/000008.pcd",
                            "gnss/hk_tst_ublox_m8t_20190428/groundTruth_TST.csv"}) {
      if (!skygraph::testing::PathExists(SharedData(rel))) {
        skip_ = "shared data not found: " + SharedData(rel);
        return;
      }
    }
    dir_ = ::testing::TempDir() + "skygraph_import_test_" + std::to_string(::getpid());
    ASSERT_TRUE(MakeDirs(dir_ + "/scans"));
    auto read = [](const std::string& rel, const std::string& ring_rel, double period_s, perception::Scan* out) {
      auto s = perception::ReadScan(SharedData(rel));
      ASSERT_TRUE(s.ok()) << s.message();
      *out = s.value();
      ASSERT_EQ(out->nonfinite_dropped, 0u);
      if (!ring_rel.empty()) {
        const std::vector<uint8_t> ring = ReadBytes(SharedData(ring_rel));
        ASSERT_EQ(ring.size(), out->points.size());
        out->ring.assign(ring.begin(), ring.end());
      }
      if (period_s > 0) out->time_s = TimesFromAzimuth(out->points, period_s);
    };
    read("lidar/nuscenes_demo_hdl32e/LIDAR_TOP_1532402927647951.pcd",
         "lidar/nuscenes_demo_hdl32e/LIDAR_TOP_1532402927647951.ring.u8", 0.05, &nuscenes_);
    read("lidar/kitti_000008_reduced/000008.pcd", "", 0.0, &kitti_);
    read("lidar/av2_adcf7d18_bus/315973157959879000.pcd", "lidar/av2_adcf7d18_bus/315973157959879000.laser_number.u8",
         0.1, &av2_);
    ASSERT_TRUE(perception::WritePcdBinary(dir_ + "/scans/nuscenes.pcd", nuscenes_).ok());
    ASSERT_TRUE(perception::WritePcdBinary(dir_ + "/scans/kitti.pcd", kitti_).ok());
    ASSERT_TRUE(perception::WritePcdBinary(dir_ + "/scans/av2.pcd", av2_).ok());
    const std::string truth = SharedData(kTst + "/groundTruth_TST.csv");
    RunResult r = Shell(Quote(kPython) + " " + Quote(kScript) + " layouts " + Quote(dir_ + "/scans") + " " + Quote(truth) +
                      " " + Quote(dir_));
    ASSERT_EQ(r.rc, 0) << r.output;
    r = Shell(Quote(kPython) + " " + Quote(kScript) + " errors " + Quote(dir_ + "/scans") + " " + Quote(dir_));
    ASSERT_EQ(r.rc, 0) << r.output;
  }
  static void TearDownTestSuite() {
    if (!dir_.empty()) Shell("rm -rf " + Quote(dir_));
  }
  void SetUp() override {
    if (!skip_.empty()) GTEST_SKIP() << skip_;
  }

  // Runs skygraph_import with the UrbanNav RINEX pair and the given flags into dir_/name.
  static RunResult Import(const std::string& name, const std::string& flags, bool with_gnss = true) {
    std::string cmd = Quote(kImporter) + " --out=" + Quote(dir_ + "/" + name) + " " + flags;
    if (with_gnss) {
      cmd += " --obs=" + Quote(SharedData(kTst + "/COM3_190428_124409.obs")) +
             " --nav=" + Quote(SharedData(kTst + "/hksc1180.19n"));
    }
    return Shell(cmd);
  }
  static std::string Bag(const std::string& name) { return dir_ + "/" + name; }

  static inline std::string skip_;
  static inline std::string dir_;
  static inline perception::Scan nuscenes_, kitti_, av2_;
};

// The points an imported scan must hold: the source's, in the message's order.
struct Expected {
  perception::Points points;
  std::vector<float> intensity;
  std::vector<uint16_t> ring;
  std::vector<double> time_raw_s;  // the message's time field, seconds
};

Expected InOrder(const perception::Scan& s, const std::vector<size_t>& order) {
  Expected e;
  for (size_t i : order) {
    e.points.push_back(s.points[i]);
    if (!s.intensity.empty()) e.intensity.push_back(s.intensity[i]);
    if (!s.ring.empty()) e.ring.push_back(s.ring[i]);
    if (!s.time_s.empty()) e.time_raw_s.push_back(static_cast<double>(s.time_s[i]));
  }
  return e;
}

std::vector<size_t> Identity(size_t n) {
  std::vector<size_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = i;
  return v;
}

// Compares every point of an imported scan with the source.
void ExpectScan(const std::string& path, const Expected& e, bool with_ring, bool with_time) {
  auto got = perception::ReadScan(path);
  ASSERT_TRUE(got.ok()) << got.message();
  const perception::Scan& s = got.value();
  ASSERT_EQ(s.points.size(), e.points.size()) << path;
  ASSERT_EQ(s.intensity.size(), e.intensity.size()) << path;
  ASSERT_EQ(s.ring.size(), with_ring ? e.ring.size() : 0u) << path;
  ASSERT_EQ(s.time_s.size(), with_time ? e.time_raw_s.size() : 0u) << path;
  double lo = 1e9, hi = -1e9;
  for (double t : e.time_raw_s) {
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  const double mid = 0.5 * (lo + hi);
  size_t bad = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    bool ok = s.points[i] == e.points[i] && s.intensity[i] == e.intensity[i];
    if (with_ring) ok = ok && s.ring[i] == e.ring[i];
    if (with_time) ok = ok && std::abs(s.time_s[i] - (e.time_raw_s[i] - mid)) <= 1e-7;
    if (!ok && bad++ < 5) {
      ADD_FAILURE() << path << ": point " << i << " (" << s.points[i].transpose() << ") expected ("
                    << e.points[i].transpose() << ")";
    }
  }
  EXPECT_EQ(bad, 0u) << path;
  if (with_time) {
    // The log's convention: relative to the middle of the turn.
    const auto [tmin, tmax] = std::minmax_element(s.time_s.begin(), s.time_s.end());
    EXPECT_NEAR(*tmin + *tmax, 0.0, 1e-6);
  }
}

TEST_F(ImportTest, EveryLayoutRoundTripsEveryPoint) {
  const RunResult r = Import("layouts", "--bag=" + Quote(Bag("layouts.bag")) +
                                            " --truth_topic=/novatel_data/inspvax --pose_topic=/novatel_data/inspvax"
                                            " --antenna_in_lidar_m=0.1,-0.2,0.35 --ego_box_m=-1,-1,-2,3,1,0.5"
                                            " --lidar_model=HDL-32E --lidar_height_m=1.9");
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string log = dir_ + "/layouts";
  const auto index = ReadCsv(log + "/lidar/index.csv");
  ASSERT_EQ(index.size(), 4u);
  for (size_t k = 0; k < index.size(); ++k) {
    EXPECT_EQ(index[k][0], "2051");
    EXPECT_NEAR(std::stod(index[k][1]), kScanMiddleTow0 + k, 1e-6) << "scan " << k;
  }
  const size_t n = nuscenes_.points.size();
  // 0: Velodyne XYZIRT float32; 2: the same big-endian.
  ExpectScan(log + "/lidar/" + index[0][2], InOrder(nuscenes_, Identity(n)), true, true);
  ExpectScan(log + "/lidar/" + index[2][2], InOrder(nuscenes_, Identity(n)), true, true);
  // 1: float64 KITTI, no ring, no time.
  ExpectScan(log + "/lidar/" + index[1][2], InOrder(kitti_, Identity(kitti_.points.size())), false, false);
  // 3: organized by ring, NaN returns dropped: row-major order of the rings.
  std::map<uint16_t, std::vector<size_t>> by_ring;
  for (size_t i = 0; i < n; ++i) by_ring[nuscenes_.ring[i]].push_back(i);
  std::vector<size_t> order;
  size_t width = 0;
  for (const auto& [ring, idx] : by_ring) width = std::max(width, idx.size() + 3);  // make_test_bags.py
  for (const auto& [ring, idx] : by_ring) order.insert(order.end(), idx.begin(), idx.end());
  ExpectScan(log + "/lidar/" + index[3][2], InOrder(nuscenes_, order), true, true);
  const size_t nan_returns = by_ring.size() * width - n;
  ASSERT_GT(nan_returns, 0u);

  // The summary counts what was dropped.
  const std::string json = ReadWholeFile(log + "/import.json");
  EXPECT_NE(json.find("\"points_nonfinite_dropped\": " + std::to_string(nan_returns)), std::string::npos) << json;
  EXPECT_NE(json.find("\"points_written\": " + std::to_string(3 * n + kitti_.points.size())), std::string::npos) << json;
  EXPECT_NE(json.find("\"lidar_time_field\": \"time\""), std::string::npos) << json;
  EXPECT_NE(r.output.find(std::to_string(nan_returns) + " non-finite points dropped"), std::string::npos) << r.output;
  const std::string settings = ReadWholeFile(log + "/skygraph_import.flags");
  EXPECT_NE(settings.find("--truth_topic=/novatel_data/inspvax\n"), std::string::npos) << settings;
  EXPECT_NE(settings.find("--lidar_stamp=end\n"), std::string::npos) << settings;

  // rig.flags: the extrinsic, the footprint and the time offset.
  const std::string rig = ReadWholeFile(log + "/rig.flags");
  EXPECT_NE(rig.find("--antenna_in_lidar_m=0.1000,-0.2000,0.3500\n"), std::string::npos) << rig;
  EXPECT_NE(rig.find("--ego_box_m=-1,-1,-2,3,1,0.5\n"), std::string::npos) << rig;
  EXPECT_NE(rig.find("--lidar_model=HDL-32E\n"), std::string::npos) << rig;
  EXPECT_NE(rig.find("--lidar_height_m=1.9\n"), std::string::npos) << rig;
  EXPECT_NE(rig.find("--utc_to_gpst_s=18 "), std::string::npos) << rig;
  auto parsed = ReadRigFlags(log + "/rig.flags");  // the tools' reader takes it
  ASSERT_TRUE(parsed.ok()) << parsed.message();
  ASSERT_TRUE(parsed->antenna_in_lidar_m.has_value());
  EXPECT_DOUBLE_EQ(parsed->antenna_in_lidar_m->y(), -0.2);

  // truth.csv: the SPAN truth rows, height above the ellipsoid again (altitude + undulation).
  std::vector<std::vector<std::string>> source;
  {
    std::ifstream in(SharedData(kTst + "/groundTruth_TST.csv"));
    std::string line;
    while (source.size() < static_cast<size_t>(kTruthRows) && std::getline(in, line)) source.push_back(SplitFields(line, ','));
  }
  const auto truth = ReadCsv(log + "/truth.csv");
  ASSERT_EQ(truth.size(), static_cast<size_t>(kTruthRows));
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(truth[i][0], source[i][0]);
    EXPECT_DOUBLE_EQ(std::stod(truth[i][1]), std::stod(source[i][1]));
    EXPECT_NEAR(std::stod(truth[i][2]), std::stod(source[i][2]), 1e-9);
    EXPECT_NEAR(std::stod(truth[i][3]), std::stod(source[i][3]), 1e-9);
    EXPECT_NEAR(std::stod(truth[i][4]), std::stod(source[i][4]), 1e-4);
  }
  // pose.csv from the same INSPVAX: roll and pitch as written, heading in [0, 360).
  auto poses = ReadPoseCsv(log + "/pose.csv");
  ASSERT_TRUE(poses.ok()) << poses.message();
  ASSERT_EQ(poses->size(), static_cast<size_t>(kTruthRows));
  for (size_t i = 0; i < poses->size(); ++i) {
    EXPECT_NEAR(Deg((*poses)[i].attitude.roll_rad), 0.5 + 0.1 * i, 1e-6);
    EXPECT_NEAR(Deg((*poses)[i].attitude.pitch_rad), -1.0 + 0.05 * i, 1e-6);
    EXPECT_GE(Deg((*poses)[i].attitude.heading_rad), 0.0);
    EXPECT_LT(Deg((*poses)[i].attitude.heading_rad), 360.0);
  }
}

TEST_F(ImportTest, OusterLayoutNanosecondTimesFromTheStart) {
  const RunResult r = Import("ouster", "--bag=" + Quote(Bag("layouts.bag")) +
                                           " --lidar_topic=/os_cloud_node/points --lidar_stamp=start");
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto index = ReadCsv(dir_ + "/ouster/lidar/index.csv");
  ASSERT_EQ(index.size(), 1u);
  EXPECT_NEAR(std::stod(index[0][1]), kOusterMiddleTow, 1e-6);
  // The message carries t = round(time * 1e9) ns, ring as uint8, intensity as uint16.
  Expected e = InOrder(av2_, Identity(av2_.points.size()));
  for (double& t : e.time_raw_s) t = static_cast<double>(std::llround(t * 1e9)) * 1e-9;
  ExpectScan(dir_ + "/ouster/lidar/" + index[0][2], e, true, true);
  EXPECT_NE(ReadWholeFile(dir_ + "/ouster/import.json").find("\"lidar_time_field\": \"t\""), std::string::npos);
}

TEST_F(ImportTest, TruthAndPoseTypesAgree) {
  const std::string bag = " --lidar_topic= --bag=" + Quote(Bag("layouts.bag"));
  ASSERT_EQ(Import("t_inspvax", bag + " --truth_topic=/novatel_data/inspvax --pose_topic=/novatel_data/inspvax").rc, 0);
  const RunResult fix = Import("t_fix", bag + " --truth_topic=/fix --pose_topic=/odom");
  ASSERT_EQ(fix.rc, 0) << fix.output;
  ASSERT_EQ(Import("t_pvt", bag + " --truth_topic=/navpvt --pose_topic=/pose").rc, 0);
  const auto ref = ReadCsv(dir_ + "/t_inspvax/truth.csv");
  const auto from_fix = ReadCsv(dir_ + "/t_fix/truth.csv");
  const auto from_pvt = ReadCsv(dir_ + "/t_pvt/truth.csv");
  ASSERT_EQ(ref.size(), static_cast<size_t>(kTruthRows));
  // NavSatFix row 3 has no fix and NavPVT row 5 is not gnssFixOK: both dropped and counted.
  ASSERT_EQ(from_fix.size(), ref.size() - 1);
  ASSERT_EQ(from_pvt.size(), ref.size() - 1);
  EXPECT_NE(fix.output.find("1 without a valid fix"), std::string::npos) << fix.output;
  EXPECT_NE(ReadWholeFile(dir_ + "/t_fix/import.json").find("\"skipped\": 1"), std::string::npos);
  for (size_t i = 0, j = 0; i < ref.size(); ++i) {
    if (i == 3) continue;
    // UTC header stamps + 18 s (the navigation header) = the NovAtel GPST.
    EXPECT_NEAR(std::stod(from_fix[j][1]), std::stod(ref[i][1]), 1e-6) << i;
    EXPECT_EQ(from_fix[j][2], ref[i][2]);
    EXPECT_NEAR(std::stod(from_fix[j][4]), std::stod(ref[i][4]), 1e-4);
    ++j;
  }
  for (size_t i = 0, j = 0; i < ref.size(); ++i) {
    if (i == 5) continue;
    EXPECT_NEAR(std::stod(from_pvt[j][1]), std::stod(ref[i][1]), 1e-6) << i;  // iTOW, week from the bag time
    EXPECT_NEAR(std::stod(from_pvt[j][2]), std::stod(ref[i][2]), 1e-7);     // 1e-7 deg units
    EXPECT_NEAR(std::stod(from_pvt[j][4]), std::stod(ref[i][4]), 1e-3);     // mm
    ++j;
  }
  // Quaternions of Odometry and PoseStamped give INSPVAX's roll, pitch and azimuth back.
  auto a = ReadPoseCsv(dir_ + "/t_inspvax/pose.csv");
  auto b = ReadPoseCsv(dir_ + "/t_fix/pose.csv");
  auto c = ReadPoseCsv(dir_ + "/t_pvt/pose.csv");
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  ASSERT_EQ(a->size(), b->size());
  ASSERT_EQ(a->size(), c->size());
  for (size_t i = 0; i < a->size(); ++i) {
    for (const auto* other : {&b.value(), &c.value()}) {
      EXPECT_NEAR((*other)[i].time - (*a)[i].time, 0.0, 1e-6);
      EXPECT_NEAR(Deg((*other)[i].attitude.roll_rad), Deg((*a)[i].attitude.roll_rad), 1e-6);
      EXPECT_NEAR(Deg((*other)[i].attitude.pitch_rad), Deg((*a)[i].attitude.pitch_rad), 1e-6);
      EXPECT_NEAR(std::remainder(Deg((*other)[i].attitude.heading_rad - (*a)[i].attitude.heading_rad), 360.0), 0.0, 1e-6);
    }
  }
}

TEST_F(ImportTest, TimeOffsetFromNavHeaderFlagOrTable) {
  const std::string bag = " --lidar_topic= --truth_topic=/fix --bag=" + Quote(Bag("layouts.bag"));
  const std::string obs = " --obs=" + Quote(SharedData(kTst + "/COM3_190428_124409.obs"));
  // GPS navigation header: LEAP SECONDS 18.
  ASSERT_EQ(Import("leap_gps", bag, true).rc, 0);
  std::string json = ReadWholeFile(dir_ + "/leap_gps/import.json");
  EXPECT_NE(json.find("\"utc_to_gpst_s\": 18"), std::string::npos) << json;
  EXPECT_NE(json.find("hksc1180.19n:6: LEAP SECONDS"), std::string::npos) << json;
  // BeiDou navigation header: LEAP SECONDS 4 is BDT - UTC, + 14 s.
  RunResult r = Import("leap_bds", bag + obs + " --nav=" + Quote(SharedData(kTst + "/hksc1180.19b")), false);
  ASSERT_EQ(r.rc, 0) << r.output;
  json = ReadWholeFile(dir_ + "/leap_bds/import.json");
  EXPECT_NE(json.find("\"utc_to_gpst_s\": 18"), std::string::npos) << json;
  EXPECT_NE(json.find("BDT - UTC + 14 s"), std::string::npos) << json;
  // A header without LEAP SECONDS: the table at the bag's date.
  {
    std::ifstream in(SharedData(kTst + "/hksc1180.19n"));
    std::ofstream out(dir_ + "/no_leap.19n");
    for (std::string line; std::getline(in, line);) {
      if (line.find("LEAP SECONDS") == std::string::npos) out << line << "\n";
    }
  }
  r = Import("leap_table", bag + obs + " --nav=" + Quote(dir_ + "/no_leap.19n"), false);
  ASSERT_EQ(r.rc, 0) << r.output;
  json = ReadWholeFile(dir_ + "/leap_table/import.json");
  EXPECT_NE(json.find("\"leap_source\": \"leap second table at 2019-04-28 (UTC)\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"utc_to_gpst_s\": 18"), std::string::npos) << json;
  // The flag wins, is written to rig.flags, and moves every UTC stamp.
  r = Import("leap_flag", bag + " --utc_to_gpst_s=17");
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("warning: GPST - UTC = 17 s (--utc_to_gpst_s) differs from the leap second table's 18 s"),
            std::string::npos)
      << r.output;
  EXPECT_NE(ReadWholeFile(dir_ + "/leap_flag/rig.flags").find("--utc_to_gpst_s=17 "), std::string::npos);
  const auto a = ReadCsv(dir_ + "/leap_gps/truth.csv"), b = ReadCsv(dir_ + "/leap_flag/truth.csv");
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(std::stod(b[i][1]) - std::stod(a[i][1]), -1.0, 1e-6);
}

TEST(ImportTime, LeapSecondsFromNavHeaders) {
  SKYGRAPH_REQUIRE_DATA("gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_MN.rnx");
  std::string source;
  auto mixed = LeapSecondsFromNavHeaders({SharedData("gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_MN.rnx")}, &source);
  ASSERT_TRUE(mixed.ok()) << mixed.message();
  EXPECT_EQ(mixed.value(), 18);
  auto old = LeapSecondsFromNavHeaders({SharedData("gnss/rtklib_brdc_sp3_20100701/brdc1820.10n")}, &source);
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old.value(), 15);  // RINEX 2, 2010
  auto both = LeapSecondsFromNavHeaders(
      {SharedData("gnss/hk_tst_ublox_m8t_20190428/hksc1180.19n"), SharedData("gnss/hk_tst_ublox_m8t_20190428/hksc1180.19b")},
      &source);
  ASSERT_TRUE(both.ok()) << both.message();
  EXPECT_EQ(both.value(), 18);
  auto disagree = LeapSecondsFromNavHeaders(
      {SharedData("gnss/hk_tst_ublox_m8t_20190428/hksc1180.19n"), SharedData("gnss/rtklib_brdc_sp3_20100701/brdc1820.10n")},
      &source);
  ASSERT_FALSE(disagree.ok());
  EXPECT_NE(disagree.message().find("brdc1820.10n:7: LEAP SECONDS gives GPST - UTC = 15 s"), std::string::npos)
      << disagree.message();
}

TEST(ImportRig, AttitudeFromQuaternionInvertsTheRigRotation) {
  // Identity: the vehicle's x axis points east.
  Attitude a = AttitudeFromEnuQuaternion(1, 0, 0, 0);
  EXPECT_NEAR(a.heading_deg, 90.0, 1e-12);
  EXPECT_NEAR(a.roll_deg, 0.0, 1e-12);
  EXPECT_NEAR(a.pitch_deg, 0.0, 1e-12);
  // R_enu_lidar of perception/rig.h as a quaternion gives its angles back.
  for (const auto& [roll, pitch, heading] : {std::tuple{3.0, -2.0, 10.0}, {-10.0, 15.0, 200.0}, {0.0, 0.0, 359.5},
                                             {20.0, -30.0, 90.0}}) {
    perception::RigAttitude att;
    att.roll_rad = roll * M_PI / 180;
    att.pitch_rad = pitch * M_PI / 180;
    att.heading_rad = heading * M_PI / 180;
    const Eigen::Quaterniond q(perception::RotationEnuFromLidar(att));
    const Attitude back = AttitudeFromEnuQuaternion(q.w(), q.x(), q.y(), q.z());
    EXPECT_NEAR(back.roll_deg, roll, 1e-9);
    EXPECT_NEAR(back.pitch_deg, pitch, 1e-9);
    EXPECT_NEAR(back.heading_deg, heading, 1e-9);
  }
}

TEST(ImportRig, AntennaCalibrationFile) {
  const std::string dir = ::testing::TempDir();
  const std::string path = dir + "/calib_" + std::to_string(::getpid()) + ".txt";
  {
    std::ofstream f(path);
    f << "# T_lidar_antenna\n[1, 0, 0, 0.12;\n 0, 1, 0, -0.05;\n 0, 0, 1, 0.8;\n 0, 0, 0, 1]\n";
  }
  auto a = ReadAntennaCalibration(path);
  ASSERT_TRUE(a.ok()) << a.message();
  EXPECT_DOUBLE_EQ(a->x(), 0.12);
  EXPECT_DOUBLE_EQ(a->y(), -0.05);
  EXPECT_DOUBLE_EQ(a->z(), 0.8);
  {
    std::ofstream f(path);
    f << "1 0 0 0.12\n0 1 0 x\n";
  }
  auto bad = ReadAntennaCalibration(path);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find(":2: expected numbers"), std::string::npos) << bad.message();
  {
    std::ofstream f(path);
    f << "1 0 0 0.12 0 1 0 0\n";
  }
  EXPECT_NE(ReadAntennaCalibration(path).message().find("found 8"), std::string::npos);
  std::remove(path.c_str());
}

TEST_F(ImportTest, BadBagsGiveClearErrors) {
  const std::string layouts = " --bag=" + Quote(Bag("layouts.bag"));
  const std::string errors = " --lidar_topic= --bag=" + Quote(Bag("errors.bag"));
  struct Case {
    std::string name, flags;
    std::vector<std::string> expect;
  };
  // A copy of the bag cut in the middle (its index, at the end, is lost).
  {
    const std::vector<uint8_t> bytes = ReadBytes(Bag("layouts.bag"));
    std::ofstream out(Bag("truncated.bag"), std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size() * 6 / 10));
  }
  const std::vector<Case> cases = {
      {"e_missing_topic", layouts + " --lidar_topic=/points_raw", {"layouts.bag", "no topic /points_raw (--lidar_topic)"}},
      {"e_truncated", " --bag=" + Quote(Bag("truncated.bag")), {"truncated.bag", "truncated, unindexed or not a ROS 1 bag"}},
      {"e_unknown_type",
       errors + " --truth_topic=/custom_truth",
       {"errors.bag", "topic /custom_truth has type my_msgs/Fix: unknown message type for --truth_topic"}},
      {"e_missing_field",
       errors + " --truth_topic=/inspvax_no_latitude",
       {"topic /inspvax_no_latitude", "novatel_msgs/INSPVAX (as the bag defines it) has no scalar field 'latitude'"}},
      {"e_undefined_nested",
       errors + " --truth_topic=/inspvax_undefined_header",
       {"novatel_msgs/CommonHeader, which the message definition does not define"}},
      {"e_short_message",
       errors + " --truth_topic=/short_fix",
       {"errors.bag: topic /short_fix: message index 1: sensor_msgs/NavSatFix: message of", "ends inside field"}},
      {"e_short_cloud",
       " --lidar_topic=/short_cloud --bag=" + Quote(Bag("errors.bag")),
       {"errors.bag: topic /short_cloud: message index 2: malformed PointCloud2: data has", "needs"}},
      {"e_wrong_lidar_type",
       layouts + " --lidar_topic=/fix",
       {"topic /fix has type sensor_msgs/NavSatFix: --lidar_topic takes sensor_msgs/PointCloud2"}},
  };
  for (const Case& c : cases) {
    const RunResult r = Import(c.name, c.flags);
    EXPECT_EQ(r.rc, 1) << c.name << ": " << r.output;
    for (const std::string& e : c.expect) EXPECT_NE(r.output.find(e), std::string::npos) << c.name << ": " << r.output;
  }
}

TEST_F(ImportTest, UsageErrorsExitTwo) {
  const std::string bag = " --bag=" + Quote(Bag("layouts.bag"));
  EXPECT_EQ(Shell(Quote(kImporter) + bag).rc, 2);  // no --out
  EXPECT_EQ(Import("u1", bag + " --lidar_stamp=first").rc, 2);
  EXPECT_EQ(Import("u2", " --bag=" + Quote(Bag("absent.bag"))).rc, 2);
  EXPECT_EQ(Import("u3", bag + " --no_such_flag=1").rc, 2);
  EXPECT_EQ(Import("u4", bag + " --antenna_in_lidar_m=1,2").rc, 2);
  EXPECT_EQ(Import("u5", bag + " --ego_box_m=1,1,1,0,0,0").rc, 2);
  EXPECT_EQ(Import("u6", bag, false).rc, 2);  // no GNSS
  ASSERT_TRUE(MakeDirs(dir_ + "/used/x"));
  const RunResult used = Import("used", bag);
  EXPECT_EQ(used.rc, 2) << used.output;
  EXPECT_NE(used.output.find("exists and is not empty"), std::string::npos) << used.output;
}

// The closing note of issue 14: a bag with the real LiDAR scans (AV2 with a
// bus beside the car, KITTI) whose stamps are moved onto epochs of the real
// UrbanNav drive, with its SPAN truth, imported with the drive's RINEX, then
// solved and detected. The scans were not recorded in Hong Kong: the shift is
// there so that observations and scans share times.
TEST_F(ImportTest, ImportedLogIsSolvedAndDetected) {
  RunResult r = Shell(Quote(kPython) + " " + Quote(kScript) + " demo " + Quote(dir_ + "/scans") + " " +
                    Quote(SharedData(kTst + "/groundTruth_TST.csv")) + " " +
                    Quote(SharedData(kTst + "/COM3_190428_124409.obs")) + " " + Quote(dir_));
  ASSERT_EQ(r.rc, 0) << r.output;
  std::vector<double> epochs;
  {
    std::istringstream in(r.output);
    for (double t; in >> t;) epochs.push_back(t);
  }
  ASSERT_EQ(epochs.size(), 3u) << r.output;
  r = Shell(Quote(kImporter) + " --out=" + Quote(dir_ + "/demo") + " --bag=" + Quote(Bag("demo.bag")) +
          " --obs=" + Quote(SharedData(kTst + "/COM3_190428_124409.obs")) +
          " --nav=" + Quote(SharedData(kTst + "/hksc1180.19n")) + "," + Quote(SharedData(kTst + "/hksc1180.19b")) +
          " --truth_topic=/novatel_data/inspvax --pose_topic=/novatel_data/inspvax"
          " --antenna_in_lidar_m=1.0,0.0,1.5 --lidar_model=VLP-32C");
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string log = dir_ + "/demo";
  const auto index = ReadCsv(log + "/lidar/index.csv");
  ASSERT_EQ(index.size(), 3u);
  for (size_t k = 0; k < 3; ++k) EXPECT_NEAR(std::stod(index[k][1]), epochs[k], 1e-6);

  const std::string bin = std::string(SKYGRAPH_BINARY_DIR) + "/apps/";
  r = Shell(Quote(bin + "skygraph_solve") + " --log=" + Quote(log) + " --modes=wls_esf --out=" + Quote(dir_ + "/demo_solve"));
  ASSERT_EQ(r.rc, 0) << r.output;
  const std::string summary = ReadWholeFile(dir_ + "/demo_solve/summary.json");
  // 60 s of truth.csv (TOW 46701-46760) against the 1760 epochs of the drive.
  EXPECT_NE(summary.find("\"truth_epochs\": 60"), std::string::npos) << summary;

  r = Shell(Quote(bin + "skygraph_detect") + " --input=" + Quote(log) + " --out=" + Quote(dir_ + "/demo_detect"));
  ASSERT_EQ(r.rc, 0) << r.output;
  const auto boxes = ReadCsv(dir_ + "/demo_detect/boxes.csv");
  std::map<std::string, int> buses;
  for (const auto& b : boxes) buses[b[0]] += b[1] == "bus" && b.back() == "0";
  EXPECT_EQ(buses[index[0][2]], 1);  // the AV2 bus, in both of its scans
  EXPECT_EQ(buses[index[2][2]], 1);
  EXPECT_EQ(buses[index[1][2]], 0);  // KITTI: cars only
  const auto nlos = ReadCsv(dir_ + "/demo_detect/nlos.csv");
  std::map<std::string, int> rows_per_epoch;
  for (const auto& n : nlos) rows_per_epoch[n[1]]++;
  EXPECT_EQ(rows_per_epoch.size(), 3u);  // every scan served its GNSS epoch
}

// No raw u-blox log is among the shared data: make_test_ubx.py writes
// RXM-RAWX from the first 120 epochs of the UrbanNav M8T observations and
// RXM-SFRBX subframes 1-3 from the GPS ephemerides of its navigation file.
// skygraph_import --ubx runs convbin; its RINEX must give back the source.
TEST(ImportUbx, ConvbinRinexAgreesWithTheSource) {
  SKYGRAPH_REQUIRE_DATA("gnss/hk_tst_ublox_m8t_20190428/COM3_190428_124409.obs");
  if (kPlainPython.empty()) GTEST_SKIP() << "no python3 found";
  if (Shell("command -v convbin").rc != 0) GTEST_SKIP() << "convbin not found (Debian package rtklib)";
  const std::string dir = ::testing::TempDir() + "skygraph_import_ubx_" + std::to_string(::getpid());
  ASSERT_TRUE(MakeDirs(dir));
  const std::string obs = SharedData(kTst + "/COM3_190428_124409.obs"), nav = SharedData(kTst + "/hksc1180.19n");
  RunResult r = Shell(Quote(kPlainPython) + " " + Quote(kUbxScript) + " " + Quote(obs) + " " + Quote(nav) + " 120 " +
                      Quote(dir + "/m8t.ubx"));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(r.output.find("120 epochs, 24 GPS ephemerides"), std::string::npos) << r.output;
  r = Shell(Quote(kImporter) + " --ubx=" + Quote(dir + "/m8t.ubx") + " --out=" + Quote(dir + "/log"));
  ASSERT_EQ(r.rc, 0) << r.output;

  // Observations: every epoch, satellite and value of the source.
  auto src = RinexObsReader::Open(obs);
  auto got = RinexObsReader::Open(dir + "/log/gnss/obs.rnx");
  ASSERT_TRUE(src.ok() && got.ok()) << src.message() << got.message();
  ObsEpoch a, b;
  int epochs = 0;
  size_t values = 0;
  while (epochs < 120 && src.value()->Next(&a)) {
    ASSERT_TRUE(got.value()->Next(&b)) << "epoch " << epochs;
    ++epochs;
    EXPECT_NEAR(b.time - a.time, 0.0, 1e-7) << a.time.ToString();
    ASSERT_EQ(a.sats.size(), b.sats.size()) << a.time.ToString();
    for (const SatObservation& sa : a.sats) {
      const SatObservation* sb = nullptr;
      for (const SatObservation& x : b.sats) {
        if (x.sat == sa.sat) sb = &x;
      }
      ASSERT_NE(sb, nullptr) << sa.sat.ToString() << " at " << a.time.ToString();
      EXPECT_EQ(sb->code, sa.code);
      EXPECT_NEAR(sb->pseudorange_m, sa.pseudorange_m, 5e-4);
      EXPECT_EQ(HasValue(sb->carrier_cycles), HasValue(sa.carrier_cycles));
      if (HasValue(sa.carrier_cycles)) {
        // Observed: convbin 2.4.3 b34 writes the phase of the BeiDou GEO
        // satellites (C01-C05) half a cycle above the cpMes it decodes; the
        // source file (RTKCONV 2.4.3 b30 from the M8T's own raw data) does not.
        const bool bds_geo = sa.sat.system() == GnssSystem::kBeidou && sa.sat.prn() <= 5;
        EXPECT_NEAR(sb->carrier_cycles, sa.carrier_cycles + (bds_geo ? 0.5 : 0.0), 5e-4) << sa.sat.ToString();
      }
      EXPECT_NEAR(sb->doppler_hz, sa.doppler_hz, 1.5e-3);  // doMes is a float32
      EXPECT_EQ(sb->cn0_dbhz, sa.cn0_dbhz);
      ++values;
    }
  }
  EXPECT_EQ(epochs, 120);
  EXPECT_FALSE(got.value()->Next(&b));
  EXPECT_GT(values, 1400u);  // satellite-epochs compared (1443)

  // Ephemerides: each of the 24 decoded from the subframes equals its source record.
  auto src_nav = ReadRinexNavFiles({nav});
  auto got_nav = ReadRinexNavFiles({dir + "/log/gnss/nav.rnx"});
  ASSERT_TRUE(src_nav.ok() && got_nav.ok()) << src_nav.message() << got_nav.message();
  EXPECT_EQ(got_nav->NumKepler(), 24u);
  int matched = 0;
  for (int prn = 1; prn <= 32; ++prn) {
    const SatId sat{GnssSystem::kGps, prn};
    for (const KeplerEphemeris& e : got_nav->kepler(sat)) {
      const KeplerEphemeris* s = nullptr;
      for (const KeplerEphemeris& c : src_nav->kepler(sat)) {
        if (c.toe == e.toe && c.iode == e.iode) s = &c;
      }
      ASSERT_NE(s, nullptr) << sat.ToString() << " toe " << e.toe.ToString();
      ++matched;
      // Each field against its source within 1/100 of the message's resolution
      // (IS-GPS-200 scale factors): the same integer went through the
      // subframe. (The HKSC file's rate terms sit 5e-4 resolution steps off
      // the grid: its writer converted semicircles with a slightly short pi.)
      const double sc = M_PI;
      const std::tuple<double, double, double> fields[] = {
          {e.af0_s, s->af0_s, std::ldexp(1, -31)}, {e.af1_sps, s->af1_sps, std::ldexp(1, -43)},
          {e.af2_sps2, s->af2_sps2, std::ldexp(1, -55)}, {e.sqrt_a_sqrtm, s->sqrt_a_sqrtm, std::ldexp(1, -19)},
          {e.e, s->e, std::ldexp(1, -33)}, {e.i0_rad, s->i0_rad, sc * std::ldexp(1, -31)},
          {e.omega0_rad, s->omega0_rad, sc * std::ldexp(1, -31)}, {e.omega_rad, s->omega_rad, sc * std::ldexp(1, -31)},
          {e.m0_rad, s->m0_rad, sc * std::ldexp(1, -31)}, {e.delta_n_radps, s->delta_n_radps, sc * std::ldexp(1, -43)},
          {e.idot_radps, s->idot_radps, sc * std::ldexp(1, -43)},
          {e.omega_dot_radps, s->omega_dot_radps, sc * std::ldexp(1, -43)}, {e.cuc_rad, s->cuc_rad, std::ldexp(1, -29)},
          {e.cus_rad, s->cus_rad, std::ldexp(1, -29)}, {e.crc_m, s->crc_m, std::ldexp(1, -5)},
          {e.crs_m, s->crs_m, std::ldexp(1, -5)}, {e.cic_rad, s->cic_rad, std::ldexp(1, -29)},
          {e.cis_rad, s->cis_rad, std::ldexp(1, -29)}, {e.tgd_s[0], s->tgd_s[0], std::ldexp(1, -31)},
          {e.toe_sow_s, s->toe_sow_s, 16.0}, {e.ura_m, s->ura_m, 0.01}};
      for (size_t k = 0; k < std::size(fields); ++k) {
        const auto [x, y, step] = fields[k];
        EXPECT_LE(std::abs(x - y), 0.01 * step) << sat.ToString() << " field " << k << ": " << x << " vs " << y;
      }
      EXPECT_TRUE(e.toc == s->toc);
      EXPECT_NEAR(e.ttr - s->ttr, 0.0, 1e-9);
      EXPECT_EQ(e.iodc, s->iodc);
      EXPECT_EQ(e.health, s->health);
      EXPECT_EQ(e.week, s->week);
    }
  }
  EXPECT_EQ(matched, 24);

  // The converted log solves (GPS only: the subframes are GPS LNAV).
  r = Shell(Quote(std::string(SKYGRAPH_BINARY_DIR) + "/apps/skygraph_solve") + " --log=" + Quote(dir + "/log") +
            " --modes=wls_esf --out=" + Quote(dir + "/solve"));
  ASSERT_EQ(r.rc, 0) << r.output;
  EXPECT_NE(ReadWholeFile(dir + "/solve/summary.json").find("\"epochs\": 120"), std::string::npos);

  // No RXM-RAWX: a clear error naming the file.
  {
    std::ofstream f(dir + "/empty.ubx", std::ios::binary);
    f << "not a u-blox file";
  }
  r = Shell(Quote(kImporter) + " --ubx=" + Quote(dir + "/empty.ubx") + " --out=" + Quote(dir + "/log2"));
  EXPECT_EQ(r.rc, 1) << r.output;
  EXPECT_NE(r.output.find("empty.ubx: convbin wrote no observation epoch"), std::string::npos) << r.output;
  Shell("rm -rf " + Quote(dir));
}

}  // namespace
}  // namespace skygraph::import
