#include "core/snapshot_solver.h"

#include <gtest/gtest.h>

#include "core/constants.h"
#include "test/support/synthetic_sky.h"

namespace skygraph {
namespace {

using testing::HongKongEcef;
using testing::MakeSky;
using testing::OpenSky;
using testing::SkySat;
using testing::VacuumOptions;

constexpr std::array<double, kNumClockGroups> kClock{3000.0, 0.0, 0.0, 3012.5, 0.0, 0.0};  // GPS, BeiDou clocks (m)

EpochSolution SolveMode(SnapshotMode mode, MeasurementSet* set, SnapshotOptions options = {}) {
  options.mode = mode;
  static const NavData nav;  // no ionosphere coefficients: none applied
  return SnapshotSolver(options).Solve(nav, VacuumOptions(), Eigen::Vector3d::Zero(), set);
}

TEST(SnapshotSolver, RecoversKnownPositionAndClocksInEveryMode) {
  for (SnapshotMode mode : {SnapshotMode::kLs, SnapshotMode::kLsEsf, SnapshotMode::kWlsEsf, SnapshotMode::kWlsEsfNe}) {
    MeasurementSet set = MakeSky(HongKongEcef(), OpenSky(), kClock);
    const EpochSolution sol = SolveMode(mode, &set);
    ASSERT_TRUE(sol.usable) << SnapshotModeName(mode) << ": " << sol.status;
    EXPECT_EQ(sol.status, "ok");
    EXPECT_NEAR((sol.pos_ecef_m - HongKongEcef()).norm(), 0.0, 1e-4) << SnapshotModeName(mode);
    EXPECT_NEAR(sol.clock_m[0], 3000.0, 1e-4);
    EXPECT_NEAR(sol.clock_m[3], 3012.5, 1e-4);
    EXPECT_TRUE(sol.clock_estimated[0] && sol.clock_estimated[3]);
    EXPECT_FALSE(sol.clock_estimated[1]);
    EXPECT_LT(sol.residual_rms_m, 1e-4);
    EXPECT_GT(sol.pdop, sol.hdop);
    // The time tag is corrected by the GPS clock.
    EXPECT_NEAR(sol.time - sol.solution_time, 3000.0 / kSpeedOfLight_mps, 1e-12);
  }
}

TEST(SnapshotSolver, EsfFiltersRejectLowElevationAndWeakSignals) {
  std::vector<SkySat> sky = OpenSky();
  sky[1].cn0_dbhz = 15.0;  // G05 below the 20 dB-Hz mask
  MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  const EpochSolution esf = SolveMode(SnapshotMode::kLsEsf, &set);
  ASSERT_TRUE(esf.usable);
  int used = 0;
  for (const SatReport& r : esf.sats) {
    used += r.used;
    if (r.sat == SatId(GnssSystem::kGps, 29)) { EXPECT_EQ(r.rejection, Rejection::kElevationMask); }  // 12 deg
    if (r.sat == SatId(GnssSystem::kBeidou, 21)) { EXPECT_EQ(r.rejection, Rejection::kElevationMask); }  // 15 deg
    if (r.sat == SatId(GnssSystem::kGps, 5)) { EXPECT_EQ(r.rejection, Rejection::kCn0Mask); }
  }
  EXPECT_EQ(used, 10);
  const EpochSolution ls = SolveMode(SnapshotMode::kLs, &set);
  EXPECT_EQ(ls.num_used, 13);  // plain LS keeps them all
}

TEST(SnapshotSolver, NeModeDropsNlosMarkedSatellite) {
  std::vector<SkySat> sky = OpenSky();
  sky[3].bias_m = 50.0;  // G12 arrives reflected, 50 m late
  MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  set.meas[3].los = {LosState::kNlos, "manual"};
  const EpochSolution wls = SolveMode(SnapshotMode::kWlsEsf, &set);
  const EpochSolution ne = SolveMode(SnapshotMode::kWlsEsfNe, &set);
  ASSERT_TRUE(wls.usable && ne.usable);
  EXPECT_GT((wls.pos_ecef_m - HongKongEcef()).norm(), 5.0);
  EXPECT_NEAR((ne.pos_ecef_m - HongKongEcef()).norm(), 0.0, 1e-4);
  EXPECT_EQ(ne.sats[3].rejection, Rejection::kNlos);
  EXPECT_FALSE(ne.sats[3].used);
  EXPECT_NEAR(ne.sats[3].residual_m, 50.0, 1e-3);  // the report still shows its residual
}

TEST(SnapshotSolver, WeightIsTheInverseOfTheVarianceFactor) {
  // A biased satellite with weak signal pulls WLS less than LS by the ratio
  // of the weights; with only it weakened, the WLS shift must be smaller.
  std::vector<SkySat> sky = OpenSky();
  for (SkySat& s : sky) s.cn0_dbhz = 45.0;
  sky[5].cn0_dbhz = 22.0;
  sky[5].bias_m = 30.0;
  MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  const double ls_err = (SolveMode(SnapshotMode::kLsEsf, &set).pos_ecef_m - HongKongEcef()).norm();
  const double wls_err = (SolveMode(SnapshotMode::kWlsEsf, &set).pos_ecef_m - HongKongEcef()).norm();
  EXPECT_LT(wls_err, 0.25 * ls_err);
  const SnapshotSolver solver(SnapshotOptions{});
  Measurement m = set.meas[5];
  m.azel.elevation_rad = 50.0 * kDegToRad;
  EXPECT_NEAR(solver.Variance(m), PaperVarianceFactor(m.azel.elevation_rad, 22.0, PaperWeightingOptions{}), 1e-12);
  // With the broadcast models' errors added, the variance is their sum.
  SnapshotOptions with_broadcast;
  with_broadcast.paper.broadcast_errors = true;
  with_broadcast.paper.sigma0_m = 2.0;
  EXPECT_NEAR(SnapshotSolver(with_broadcast).Variance(m),
              4.0 * PaperVarianceFactor(m.azel.elevation_rad, 22.0, PaperWeightingOptions{}) +
                  BroadcastModelVariance(m.sat.system(), m.azel.elevation_rad, m.sat_state.ura_m, m.iono_m,
                                         RtklibWeightingOptions{}),
              1e-9);
  // A dual-frequency ionosphere adds the second code's eq. (8) variance
  // (its own C/N0) through the combination; RTKLIB's model takes its 3^2.
  m.iono_from_dual = true;
  m.frequency2_hz = kFreqL2_hz;
  m.cn0_2_dbhz = 30.0;
  m.iono_dual_noise = 1.0;
  const double g = (kFreqL1_hz / kFreqL2_hz) * (kFreqL1_hz / kFreqL2_hz);
  const PaperWeightingOptions paper;
  EXPECT_NEAR(solver.Variance(m),
              DualFrequencyCodeVariance(PaperVarianceFactor(m.azel.elevation_rad, 22.0, paper),
                                        PaperVarianceFactor(m.azel.elevation_rad, 30.0, paper), g, 1.0),
              1e-9);
  SnapshotOptions rtklib;
  rtklib.weighting = WeightingModel::kRtklib;
  EXPECT_NEAR(SnapshotSolver(rtklib).Variance(m),
              RtklibVariance(m.sat.system(), m.azel.elevation_rad, m.sat_state.ura_m, m.iono_m,
                             RtklibWeightingOptions{}, true, 1.0),
              1e-12);
}

TEST(SnapshotSolver, TooFewSatellitesIsFlaggedNotNaN) {
  const std::vector<SkySat> all = OpenSky();
  const std::vector<SkySat> sky(all.begin(), all.begin() + 3);
  MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  const EpochSolution sol = SolveMode(SnapshotMode::kWlsEsf, &set);
  EXPECT_FALSE(sol.usable);
  EXPECT_NE(sol.status.find("too few satellites"), std::string::npos) << sol.status;
  EXPECT_TRUE(sol.pos_ecef_m.allFinite());
  // Two systems need five satellites: three GPS + one BeiDou are too few.
  const std::vector<SkySat> mixed = {all[0], all[1], all[2], all[8]};
  MeasurementSet set2 = MakeSky(HongKongEcef(), mixed, kClock);
  EXPECT_FALSE(SolveMode(SnapshotMode::kLs, &set2).usable);
  MeasurementSet empty;
  EXPECT_FALSE(SolveMode(SnapshotMode::kLs, &empty).usable);
}

TEST(SnapshotSolver, DegenerateGeometryIsFlagged) {
  // Five GPS satellites at the same point of the sky.
  std::vector<SkySat> sky;
  for (int i = 0; i < 5; ++i) sky.push_back({SatId(GnssSystem::kGps, i + 1), 45.0, 60.0});
  MeasurementSet set = MakeSky(HongKongEcef(), sky, kClock);
  const EpochSolution sol = SolveMode(SnapshotMode::kLs, &set);
  EXPECT_FALSE(sol.usable);
  EXPECT_TRUE(sol.pos_ecef_m.allFinite());
  EXPECT_TRUE(std::isfinite(sol.gdop));
}

TEST(SnapshotSolver, UnmodelledMeasurementsKeepTheirReason) {
  MeasurementSet set = MakeSky(HongKongEcef(), OpenSky(), kClock);
  set.meas[0].unavailable = Rejection::kNoEphemeris;
  const EpochSolution sol = SolveMode(SnapshotMode::kWlsEsf, &set);
  ASSERT_TRUE(sol.usable);
  EXPECT_EQ(sol.sats[0].rejection, Rejection::kNoEphemeris);
  EXPECT_EQ(sol.num_tracked, 13);
}

TEST(SnapshotOptions, Validate) {
  SnapshotOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.cn0_mask_dbhz = -1.0;
  EXPECT_NE(o.Validate(), "");
  SnapshotMode m;
  EXPECT_TRUE(ParseSnapshotMode("wls_esf_ne", &m));
  EXPECT_EQ(m, SnapshotMode::kWlsEsfNe);
  EXPECT_FALSE(ParseSnapshotMode("fgo", &m));
}

}  // namespace
}  // namespace skygraph
