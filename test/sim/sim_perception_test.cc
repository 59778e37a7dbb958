// The simulated scans pass through the perception pipeline (issue 4): in
// every scan where at least 500 points of a bus are visible (bus-stop
// scenario; while driving: every scan with the bus beside the car, and at
// least 95 % of all such scans, end-on views included),
// BusDetector (default options) finds a bus whose extended box is where the
// simulated bus is (sim/objects.csv: its centre and visible points). The
// PCD files are read back with perception's reader.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "apps/sim/simulator.h"
#include "perception/bus_detector.h"
#include "perception/scan_io.h"

namespace skygraph::sim {
namespace {

struct Outcome {
  int scans_with_visible_bus = 0;  // a bus with >= 500 visible points
  int detected = 0;
  int side_views = 0;              // ... of which the bus is beside the sensor (|x| < half its length)
  int side_detected = 0;
  int false_buses = 0;
};

// The rows of sim/objects.csv (the simulator's truth per scan), by scan file.
struct TrueVehicle {
  std::string kind;
  Eigen::Vector2d center_lidar_m;
  int visible_points = 0;
};
std::map<std::string, std::vector<TrueVehicle>> ReadObjects(const std::string& path) {
  std::map<std::string, std::vector<TrueVehicle>> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("scan_file,gps_week,gps_tow_s,object_id,kind,cx_m,cy_m", 0), 0u) << line;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string item;
    while (std::getline(ss, item, ',')) f.push_back(item);
    EXPECT_GE(f.size(), 17u) << line;  // 19 since visible_length_m, visible_top_m (empty: no points)
    if (f.size() < 17u) continue;
    out[f[0]].push_back(TrueVehicle{f[4], Eigen::Vector2d(std::stod(f[5]), std::stod(f[6])), std::stoi(f[12])});
  }
  return out;
}

// extra: scenario flags applied over the file's ("vehicle=car,101,3.8,0").
Outcome SimulateAndDetect(const std::string& scenario, double duration_s, const std::string& dir, bool side_only,
                          const std::vector<std::string>& extra = {},
                          const perception::DetectorOptions& detector_options = perception::DetectorOptions(),
                          bool expect_found = true) {
  auto o = ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/" + scenario);
  EXPECT_TRUE(o.ok()) << o.message();
  ScenarioOptions options = o.value();
  options.duration_s = duration_s;
  for (const std::string& flag : extra) {
    const Status st = ApplyScenarioFlag(flag, "extra: ", 0, &options);
    EXPECT_TRUE(st.ok()) << st.message();
  }
  auto report = SimulateLog(options, dir);
  EXPECT_TRUE(report.ok()) << report.message();
  const auto objects = ReadObjects(dir + "/sim/objects.csv");
  perception::BusDetector detector{detector_options};
  Outcome out;
  const int num_scans = static_cast<int>(std::floor(options.duration_s * options.lidar_rate_hz + 1e-9));
  for (int j = 0; j < num_scans; j += options.lidar_keep_every) {
    char name[32];
    std::snprintf(name, sizeof(name), "%06d.pcd", j);
    auto scan = perception::ReadScan(dir + "/lidar/" + name);
    EXPECT_TRUE(scan.ok()) << scan.message();
    if (!scan.ok()) continue;
    const perception::DetectionResult result = detector.Detect(scan->points);
    const auto it = objects.find(name);
    const std::vector<TrueVehicle> none;
    const std::vector<TrueVehicle>& truth = it == objects.end() ? none : it->second;
    std::vector<Eigen::Vector2d> true_centres;
    for (const TrueVehicle& v : truth) {
      if (v.kind != "bus") continue;
      const Eigen::Vector2d c_lidar = v.center_lidar_m;
      true_centres.push_back(c_lidar);
      if (v.visible_points < 500) continue;
      ++out.scans_with_visible_bus;
      bool found = false;
      std::string nearest;  // the cluster nearest to the bus, for the message
      double nearest_m = 1e9;
      for (const perception::Detection& d : result.detections) {
        if (d.bus && (d.extended.center_m.head<2>() - c_lidar).norm() < 2.0) found = true;
        const double dist = (d.box.center_m.head<2>() - c_lidar).norm();
        if (dist < nearest_m) {
          nearest_m = dist;
          char buf[256];
          std::snprintf(buf, sizeof(buf), "centre (%.2f, %.2f, %.2f) %.2f x %.2f x %.2f m, yaw %.1f deg, %d points: %s",
                        d.box.center_m.x(), d.box.center_m.y(), d.box.center_m.z(), d.box.length_m, d.box.width_m,
                        d.box.height_m, d.box.yaw_rad * 57.29578, d.points,
                        d.bus ? "bus" : d.why_not_bus.c_str());
          nearest = buf;
        }
      }
      const bool side_view = std::abs(c_lidar.x()) < 0.5 * options.bus_size_m.x();
      if (expect_found && (side_view || !side_only)) {
        EXPECT_TRUE(found) << scenario << " scan " << j << ": bus with " << v.visible_points
                           << " visible points at lidar (" << c_lidar.x() << ", " << c_lidar.y()
                           << ") not detected (" << result.NumBuses() << " buses detected); nearest cluster: " << nearest;
      } else if (expect_found && !found) {
        std::cout << scenario << " scan " << j << ": bus seen end-on at lidar (" << c_lidar.x() << ", "
                  << c_lidar.y() << ") with " << v.visible_points << " points not detected; nearest cluster: " << nearest
                  << "\n";
      }
      out.detected += found;
      out.side_views += side_view;
      out.side_detected += side_view && found;
    }
    for (const perception::Detection& d : result.detections) {
      if (!d.bus) continue;
      bool near_true = false;
      for (const Eigen::Vector2d& c : true_centres) near_true = near_true || (d.extended.center_m.head<2>() - c).norm() < 4.0;
      out.false_buses += !near_true;
      if (!near_true) {
        std::cout << scenario << " scan " << j << ": false bus, measured centre (" << d.box.center_m.x() << ", "
                  << d.box.center_m.y() << ") " << d.box.length_m << " x " << d.box.width_m << " x " << d.box.height_m
                  << " m, " << d.points << " points\n";
      }
    }
  }
  return out;
}

