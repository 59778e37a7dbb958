// Synthetic skyplots with known geometry: a 12.8 x 2.5 x 4.4 m bus whose near
// side is 1.2 m north of the antenna, running east-west, its top 2.8 m above
// the antenna (the antenna 1.6 m above the road). The paper's example, PRN 26
// at azimuth 8 deg and elevation 54 deg, is behind the bus.
#include "perception/skyplot.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace skygraph::perception {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Box3 BusBeside() {
  Box3 b;
  b.center_m = Eigen::Vector3d(0.0, 1.2 + 1.25, -1.6 + 2.2);
  b.half_extent_m = Eigen::Vector3d(6.4, 1.25, 2.2);
  return b;
}

SatDirection Sat(int prn, double az_deg, double el_deg, double cn0 = 40.0) {
  SatDirection s;
  s.sat = SatId(GnssSystem::kGps, prn);
  s.azel.azimuth_rad = std::fmod(az_deg + 360.0, 360.0) * kDeg;
  s.azel.elevation_rad = el_deg * kDeg;
  s.cn0_dbhz = cn0;
  return s;
}

const double kBeamDeg = std::atan2(6.4, 1.2) / kDeg;                             // 79.38 deg: the edge beams
const double kEdgeAt8Deg = std::atan2(2.8, 1.2 / std::cos(8 * kDeg)) / kDeg;     // 66.6 deg

std::vector<SatDirection> Sky() {
  return {Sat(26, 8, 54),                      // the paper's PRN 26: behind the bus
          Sat(1, 8, 80),                       // above the edge
          Sat(2, 180, 30),                     // the other side
          Sat(3, -40, 40),                     // behind the bus, west of north
          Sat(4, kBeamDeg + 1.0, 10),          // 1 deg outside the edge beam
          Sat(5, kBeamDeg - 2.0, 10),          // 2 deg inside the edge beam
          Sat(6, 8, 54, 48.0),                 // like PRN 26 with a strong signal
          Sat(7, 8, kEdgeAt8Deg - 0.05)};      // a hair below the top edge
}

std::vector<LosState> States(const std::vector<LineOfSight>& los) {
  std::vector<LosState> s;
  for (const auto& l : los) s.push_back(l.state);
  return s;
}

TEST(Skyplot, TopEdgeIsTheWholeEdge) {
  const SkyplotEdge e = ProjectTopEdge(BusBeside(), 0.5 * kDeg);
  EXPECT_NEAR(e.span_rad / kDeg, 2 * kBeamDeg, 1e-6);
  EXPECT_NEAR(e.az_min_rad / kDeg, 360.0 - kBeamDeg, 1e-6);
  ASSERT_GT(e.top.size(), 300u);
  double el = 0;
  ASSERT_TRUE(EdgeElevation(BusBeside(), 8 * kDeg, &el));
  EXPECT_NEAR(el / kDeg, kEdgeAt8Deg, 1e-3);
  // Highest straight north, lowest at the edge beams.
  double top = 0;
  for (const AzEl& p : e.top) top = std::max(top, p.elevation_rad);
  EXPECT_NEAR(top / kDeg, std::atan2(2.8, 1.2) / kDeg, 0.01);
  EXPECT_LT(e.top.front().elevation_rad / kDeg, 25.0);
  EXPECT_TRUE(e.Contains(0.0));
  EXPECT_FALSE(e.Contains(180 * kDeg));
  EXPECT_NEAR(e.DistanceToBeam((kBeamDeg - 2.0) * kDeg) / kDeg, 2.0, 1e-6);
}

TEST(Skyplot, PaperMethodGivesTheExpectedSet) {
  LosOptions o;
  o.method = NlosMethod::kPaper;
  ASSERT_EQ(o.Validate(), "");
  const auto los = LosClassifier(o).Classify({BusBeside()}, Sky());
  const std::vector<LosState> expected = {LosState::kNlos, LosState::kLos, LosState::kLos, LosState::kNlos,
                                          LosState::kLos, LosState::kNearBoundary, LosState::kLos,
                                          LosState::kNearBoundary};
  EXPECT_EQ(States(los), expected);
  for (size_t i = 0; i < los.size(); ++i) std::printf("paper G%02d %s: %s\n", Sky()[i].sat.prn(), LosStateName(los[i].state), los[i].reason.c_str());
  EXPECT_NE(los[0].reason.find("bus 0"), std::string::npos);
  EXPECT_NE(los[6].reason.find("C/N0"), std::string::npos);
  EXPECT_NE(los[5].reason.find("edge beam"), std::string::npos);
}

