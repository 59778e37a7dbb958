// Scenario files: the shipped ones parse and are valid; an unknown flag, a
// malformed value or an impossible setting (a bus inside a building, a
// negative height) fails with a message naming the file and the line.
#include "apps/sim/scenario.h"

#include <fstream>

#include <gtest/gtest.h>

#include "apps/sim/lidar.h"
#include "apps/sim/scene.h"

namespace skygraph::sim {
namespace {

std::string Config(const std::string& name) { return std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/" + name; }

// A small valid street: high-rises 14 m left and right, a bus in the kerb lane.
std::string WriteScenario(const std::string& name, const std::string& extra) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream out(path);
  out << "# test scenario\n"
         "--name=test\n"
         "--route=0,0;200,0\n"
         "--rig_along_m=100\n"
         "--rig_lateral_m=3.3\n"
         "--buildings_left=14,30,60,30,5\n"
         "--buildings_right=14,30,60,30,5\n"
         "--vehicle=bus,102,6.5,0   # beside the rig\n"
      << extra;
  return path;
}

TEST(Scenario, ShippedScenariosAreValid) {
  for (const char* name : {"busstop_static.flags", "street_dynamic.flags", "open_sky.flags", "paper_static.flags",
                           "overtaking.flags", "random_street.flags"}) {
    auto o = ReadScenarioFile(Config(name));
    ASSERT_TRUE(o.ok()) << name << ": " << o.message();
    EXPECT_EQ(o->source, Config(name));
  }
  auto busstop = ReadScenarioFile(Config("busstop_static.flags"));
  ASSERT_TRUE(busstop.ok());
  EXPECT_EQ(busstop->systems, "G,C");
  EXPECT_DOUBLE_EQ(busstop->duration_s, 360.0);
  EXPECT_DOUBLE_EQ(busstop->rig_speed_mps, 0.0);
  int buses = 0;
  for (const VehicleSpec& v : busstop->vehicles) buses += v.type == VehicleType::kBus;
  EXPECT_EQ(buses, 1);
  // The rig's LiDAR at a realistic roof height, the antenna slightly above it.
  EXPECT_GE(busstop->lidar_height_m, 1.8);
  EXPECT_LE(busstop->lidar_height_m, 2.1);
  EXPECT_GT(busstop->antenna_in_lidar_m.z(), 0.0);
  // The paper's setup: a tripod, the LiDAR below 1 m, the bus's near side 2 m away.
  auto paper = ReadScenarioFile(Config("paper_static.flags"));
  ASSERT_TRUE(paper.ok());
  EXPECT_FALSE(paper->rig_car);
  EXPECT_LT(paper->lidar_height_m, 1.0);
  ASSERT_EQ(paper->vehicles[0].type, VehicleType::kBus);
  EXPECT_NEAR(paper->vehicles[0].lateral_m - 0.5 * paper->bus_size_m.y() - paper->rig_lateral_m, 2.0, 1e-9);
  // Overtaking: a moving car, buses in the kerb lane 2.3 m from the LiDAR, raw scans, every scan.
  auto overtaking = ReadScenarioFile(Config("overtaking.flags"));
  ASSERT_TRUE(overtaking.ok());
  EXPECT_GT(overtaking->rig_speed_mps, 0.0);
  EXPECT_TRUE(overtaking->lidar_distortion);
  EXPECT_EQ(overtaking->lidar_keep_every, 1);
  int passing = 0;
  for (const VehicleSpec& v : overtaking->vehicles) {
    if (v.type != VehicleType::kBus) continue;
    ++passing;
    EXPECT_GT(v.speed_mps, overtaking->rig_speed_mps);
    EXPECT_NEAR(v.lateral_m - 0.5 * overtaking->bus_size_m.y() - overtaking->rig_lateral_m, 2.3, 1e-9);
  }
  EXPECT_EQ(passing, 5);
}

TEST(Scenario, ValidTestScenarioParses) {
  auto o = ReadScenarioFile(WriteScenario("valid.flags", ""));
  ASSERT_TRUE(o.ok()) << o.message();
  ASSERT_EQ(o->vehicles.size(), 1u);
  EXPECT_EQ(o->vehicles[0].line, 8);
  EXPECT_DOUBLE_EQ(o->vehicles[0].lateral_m, 6.5);
}

TEST(Scenario, UnknownFlagNamesFileAndLine) {
  const std::string path = WriteScenario("unknown.flags", "--bus_colour=red\n");
  auto o = ReadScenarioFile(path);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find(path + ":9: unknown flag --bus_colour"), std::string::npos) << o.message();
}

TEST(Scenario, MalformedValueNamesFileAndLine) {
  const std::string path = WriteScenario("malformed.flags", "--duration_s=six minutes\n");
  auto o = ReadScenarioFile(path);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find(path + ":9: --duration_s=six minutes: expected a number"), std::string::npos)
      << o.message();
  const std::string path2 = WriteScenario("malformed_vehicle.flags", "--vehicle=tram,10,3\n");
  auto o2 = ReadScenarioFile(path2);
  ASSERT_FALSE(o2.ok());
  EXPECT_NE(o2.message().find(path2 + ":9: --vehicle=tram,10,3: expected bus|car|van|truck"), std::string::npos)
      << o2.message();
}