TEST(SimulatedScans, BusAtTheStopIsDetectedInEveryScan) {
  const Outcome o = SimulateAndDetect("busstop_static.flags", 10.0, ::testing::TempDir() + "/sim_perception_busstop", false);
  std::cout << "busstop_scans_with_bus: " << o.scans_with_visible_bus << "\nbusstop_detected: " << o.detected
            << "\nbusstop_false_buses: " << o.false_buses << "\n";
  EXPECT_EQ(o.scans_with_visible_bus, 10);
  EXPECT_EQ(o.detected, o.scans_with_visible_bus);
  EXPECT_EQ(o.false_buses, 0);
}

// A car parked between the sensor and the bus, 0.2 m in front of its face:
// one cluster with the bus. Its near side is the densest band of the
// cluster; the bus face is found among the points above the car, the car is
// trimmed off, and the bus is where it is (not pulled 2 m towards the sensor
// by the car, a false bus with a wrong box, as when the band is counted
// over all points: face_upper_m = 0).
TEST(SimulatedScans, CarParkedInFrontOfTheBusIsTrimmedOff) {
  // A tripod, 1.87 m high; the car's near side 0.6 m from it, the bus face 2.7 m.
  const std::vector<std::string> car = {"rig_vehicle=none", "rig_lateral_m=2.09", "lidar_height_m=1.87",
                                        "vehicle=car,100,3.6,0"};
  const Outcome o = SimulateAndDetect("busstop_static.flags", 3.0, ::testing::TempDir() + "/sim_perception_car", false, car);
  EXPECT_EQ(o.scans_with_visible_bus, 3);
  EXPECT_EQ(o.detected, o.scans_with_visible_bus);
  EXPECT_EQ(o.false_buses, 0);
  perception::DetectorOptions all_points;
  all_points.merge.face_upper_m = 0.0;
  const Outcome before = SimulateAndDetect("busstop_static.flags", 3.0, ::testing::TempDir() + "/sim_perception_car0",
                                           false, car, all_points, false);
  EXPECT_EQ(before.scans_with_visible_bus, 3);
  EXPECT_EQ(before.detected, 0);  // a bus box 2.3 m nearer than the bus (within 4 m: not counted as false)
}

TEST(SimulatedScans, BusesInTrafficAreDetectedWhenVisible) {
  const Outcome o = SimulateAndDetect("street_dynamic.flags", 120.0, ::testing::TempDir() + "/sim_perception_street", true);
  std::cout << "street_scans_with_bus: " << o.scans_with_visible_bus << "\nstreet_detected: " << o.detected
            << "\nstreet_side_views: " << o.side_views << "\nstreet_side_views_detected: " << o.side_detected
            << "\nstreet_false_buses: " << o.false_buses << "\n";
  // Buses beside the car (overtaking, at a stop) are found in every scan;
  // buses seen end-on (ahead or behind) by the end-on rule of the classifier
  // (height and width of a double-decker, a full-width lower band). A bus
  // mostly hidden behind other traffic can still fall apart into small
  // clusters: those scans are printed above.
  EXPECT_GT(o.side_views, 5);
  EXPECT_EQ(o.side_detected, o.side_views);
  EXPECT_GE(o.detected, 0.95 * o.scans_with_visible_bus);
  EXPECT_EQ(o.false_buses, 0);
}

}  // namespace
}  // namespace skygraph::sim