TEST(Skyplot, GeometricMethodGivesTheExpectedSet) {
  LosOptions o;
  o.method = NlosMethod::kGeometric;
  const auto los = LosClassifier(o).Classify({BusBeside()}, Sky());
  // PRN 6 (48 dB-Hz) is kept as LOS by the SNR rule (geometric_snr, the default).
  const std::vector<LosState> expected = {LosState::kNlos, LosState::kLos, LosState::kLos, LosState::kNlos,
                                          LosState::kLos, LosState::kNlos, LosState::kLos,
                                          LosState::kNearBoundary};
  EXPECT_EQ(States(los), expected);
  for (size_t i = 0; i < los.size(); ++i) std::printf("geometric G%02d %s: %s\n", Sky()[i].sat.prn(), LosStateName(los[i].state), los[i].reason.c_str());
  o.geometric_snr = false;
  EXPECT_EQ(LosClassifier(o).Classify({BusBeside()}, {Sky()[6]})[0].state, LosState::kNlos);
  // Without a margin the hair-below satellite is plainly NLOS.
  o.margin_deg = 0.0;
  EXPECT_EQ(LosClassifier(o).Classify({BusBeside()}, {Sky()[7]})[0].state, LosState::kNlos);
  // A hair above the edge is near boundary with the margin, LOS without.
  const SatDirection above = Sat(8, 8, kEdgeAt8Deg + 0.05);
  EXPECT_EQ(LosClassifier(o).Classify({BusBeside()}, {above})[0].state, LosState::kLos);
  o.margin_deg = 0.5;
  EXPECT_EQ(LosClassifier(o).Classify({BusBeside()}, {above})[0].state, LosState::kNearBoundary);
}

TEST(Skyplot, GeometricSnrRuleKeepsAStrongSignalBehindABox) {
  LosOptions o;
  o.method = NlosMethod::kGeometric;
  const SatDirection strong = Sat(6, 8, 54, 48.0), weak = Sat(26, 8, 54, 40.0);
  o.geometric_snr = false;
  EXPECT_EQ(LosClassifier(o).Classify({BusBeside()}, {strong})[0].state, LosState::kNlos);
  o.geometric_snr = true;  // the default: Algorithm 2's SNR_threshold, 45 dB-Hz
  const auto los = LosClassifier(o).Classify({BusBeside()}, {strong, weak});
  EXPECT_EQ(los[0].state, LosState::kLos);
  EXPECT_NE(los[0].reason.find("48.0 >= 45.0"), std::string::npos) << los[0].reason;
  EXPECT_EQ(los[1].state, LosState::kNlos);
  SatDirection no_cn0 = strong;
  no_cn0.cn0_dbhz = kMissing;
  EXPECT_EQ(LosClassifier(o).Classify({BusBeside()}, {no_cn0})[0].state, LosState::kNlos);
}

TEST(Cn0Profile, UpperQuantileOfEachElevationBand) {
  Cn0Profile p(5.0);
  double e = 0.0;
  EXPECT_FALSE(p.Expected(32.0 * kDeg, 0.9, 1, &e));
  // Band 30-35 deg: 100 values 30.0, 30.25, ..., 54.75 dB-Hz; band 60-65: 10 values of 50.
  for (int i = 0; i < 100; ++i) p.Add(32.0 * kDeg, 30.0 + 0.25 * i);
  for (int i = 0; i < 10; ++i) p.Add(61.0 * kDeg, 50.0);
  p.Add(32.0 * kDeg, kMissing);  // ignored
  p.Add(std::nan(""), 40.0);     // ignored
  EXPECT_EQ(p.Samples(31.0 * kDeg), 100);
  ASSERT_TRUE(p.Expected(34.9 * kDeg, 0.9, 50, &e));
  EXPECT_NEAR(e, 30.0 + 0.25 * 89, 0.25);  // the 90th value
  ASSERT_TRUE(p.Expected(30.1 * kDeg, 0.5, 50, &e));
  EXPECT_NEAR(e, 30.0 + 0.25 * 49, 0.25);
  EXPECT_FALSE(p.Expected(62.0 * kDeg, 0.9, 50, &e)) << "10 samples are not enough";
  ASSERT_TRUE(p.Expected(62.0 * kDeg, 0.9, 10, &e));
  EXPECT_NEAR(e, 50.0, 0.25);
  EXPECT_FALSE(p.Expected(40.0 * kDeg, 0.9, 1, &e)) << "an empty band";
  // Widened: 60-65 deg holds 10 values of 50; with 65-70 deg's 30 of 40 (and 55-60 deg's none) it has 40.
  for (int i = 0; i < 30; ++i) p.Add(67.0 * kDeg, 40.0);
  EXPECT_FALSE(p.Expected(62.0 * kDeg, 0.9, 20, &e, 0.0));
  ASSERT_TRUE(p.Expected(62.0 * kDeg, 0.5, 20, &e, 5.0 * kDeg));
  EXPECT_NEAR(e, 40.0, 0.25);
  ASSERT_TRUE(p.Expected(62.0 * kDeg, 0.9, 20, &e, 5.0 * kDeg));
  EXPECT_NEAR(e, 50.0, 0.25);
  EXPECT_FALSE(p.Expected(62.0 * kDeg, 0.9, 41, &e, 5.0 * kDeg)) << "40 values in the widest band";
  ASSERT_TRUE(p.Expected(62.0 * kDeg, 0.9, 10, &e, 5.0 * kDeg));
  EXPECT_NEAR(e, 50.0, 0.25) << "10 in its own band: not widened";
}

