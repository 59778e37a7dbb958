#include "core/consistency.h"

#include <gtest/gtest.h>

#include "test/support/synthetic_sky.h"

namespace skygraph {
namespace {

using testing::HongKongEcef;
using testing::MakeSky;
using testing::OpenSky;
using testing::SkySat;
using testing::VacuumOptions;

constexpr std::array<double, kNumClockGroups> kClock{3000.0, 0.0, 0.0, 3012.5, 0.0, 0.0};  // GPS, BeiDou (m)

ConsistencyResult Residuals(const std::vector<SkySat>& sky, const std::vector<size_t>& candidates,
                       ConsistencyOptions options = {}, const std::vector<size_t>& suspects = {}) {
  static const NavData nav;
  const MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  return CandidateResiduals(nav, VacuumOptions(), SnapshotOptions{}, Eigen::Vector3d::Zero(), set, candidates,
                            options, suspects);
}

TEST(Consistency, AReflectedCandidateIsLateADirectOneIsNot) {
  std::vector<SkySat> sky = OpenSky();
  sky[1].bias_m = 23.0;  // G05 reflected: 23 m of extra path
  const ConsistencyResult r = Residuals(sky, {1, 5});  // G05 and G24 (direct)
  EXPECT_EQ(r.status, "ok");
  EXPECT_EQ(r.excluded, 0);
  EXPECT_EQ(r.used, 9);  // 13 less the two candidates and G29, BDS C21 under the 20 deg mask
  ASSERT_TRUE(r.candidates[0].tested && r.candidates[1].tested);
  EXPECT_NEAR(r.candidates[0].residual_m, 23.0, 1e-3);
  EXPECT_NEAR(r.candidates[1].residual_m, 0.0, 1e-3);
}

TEST(Consistency, AFaultAmongTheOthersIsLeftOutFirst) {
  // G12 among the others arrives 40 m late (a reflection nobody marked): it
  // pulls the fix of the others, and so the candidate's residual, unless
  // the fix leaves it out.
  std::vector<SkySat> sky = OpenSky();
  sky[3].bias_m = 40.0;
  const ConsistencyResult r = Residuals(sky, {5});
  EXPECT_EQ(r.excluded, 1);
  ASSERT_TRUE(r.candidates[0].tested);
  EXPECT_NEAR(r.candidates[0].residual_m, 0.0, 1e-3);
  ConsistencyOptions never;
  never.fault_sigmas = 1e9;
  const ConsistencyResult pulled = Residuals(sky, {5}, never);
  EXPECT_EQ(pulled.excluded, 0);
  ASSERT_TRUE(pulled.candidates[0].tested);
  EXPECT_GT(std::abs(pulled.candidates[0].residual_m), 1.0);
}

TEST(Consistency, TheFixKeepsItsRedundancy) {
  // Five GPS satellites, one of them 40 m late, and one candidate: four
  // unknowns, one more than that; leaving out the fault would leave none
  // to tell a fault by, so nothing is left out.
  std::vector<SkySat> sky = OpenSky();
  sky[3].bias_m = 40.0;
  ConsistencyOptions o;
  const ConsistencyResult keep = Residuals({sky[0], sky[1], sky[2], sky[3], sky[4], sky[5]}, {5}, o);
  EXPECT_EQ(keep.excluded, 0);
  EXPECT_EQ(keep.used, 5);
  ASSERT_TRUE(keep.candidates[0].tested);
  o.min_redundancy = 0;
  const ConsistencyResult none = Residuals({sky[0], sky[1], sky[2], sky[3], sky[4], sky[5]}, {5}, o);
  EXPECT_EQ(none.excluded, 1);
  EXPECT_EQ(none.used, 4);
}

TEST(Consistency, NoFixOfTheOthersNoTest) {
  // Three GPS satellites besides the candidate: no fix.
  const std::vector<SkySat> all = OpenSky();
  const ConsistencyResult r = Residuals({all[0], all[1], all[2], all[3]}, {0});
  EXPECT_FALSE(r.candidates[0].tested);
  EXPECT_NE(r.status.find("too few satellites"), std::string::npos) << r.status;
  // A candidate of a constellation the fix has no other satellite of: its clock is unknown.
  std::vector<SkySat> gps(all.begin(), all.begin() + 8);
  gps.push_back({SatId(GnssSystem::kGalileo, 3), 45, 50});
  const ConsistencyResult e = Residuals(gps, {8, 99});
  EXPECT_EQ(e.status, "ok");
  EXPECT_FALSE(e.candidates[0].tested);
  EXPECT_FALSE(e.candidates[1].tested);  // not an index of the set
}

TEST(Consistency, ACandidateWhoseConstellationIsAllSuspectIsNotTested) {
  // The only other BeiDou satellite above the mask is a reflection behind
  // the same box (C16, 18 m late; a suspect: its C/N0 was not weak): against
  // it the candidate C07 (20 m late) is 2 m "late", a direct signal by the
  // test. So the candidate is not tested (its C/N0 decides).
  const std::vector<SkySat> all = OpenSky();
  std::vector<SkySat> sky(all.begin(), all.begin() + 8);
  sky.push_back(all[8]);
  sky.back().bias_m = 20.0;  // C07, index 8
  sky.push_back(all[11]);
  sky.back().bias_m = 18.0;  // C16, index 9
  ConsistencyOptions o;
  o.circular_untested = false;
  const ConsistencyResult circular = Residuals(sky, {8}, o, {9});
  ASSERT_TRUE(circular.candidates[0].tested);
  EXPECT_NEAR(circular.candidates[0].residual_m, 2.0, 1e-3);
  EXPECT_EQ(circular.circular, 0);
  o.circular_untested = true;
  const ConsistencyResult r = Residuals(sky, {8}, o, {9});
  EXPECT_EQ(r.status, "ok");
  EXPECT_EQ(r.used, circular.used) << "the suspect stays in the fix";
  EXPECT_FALSE(r.candidates[0].tested);
  EXPECT_TRUE(r.candidates[0].circular);
  EXPECT_EQ(r.circular, 1);
  // Without the suspects' fix BeiDou has no clock: the suspect has no residual of its own.
  EXPECT_TRUE(r.without_suspects);
  EXPECT_FALSE(r.suspects[0].tested);
  // Not a suspect: the same C16 tests the candidate as before.
  const ConsistencyResult plain = Residuals(sky, {8}, o, {});
  ASSERT_TRUE(plain.candidates[0].tested);
  EXPECT_NEAR(plain.candidates[0].residual_m, 2.0, 1e-3);
}

TEST(Consistency, ASuspectAmongDirectSatellitesStaysInTheFix) {
  // BeiDou C07 (the candidate) and C16 (a suspect) both reflected, 20 and
  // 18 m late; C10 and C13 direct. The BeiDou clock has direct satellites:
  // the candidate is tested against the fix with the suspect in it (faults
  // never left out here), pulled below its 20 m as without the rule; the
  // suspect's own residual, against the fix without it, is its 18 m.
  std::vector<SkySat> sky = OpenSky();
  sky[8].bias_m = 20.0;   // C07
  sky[11].bias_m = 18.0;  // C16
  ConsistencyOptions o;
  o.fault_sigmas = 1e9;
  const ConsistencyResult r = Residuals(sky, {8}, o, {11, 77});  // 77: not an index, ignored
  EXPECT_EQ(r.circular, 0);
  ASSERT_TRUE(r.candidates[0].tested);
  EXPECT_LT(r.candidates[0].residual_m, 16.0);
  o.circular_untested = false;
  const ConsistencyResult off = Residuals(sky, {8}, o, {11});
  EXPECT_NEAR(r.candidates[0].residual_m, off.candidates[0].residual_m, 1e-9);
  EXPECT_TRUE(r.without_suspects);
  ASSERT_EQ(r.suspects.size(), 2u);
  ASSERT_TRUE(r.suspects[0].tested);
  EXPECT_NEAR(r.suspects[0].residual_m, 18.0, 1e-3);
  EXPECT_FALSE(r.suspects[1].tested);
}

TEST(Consistency, WithoutAFixFreeOfTheSuspectsTheyHaveNoResidual) {
  // Five GPS satellites: the candidate, a suspect and three others. The
  // candidate is tested against the four; without the suspect three remain, no fix.
  const std::vector<SkySat> all = OpenSky();
  const std::vector<SkySat> sky{all[0], all[1], all[2], all[3], all[4]};
  const ConsistencyResult r = Residuals(sky, {0}, ConsistencyOptions{}, {1});
  EXPECT_EQ(r.used, 4);
  ASSERT_TRUE(r.candidates[0].tested);
  EXPECT_NEAR(r.candidates[0].residual_m, 0.0, 1e-3);
  EXPECT_FALSE(r.without_suspects);
  EXPECT_FALSE(r.suspects[0].tested);
}

TEST(Consistency, TheSetIsNotChanged) {
  static const NavData nav;
  std::vector<SkySat> sky = OpenSky();
  sky[3].bias_m = 40.0;
  MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  set.meas[2].los = {LosState::kNlos, "bus 0"};
  const MeasurementSet before = set;
  CandidateResiduals(nav, VacuumOptions(), SnapshotOptions{}, Eigen::Vector3d::Zero(), set, {1, 5});
  for (size_t i = 0; i < set.meas.size(); ++i) {
    EXPECT_EQ(set.meas[i].los.state, before.meas[i].los.state);
    EXPECT_EQ(set.meas[i].los.reason, before.meas[i].los.reason);
  }
  EXPECT_EQ(ConsistencyOptions{}.Validate(), "");
  ConsistencyOptions bad;
  bad.fault_sigmas = 0.0;
  EXPECT_NE(bad.Validate(), "");
}

}  // namespace
}  // namespace skygraph
