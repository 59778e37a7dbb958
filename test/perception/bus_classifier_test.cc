// The size ranges of eq. (2)-(3): what is a bus and what is not.
#include "perception/bus_classifier.h"

#include <limits>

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

// A view where everything is measured but what the test cuts.
ClusterView Seen() {
  ClusterView v;
  v.analysed = true;
  v.width = Cut::kUnseen;  // a single face
  v.under = ClusterView::Under::kOpen;
  return v;
}

TEST(BusClassifier, SizesAreIntervals) {
  const BusClassOptions o;
  ClusterView v = Seen();
  const OrientedBox side = Box(12.0, 0.2, 1.0);  // top seen at 1.3 m
  SeenSize s = SizeFromView(side, 0.0, v, o);
  EXPECT_NEAR(s.length_m.lo, 11.7, 1e-9);
  EXPECT_NEAR(s.length_m.hi, 12.3, 1e-9);
  EXPECT_EQ(s.width_m.hi, std::numeric_limits<double>::infinity());  // one face: its depth is unknown
  EXPECT_NEAR(s.top_m.hi, 1.6, 1e-9);
  v.top = Cut::kTopBeam;
  v.end_max = Cut::kOccluder;
  v.continued_length_m = 16.0;  // the face goes on past the occluder
  s = SizeFromView(side, 0.0, v, o);
  EXPECT_EQ(s.top_m.hi, std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.length_m.hi, std::numeric_limits<double>::infinity());
  EXPECT_NEAR(s.length_m.lo, 16.0, 1e-9);
  v.bottom = Cut::kOccluder;
  s = SizeFromView(Box(12.0, 0.2, 1.0, 1.5), 0.0, v, o);
  EXPECT_EQ(s.bottom_m.lo, 0.0);  // hidden by something in front: it may reach the road
}

// The paper's setup: the lower metre of a double-decker 2 m from a LiDAR 0.9 m up.
TEST(BusClassifier, TopCutByTheBeamIsCompatibleWithADoubleDecker) {
  const BusClassOptions o;
  ClusterView v = Seen();
  const OrientedBox low = Box(12.6, 0.05, 1.0);
  EXPECT_FALSE(ClassifyBus(low, 5000, 0.0, v, o, -1, -1).bus());  // its top seen at 1.3 m: a low wall
  v.top = Cut::kTopBeam;
  const BusDecision d = ClassifyBus(low, 5000, 0.0, v, o, -1, -1);
  EXPECT_TRUE(d.bus()) << d.why_not;
  EXPECT_EQ(d.evidence, BusEvidence::kSide);
}

TEST(BusClassifier, CutSideNeedsMoreThanATruckAndOneCutEnd) {
  const BusClassOptions o;
  ClusterView v = Seen();
  v.top = Cut::kTopBeam;
  v.end_min = Cut::kOccluder;
  const OrientedBox nine = Box(9.0, 0.1, 2.0);
  BusDecision d = ClassifyBus(nine, 3000, 0.0, v, o, -1, -1);
  EXPECT_EQ(d.evidence, BusEvidence::kCutSide) << d.why_not;
  EXPECT_FALSE(ClassifyBus(Box(7.4, 0.1, 2.0), 3000, 0.0, v, o, -1, -1).bus());  // a box truck's length
  v.end_max = Cut::kOccluder;  // a face between two occluders: a wall as likely
  d = ClassifyBus(nine, 3000, 0.0, v, o, -1, -1);
  EXPECT_FALSE(d.bus());
  EXPECT_NE(d.why_not.find("both ends cut"), std::string::npos) << d.why_not;
  v.end_max = Cut::kNone;
  v.top = Cut::kNone;  // top seen at 3.3 m: a truck's
  d = ClassifyBus(Box(9.0, 0.1, 3.0), 3000, 0.0, v, o, -1, -1);
  EXPECT_FALSE(d.bus());
  v.top = Cut::kNone;  // top seen at 4.3 m: only a double-decker is that tall
  EXPECT_EQ(ClassifyBus(Box(9.0, 0.1, 4.0), 3000, 0.0, v, o, -1, -1).evidence, BusEvidence::kCutSide);
}

