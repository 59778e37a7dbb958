// The random street family (apps/sim/family.h): the same seed draws the
// same scene, other seeds other scenes; over 50 seeds every drawn scene is
// physically possible (Scene::CheckPlacement) and the draws cover the stated
// ranges (LiDAR height, rig kinds, bus count, distances, behaviours,
// occluders, distractors, headings, start times, the receiver's C/N0
// fading); the drawn scene written as
// flags reads back and simulates to the same bytes; bad ranges name the line.
#include "apps/sim/family.h"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gtest/gtest.h>

#include "apps/sim/scene.h"
#include "apps/sim/simulator.h"
#include "core/constants.h"

namespace skygraph::sim {
namespace {

std::string Family() { return std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/random_street.flags"; }

ScenarioOptions Seeded(uint64_t seed) {
  auto o = ReadScenarioFile(Family());
  EXPECT_TRUE(o.ok()) << o.message();
  ScenarioOptions s = o.value();
  s.seed = seed;
  return s;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Family, SameSeedSameSceneOtherSeedOtherScene) {
  auto a = DrawScenario(Seeded(7)), b = DrawScenario(Seeded(7)), c = DrawScenario(Seeded(8));
  ASSERT_TRUE(a.ok() && b.ok() && c.ok()) << a.message() << b.message() << c.message();
  EXPECT_EQ(a->ToFlags(), b->ToFlags());
  EXPECT_NE(a->ToFlags(), c->ToFlags());
  EXPECT_FALSE(a->family.enabled);
  EXPECT_EQ(a->name, "random_street_7");
  // What is not part of the scene is the file's.
  EXPECT_EQ(a->systems, "G,C,E");
  EXPECT_DOUBLE_EQ(a->duration_s, 20.0);
  EXPECT_EQ(a->lidar_keep_every, 1);
  EXPECT_DOUBLE_EQ(a->lidar_rate_hz, 10.0);
  EXPECT_TRUE(a->lidar_distortion);
  // A scenario without a family is returned as it is.
  auto plain = ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/busstop_static.flags");
  ASSERT_TRUE(plain.ok());
  auto same = DrawScenario(plain.value());
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->ToFlags(), plain->ToFlags());
}

TEST(Family, FiftySeedsArePossibleAndCoverTheRanges) {
  std::set<std::string> rigs, behaviours, occluders;
  std::map<int, int> bus_counts;
  int near = 0, middle = 0, far = 0, trucks = 0, vans = 0, cars = 0, bumper = 0, roof = 0, no_time = 0, ccw = 0;
  double h_min = 1e9, h_max = -1e9, heading_min = 1e9, heading_max = -1e9, tow_min = 1e9, tow_max = -1e9;
  double fade_min = 1e9, fade_max = -1e9;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    auto d = DrawScenario(Seeded(seed));
    ASSERT_TRUE(d.ok()) << "seed " << seed << ": " << d.message();
    const ScenarioOptions& s = d.value();
    EXPECT_EQ(Scene(s).CheckPlacement(), "") << "seed " << seed;
    EXPECT_GE(s.lidar_height_m, 0.8);
    EXPECT_LE(s.lidar_height_m, 2.2);
    h_min = std::min(h_min, s.lidar_height_m);
    h_max = std::max(h_max, s.lidar_height_m);
    const Eigen::Vector2d dir = s.route[1] - s.route[0];
    const double heading = std::atan2(dir.x(), dir.y()) * kRadToDeg;
    heading_min = std::min(heading_min, heading);
    heading_max = std::max(heading_max, heading);
    tow_min = std::min(tow_min, s.start_gps_tow_s);
    tow_max = std::max(tow_max, s.start_gps_tow_s);
    EXPECT_EQ(s.start_gps_tow_s, std::floor(s.start_gps_tow_s));
    EXPECT_GE(s.cn0_fade_sigma_dbhz, 0.0);
    EXPECT_LE(s.cn0_fade_sigma_dbhz, 5.0);
    EXPECT_GE(s.cn0_fade_time_s, 2.0);
    EXPECT_LE(s.cn0_fade_time_s, 10.0);
    fade_min = std::min(fade_min, s.cn0_fade_sigma_dbhz);
    fade_max = std::max(fade_max, s.cn0_fade_sigma_dbhz);
    rigs.insert(!s.rig_car ? "tripod" : (s.rig_speed_mps > 0.0 ? "moving" : "parked"));
    if (s.rig_car) (s.lidar_mount_x_m > 0.0 ? bumper : roof) += 1;
    no_time += !s.lidar_time_field;
    ccw += !s.lidar_clockwise;
    int buses = 0;
    const double rig_half = s.rig_car ? 0.9 : 0.3;
    for (const VehicleSpec& v : s.vehicles) {
      trucks += v.type == VehicleType::kTruck;
      vans += v.type == VehicleType::kVan;
      cars += v.type == VehicleType::kCar;
      if (v.type != VehicleType::kBus) continue;
      ++buses;
      const double gap = std::abs(v.lateral_m - s.rig_lateral_m) - 0.5 * s.bus_size_m.y();  // sensor to near face
      EXPECT_GE(gap, 1.2 - 1e-9) << "seed " << seed;
      EXPECT_LE(gap, 10.0 + 1e-9) << "seed " << seed;
      (gap < 3.0 ? near : (gap < 8.0 ? middle : far)) += 1;
      if (v.speed_mps == 0.0) behaviours.insert("parked");
      else if (!v.stops.empty()) behaviours.insert("stop_and_go");
      else if (v.speed_mps < 0.0) behaviours.insert("oncoming");
      else if (v.speed_mps > s.rig_speed_mps) behaviours.insert("overtaking");
      else behaviours.insert("overtaken");
      // Occluders: something laterally between the sensor and this bus.
      const double lo = std::min(s.rig_lateral_m, v.lateral_m), hi = std::max(s.rig_lateral_m, v.lateral_m);
      for (const PointSpec& p : s.pedestrians) {
        if (p.lateral_m > lo + rig_half && p.lateral_m < hi - 1.25 && std::abs(p.along_m - v.along_m) < 60.0) occluders.insert("pedestrian");
      }
      for (const PointSpec& p : s.poles) {
        if (p.lateral_m > lo + rig_half && p.lateral_m < hi - 1.25) occluders.insert("pole");
      }
      for (const VehicleSpec& o : s.vehicles) {
        if (o.type != VehicleType::kBus && o.speed_mps == 0.0 && o.lateral_m > lo + rig_half && o.lateral_m < hi - 1.25) {
          occluders.insert(VehicleTypeName(o.type));
        }
      }
    }
    EXPECT_LE(buses, 3);
    ++bus_counts[buses];
  }
  EXPECT_EQ(rigs, (std::set<std::string>{"tripod", "parked", "moving"}));
  EXPECT_EQ(behaviours, (std::set<std::string>{"parked", "overtaking", "overtaken", "oncoming", "stop_and_go"}));
  for (int n = 0; n <= 3; ++n) EXPECT_GT(bus_counts[n], 0) << n << " buses";
  EXPECT_GT(near, 3);
  EXPECT_GT(middle, 3);
  EXPECT_GT(far, 0);
  EXPECT_GT(bumper, 0);
  EXPECT_GT(roof, 0);
  EXPECT_GT(trucks + vans, 10);
  EXPECT_GT(cars, 10);
  EXPECT_GT(no_time, 3);
  EXPECT_GT(ccw, 10);
  EXPECT_LT(h_min, 1.0);
  EXPECT_GT(h_max, 2.0);
  EXPECT_GT(heading_max - heading_min, 270.0);
  EXPECT_GT(tow_max - tow_min, 300000.0);
  EXPECT_GE(occluders.size(), 3u);
  EXPECT_LT(fade_min, 1.0);
  EXPECT_GT(fade_max, 4.0);
}

TEST(Family, DrawnSceneWrittenAsFlagsSimulatesToTheSameBytes) {
  ScenarioOptions family = Seeded(11);
  family.duration_s = 3.0;
  family.lidar_azimuth_step_deg = 2.0;
  const std::string a = ::testing::TempDir() + "/family_a", b = ::testing::TempDir() + "/family_b";
  auto report = SimulateLog(family, a);
  ASSERT_TRUE(report.ok()) << report.message();
  EXPECT_EQ(report->scans, 30);
  auto again = ReadScenarioFile(a + "/sim/scenario.flags");
  ASSERT_TRUE(again.ok()) << again.message();
  auto drawn = DrawScenario(family);
  ASSERT_TRUE(drawn.ok());
  EXPECT_EQ(again->ToFlags(), drawn->ToFlags());
  ASSERT_TRUE(SimulateLog(again.value(), b).ok());
  for (const char* f : {"/gnss/obs.rnx", "/rig.flags", "/sim/objects.csv", "/blocked.csv", "/lidar/000017.pcd",
                        "/sim/scenario.flags"}) {
    const std::string x = ReadAll(a + f);
    EXPECT_FALSE(x.empty()) << f;
    EXPECT_EQ(x, ReadAll(b + f)) << f;
  }
}

TEST(Family, BadRangesNameTheLine) {
  const std::string path = ::testing::TempDir() + "/bad_family.flags";
  std::ofstream(path) << "--name=bad\n--family=random_street\n--family_bus_distance_m=10,1.2\n";
  auto o = ReadScenarioFile(path);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find(path + ":3: --family_bus_distance_m: needs 0 <= min <= max"), std::string::npos)
      << o.message();
  std::ofstream(path) << "--name=bad\n--family=random_street\n--family_bus_behaviours=parked,flying\n";
  auto o2 = ReadScenarioFile(path);
  ASSERT_FALSE(o2.ok());
  EXPECT_NE(o2.message().find(path + ":3: --family_bus_behaviours=parked,flying: expected a list of parked"),
            std::string::npos)
      << o2.message();
  std::ofstream(path) << "--name=bad\n--family=random_street\n--family_colour=red\n";
  auto o3 = ReadScenarioFile(path);
  ASSERT_FALSE(o3.ok());
  EXPECT_NE(o3.message().find(path + ":3: unknown flag --family_colour"), std::string::npos) << o3.message();
}

}  // namespace
}  // namespace skygraph::sim
