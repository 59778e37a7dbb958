// The size ranges of eq. (2)-(3): what is a bus and what is not.
#include "perception/bus_classifier.h"

#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

OrientedBox Box(double l, double w, double h, double bottom = 0.3) {
  OrientedBox b;
  b.length_m = l;
  b.width_m = w;
  b.height_m = h;
  b.center_m = Eigen::Vector3d(10, 0, bottom + 0.5 * h);
  return b;
}

TEST(BusClassifier, BusesSeenFromTheSide) {
  const BusClassOptions o;
  EXPECT_EQ(o.Validate(), "");
  EXPECT_TRUE(IsBus(Box(11.6, 0.3, 2.2), 800, 0.0, o));   // side face only, 3 m away: lower 2.5 m seen
  EXPECT_TRUE(IsBus(Box(12.8, 2.5, 4.3), 5000, 0.0, o));  // double-decker, whole
  EXPECT_TRUE(IsBus(Box(11.58, 2.5, 2.7), 5000, 0.0, o)); // the Argoverse 2 bus
}

TEST(BusClassifier, OtherVehiclesAreNot) {
  const BusClassOptions o;
  EXPECT_NE(WhyNotBus(Box(4.5, 1.8, 1.5), 900, 0.0, o).find("length"), std::string::npos);  // car
  EXPECT_NE(WhyNotBus(Box(5.5, 2.0, 2.5), 900, 0.0, o).find("length"), std::string::npos);  // van
  EXPECT_NE(WhyNotBus(Box(7.8, 2.5, 3.5), 900, 0.0, o).find("length"), std::string::npos);  // box truck
  EXPECT_FALSE(IsBus(Box(10.2, 2.88, 3.6), 900, 0.0, o));                                    // nuScenes truck
  EXPECT_NE(WhyNotBus(Box(11.0, 2.88, 3.6), 900, 0.0, o).find("width"), std::string::npos);  // too wide
  EXPECT_NE(WhyNotBus(Box(12.0, 2.5, 1.2), 900, 0.0, o).find("top"), std::string::npos);  // a low wall
  EXPECT_NE(WhyNotBus(Box(12.0, 0.3, 3.0, 3.0), 900, 0.0, o).find("bottom"), std::string::npos);  // a banner
  EXPECT_NE(WhyNotBus(Box(12.0, 2.5, 3.0), 10, 0.0, o).find("points"), std::string::npos);
  EXPECT_NE(WhyNotBus(Box(30.0, 2.5, 3.0), 900, 0.0, o).find("length"), std::string::npos);  // a building face
  BusClassOptions bad;
  bad.min_height_m = 9.0;
  EXPECT_NE(bad.Validate(), "");
}

}  // namespace
}  // namespace skygraph::perception