TEST(Skyplot, PossibleBusMarksOnlyAWeakSignal) {
  LosOptions o;
  o.possible.drop_db = 6.0;
  o.possible.min_samples = 20;
  const LosClassifier c(o);
  Cn0Profile profile(o.possible.band_deg);
  const Box3 possible = BusBeside();
  const SatDirection behind = Sat(26, 8, 54);  // 54 deg: behind the box
  LineOfSight los{LosState::kLos, "clear of the buses"};
  c.ClassifyPossible({possible}, Sat(26, 8, 54, 30.0), profile, &los);
  EXPECT_EQ(los.state, LosState::kLos) << "nothing learned of this elevation yet";
  EXPECT_NE(los.reason.find("not learned"), std::string::npos) << los.reason;
  for (int i = 0; i < 40; ++i) profile.Add(behind.azel.elevation_rad, 44.0 + 0.05 * i);  // direct: 44-46 dB-Hz
  double expected = 0.0;
  ASSERT_TRUE(profile.Expected(behind.azel.elevation_rad, o.possible.quantile, o.possible.min_samples, &expected));
  EXPECT_NEAR(expected, 45.8, 0.3);
  // 6 dB below the expected direct signal: reflected.
  los = {LosState::kLos, "clear of the buses"};
  c.ClassifyPossible({possible}, Sat(26, 8, 54, expected - 6.5), profile, &los);
  EXPECT_EQ(los.state, LosState::kNlos) << los.reason;
  EXPECT_NE(los.reason.find("possible bus 0"), std::string::npos) << los.reason;
  // A strong signal behind it: kept, the reason says why.
  los = {LosState::kLos, "clear of the buses"};
  c.ClassifyPossible({possible}, Sat(26, 8, 54, expected - 3.0), profile, &los);
  EXPECT_EQ(los.state, LosState::kLos);
  EXPECT_NE(los.reason.find("kept"), std::string::npos) << los.reason;
  // A weak signal the box does not block, and states other than LOS, are not touched.
  los = {LosState::kLos, "clear of the buses"};
  c.ClassifyPossible({possible}, Sat(2, 180, 54, 20.0), profile, &los);
  EXPECT_EQ(los.state, LosState::kLos);
  EXPECT_EQ(los.reason, "clear of the buses");
  los = {LosState::kNearBoundary, "bus 0 edge"};
  c.ClassifyPossible({possible}, Sat(26, 8, 54, 20.0), profile, &los);
  EXPECT_EQ(los.state, LosState::kNearBoundary);
  // Which rays the box blocks, whatever the signal (the suspects of the pseudorange's fix).
  EXPECT_TRUE(LosClassifier::PossibleBlocks({possible}, Sat(26, 8, 54, 45.0)));
  EXPECT_FALSE(LosClassifier::PossibleBlocks({possible}, Sat(2, 180, 54, 20.0)));
  EXPECT_FALSE(LosClassifier::PossibleBlocks({possible}, Sat(26, 8, 85, 20.0))) << "above the box";
  EXPECT_FALSE(LosClassifier::PossibleBlocks({}, Sat(26, 8, 54, 20.0)));
  o.possible.quantile = 1.5;
  EXPECT_NE(o.Validate(), "");
}

