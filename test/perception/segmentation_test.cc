// Crop, voxel grid and ground removal on synthetic scenes and the real scans.
#include "perception/segmentation.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "perception/scan_io.h"
#include "perception/sensor_model.h"
#include "test/perception/real_scans.h"
#include "test/support/test_data.h"

namespace skygraph::perception {
namespace {

// Flat ground at ground_z on a 0.2 m lattice plus a 2 m x 2 m x 2 m box at (10, 0).
Points Scene(float ground_z, float slope = 0.0f) {
  Points p;
  for (float x = -30; x <= 30; x += 0.2f) {
    for (float y = -30; y <= 30; y += 0.2f) p.emplace_back(x, y, ground_z + slope * x);
  }
  for (int i = 0; i <= 20; ++i) {
    for (int k = 0; k < 18; ++k) p.emplace_back(9.0f, -1.0f + 0.1f * i, ground_z + slope * 9.0f + 0.3f + 0.1f * k);
  }
  return p;
}

TEST(Segmentation, CropWithoutEgoBoxKeepsAllButTheBlindRadius) {
  // A static rig: only the sensor's blind radius (1 m for an HDL-32E) goes;
  // a bus side 1.2 m away stays.
  const Points in = {{0.5f, 0.5f, 0.0f}, {0.0f, 1.2f, -0.5f}, {10.0f, 0.0f, 0.0f}, {70.0f, 0.0f, 0.0f},
                     {10.0f, 0.0f, 20.0f}, {2.0f, 0.0f, -0.5f}};
  CropOptions o;
  EXPECT_FALSE(o.ego_box.has_value());
  o.blind_radius_m = static_cast<float>(DefaultSensorModel().blind_radius_m);
  EXPECT_EQ(o.Validate(), "");
  Points out;
  std::vector<int> index;
  Crop(in, o, &out, &index);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_FLOAT_EQ(out[0].y(), 1.2f);
  EXPECT_FLOAT_EQ(out[1].x(), 10.0f);
  EXPECT_FLOAT_EQ(out[2].x(), 2.0f);
  EXPECT_EQ(index, (std::vector<int>{1, 2, 5}));
  EXPECT_TRUE(InEgoCrop(in[0], o));
  EXPECT_FALSE(InEgoCrop(in[1], o));
  // Nothing set: no blind radius either.
  Crop(in, CropOptions(), &out);
  EXPECT_EQ(out.size(), 4u);
}

TEST(Segmentation, CropWithTheRigsEgoBox) {
  // A car's footprint (4.6 x 1.8 m, roof 0.2 m under the LiDAR): its roof
  // returns go, a bus side 1.2 m to the left stays.
  CropOptions o;
  o.ego_box = AxisBox{Eigen::Vector3f(-2.4f, -1.0f, -2.0f), Eigen::Vector3f(2.4f, 1.0f, -0.1f)};
  o.blind_radius_m = 1.0f;
  const Points in = {{1.5f, 0.3f, -0.2f}, {-2.2f, -0.8f, -0.3f}, {0.0f, 1.2f, -0.5f}, {3.0f, 0.0f, -0.5f}};
  Points out;
  Crop(in, o, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out[0].y(), 1.2f);
  EXPECT_FLOAT_EQ(out[1].x(), 3.0f);
  CropOptions bad = o;
  bad.ego_box->min_m.x() = 3.0f;
  EXPECT_NE(bad.Validate().find("ego_box"), std::string::npos);
  bad = o;
  bad.max_range_m = -1;
  EXPECT_NE(bad.Validate(), "");
  bad = o;
  bad.blind_radius_m = -1.0f;
  EXPECT_NE(bad.Validate().find("blind_radius_m"), std::string::npos);
}

TEST(Segmentation, VoxelGridAveragesPerVoxel) {
  const Points in = {{0.01f, 0.01f, 0.01f}, {0.03f, 0.03f, 0.03f}, {0.5f, 0.5f, 0.5f}};
  Points out;
  VoxelDownsample(in, 0.1f, &out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_NEAR(out[0].x(), 0.02f, 1e-6);
}

TEST(Segmentation, GroundAtAnyHeightWithoutRetuning) {
  for (float ground_z : {-0.35f, -1.9f, -1.73f, 0.8f}) {
    const Points scene = Scene(ground_z);
    Points objects;
    const GroundModel g = RemoveGround(scene, GroundOptions(), 60.0f, &objects);
    EXPECT_NEAR(g.z0_m, ground_z, 0.1f);
    // Only the box remains (its points from 0.3 m up).
    for (const Eigen::Vector3f& p : objects) EXPECT_NEAR(p.x(), 9.0f, 1e-4) << ground_z;
    EXPECT_EQ(objects.size(), 21u * 18u);
    EXPECT_NEAR(g.At(9.0f, 0.0f), ground_z, 0.05f);
  }
}

TEST(Segmentation, SlopedGroundAndBelowGroundNoise) {
  Points scene = Scene(-1.8f, 0.03f);  // 3 % slope: 0.9 m over 30 m
  scene.emplace_back(20.0f, 20.0f, -9.0f);  // a reflection far below the road
  Points objects;
  const GroundModel g = RemoveGround(scene, GroundOptions(), 60.0f, &objects);
  EXPECT_EQ(objects.size(), 21u * 18u);
  EXPECT_NEAR(g.At(25.0f, 5.0f), -1.8f + 0.03f * 25.0f, 0.1f);
}

// A crowded street (family seed 14111): the road the sensor sees is a
// sparse strip far out, while a flat roof beside the sensor (here 1.1 m
// above the road, 3-10 m away) puts more points into one 0.1 m bin. The
// scan alone takes the roof for the ground; with the rig's height
// (expected_z0_m = -1.72) z0 is the road, and the roof near the sensor is
// an object again.
// A prior with no point near it changes nothing.
TEST(Segmentation, TheRigsHeightKeepsTheGroundOnTheRoad) {
  const float road = -1.72f, roof = -0.62f;
  Points scene;
  for (float x = 12; x <= 24; x += 0.5f) {
    for (float y = -1; y <= 1; y += 0.5f) scene.emplace_back(x, y, road);
  }
  for (float x = 3; x <= 10; x += 0.1f) {
    for (float y = 2; y <= 4; y += 0.1f) scene.emplace_back(x, y, roof);
  }
  Points objects;
  GroundOptions o;
  EXPECT_NEAR(RemoveGround(scene, o, 60.0f, &objects).z0_m, roof, 0.06f);  // the scan alone
  o.expected_z0_m = road;
  EXPECT_EQ(o.Validate(), "");
  const GroundModel g = RemoveGround(scene, o, 60.0f, &objects);
  EXPECT_NEAR(g.z0_m, road, 0.06f);
  // The roof is an object again where the slope bound (z0 + 0.06 * range +
  // 0.4 m) does not reach 0.25 m below it: within 7 m, all of it.
  const auto near_roof = [&](const Points& pts) {
    size_t n = 0;
    for (const Eigen::Vector3f& p : pts) n += std::abs(p.z() - roof) < 1e-4f && p.head<2>().norm() < 7.0f;
    return n;
  };
  EXPECT_GT(near_roof(scene), 300u);
  EXPECT_EQ(near_roof(objects), near_roof(scene));
  for (const Eigen::Vector3f& p : objects) EXPECT_NEAR(p.z(), roof, 1e-4f);  // no road point
  o.expected_z0_m = -4.0f;  // no point within 0.5 m of it: the whole histogram
  EXPECT_NEAR(RemoveGround(scene, o, 60.0f, &objects).z0_m, roof, 0.06f);
  o.expected_window_m = 0.0f;
  EXPECT_NE(o.Validate(), "");
}

// What OptionsFor fills for a real scan's rig (its model and footprint).
struct RigCrop {
  std::string lidar_model;
  CropOptions crop;
};

TEST(Segmentation, RealScansGround) {
  const float expected[] = {-0.35f, -1.9f, -1.73f};
  int k = 0;
  for (const auto& s : skygraph::testing::RealScans()) {
    const float z = expected[k++];
    SKYGRAPH_REQUIRE_DATA(s.pcd);
    auto scan = ReadScan(skygraph::testing::SharedData(s.pcd));
    ASSERT_TRUE(scan.ok());
    Points cropped, objects;
    Crop(scan.value().points, skygraph::testing::OptionsFor<RigCrop>(s).crop, &cropped);
    const GroundModel g = RemoveGround(cropped, GroundOptions(), 60.0f, &objects);
    EXPECT_NEAR(g.z0_m, z, 0.2f) << s.name;
    // Few object points are left within 0.15 m of the nominal ground near the sensor.
    int low = 0, near = 0;
    for (const Eigen::Vector3f& p : objects) {
      if (p.head<2>().norm() > 15.0f) continue;
      ++near;
      if (p.z() < z + 0.15f) ++low;
    }
    EXPECT_LT(low, near / 50) << s.name;
    std::printf("%s: z0 %.2f, %zu of %zu points are objects\n", s.name, g.z0_m, objects.size(), cropped.size());
  }
}

}  // namespace
}  // namespace skygraph::perception