TEST(BusClassifier, AShortCutFaceWithItsTopCutIsAPossibleBusOnly) {
  BusClassOptions o;
  ClusterView v = Seen();
  v.top = Cut::kTopBeam;
  v.end_min = Cut::kCrop;  // the rear in the shadow of the sensor's own car
  v.under = ClusterView::Under::kOpen;  // the road seen under it
  const OrientedBox six = Box(6.0, 0.1, 2.0);
  EXPECT_EQ(o.possible_min_length_m, 3.5);
  BusDecision d = ClassifyBus(six, 3000, 0.0, v, o, -1, -1);
  EXPECT_FALSE(d.bus()) << "a box truck with its end hidden looks the same";
  EXPECT_TRUE(d.possible) << d.why_not;
  EXPECT_NE(d.why_not.find("possible"), std::string::npos) << d.why_not;
  // Shorter than the bound, both ends measured, both ends cut, or the top
  // measured (a truck's 3.3 m): not possible.
  EXPECT_FALSE(ClassifyBus(Box(3.0, 0.1, 2.0), 3000, 0.0, v, o, -1, -1).possible);
  ClusterView both = v;
  both.end_max = Cut::kOccluder;
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, both, o, -1, -1).possible);
  ClusterView ends_seen = v;
  ends_seen.end_min = Cut::kNone;
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, ends_seen, o, -1, -1).possible);
  ClusterView under_unknown = v;  // a wall behind parked cars shows no road under it
  under_unknown.under = ClusterView::Under::kUnknown;
  under_unknown.bottom = Cut::kOccluder;  // ... its bottom cut by the cars
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, under_unknown, o, -1, -1).possible);
  // A face so near that the lowest beam cuts its bottom (a bus 1.2 m beside
  // a bumper LiDAR): no ray passes under it, so the road cannot be seen.
  ClusterView near_face = under_unknown;
  near_face.bottom = Cut::kLowestBeam;
  EXPECT_FALSE(o.possible_near_face);  // off by default
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, near_face, o, -1, -1).possible);
  BusClassOptions near = o;
  near.possible_near_face = true;
  EXPECT_TRUE(ClassifyBus(six, 3000, 0.0, near_face, near, -1, -1).possible);
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, under_unknown, near, -1, -1).possible);  // the cars cut it, not the beam
  ClusterView near_wall = near_face;  // ... but a face going on down into the road is a wall
  near_wall.under = ClusterView::Under::kClosed;
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, near_wall, near, -1, -1).possible);
  ClusterView top_seen = v;
  top_seen.top = Cut::kNone;
  EXPECT_FALSE(ClassifyBus(Box(6.0, 0.1, 3.0), 3000, 0.0, top_seen, o, -1, -1).possible);
  // Long enough for the cut-side rule: a bus, not merely possible.
  d = ClassifyBus(Box(9.0, 0.1, 2.0), 3000, 0.0, v, o, -1, -1);
  EXPECT_EQ(d.evidence, BusEvidence::kCutSide);
  EXPECT_FALSE(d.possible);
  o.possible_min_length_m = 0.0;  // off
  EXPECT_FALSE(ClassifyBus(six, 3000, 0.0, v, o, -1, -1).possible);
  o.possible_min_length_m = -1.0;
  EXPECT_NE(o.Validate(), "");
}

TEST(BusClassifier, ClosedUnderAndThinBandsAreNotBuses) {
  const BusClassOptions o;
  ClusterView v = Seen();
  v.under = ClusterView::Under::kClosed;
  BusDecision d = ClassifyBus(Box(12.2, 0.1, 3.5, 0.25), 6000, 0.0, v, o, -1, -1);
  EXPECT_FALSE(d.bus());
  EXPECT_NE(d.why_not.find("closed under"), std::string::npos);
  v.under = ClusterView::Under::kUnknown;  // cannot tell: the other evidence decides
  EXPECT_TRUE(ClassifyBus(Box(12.2, 0.1, 3.5, 0.25), 6000, 0.0, v, o, -1, -1).bus());
  d = ClassifyBus(Box(12.2, 0.1, 0.3, 2.0), 6000, 0.0, v, o, -1, -1);  // one beam of something far
  EXPECT_NE(d.why_not.find("seen height"), std::string::npos);
}

TEST(BusClassifier, EndFaceSeenStraightOn) {
  const BusClassOptions o;
  ClusterView v = Seen();
  const OrientedBox rear = Box(2.5, 0.1, 3.9);  // the rear of a double-decker, 4.2 m up
  BusDecision d = ClassifyBus(rear, 2000, 0.0, v, o, 2.4, 0.1);
  EXPECT_EQ(d.evidence, BusEvidence::kEndOn) << d.why_not;
  EXPECT_TRUE(d.end_face);
  d = ClassifyBus(rear, 2000, 0.0, v, o, 0.4, 0.1);  // a narrow trunk under a wide top: a tree
  EXPECT_FALSE(d.bus());
  EXPECT_NE(d.why_not.find("lower band"), std::string::npos);
}

// A tall face 2.5 m wide whose one edge is cut (a building's facade seen
// between the vehicle's own body and the gap to the next block, family
// seeds 13002, 13011, 13061) may be far wider than a bus: no end-on bus,
// unless tall_face_edges_seen is off.
TEST(BusClassifier, AnEndFaceWithAnEdgeCutIsNotABus) {
  BusClassOptions o;
  const OrientedBox face = Box(2.6, 0.1, 4.3);
  for (Cut cut : {Cut::kCrop, Cut::kOccluder, Cut::kUnseen}) {
    ClusterView v = Seen();
    v.top = Cut::kTopBeam;
    v.end_max = cut;
    o.tall_face_edges_seen = true;
    BusDecision d = ClassifyBus(face, 2000, 0.0, v, o, 2.5, 0.1);
    EXPECT_FALSE(d.bus()) << CutName(cut);
    EXPECT_FALSE(d.possible) << CutName(cut);
    o.tall_face_edges_seen = false;
    d = ClassifyBus(face, 2000, 0.0, v, o, 2.5, 0.1);
    EXPECT_EQ(d.evidence, BusEvidence::kEndOn) << CutName(cut) << ": " << d.why_not;
  }
  // An L-shape: the end face across the view, its outer edge cut.
  ClusterView v = Seen();
  v.top = Cut::kTopBeam;
  v.width = Cut::kNone;
  v.end_max = Cut::kUnseen;  // the side goes on behind the end face
  o.tall_face_edges_seen = true;
  const OrientedBox corner = Box(3.0, 2.5, 4.3);  // end face 2.5 m, 3 m of the side
  EXPECT_EQ(ClassifyBus(corner, 2000, 0.0, v, o, 3.0, 2.45).evidence, BusEvidence::kEndOn);
  v.width = Cut::kOccluder;
  EXPECT_FALSE(ClassifyBus(corner, 2000, 0.0, v, o, 3.0, 2.45).bus());
}

}  // namespace
}  // namespace skygraph::perception