// Near a bus's boundary, the signal decides (near_boundary_by_signal): a
// weak C/N0 for its elevation makes it NLOS, a strong one leaves it near
// the boundary; off, or another state, nothing changes.
TEST(Skyplot, NearBoundaryIsDecidedByTheSignal) {
  LosOptions o;
  o.possible.min_samples = 20;
  Cn0Profile profile(o.possible.band_deg);
  const SatDirection at = Sat(26, 8, 54);
  for (int i = 0; i < 40; ++i) profile.Add(at.azel.elevation_rad, 44.0 + 0.05 * i);  // direct: 44-46 dB-Hz
  const std::string edge = "bus 0 edge within 0.5 deg of the ray";
  LineOfSight los{LosState::kNearBoundary, edge};
  EXPECT_FALSE(LosClassifier(o).ClassifyNearBoundary(Sat(26, 8, 54, 30.0), profile, &los)) << "off by default";
  EXPECT_EQ(los.state, LosState::kNearBoundary);
  EXPECT_EQ(los.reason, edge);
  o.near_boundary_by_signal = true;
  const LosClassifier c(o);
  EXPECT_TRUE(c.ClassifyNearBoundary(Sat(26, 8, 54, 30.0), profile, &los));
  EXPECT_EQ(los.state, LosState::kNlos);
  EXPECT_EQ(los.reason.rfind(edge + " and C/N0 30.0 <= ", 0), 0u) << los.reason;
  los = {LosState::kNearBoundary, edge};
  EXPECT_FALSE(c.ClassifyNearBoundary(Sat(26, 8, 54, 45.0), profile, &los));
  EXPECT_EQ(los.state, LosState::kNearBoundary);
  EXPECT_EQ(los.reason.rfind(edge + " (C/N0 45.0 > ", 0), 0u) << los.reason;
  los = {LosState::kNearBoundary, edge};
  EXPECT_FALSE(c.ClassifyNearBoundary(Sat(26, 8, 20, 30.0), profile, &los)) << "20 deg: nothing learned there";
  EXPECT_EQ(los.state, LosState::kNearBoundary);
  EXPECT_NE(los.reason.find("not learned"), std::string::npos) << los.reason;
  los = {LosState::kLos, "clear of the buses"};
  EXPECT_FALSE(c.ClassifyNearBoundary(Sat(26, 8, 54, 30.0), profile, &los));
  EXPECT_EQ(los.reason, "clear of the buses");
}

// The pseudorange's word on a mark of the C/N0 rule: late by at least
// min_excess_m, it stays NLOS; not late (a direct signal that faded), LOS
// again, the residual in the reason.
TEST(Skyplot, PossibleBusMarkNeedsALatePseudorange) {
  LosOptions o;
  o.possible.min_excess_m = 4.0;
  const LosClassifier c(o);
  const std::string weak = "possible bus 0 ray enters the box at 3.0 m and C/N0 38.0 <= 44.0 dB-Hz";
  LineOfSight los{LosState::kNlos, weak};
  EXPECT_TRUE(c.ConfirmLate(12.5, &los));
  EXPECT_EQ(los.state, LosState::kNlos);
  EXPECT_EQ(los.reason, weak + " and pseudorange 12.5 >= 4.0 m late");
  los = {LosState::kNlos, weak};
  EXPECT_FALSE(c.ConfirmLate(3.9, &los));
  EXPECT_EQ(los.state, LosState::kLos);
  EXPECT_EQ(los.reason, weak + " but pseudorange 3.9 < 4.0 m late: kept");
  los = {LosState::kNlos, weak};
  EXPECT_FALSE(c.ConfirmLate(-8.0, &los)) << "early is not reflected either";
  EXPECT_EQ(los.state, LosState::kLos);
  o.possible.min_excess_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(o.Validate(), "");
}

// A strong signal behind a possible bus: its C/N0 does not mark it, its
// pseudorange alone does when strong_min_excess_m is set and it is that late
// against the fix without the box's satellites.
TEST(Skyplot, AStrongSignalBehindAPossibleBusIsMarkedOnlyWhenVeryLate) {
  const std::string kept = "possible bus 0 blocks the ray but C/N0 44.0 > 39.0 dB-Hz: kept";
  LosOptions o;
  LineOfSight los{LosState::kLos, kept};
  EXPECT_FALSE(LosClassifier(o).MarkStrongLate(30.0, &los)) << "off by default";
  EXPECT_EQ(los.state, LosState::kLos);
  EXPECT_EQ(los.reason, kept);
  o.possible.strong_min_excess_m = 8.0;
  const LosClassifier c(o);
  EXPECT_FALSE(c.MarkStrongLate(7.9, &los));
  EXPECT_EQ(los.state, LosState::kLos);
  EXPECT_FALSE(c.MarkStrongLate(std::numeric_limits<double>::quiet_NaN(), &los)) << "not tested";
  EXPECT_TRUE(c.MarkStrongLate(12.5, &los));
  EXPECT_EQ(los.state, LosState::kNlos);
  EXPECT_EQ(los.reason, kept + ", yet pseudorange 12.5 >= 8.0 m late without the box's satellites");
  LineOfSight nlos{LosState::kNlos, "bus 0 ray enters the box"};
  EXPECT_FALSE(c.MarkStrongLate(30.0, &nlos)) << "only a LOS satellite";
  EXPECT_EQ(nlos.reason, "bus 0 ray enters the box");
  o.possible.strong_min_excess_m = -1.0;
  EXPECT_NE(o.Validate(), "");
}