// Integer flags beyond int are malformed, not converted (fuzz_scenario found
// --lidar_keep_every=1.8e32 overflowing the int).
TEST(Scenario, IntegerBeyondIntNamesFileAndLine) {
  for (const char* flag : {"--lidar_keep_every=177777777777777777777777777777770", "--start_gps_week=1e300",
                           "--start_gps_week=-3000000000"}) {
    const std::string path = WriteScenario("int_overflow.flags", std::string(flag) + "\n");
    auto o = ReadScenarioFile(path);
    ASSERT_FALSE(o.ok()) << flag;
    EXPECT_NE(o.message().find(path + ":9: "), std::string::npos) << o.message();
    EXPECT_NE(o.message().find("an integer"), std::string::npos) << o.message();
  }
}

TEST(Scenario, BusInsideBuildingFails) {
  // Lateral 20 m: beyond the facades at 14 m.
  const std::string path = WriteScenario("bus_in_building.flags", "--vehicle=bus,50,20,0\n");
  auto o = ReadScenarioFile(path);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find(path + ":9: --vehicle=bus at along 50.0 m, lateral 20.0 m: the bus is inside building"),
            std::string::npos)
      << o.message();
  // Partly inside: the bus is 2.5 m wide, its far side at 14.05 m.
  auto o2 = ReadScenarioFile(WriteScenario("bus_touching.flags", "--vehicle=bus,50,12.8,0\n"));
  ASSERT_FALSE(o2.ok());
  EXPECT_NE(o2.message().find("inside building"), std::string::npos) << o2.message();
}

TEST(Scenario, NegativeHeightFails) {
  const std::string path = WriteScenario("negative_height.flags", "--lidar_height_m=-1.9\n");
  auto o = ReadScenarioFile(path);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find(path + ":9: --lidar_height_m=-1.9: must be a height above the ground"),
            std::string::npos)
      << o.message();
  const std::string path2 = WriteScenario("negative_building.flags", "--building=10,40,left,14,20,-30\n");
  auto o2 = ReadScenarioFile(path2);
  ASSERT_FALSE(o2.ok());
  EXPECT_NE(o2.message().find(path2 + ":9: --building: needs"), std::string::npos) << o2.message();
  EXPECT_NE(o2.message().find("height -30 m"), std::string::npos) << o2.message();
  const std::string path3 = WriteScenario("negative_row.flags", "--buildings_right=14,-5,60,30,5\n");
  auto o3 = ReadScenarioFile(path3);
  ASSERT_FALSE(o3.ok());
  EXPECT_NE(o3.message().find(path3 + ":9: --buildings_right: heights must be > 0 m"), std::string::npos)
      << o3.message();
}

TEST(Scenario, OtherImpossibleSettingsFail) {
  const struct {
    const char* line;
    const char* expected;
  } cases[] = {
      {"--vehicle=car,100,3.3,0\n", "overlaps the rig's car"},
      {"--vehicle=car,103,6.5,0\n", "overlaps the vehicle of line 8"},
      {"--rig_speed_mps=10\n", "the rig leaves the route"},
      {"--multipath_amplitude=1.5\n", "must be in [0, 1)"},
      {"--systems=G,R\n", "expected G, C and/or E"},
      {"--pedestrian=100,30\n", "--pedestrian: inside building"},
      // fuzz_scenario's out-of-memory: building rows along a route of 1e29 m.
      {"--route=-76.6,64.3;76.6,-1.1e29\n", "--route: waypoint 2 (76.6,-1.1e+29) is more than 20000 m from the origin"},
      {"--route=0,0;19000,0;-19000,0;19000,0\n", "--route: 95000 m long, more than 50000 m"},
  };
  for (const auto& c : cases) {
    auto o = ReadScenarioFile(WriteScenario("impossible.flags", c.line));
    ASSERT_FALSE(o.ok()) << c.line;
    EXPECT_NE(o.message().find(c.expected), std::string::npos) << c.line << " -> " << o.message();
  }
}

TEST(Scenario, DefaultOptionsAreValid) {
  ScenarioOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.lidar_height_m = -1.0;
  EXPECT_NE(o.Validate().find("--lidar_height_m=-1"), std::string::npos);
}

