// The open_sky control: the simulated log solved by skygraph's wls_esf has
// a 3D RMS error of at most 3 m, and RTKLIB 2.4.3 (rnx2rtkp with
// ../shared/data/rtklib/spp.conf, GPS + Galileo + BeiDou) reads the same
// RINEX files and agrees with skygraph configured like it (RTKLIB variance
// model, 10 deg mask, no C/N0 mask) within 0.5 m RMS.
//
// Group delays: Debian's rnx2rtkp (2.4.3 b34) subtracts the message's first
// group delay field from every L1-band code: GPS TGD, Galileo BGD E5a/E1,
// BeiDou TGD1 (B1I) — measured on this log, it matches skygraph's
// --group_delay=icd for BeiDou to millimetres (without the BeiDou TGD the
// difference is ~1 m; --group_delay=rtklib243 now applies it too). Galileo
// I/NAV differs by BGD E5b/E1 - E5a/E1 (the simulated messages keep it below
// 0.5 ns), so icd is compared.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>

#include <unistd.h>

#include <gtest/gtest.h>

#include "apps/sim/simulator.h"
#include "apps/solve_pipeline.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

const std::string& LogDir() {
  // One log per process: ctest runs each case as its own process, in parallel.
  static const std::string dir = ::testing::TempDir() + "/sim_open_sky_" + std::to_string(::getpid());
  return dir;
}

class OpenSky : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto o = sim::ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/open_sky.flags");
    ASSERT_TRUE(o.ok()) << o.message();
    sim::ScenarioOptions options = o.value();
    options.lidar = false;
    auto report = sim::SimulateLog(options, LogDir());
    ASSERT_TRUE(report.ok()) << report.message();
    std::cout << "open_sky: " << report->Summary() << "\n";
  }
  static SolveConfig Config(const std::string& out) {
    SolveConfig c;
    c.obs_path = LogDir() + "/gnss/obs.rnx";
    c.nav_paths = {LogDir() + "/gnss/nav.rnx"};
    c.modes = {"wls_esf"};
    auto truth = Truth::ReadCsv(LogDir() + "/truth.csv");
    EXPECT_TRUE(truth.ok()) << truth.message();
    c.truth = std::make_shared<Truth>(std::move(truth.value()));
    c.out_dir = out;
    EXPECT_EQ(std::system(("mkdir -p " + out).c_str()), 0);
    return c;
  }
};

TEST_F(OpenSky, WlsEsfWithinThreeMetres) {
  auto s = RunSolve(Config(::testing::TempDir() + "/open_sky_wls"));
  ASSERT_TRUE(s.ok()) << s.message();
  const ModeSummary& m = s->modes.front();
  std::cout << "open_sky_wls_esf_rms_3d_m: " << m.error_3d_m.rms << "\nopen_sky_wls_esf_rms_h_m: "
            << m.error_h_m.rms << "\nopen_sky_wls_esf_mean_3d_m: " << m.error_3d_m.mean << "\n";
  EXPECT_EQ(m.solved, m.epochs);
  EXPECT_EQ(m.truth_solved, 600);
  EXPECT_LE(m.error_3d_m.rms, 3.0);
  EXPECT_GT(m.error_3d_m.rms, 0.1);  // the noise and the error terms are there
}

TEST_F(OpenSky, RtklibAgreesWithinHalfAMetre) {
  SKYGRAPH_REQUIRE_DATA("rtklib/spp.conf");
  if (std::system("command -v rnx2rtkp > /dev/null 2>&1") != 0) GTEST_SKIP() << "rnx2rtkp not installed";
  const std::string out = ::testing::TempDir() + "/open_sky_rtklib";
  SolveConfig c = Config(out);
  c.snapshot.weighting = WeightingModel::kRtklib;
  c.snapshot.elevation_mask_deg = 10.0;
  c.snapshot.cn0_mask_dbhz = 0.0;
  c.measurement.group_delay = GroupDelayModel::kIcd;
  auto s = RunSolve(c);
  ASSERT_TRUE(s.ok()) << s.message();
  // spp.conf with GPS + Galileo + BeiDou (navsys 1 + 8 + 32).
  std::ifstream in(testing::SharedData("rtklib/spp.conf"));
  std::ofstream conf(out + "/spp_gec.conf");
  std::string line;
  while (std::getline(in, line)) conf << (line.rfind("pos1-navsys", 0) == 0 ? "pos1-navsys        =41" : line) << "\n";
  conf.close();
  const std::string cmd = "rnx2rtkp -k " + out + "/spp_gec.conf -o " + out + "/rtklib.pos " + LogDir() +
                          "/gnss/obs.rnx " + LogDir() + "/gnss/nav.rnx > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto ours = ReadRtklibPos(out + "/wls_esf.pos");
  auto rtk = ReadRtklibPos(out + "/rtklib.pos");
  ASSERT_TRUE(ours.ok() && rtk.ok());
  std::map<long, Eigen::Vector3d> by_time;
  for (const PosRecord& r : *ours) by_time[std::lround(r.time.tow_s() * 10.0)] = r.pos_ecef_m;
  double sum = 0.0, max_diff = 0.0;
  int matched = 0;
  for (const PosRecord& r : *rtk) {
    const auto it = by_time.find(std::lround(r.time.tow_s() * 10.0));
    if (it == by_time.end()) continue;
    const double d = (it->second - r.pos_ecef_m).norm();
    sum += d * d;
    max_diff = std::max(max_diff, d);
    ++matched;
  }
  const double rms = matched > 0 ? std::sqrt(sum / matched) : 1e9;
  std::cout << "open_sky_rtklib_matched_epochs: " << matched << "\nopen_sky_rtklib_rms_diff_m: " << rms
            << "\nopen_sky_rtklib_max_diff_m: " << max_diff << "\n";
  EXPECT_GE(matched, 599);
  EXPECT_LE(rms, 0.5);
}

}  // namespace
}  // namespace skygraph
