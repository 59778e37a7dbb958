// What the sensor cannot see (perception/visibility.h) on ray-cast synthetic
// streets (test/support/synthetic_lidar.h, HDL-32E beams at 0.2 deg): the top
// cut by the highest beam, a face split by a pole's shadow, an end hidden by
// a van in front, a box truck and a wall seen whole, the road seen under a
// bus but not under a wall, the rear hidden by the vehicle itself.
#include "perception/visibility.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "perception/bus_detector.h"
#include "test/support/synthetic_lidar.h"

namespace skygraph::perception {
namespace {

using skygraph::testing::CastStreet;
using skygraph::testing::SyntheticStreet;

// The detection (cluster or joined face) whose measured box contains (x, y), preferring joined faces.
const Detection* At(const DetectionResult& r, double x, double y) {
  const Detection* best = nullptr;
  for (const Detection& d : r.detections) {
    const Eigen::Vector2d q = Eigen::Vector2d(x, y) - d.box.center_m.head<2>();
    if (std::abs(q.dot(d.box.LengthAxis())) > 0.5 * d.box.length_m + 0.3 ||
        std::abs(q.dot(d.box.WidthAxis())) > 0.5 * d.box.width_m + 0.3) {
      continue;
    }
    if (d.why_not_bus.rfind("part of face", 0) == 0) continue;
    if (best == nullptr || d.points > best->points) best = &d;
  }
  return best;
}

void Print(const DetectionResult& r) {
  for (const Detection& d : r.detections) {
    if (d.box.length_m < 1.0) continue;
    std::printf("  %s c=(%.2f,%.2f,%.2f) lwh %.2f %.2f %.2f n=%d %s [%s]\n", d.bus ? "BUS" : "   ", d.box.center_m.x(),
                d.box.center_m.y(), d.box.center_m.z(), d.box.length_m, d.box.width_m, d.box.height_m, d.points,
                d.bus ? BusEvidenceName(d.evidence) : d.why_not_bus.c_str(), d.view.Describe().c_str());
  }
}

DetectionResult Detect(const SyntheticStreet& street, DetectorOptions o = DetectorOptions()) {
  std::vector<uint16_t> ring;
  const Points p = CastStreet(street, DefaultSensorModel(), 0.2, &ring);
  BusDetector detector(o);
  const DetectionResult r = detector.Detect(p, p, ring);
  Print(r);
  return r;
}

TEST(Visibility, DefaultOptionsAreValid) {
  EXPECT_EQ(VisibilityOptions().Validate(), "");
  VisibilityOptions bad;
  bad.min_cut_fraction = 0.0;
  EXPECT_NE(bad.Validate().find("min_cut_fraction"), std::string::npos);
}

TEST(Visibility, RangeImageBinsAsTheBeams) {
  const SensorModel& m = DefaultSensorModel();
  const RangeImage image(m, 0.5);
  EXPECT_EQ(image.columns(), 720);
  EXPECT_EQ(image.rows(), 32);
  EXPECT_EQ(image.Column(Eigen::Vector3f(1, 0, 0)), 0);
  EXPECT_EQ(image.Column(Eigen::Vector3f(0, 1, 0)), 180);   // 90 deg
  EXPECT_EQ(image.Column(Eigen::Vector3f(-1, -1, 0)), 450);  // 225 deg
  EXPECT_EQ(image.Column(Eigen::Vector3f(1, -0.001f, 0)), 719);
  const Eigen::Vector3d d = image.CellDirection(180, 31);
  EXPECT_NEAR(std::atan2(d.z(), d.head<2>().norm()), m.highest_rad(), 1e-9);
}

// Build against its definition, cell by cell, on a random cloud: the nearest
// object or ego return within the column's limit, the farthest and nearest
// ground return within the limit plus kGroundReach_m (ties: the lowest
// index), the cell of every object return, and the vehicle's own returns
// marked. With rows from the elevation and from a ring field.
TEST(Visibility, RangeImageKeepsTheNearestReturnOfEachCell) {
  const SensorModel& m = DefaultSensorModel();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Points raw, frame;
  std::vector<uint8_t> kind;
  std::vector<uint16_t> ring;
  for (int i = 0; i < 20000; ++i) {
    const float range = i % 10 == 0 ? 0.3f + 1.5f * std::abs(u(rng)) : 40.0f * std::abs(u(rng));
    const float az = 3.14159265f * u(rng), z = 0.4f * range * u(rng);
    Eigen::Vector3f p(range * std::cos(az), range * std::sin(az), z);
    if (i % 97 == 0 && i >= 30) p = raw[static_cast<size_t>(i) - 30];  // exact ties, of the same kind
    raw.push_back(p);
    frame.push_back(p);
    kind.push_back(i % 10 == 0 ? SensorScan::kOther : i % 3 == 0 ? SensorScan::kGround : SensorScan::kObject);
    ring.push_back(static_cast<uint16_t>(i % 33));  // 32: out of the table, the elevation decides
  }
  CropOptions crop;
  crop.blind_radius_m = 1.2f;
  crop.ego_box = AxisBox{Eigen::Vector3f(-0.9f, -1.5f, -2.0f), Eigen::Vector3f(0.9f, 1.5f, 0.1f)};
  for (const bool with_ring : {false, true}) {
    RangeImage image(m, 0.5);
    std::vector<float> limit(static_cast<size_t>(image.columns()), 0.0f);
    for (int c = 0; c < image.columns(); ++c) {
      if (c % 5 != 0) limit[static_cast<size_t>(c)] = 3.0f + static_cast<float>(c % 37);
    }
    SensorScan scan;
    scan.raw = &raw;
    scan.cropped_frame = &frame;
    scan.crop = &crop;
    scan.ring = with_ring ? &ring : nullptr;
    scan.kind = kind;
    image.Build(&scan, limit);
    const int cells = image.columns() * image.rows();
    std::vector<int> nearest(cells, -1), far(cells, -1), near(cells, -1);
    std::vector<float> nearest_r2(cells, 1e30f), far_r2(cells, -1.0f), near_r2(cells, 1e30f);
    int ego = 0;
    for (size_t i = 0; i < raw.size(); ++i) {
      const Eigen::Vector3f& p = raw[i];
      const float r2 = p.x() * p.x() + p.y() * p.y();
      const int c = image.Column(p), k = c * image.rows() + image.Row(p, static_cast<int>(i));
      const float l = limit[static_cast<size_t>(c)];
      uint8_t expected = kind[i];
      if (kind[i] == SensorScan::kOther && InEgoCrop(p, crop)) expected = SensorScan::kEgo;
      ASSERT_EQ(scan.kind[i], expected) << i;
      ego += expected == SensorScan::kEgo;
      if (expected == SensorScan::kGround) {
        if (l <= 0.0f || r2 > (l + RangeImage::kGroundReach_m) * (l + RangeImage::kGroundReach_m)) continue;
        if (r2 > far_r2[k]) far_r2[k] = r2, far[k] = static_cast<int>(i);
        if (r2 < near_r2[k]) near_r2[k] = r2, near[k] = static_cast<int>(i);
        continue;
      }
      if (expected == SensorScan::kOther) continue;
      const RangeImage::PointCell cell = image.CellOf(static_cast<int>(i));
      if (r2 > l * l) {
        EXPECT_EQ(cell.column, -1) << i;
        continue;
      }
      EXPECT_EQ(cell.column, c) << i;
      EXPECT_EQ(cell.row, k % image.rows()) << i;
      if (r2 < nearest_r2[k]) nearest_r2[k] = r2, nearest[k] = static_cast<int>(i);
    }
    EXPECT_GT(ego, 500);
    int filled = 0;
    for (int c = 0; c < image.columns(); ++c) {
      if (limit[static_cast<size_t>(c)] <= 0.0f) continue;  // never read
      for (int r = 0; r < image.rows(); ++r) {
        const int k = c * image.rows() + r;
        ASSERT_EQ(image.Nearest(c, r), nearest[k]) << c << " " << r;
        ASSERT_EQ(image.FarGround(c, r), far[k]) << c << " " << r;
        ASSERT_EQ(image.NearGround(c, r), near[k]) << c << " " << r;
        filled += nearest[k] >= 0;
      }
    }
    EXPECT_GT(filled, 2000);
  }
}

// The paper's setup (section V-A): a LiDAR 0.9 m above the road, the bus's
// near side 2 m away. The top beam reaches 1.28 m above the road there: the
// face's top is cut, 1 m of it is seen, and it is a bus all the same.
TEST(Visibility, FaceCutByTheTopBeamIsStillABus) {
  SyntheticStreet s;
  s.lidar_height_m = 0.9;
  s.Add(-4.0, 8.8, 2.0, 4.5, 4.4, 0.3);
  const DetectionResult r = Detect(s);
  const Detection* bus = At(r, 2.4, 2.05);
  ASSERT_NE(bus, nullptr);
  EXPECT_EQ(bus->view.top, Cut::kTopBeam);
  EXPECT_EQ(bus->view.end_min, Cut::kNone);
  EXPECT_EQ(bus->view.end_max, Cut::kNone);
  EXPECT_EQ(bus->view.width, Cut::kUnseen);
  EXPECT_EQ(bus->view.under, ClusterView::Under::kOpen);
  EXPECT_LT(bus->box.TopZ() + 0.9, 3.0);  // what is seen of it: 1.28 m up in front, 2.3 m up at the ends
  ASSERT_TRUE(bus->bus) << bus->why_not_bus;
  EXPECT_EQ(bus->evidence, BusEvidence::kSide);
  EXPECT_NEAR(bus->extended.TopZ() + 0.9, 4.4, 0.15);   // the cut top grows to a double-decker
  EXPECT_NEAR(bus->extended.BottomZ(), -0.9, 0.15);     // on the road
  EXPECT_NEAR(bus->extended.length_m, bus->box.length_m, 1e-9);  // both ends seen: the length stays
  EXPECT_NEAR(bus->extended.center_m.y() - 0.5 * bus->extended.width_m, 2.0, 0.1);  // the seen side stays
  EXPECT_EQ(r.NumBuses(), 1);
}

// A pole between the sensor and the bus: its shadow splits the face in two
// pieces, in line, their facing edges cut by the pole. One face.
TEST(Visibility, FaceSplitByAPoleShadowIsOneFace) {
  SyntheticStreet s;
  s.Add(-5.0, 7.8, 3.0, 5.5, 4.4, 0.3);
  s.Add(0.85, 1.15, 1.35, 1.65, 6.0);  // pole 0.3 m across, 1.5 m away
  const DetectionResult r = Detect(s);
  int pieces = 0;
  const Detection* face = nullptr;
  for (const Detection& d : r.detections) {
    if (std::abs(d.box.center_m.y() - 3.0) < 0.3 && d.parts.empty() && d.box.length_m > 1.5) ++pieces;
    if (!d.parts.empty()) face = &d;
  }
  EXPECT_EQ(pieces, 2);  // the clusters on either side of the shadow
  ASSERT_NE(face, nullptr);
  EXPECT_EQ(face->parts.size(), 2u);
  EXPECT_NEAR(face->box.length_m, 12.8, 0.3);
  EXPECT_TRUE(face->bus) << face->why_not_bus;
  EXPECT_EQ(r.NumBuses(), 1);
}

// A truck in front (3 m high, above the top beam's path there) hides
// the bus's far end in every beam: that end is cut by an occluder, the near
// end is seen, and the extension grows towards the hidden end only.
TEST(Visibility, EndHiddenByATruckInFront) {
  SyntheticStreet s;
  s.Add(-2.0, 10.8, 6.0, 8.5, 4.4, 0.3);
  s.Add(4.5, 12.0, 1.5, 3.5, 3.0, 0.2);  // a truck in the next lane, 3 m high: every beam towards x > 7.7 ends on it
  const DetectionResult r = Detect(s);
  const Detection* bus = At(r, 2.0, 6.05);
  ASSERT_NE(bus, nullptr);
  const double x_min = bus->box.center_m.x() - 0.5 * bus->box.length_m;
  const double x_max = bus->box.center_m.x() + 0.5 * bus->box.length_m;
  EXPECT_NEAR(x_min, -2.0, 0.3);
  EXPECT_NEAR(x_max, 7.7, 0.4);
  // The box's length axis may point either way: the cut end is the one at +x.
  const bool axis_along_x = bus->box.LengthAxis().x() > 0;
  EXPECT_EQ(axis_along_x ? bus->view.end_max : bus->view.end_min, Cut::kOccluder);
  EXPECT_EQ(axis_along_x ? bus->view.end_min : bus->view.end_max, Cut::kNone);
  ASSERT_TRUE(bus->bus) << bus->why_not_bus;
  EXPECT_EQ(bus->evidence, BusEvidence::kCutSide);
  EXPECT_NEAR(bus->extended.length_m, 12.8, 1e-9);
  EXPECT_NEAR(bus->extended.center_m.x() - 0.5 * bus->extended.length_m, x_min, 1e-6);  // the seen end stays
}

// A box truck (7.5 x 2.4 x 3.6 m) beside the sensor, both ends seen: it is
// what it looks like, not a bus.
TEST(Visibility, BoxTruckWithBothEndsSeenIsNotABus) {
  SyntheticStreet s;
  s.Add(-2.0, 5.5, 3.0, 5.4, 3.6, 0.3);
  const DetectionResult r = Detect(s);
  const Detection* truck = At(r, 1.0, 3.05);
  ASSERT_NE(truck, nullptr);
  EXPECT_EQ(truck->view.end_min, Cut::kNone);
  EXPECT_EQ(truck->view.end_max, Cut::kNone);
  EXPECT_NEAR(truck->box.length_m, 7.5, 0.3);
  EXPECT_FALSE(truck->bus);
  EXPECT_EQ(r.NumBuses(), 0);
}

// Building faces: a long one (its ends seen, far longer than a bus), and a
// bus-long block whose face goes down into the road (closed under), seen
// beside a bus on wheels (open under).
TEST(Visibility, WallsAreNotBuses) {
  SyntheticStreet s;
  s.Add(-15.0, 15.0, 8.0, 20.0, 12.0);   // long block
  s.Add(-6.0, 6.4, -17.0, -5.0, 12.0);   // a 12.4 m block 5 m to the right
  s.Add(-4.0, 8.8, 3.0, 5.5, 4.4, 0.3);  // a bus on the left
  const DetectionResult r = Detect(s);
  const Detection* wall = At(r, 0.0, -5.05);
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(wall->view.under, ClusterView::Under::kClosed);
  EXPECT_FALSE(wall->bus);
  const Detection* bus = At(r, 2.0, 3.05);
  ASSERT_NE(bus, nullptr);
  EXPECT_EQ(bus->view.under, ClusterView::Under::kOpen);
  EXPECT_TRUE(bus->bus) << bus->why_not_bus;
  EXPECT_EQ(r.NumBuses(), 1);
}

// A building 25-38 m away along the street, its lower part hidden by a row
// of parked vans (family seeds 13053 and 13070). That far the beams are
// 0.6-0.9 m apart on its face, more than the clustering's 0.5 m, so the
// face splits into bands of one beam, 13 m long and (at that grazing
// angle) 0.5-1 m high. The lowest band has its bottom hidden by the vans
// and its top, where the next beam is, at a bus's height: without
// top_continuation it is taken for a bus side. With it, the beams above
// return on the same face up to the top beam, and the band is a wall.
TEST(Visibility, AFarWallSplitIntoBandsIsNotABus) {
  SyntheticStreet s;
  s.lidar_height_m = 1.5;
  s.Add(10.0, 25.5, 14.0, 24.0, 20.0);  // a building in front of the next one's end
  s.Add(25.0, 42.0, 16.0, 26.0, 20.0);  // the building, 13 m of its face seen
  s.Add(15.0, 45.0, 11.0, 13.0, 2.3);   // the vans (one long row: 30 m, no bus)
  DetectorOptions on, off;
  off.visibility.top_continuation = false;
  int bands_off = 0;
  {
    const DetectionResult r = Detect(s, off);
    bands_off = r.NumBuses();
  }
  EXPECT_GE(bands_off, 1) << "the geometry no longer makes a false bus: the test proves nothing";
  const DetectionResult r = Detect(s, on);
  EXPECT_EQ(r.NumBuses(), 0);
  int continued = 0;
  for (const Detection& d : r.detections) {
    if (!d.view.analysed || std::isnan(d.view.continued_top_z_m)) continue;
    ++continued;
    EXPECT_GT(d.view.continued_top_z_m, d.box.TopZ());
    EXPECT_EQ(d.view.top, Cut::kTopBeam);  // the face goes on up to the top beam
  }
  EXPECT_GE(continued, 1);
}

// A bus in front of a building: the beams over its top return from the
// building's face, metres behind it, so its top is its own.
TEST(Visibility, ABusInFrontOfAWallKeepsItsOwnTop) {
  SyntheticStreet s;
  s.lidar_height_m = 1.5;
  s.Add(-4.0, 8.8, 6.0, 8.5, 4.4, 0.3);  // the bus
  s.Add(-20.0, 20.0, 11.0, 20.0, 20.0);  // the building 2.5 m behind it
  const DetectionResult r = Detect(s);
  const Detection* bus = At(r, 2.0, 6.05);
  ASSERT_NE(bus, nullptr);
  EXPECT_TRUE(bus->bus) << bus->why_not_bus;
  EXPECT_TRUE(std::isnan(bus->view.continued_top_z_m));
}

// A pole 0.26-0.46 m in front of a bus's face joins its cluster (family
// seed 13194): a box 0.6 m wide, its near side 0.5 m in front of the bus,
// and the extended bus as much nearer. The face band trims it off.
TEST(Visibility, APoleJustInFrontOfTheFaceIsTrimmedOff) {
  SyntheticStreet s;
  s.lidar_height_m = 1.4;
  s.Add(-4.0, 8.8, 3.0, 5.5, 4.4, 0.3);    // the bus, its face at y = 3.0
  s.Add(2.0, 2.2, 2.54, 2.74, 4.0);        // the pole
  DetectorOptions off;
  off.merge.face_band_m = 0.0;
  const DetectionResult wide = Detect(s, off);
  const Detection* untrimmed = At(wide, 5.0, 3.05);
  ASSERT_NE(untrimmed, nullptr);
  EXPECT_GT(untrimmed->box.width_m, 0.4);  // pole and face together
  const DetectionResult r = Detect(s);
  const Detection* bus = At(r, 5.0, 3.05);
  ASSERT_NE(bus, nullptr);
  EXPECT_TRUE(bus->bus) << bus->why_not_bus;
  EXPECT_LT(bus->box.width_m, 0.3);
  EXPECT_NEAR(bus->extended.center_m.y(), 4.25, 0.15);  // the bus's own centre
}

// A car parked 0.45 m in front of a box truck beside the sensor (family seed
// 17091): Table I's 0.5 m makes one cluster of them, 12.4 m long, and its
// side passed for a bus in every scan. Split where the car's measured top
// (1.5 m) steps up to the truck's, they are a car and a truck. A bus whose
// face a pole's shadow splits keeps its height on both sides: not split.
TEST(Visibility, VehiclesInARowAreSplitAtTheStep) {
  SyntheticStreet s;
  s.lidar_height_m = 1.17;
  s.Add(0.38, 4.98, 2.56, 4.36, 1.5, 0.15);   // the car
  s.Add(5.43, 12.93, 2.29, 4.69, 3.6, 0.3);   // the truck
  DetectorOptions off;
  off.merge.row_gap_m = 0.0;
  const DetectionResult joined = Detect(s, off);
  ASSERT_EQ(joined.NumBuses(), 1) << "car and truck no longer make a false bus: the test proves nothing";
  const DetectionResult r = Detect(s);
  EXPECT_EQ(r.NumBuses(), 0);
  const Detection* truck = At(r, 9.0, 2.3);
  ASSERT_NE(truck, nullptr);
  EXPECT_NEAR(truck->box.length_m, 7.5, 0.3);
  const Detection* car = At(r, 2.5, 2.6);
  ASSERT_NE(car, nullptr);
  EXPECT_LT(car->box.length_m, 4.8);
  // A bus behind a pole whose shadow leaves a 0.4 m gap in its face: one bus still.
  SyntheticStreet b;
  b.lidar_height_m = 1.17;
  b.Add(-4.0, 8.8, 4.0, 6.5, 4.4, 0.3);   // the bus
  b.Add(2.0, 2.25, 2.5, 2.75, 4.0);       // the pole: a 0.4 m shadow on the face
  const DetectionResult bus = Detect(b), bus_off = Detect(b, off);
  EXPECT_EQ(bus.NumBuses(), 1);
  EXPECT_EQ(bus.detections.size(), bus_off.detections.size());  // no cluster split
  FaceMergeOptions bad;
  bad.row_step_m = -1.0;
  EXPECT_NE(bad.Validate().find("row_step_m"), std::string::npos);
}

// A car parked 0.53 m from a tripod (family seed 12164), inside the
// sensor's 1 m minimum range: it returns nothing, yet it hides the rear of
// a bus 3.1 m away. Past the bus's edge on that side even the steep beams,
// which return from the road just inside the edge, return nothing: with
// blind_min_beams the end is cut by an occluder; without, it looks seen.
// Without the car, the rule leaves both ends seen.
TEST(Visibility, EndHiddenByACarInsideTheBlindRadius) {
  SyntheticStreet s;
  s.lidar_height_m = 0.81;
  s.Add(-4.18, 8.62, 3.12, 5.62, 4.1, 0.3);  // the bus
  SyntheticStreet car = s;
  car.Add(-4.23, 0.37, 0.53, 2.33, 1.5, 0.15);
  DetectorOptions o, without;
  o.visibility.blind_min_beams = 3;
  without.visibility.blind_min_beams = 0;
  for (bool with_car : {true, false}) {
    SCOPED_TRACE(with_car ? "car inside the blind radius" : "no car");
    const SyntheticStreet& street = with_car ? car : s;
    const Detection* seen = nullptr;
    const DetectionResult off = Detect(street, without);
    seen = At(off, 5.0, 3.15);
    ASSERT_NE(seen, nullptr);
    EXPECT_EQ(seen->view.end_min, Cut::kNone);
    EXPECT_EQ(seen->view.end_max, Cut::kNone);
    const DetectionResult on = Detect(street, o);
    const Detection* bus = At(on, 5.0, 3.15);
    ASSERT_NE(bus, nullptr);
    const bool axis_along_x = bus->box.LengthAxis().x() > 0;
    const Cut near_car = axis_along_x ? bus->view.end_min : bus->view.end_max;
    const Cut far_end = axis_along_x ? bus->view.end_max : bus->view.end_min;
    EXPECT_EQ(near_car, with_car ? Cut::kOccluder : Cut::kNone);
    EXPECT_EQ(far_end, Cut::kNone);
  }
  VisibilityOptions bad;
  bad.blind_min_beams = -1;
  EXPECT_NE(bad.Validate().find("blind_min_beams"), std::string::npos);
}

// A LiDAR on a car's front bumper: the car's own body (its ego box) hides
// the rear; a bus beside it is cut at that end by the crop.
TEST(Visibility, RearHiddenByTheVehicleItself) {
  SyntheticStreet s;
  s.lidar_height_m = 0.8;
  s.Add(-4.85, -0.05, -1.0, 1.0, 1.55);  // the car behind the sensor
  s.Add(-3.0, 9.8, 3.0, 5.5, 4.4, 0.3);  // bus, 3 m of it beside the car
  DetectorOptions o;
  o.crop.ego_box = AxisBox{Eigen::Vector3f(-4.85f, -1.0f, -0.8f), Eigen::Vector3f(-0.05f, 1.0f, 0.75f)};
  const DetectionResult r = Detect(s, o);
  const Detection* bus = At(r, 3.0, 3.05);
  ASSERT_NE(bus, nullptr);
  const bool axis_along_x = bus->box.LengthAxis().x() > 0;
  EXPECT_EQ(axis_along_x ? bus->view.end_min : bus->view.end_max, Cut::kCrop);
  EXPECT_EQ(axis_along_x ? bus->view.end_max : bus->view.end_min, Cut::kNone);
  EXPECT_NEAR(bus->box.center_m.x() - 0.5 * bus->box.length_m, -0.1, 0.3);  // seen from the bumper on
  ASSERT_TRUE(bus->bus) << bus->why_not_bus;
  EXPECT_EQ(bus->evidence, BusEvidence::kCutSide);
  EXPECT_NEAR(bus->extended.center_m.x() + 0.5 * bus->extended.length_m, 9.8, 0.3);  // the seen front stays
  // Without the car's footprint the view cannot know what hides the rear
  // from the returns in front of it: the end counts as seen...
  DetectorOptions off;
  off.visibility.blind_min_beams = 0;
  const DetectionResult blind = Detect(s, off);
  const Detection* b = At(blind, 3.0, 3.05);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->view.end_min, Cut::kNone);
  EXPECT_EQ(b->view.end_max, Cut::kNone);
  EXPECT_FALSE(b->bus);
  // ... unless it looks for what returns nothing: past the rear edge even
  // the steep beams end on the car's front, inside the 1 m blind radius.
  DetectorOptions on;
  on.visibility.blind_min_beams = 3;
  const DetectionResult looked = Detect(s, on);
  const Detection* l = At(looked, 3.0, 3.05);
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(l->box.LengthAxis().x() > 0 ? l->view.end_min : l->view.end_max, Cut::kOccluder);
  EXPECT_TRUE(l->bus) << l->why_not_bus;
}

}  // namespace
}  // namespace skygraph::perception
