// The sensor model table (perception/sensor_model.h): beams, blind radius,
// names as rig.flags spells them.
#include "perception/sensor_model.h"

#include <cmath>

#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

TEST(SensorModel, Hdl32eIsTheDefault) {
  const SensorModel& m = DefaultSensorModel();
  EXPECT_EQ(m.name, "HDL-32E");
  ASSERT_EQ(m.beams(), 32);
  EXPECT_NEAR(m.lowest_rad(), -30.67 * kDeg, 1e-9);
  EXPECT_NEAR(m.highest_rad(), 10.67 * kDeg, 1e-9);
  EXPECT_NEAR(m.GapAbove(0), 1.3335 * kDeg, 1e-4 * kDeg);
  EXPECT_EQ(m.GapAbove(31), 0.0);
  EXPECT_EQ(m.GapBelow(0), 0.0);
  EXPECT_DOUBLE_EQ(m.blind_radius_m, 1.0);
  // Beam 23 is level (the manual's DSR 15, 0.00 deg).
  EXPECT_EQ(m.NearestBeam(0.1 * kDeg), 23);
  EXPECT_EQ(m.NearestBeam(-40 * kDeg), 0);
  EXPECT_EQ(m.NearestBeam(40 * kDeg), 31);
}

TEST(SensorModel, TableAndNames) {
  for (const char* name : {"HDL-32E", "hdl32e", "VLP-32C", "vlp_32c", "VLP-16", "HDL-64E", "hdl 64e"}) {
    EXPECT_NE(FindSensorModel(name), nullptr) << name;
  }
  EXPECT_EQ(FindSensorModel("Ouster OS1"), nullptr);
  const SensorModel* vlp16 = FindSensorModel("VLP-16");
  ASSERT_NE(vlp16, nullptr);
  EXPECT_EQ(vlp16->beams(), 16);
  EXPECT_NEAR(vlp16->highest_rad(), 15 * kDeg, 1e-9);
  const SensorModel* vlp32 = FindSensorModel("VLP-32C");
  ASSERT_NE(vlp32, nullptr);
  EXPECT_EQ(vlp32->beams(), 32);
  EXPECT_NEAR(vlp32->lowest_rad(), -25 * kDeg, 1e-9);
  EXPECT_NEAR(vlp32->GapAbove(20), 0.333 * kDeg, 1e-9);  // dense around the horizon
  const SensorModel* hdl64 = FindSensorModel("HDL-64E");
  ASSERT_NE(hdl64, nullptr);
  EXPECT_EQ(hdl64->beams(), 64);
  EXPECT_NEAR(hdl64->highest_rad(), 2 * kDeg, 1e-9);
  for (int b = 1; b < hdl64->beams(); ++b) EXPECT_GT(hdl64->GapBelow(b), 0.0);  // ascending
  EXPECT_EQ(SensorModelNames(), "HDL-32E, VLP-32C, VLP-16, HDL-64E");
}

}  // namespace
}  // namespace skygraph::perception