TEST(Scenario, ToFlagsRoundTrips) {
  auto o = ReadScenarioFile(Config("street_dynamic.flags"));
  ASSERT_TRUE(o.ok()) << o.message();
  const std::string path = ::testing::TempDir() + "/roundtrip.flags";
  std::ofstream(path) << o->ToFlags();
  auto back = ReadScenarioFile(path);
  ASSERT_TRUE(back.ok()) << back.message();
  EXPECT_EQ(back->ToFlags(), o->ToFlags());
}

TEST(Scene, BusBesideTheRigBlocksTheSkyOnItsSide) {
  auto o = ReadScenarioFile(WriteScenario("scene.flags", ""));
  ASSERT_TRUE(o.ok()) << o.message();
  const Scene scene(o.value());
  const SceneSnapshot snap = scene.At(0.0);
  const RigState rig = scene.Rig(0.0);
  // Route to the east: left is north. The bus's near face is 6.5 - 1.25 - 3.3 = 1.95 m north of the
  // antenna, its top 4.4 - 2.3 = 2.1 m above it: blocked up to atan(2.1 / 1.95) = 47 deg due north.
  const auto dir = [](double az_deg, double el_deg) {
    const double az = az_deg * M_PI / 180.0, el = el_deg * M_PI / 180.0;
    return Eigen::Vector3d(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
  };
  EXPECT_TRUE(snap.Blocked(rig.antenna_enu_m, dir(0.0, 45.0), 1e9, {ObjectKind::kBus}));
  EXPECT_FALSE(snap.Blocked(rig.antenna_enu_m, dir(0.0, 49.0), 1e9, {ObjectKind::kBus}));
  EXPECT_FALSE(snap.Blocked(rig.antenna_enu_m, dir(180.0, 30.0), 1e9, {ObjectKind::kBus}));
  // All kinds in one pass: the same answer as one Blocked per kind, over the whole sky.
  EXPECT_NE(snap.BlockingKinds(rig.antenna_enu_m, dir(0.0, 45.0), 1e9) & KindBit(ObjectKind::kBus), 0u);
  EXPECT_EQ(snap.BlockingKinds(rig.antenna_enu_m, dir(0.0, 49.0), 1e9) & KindBit(ObjectKind::kBus), 0u);
  int blocked_rays = 0;
  for (double az = 0.0; az < 360.0; az += 7.5) {
    for (double el = 1.0; el < 90.0; el += 4.0) {
      const unsigned kinds = snap.BlockingKinds(rig.antenna_enu_m, dir(az, el), 1e9);
      for (ObjectKind k : {ObjectKind::kBuilding, ObjectKind::kBus, ObjectKind::kCar, ObjectKind::kVan,
                           ObjectKind::kTruck, ObjectKind::kPedestrian, ObjectKind::kPole}) {
        EXPECT_EQ((kinds & KindBit(k)) != 0, snap.Blocked(rig.antenna_enu_m, dir(az, el), 1e9, {k})) << az << " " << el;
      }
      blocked_rays += kinds != 0;
    }
  }
  EXPECT_GT(blocked_rays, 0);
  // A reflection from the facade across the street (14 m south of the route, 17.3 m from the
  // antenna): excess 2 d cos(el) for a satellite due north.
  const auto r = scene.FindReflection(snap, rig.antenna_enu_m, dir(0.0, 40.0));
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->excess_m, 2.0 * 17.3 * std::cos(40.0 * M_PI / 180.0), 1e-6);
  // Straight ahead the LiDAR sees the ground 1.95 m below it past the bonnet
  // of its car with the beam at -10.67 deg, and its own car's roof (no
  // return: closer than the minimum range) with the lowest beam.
  LidarOptions lo = LidarOptionsOf(o.value());
  lo.scan_start_azimuth_deg = 0.0;  // column 0 looks straight ahead
  LidarScanner scanner(scene, lo);
  const LidarReturns& scan = scanner.Scan(0.0);
  const Eigen::Vector3f ahead_15(std::cos(Hdl32BeamElevation_rad(15)), 0.0f, std::sin(Hdl32BeamElevation_rad(15)));
  const Eigen::Vector3f ahead_0(std::cos(Hdl32BeamElevation_rad(0)), 0.0f, std::sin(Hdl32BeamElevation_rad(0)));
  int found_15 = 0, found_0 = 0;
  for (size_t i = 0; i < scan.range_m.size(); ++i) {
    if ((scan.dir_lidar[i] - ahead_15).norm() < 1e-5) {
      ++found_15;
      EXPECT_NEAR(scan.range_m[i], 1.95 / -std::sin(Hdl32BeamElevation_rad(15)), 1e-4);
      EXPECT_EQ(scan.kind[i], ObjectKind::kGround);
      EXPECT_EQ(scan.ring[i], 15);
    }
    found_0 += (scan.dir_lidar[i] - ahead_0).norm() < 1e-5;
  }
  EXPECT_EQ(found_15, 1);
  EXPECT_EQ(found_0, 0);
}

}  // namespace
}  // namespace skygraph::sim