// A receiver whose direct signals spread by several dB (fading): the drop
// grows to drop_sigmas of the band's spread, (q0.9 - q0.75) / 0.607, and a
// signal 11 dB under the expected one is no longer called reflected.
TEST(Skyplot, PossibleBusDropGrowsWithTheSpreadOfTheDirectSignals) {
  Cn0Profile profile(5.0);
  const SatDirection behind = Sat(26, 8, 54);
  // 100 values: 75 at 38, 15 at 41, 10 at 44 dB-Hz: q0.75 = 38, q0.9 = 41 (bin centres 0.125 above).
  for (int i = 0; i < 75; ++i) profile.Add(behind.azel.elevation_rad, 38.0);
  for (int i = 0; i < 15; ++i) profile.Add(behind.azel.elevation_rad, 41.0);
  for (int i = 0; i < 10; ++i) profile.Add(behind.azel.elevation_rad, 44.0);
  double expected = 0.0, spread = 0.0;
  ASSERT_TRUE(profile.Expected(behind.azel.elevation_rad, 0.9, 30, &expected, 0.0, &spread));
  EXPECT_NEAR(expected, 41.125, 1e-9);
  EXPECT_NEAR(spread, 3.0 / (1.2816 - 0.6745), 1e-9);
  LosOptions o;
  o.possible.min_samples = 30;
  o.possible.drop_sigmas = 0.0;  // the fixed 6 dB only
  LineOfSight los{LosState::kLos, "clear of the buses"};
  EXPECT_TRUE(LosClassifier(o).ClassifyPossible({BusBeside()}, Sat(26, 8, 54, 30.0), profile, &los));
  EXPECT_EQ(los.state, LosState::kNlos) << los.reason;
  o.possible.drop_sigmas = 3.6;  // 17.8 dB: the threshold falls to 23.3 dB-Hz
  los = {LosState::kLos, "clear of the buses"};
  EXPECT_FALSE(LosClassifier(o).ClassifyPossible({BusBeside()}, Sat(26, 8, 54, 30.0), profile, &los));
  EXPECT_EQ(los.state, LosState::kLos);
  EXPECT_NE(los.reason.find("3.6 sigmas of a 4.9 dB spread"), std::string::npos) << los.reason;
  los = {LosState::kLos, "clear of the buses"};
  EXPECT_TRUE(LosClassifier(o).ClassifyPossible({BusBeside()}, Sat(26, 8, 54, 23.0), profile, &los));
  EXPECT_NE(los.reason.find("23.0 <= 23.3"), std::string::npos) << los.reason;
  o.possible.drop_sigmas = -1.0;
  EXPECT_NE(o.Validate(), "");
}

TEST(Skyplot, NoBusMeansLos) {
  for (NlosMethod m : {NlosMethod::kPaper, NlosMethod::kGeometric}) {
    LosOptions o;
    o.method = m;
    for (const auto& l : LosClassifier(o).Classify({}, Sky())) {
      EXPECT_EQ(l.state, LosState::kLos);
      EXPECT_EQ(l.reason, "no bus");
    }
  }
}

TEST(Skyplot, BusBelowTheAntennaBlocksNothingAbove) {
  Box3 low = BusBeside();
  low.center_m.z() = -3.0;  // top 0.8 m below the antenna
  for (NlosMethod m : {NlosMethod::kPaper, NlosMethod::kGeometric}) {
    LosOptions o;
    o.method = m;
    for (const auto& l : LosClassifier(o).Classify({low}, Sky())) EXPECT_EQ(l.state, LosState::kLos);
  }
}

TEST(Skyplot, MethodNamesAndValidation) {
  NlosMethod m;
  EXPECT_TRUE(ParseNlosMethod("paper", &m));
  EXPECT_EQ(m, NlosMethod::kPaper);
  EXPECT_TRUE(ParseNlosMethod("geometric", &m));
  EXPECT_FALSE(ParseNlosMethod("ray", &m));
  LosOptions o;
  o.margin_deg = -1;
  EXPECT_NE(o.Validate(), "");
}

}  // namespace
}  // namespace skygraph::perception
