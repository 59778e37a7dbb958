// The detection pipeline on the three real scans (issue 3, "what must be shown").
#include "perception/bus_detector.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "perception/scan_io.h"
#include "test/perception/real_scans.h"
#include "test/support/test_data.h"

namespace skygraph::perception {
namespace {

using skygraph::testing::Label;
using skygraph::testing::ReadLabels;
using skygraph::testing::SharedData;

constexpr double kPi = 3.14159265358979323846;

double YawDiff(double a, double b) {  // boxes are symmetric: modulo pi
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

void Print(const char* name, const DetectionResult& r) {
  std::printf("%s: %zu points, %zu cropped, %zu objects, z0 %.2f, %zu clusters, %d buses\n", name, r.input_points,
              r.cropped_points, r.object_points, r.ground_z0_m, r.detections.size(), r.NumBuses());
  for (const Detection& d : r.detections) {
    if (d.box.length_m < 3.0 && !d.bus) continue;
    std::printf("  %s c=(%.2f,%.2f,%.2f) yaw=%.3f lwh=%.2f,%.2f,%.2f n=%d ground=%.2f %s [%s]\n", d.bus ? "BUS" : "   ",
                d.box.center_m.x(), d.box.center_m.y(), d.box.center_m.z(), d.box.yaw_rad, d.box.length_m,
                d.box.width_m, d.box.height_m, d.points, d.ground_z_m, d.bus ? BusEvidenceName(d.evidence) : d.why_not_bus.c_str(),
                d.view.Describe().c_str());
  }
}

// The detection whose measured centre is nearest to the label (horizontal).
const Detection* Nearest(const DetectionResult& r, const Label& l, double* dist) {
  const Detection* best = nullptr;
  *dist = 1e9;
  for (const Detection& d : r.detections) {
    const double e = std::hypot(d.box.center_m.x() - l.cx, d.box.center_m.y() - l.cy);
    if (e < *dist) {
      *dist = e;
      best = &d;
    }
  }
  return best;
}

DetectionResult DetectFile(const skygraph::testing::RealScan& s, ClusterMethod method = ClusterMethod::kGrid) {
  auto scan = ReadScan(SharedData(s.pcd));
  EXPECT_TRUE(scan.ok()) << scan.message();
  DetectorOptions options = skygraph::testing::OptionsFor<DetectorOptions>(s);
  options.cluster_method = method;
  EXPECT_EQ(options.Validate(), "");
  BusDetector detector(options);
  return detector.Detect(scan.value().points);
}

TEST(BusDetector, DefaultOptionsAreValid) { EXPECT_EQ(DetectorOptions().Validate(), ""); }

TEST(BusDetector, InvalidOptionsAreNamed) {
  DetectorOptions o;
  o.cluster.tolerance_m = 0.0f;
  EXPECT_NE(o.Validate().find("tolerance_m"), std::string::npos);
  o = DetectorOptions();
  o.bus.min_length_m = 20.0;
  EXPECT_NE(o.Validate().find("min_length_m"), std::string::npos);
}

// A bus right beside the car (near face 2.6 m away, seen from 0.3 m to 2.8 m
// above the road; the lowest 0.25 m go with the ground): the car's roof hides the road on the near side, the bus the
// road behind it but for the strip seen under it. The extension must still stand on the road (z = -1.95).
TEST(BusDetector, BusBesideTheCarStandsOnTheRoad) {
  Points p;
  for (float x = -40; x <= 40; x += 0.25f) {
    for (float y = -40; y <= 40; y += 0.25f) {
      // Roof and bus shadow; under the bus (0.3 m off the road) the road is seen from y = 3.1 to 6.0.
      const bool under = std::abs(x) < 6.0f && y > 3.1f && y < 6.0f;
      const bool hidden = std::abs(x) < 9.0f && y > -3.0f && y < 8.0f && !under;
      if (!hidden) p.emplace_back(x, y, -1.95f);
    }
  }
  for (int i = 0; i <= 128; ++i) {
    for (int k = 0; k <= 25; ++k) p.emplace_back(-6.4f + 0.1f * i, 2.6f, -1.65f + 0.1f * k);
  }
  BusDetector detector{DetectorOptions()};
  const DetectionResult r = detector.Detect(p);
  Print("beside", r);
  ASSERT_EQ(r.NumBuses(), 1);
  for (const Detection& d : r.detections) {
    if (!d.bus) continue;
    // No road seen near it: the bound z0 + 3 % x range (~0.08 m here) applies.
    EXPECT_NEAR(d.ground_z_m, -1.95, 0.1);
    EXPECT_NEAR(d.extended.BottomZ(), d.ground_z_m, 1e-9);
    EXPECT_NEAR(d.extended.height_m, 4.4, 1e-9);
    EXPECT_NEAR(d.extended.center_m.y() - 0.5 * d.extended.width_m, 2.6, 0.02);  // the seen side stays
  }
}

TEST(BusDetector, Argoverse2BusIsTheOneDetection) {
  const auto& s = skygraph::testing::RealScans()[0];
  SKYGRAPH_REQUIRE_DATA(s.pcd);
  for (ClusterMethod method : {ClusterMethod::kGrid, ClusterMethod::kPcl}) {
    const DetectionResult r = DetectFile(s, method);
    Print(s.name, r);
    EXPECT_NEAR(r.ground_z0_m, -0.35, 0.2);
    ASSERT_EQ(r.NumBuses(), 1) << ClusterMethodName(method);
    EXPECT_EQ(r.NumPossible(), 0) << ClusterMethodName(method);  // with its own sensor model (VLP-32C)
    const Label* bus = nullptr;
    const std::vector<Label> labels = ReadLabels(SharedData(s.labels));
    for (const Label& l : labels) {
      if (l.cls == "BUS" && l.points > 1000) bus = &l;
    }
    ASSERT_NE(bus, nullptr);
    for (const Detection& d : r.detections) {
      if (!d.bus) continue;
      const double e2 = std::hypot(d.box.center_m.x() - bus->cx, d.box.center_m.y() - bus->cy);
      const double e3 = (d.box.center_m - Eigen::Vector3d(bus->cx, bus->cy, bus->cz)).norm();
      std::printf("bus centre error %.3f m (3D %.3f m), yaw error %.2f deg, label lwh %.2f %.2f %.2f\n", e2, e3,
                  YawDiff(d.box.yaw_rad, bus->yaw) * 180 / kPi, bus->length, bus->width, bus->height);
      EXPECT_LT(e3, 0.5);
      EXPECT_LT(YawDiff(d.box.yaw_rad, bus->yaw), 3.0 * kPi / 180.0);
      // The extension keeps the face seen from the sensor (the bus's left side, nearer y = 0).
      const double seen_y = d.box.center_m.y() + 0.5 * d.box.width_m;
      EXPECT_NEAR(d.extended.center_m.y() + 0.5 * d.extended.width_m, seen_y, 0.05);
      // Both ends are seen (the whole side, 12.05 m with the mirrors): the length stays, the cut top grows to 4.4 m.
      EXPECT_EQ(d.view.end_min, Cut::kNone);
      EXPECT_EQ(d.view.end_max, Cut::kNone);
      EXPECT_NEAR(d.extended.length_m, d.box.length_m, 1e-9);
      EXPECT_NEAR(d.extended.width_m, std::max(2.5, d.box.width_m), 1e-9);  // mirrors make the seen box wider
      EXPECT_NEAR(d.extended.BottomZ(), d.ground_z_m, 0.3);
      EXPECT_NEAR(d.extended.height_m, 4.4, 0.3);
    }
    // Cars, pedestrians and signs near the car are clusters but not buses.
    int checked = 0;
    for (const Label& l : labels) {
      if (l.cls == "BUS" || l.points < 100) continue;
      double dist = 0;
      const Detection* d = Nearest(r, l, &dist);
      if (d == nullptr || dist > 2.0) continue;
      EXPECT_FALSE(d->bus) << l.cls << " at " << l.cx << "," << l.cy;
      ++checked;
    }
    EXPECT_GE(checked, 8);
  }
}

TEST(BusDetector, NuscenesTruckAndCarsAreNotBuses) {
  const auto& s = skygraph::testing::RealScans()[1];
  SKYGRAPH_REQUIRE_DATA(s.pcd);
  const DetectionResult r = DetectFile(s);
  Print(s.name, r);
  EXPECT_NEAR(r.ground_z0_m, -1.9, 0.2);
  EXPECT_EQ(r.NumBuses(), 0);
  EXPECT_EQ(r.NumPossible(), 0);  // the 10.2 m truck shows both ends
  int truck_parts = 0;
  for (const Label& l : ReadLabels(SharedData(s.labels))) {
    if (l.cls != "truck" || l.points < 100) continue;
    // Every cluster whose centre lies in the truck's label box (1 m margin) is a part of the truck.
    const Eigen::Vector2d axis(std::cos(l.yaw), std::sin(l.yaw));
    for (const Detection& d : r.detections) {
      const Eigen::Vector2d rel(d.box.center_m.x() - l.cx, d.box.center_m.y() - l.cy);
      const double u = rel.dot(axis), v = rel.x() * -axis.y() + rel.y() * axis.x();
      if (std::abs(u) > 0.5 * l.length + 1.0 || std::abs(v) > 0.5 * l.width + 1.0) continue;
      std::printf("truck part: %d points, lwh %.2f %.2f %.2f: %s\n", d.points, d.box.length_m, d.box.width_m,
                  d.box.height_m, d.why_not_bus.c_str());
      EXPECT_FALSE(d.bus);
      if (d.points > 100) ++truck_parts;
    }
  }
  EXPECT_GE(truck_parts, 1);  // the truck is seen as a cluster ... and not a bus
}

TEST(BusDetector, KittiHasNoBus) {
  const auto& s = skygraph::testing::RealScans()[2];
  SKYGRAPH_REQUIRE_DATA(s.pcd);
  const DetectionResult r = DetectFile(s);
  Print(s.name, r);
  EXPECT_NEAR(r.ground_z0_m, -1.73, 0.2);
  EXPECT_EQ(r.NumBuses(), 0);
  EXPECT_EQ(r.NumPossible(), 0);
  // Its cars are clusters.
  int found = 0;
  for (const Label& l : ReadLabels(SharedData(s.labels))) {
    double dist = 0;
    if (Nearest(r, l, &dist) != nullptr && dist < 1.5) ++found;
  }
  EXPECT_GE(found, 5);
}

}  // namespace
}  // namespace skygraph::perception
