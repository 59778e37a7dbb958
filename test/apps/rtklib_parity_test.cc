// Parity with RTKLIB 2.4.3 (rnx2rtkp with ../shared/data/rtklib/spp.conf) on
// every static station of ../shared/data/gnss: skygraph's wls_esf configured
// like spp.conf (RTKLIB variance model, 10 deg mask, no C/N0 mask,
// Klobuchar, Saastamoinen) solves every epoch and its per-epoch positions
// differ from RTKLIB's rtklib_spp.pos by at most 0.5 m RMS (3D). With the
// paper's weighting (eq. 8 plus the broadcast models' error variance, the
// configuration for geodetic receivers in open sky: docs/weighting.md), the
// error against the station reference is no worse than RTKLIB's, except on
// HKKS (see below). Figures are printed as "name: value" lines.
//
// Dual frequency (issue 10): --iono=iono_free with RTKLIB's weighting,
// second frequencies and group delays against rnx2rtkp run here with
// pos1-ionoopt=dual-freq (a conf derived from spp.conf, written into a
// temporary directory) on HKTK, HKKS and ESBC: every epoch solved, per-epoch
// 3D RMS difference <= 0.5 m. The ionosphere fallback: HKTK's navigation
// file with its ION ALPHA/BETA lines removed (written by the test); both
// fall back to RTKLIB's default coefficients and agree to <= 0.5 m.
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "apps/solve_pipeline.h"
#include "core/geodesy.h"
#include "core/rinex_obs.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

struct Station {
  std::string name;
  std::string obs;
  std::vector<std::string> nav;
  std::string systems;  // as RTKLIB's "navi sys" of rtklib_spp.pos
  // Allowed ratio of the paper weighting's 3D RMS to RTKLIB's (1: no worse).
  double paper_tolerance = 1.0;
};

void PrintTo(const Station& s, std::ostream* os) { *os << s.name; }

std::vector<Station> Stations() {
  return {
      {"hk_satref_hkks_20160420", "hkks111a.16o", {"hkks111a.16n"}, "G",
       // HKKS's error is a -3.2 m vertical bias common to every weighting
       // (Klobuchar residual at 22 N in 2016; V std 0.4 m): any weighting
       // that trusts high satellites more keeps more of it (paper 3.81 m,
       // RTKLIB 3.65 m, equal weights 3.59 m). Measured, not a goal.
       1.05},
      {"hk_satref_hktk_20200421", "hktk112a.20o", {"hktk112a.20n"}, "G"},
      {"geonet_0759_20050402", "07590920.05o", {"07590920.05n"}, "G"},
      {"geonet_3040_20050402", "30400920.05o", {"30400920.05n"}, "G"},
      {"slac_cors_20210428", "slac1180.21o", {"brdc1180.21n"}, "G"},
      {"esbc_mgex_20200625", "ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz", {"ESBC00DNK_R_20201770000_01D_MN.rnx"},
       "GREJC"},
  };
}

// The station reference: header position raised by ANTENNA: DELTA H.
Eigen::Vector3d Reference(const std::string& obs) {
  auto reader = RinexObsReader::Open(obs);
  EXPECT_TRUE(reader.ok()) << reader.message();
  const RinexObsHeader& h = reader.value()->header();
  return EnuToEcef(Eigen::Vector3d(0, 0, h.antenna_delta_hen_m.x()), h.approx_position_ecef_m);
}

SolveConfig RtklibLikeConfig(const Station& s, const std::string& dir, const std::string& out) {
  SolveConfig c;
  c.obs_path = dir + "/" + s.obs;
  for (const std::string& n : s.nav) c.nav_paths.push_back(dir + "/" + n);
  c.measurement.systems.fill(false);
  for (char letter : s.systems) c.measurement.systems[static_cast<int>(*SystemFromLetter(letter))] = true;
  c.modes = {"wls_esf"};
  c.measurement.iono = IonoModel::kKlobuchar;  // spp.conf: broadcast ionosphere (our default is auto)
  c.snapshot.weighting = WeightingModel::kRtklib;
  c.snapshot.elevation_mask_deg = 10.0;
  c.snapshot.cn0_mask_dbhz = 0.0;
  c.out_dir = out;
  c.truth = std::make_shared<Truth>(Truth::Static(Reference(c.obs_path)));
  return c;
}

double RmsError(const std::vector<PosRecord>& pos, const Eigen::Vector3d& ref) {
  double sum = 0.0;
  for (const PosRecord& r : pos) sum += (r.pos_ecef_m - ref).squaredNorm();
  return pos.empty() ? 0.0 : std::sqrt(sum / pos.size());
}

class RtklibParity : public ::testing::TestWithParam<Station> {};

TEST_P(RtklibParity, WlsEsfMatchesRtklibSpp) {
  const Station& s = GetParam();
  SKYGRAPH_REQUIRE_DATA("gnss/" + s.name + "/rtklib_spp.pos");
  const std::string dir = testing::SharedData("gnss/" + s.name);
  const std::string out = ::testing::TempDir() + "/parity_" + s.name;
  ASSERT_EQ(std::system(("mkdir -p " + out).c_str()), 0);
  const SolveConfig config = RtklibLikeConfig(s, dir, out);
  auto summary = RunSolve(config);
  ASSERT_TRUE(summary.ok()) << summary.message();
  const ModeSummary& m = summary->modes.front();
  auto ours = ReadRtklibPos(out + "/wls_esf.pos");
  auto rtk = ReadRtklibPos(dir + "/rtklib_spp.pos");
  ASSERT_TRUE(ours.ok() && rtk.ok());

  // Match epochs by time (both tag the solution with the clock-corrected time).
  std::map<long, Eigen::Vector3d> by_time;
  for (const PosRecord& r : *ours) by_time[std::lround((r.time - GpsTime(r.time.week(), 0.0)) * 10.0)] = r.pos_ecef_m;
  double sum_sq = 0.0, max_diff = 0.0;
  int matched = 0;
  for (const PosRecord& r : *rtk) {
    const auto it = by_time.find(std::lround((r.time - GpsTime(r.time.week(), 0.0)) * 10.0));
    if (it == by_time.end()) continue;
    const double d = (it->second - r.pos_ecef_m).norm();
    sum_sq += d * d;
    max_diff = std::max(max_diff, d);
    ++matched;
  }
  const double rms_diff = matched > 0 ? std::sqrt(sum_sq / matched) : 1e9;
  const Eigen::Vector3d ref = config.truth->is_static() ? Reference(config.obs_path) : Eigen::Vector3d::Zero();
  const double rtk_rms = RmsError(*rtk, ref);

  // Same log with the paper's weighting (eq. 8), same masks.
  SolveConfig paper = config;
  paper.snapshot.weighting = WeightingModel::kPaper;
  paper.snapshot.paper.broadcast_errors = true;
  paper.out_dir.clear();
  auto paper_summary = RunSolve(paper);
  ASSERT_TRUE(paper_summary.ok()) << paper_summary.message();
  const ModeSummary& p = paper_summary->modes.front();
  SolveConfig pure = paper;
  pure.snapshot.paper.broadcast_errors = false;
  auto pure_summary = RunSolve(pure);
  ASSERT_TRUE(pure_summary.ok()) << pure_summary.message();

  std::cout << s.name << "_epochs: " << m.epochs << "\n"
            << s.name << "_availability: " << m.availability << "\n"
            << s.name << "_matched_rtklib_epochs: " << matched << " of " << rtk->size() << "\n"
            << s.name << "_rms_diff_to_rtklib_m: " << rms_diff << "\n"
            << s.name << "_max_diff_to_rtklib_m: " << max_diff << "\n"
            << s.name << "_rtklib_rms_3d_m: " << rtk_rms << "\n"
            << s.name << "_rtklib_weighting_rms_3d_m: " << m.error_3d_m.rms << "\n"
            << s.name << "_paper_weighting_rms_3d_m: " << p.error_3d_m.rms << "\n"
            << s.name << "_paper_eq8_only_rms_3d_m: " << pure_summary->modes.front().error_3d_m.rms << "\n";
  EXPECT_EQ(m.solved, m.epochs);
  EXPECT_EQ(p.solved, p.epochs);
  EXPECT_GE(matched, static_cast<int>(rtk->size()) - 1);
  EXPECT_LE(rms_diff, 0.5);
  EXPECT_LE(p.error_3d_m.rms, rtk_rms * s.paper_tolerance);
}

INSTANTIATE_TEST_SUITE_P(Stations, RtklibParity, ::testing::ValuesIn(Stations()),
                         [](const ::testing::TestParamInfo<Station>& info) { return info.param.name; });

// ---------------------------------------------------------------------------
// rnx2rtkp run by the tests.

bool HaveRnx2rtkp() { return std::system("command -v rnx2rtkp > /dev/null 2>&1") == 0; }

// spp.conf with some options replaced ("name" -> value).
std::string WriteConf(const std::string& path, const std::map<std::string, std::string>& replace) {
  std::ifstream in(testing::SharedData("rtklib/spp.conf"));
  std::ofstream out(path);
  std::string line;
  while (std::getline(in, line)) {
    const std::string key = line.substr(0, line.find_first_of(" =\t"));
    const auto it = replace.find(key);
    out << (it != replace.end() ? key + " =" + it->second : line) << "\n";
  }
  return path;
}

// Runs rnx2rtkp; true when it wrote the output.
bool RunRnx2rtkp(const std::string& conf, const std::string& out, const std::string& obs,
                 const std::vector<std::string>& nav) {
  std::string cmd = "rnx2rtkp -k '" + conf + "' -o '" + out + "' '" + obs + "'";
  for (const std::string& n : nav) cmd += " '" + n + "'";
  cmd += " > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0 && testing::PathExists(out);
}

struct Comparison {
  int matched = 0;
  double rms_m = 1e9;
  double max_m = 0.0;
};

Comparison ComparePos(const std::vector<PosRecord>& ours, const std::vector<PosRecord>& rtk) {
  std::map<long, Eigen::Vector3d> by_time;
  for (const PosRecord& r : ours) by_time[std::lround((r.time - GpsTime(r.time.week(), 0.0)) * 10.0)] = r.pos_ecef_m;
  Comparison c;
  double sum_sq = 0.0;
  for (const PosRecord& r : rtk) {
    const auto it = by_time.find(std::lround((r.time - GpsTime(r.time.week(), 0.0)) * 10.0));
    if (it == by_time.end()) continue;
    const double d = (it->second - r.pos_ecef_m).norm();
    sum_sq += d * d;
    c.max_m = std::max(c.max_m, d);
    ++c.matched;
  }
  if (c.matched > 0) c.rms_m = std::sqrt(sum_sq / c.matched);
  return c;
}

// RTKLIB's navsys bit mask of a system list.
std::string NavSys(const std::string& systems) {
  int mask = 0;
  for (char s : systems) {
    if (s == 'G') mask |= 1;
    if (s == 'R') mask |= 4;
    if (s == 'E') mask |= 8;
    if (s == 'J') mask |= 16;
    if (s == 'C') mask |= 32;
  }
  return std::to_string(mask);
}

class RtklibDualFrequency : public ::testing::TestWithParam<Station> {};

TEST_P(RtklibDualFrequency, IonoFreeMatchesRtklibDualFreq) {
  const Station& s = GetParam();
  SKYGRAPH_REQUIRE_DATA("gnss/" + s.name + "/" + s.obs);
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib, scripts/install_deps.sh)";
  const std::string dir = testing::SharedData("gnss/" + s.name);
  const std::string out = ::testing::TempDir() + "/dual_" + s.name;
  ASSERT_EQ(std::system(("mkdir -p " + out).c_str()), 0);
  const std::string conf = WriteConf(out + "/dual.conf", {{"pos1-frequency", "l1+2"},
                                                           {"pos1-ionoopt", "dual-freq"},
                                                           {"pos1-navsys", NavSys(s.systems)}});
  std::vector<std::string> nav;
  for (const std::string& n : s.nav) nav.push_back(dir + "/" + n);
  ASSERT_TRUE(RunRnx2rtkp(conf, out + "/rtklib_dual.pos", dir + "/" + s.obs, nav));
  SolveConfig config = RtklibLikeConfig(s, dir, out);
  config.measurement.iono = IonoModel::kIonoFree;
  config.measurement.group_delay = GroupDelayModel::kRtklib243;
  config.obs_codes.second = ObsCodePriority::Rtklib243SecondCodes();
  auto summary = RunSolve(config);
  ASSERT_TRUE(summary.ok()) << summary.message();
  const ModeSummary& m = summary->modes.front();
  auto ours = ReadRtklibPos(out + "/wls_esf.pos");
  auto rtk = ReadRtklibPos(out + "/rtklib_dual.pos");
  ASSERT_TRUE(ours.ok() && rtk.ok());
  const Comparison c = ComparePos(*ours, *rtk);
  const double rtk_rms = RmsError(*rtk, Reference(config.obs_path));
  std::cout << s.name << "_dual_epochs: " << m.epochs << "\n"
            << s.name << "_dual_rtklib_epochs: " << rtk->size() << "\n"
            << s.name << "_dual_rms_diff_to_rtklib_m: " << c.rms_m << "\n"
            << s.name << "_dual_max_diff_to_rtklib_m: " << c.max_m << "\n"
            << s.name << "_dual_rtklib_rms_3d_m: " << rtk_rms << "\n"
            << s.name << "_dual_rms_3d_m: " << m.error_3d_m.rms << "\n";
  EXPECT_EQ(m.solved, m.epochs);
  EXPECT_GE(c.matched, static_cast<int>(rtk->size()) - 1);
  EXPECT_GE(static_cast<int>(rtk->size()), m.epochs - 1);
  EXPECT_LE(c.rms_m, 0.5);
}

std::vector<Station> DualFrequencyStations() {
  std::vector<Station> out;
  for (const Station& s : Stations()) {
    if (s.name == "hk_satref_hktk_20200421" || s.name == "hk_satref_hkks_20160420" ||
        s.name == "esbc_mgex_20200625") {
      out.push_back(s);
    }
  }
  return out;
}

INSTANTIATE_TEST_SUITE_P(Stations, RtklibDualFrequency, ::testing::ValuesIn(DualFrequencyStations()),
                         [](const ::testing::TestParamInfo<Station>& info) { return info.param.name; });

// A navigation file without ION ALPHA / ION BETA (the 2025 SatRef case of
// issue 10, made from HKTK's file): skygraph reports default_klobuchar,
// warns naming the file, and stays within 0.5 m of rnx2rtkp, which falls
// back to the same coefficients.
TEST(RtklibIonosphereFallback, NavFileWithoutIonLinesMatchesRtklib) {
  const std::string name = "hk_satref_hktk_20200421";
  SKYGRAPH_REQUIRE_DATA("gnss/" + name + "/hktk112a.20n");
  if (!HaveRnx2rtkp()) GTEST_SKIP() << "rnx2rtkp not found (Debian package rtklib, scripts/install_deps.sh)";
  const std::string dir = testing::SharedData("gnss/" + name);
  const std::string out = ::testing::TempDir() + "/iono_fallback";
  ASSERT_EQ(std::system(("mkdir -p " + out).c_str()), 0);
  const std::string nav = out + "/hktk112a_no_ion.20n";
  {
    std::ifstream in(dir + "/hktk112a.20n");
    std::ofstream o(nav);
    std::string line;
    int removed = 0;
    while (std::getline(in, line)) {
      if (line.find("ION ALPHA") != std::string::npos || line.find("ION BETA") != std::string::npos) {
        ++removed;
        continue;
      }
      o << line << "\n";
    }
    ASSERT_EQ(removed, 2);
  }
  ASSERT_TRUE(RunRnx2rtkp(testing::SharedData("rtklib/spp.conf"), out + "/rtklib.pos", dir + "/hktk112a.20o", {nav}));
  Station s{name, "hktk112a.20o", {}, "G"};
  SolveConfig config = RtklibLikeConfig(s, dir, out);
  config.nav_paths = {nav};
  auto summary = RunSolve(config);
  ASSERT_TRUE(summary.ok()) << summary.message();
  EXPECT_EQ(summary->iono_source, IonoSource::kDefaultKlobuchar);
  EXPECT_EQ(summary->nav_stats.iono_fallback_steps, 3);
  bool warned = false;
  for (const std::string& msg : summary->nav_stats.messages) {
    warned = warned || (msg.rfind(nav + ": no GPS ionosphere coefficients", 0) == 0);
  }
  EXPECT_TRUE(warned);
  ASSERT_TRUE(WriteSummaryJson(out + "/summary.json", summary.value()).ok());
  std::ifstream json(out + "/summary.json");
  std::stringstream text;
  text << json.rdbuf();
  EXPECT_NE(text.str().find("\"iono_source\": \"default_klobuchar\""), std::string::npos);
  auto ours = ReadRtklibPos(out + "/wls_esf.pos");
  auto rtk = ReadRtklibPos(out + "/rtklib.pos");
  ASSERT_TRUE(ours.ok() && rtk.ok());
  const Comparison c = ComparePos(*ours, *rtk);
  // With the file's own coefficients, for comparison.
  SolveConfig own = config;
  own.nav_paths = {dir + "/hktk112a.20n"};
  own.out_dir.clear();
  auto own_summary = RunSolve(own);
  ASSERT_TRUE(own_summary.ok());
  EXPECT_EQ(own_summary->iono_source, IonoSource::kHeader);
  std::cout << "iono_fallback_rms_diff_to_rtklib_m: " << c.rms_m << "\n"
            << "iono_fallback_rtklib_rms_3d_m: " << RmsError(*rtk, Reference(config.obs_path)) << "\n"
            << "iono_fallback_rms_3d_m: " << summary->modes.front().error_3d_m.rms << "\n"
            << "iono_header_rms_3d_m: " << own_summary->modes.front().error_3d_m.rms << "\n";
  EXPECT_EQ(summary->modes.front().solved, summary->modes.front().epochs);
  EXPECT_GE(c.matched, static_cast<int>(rtk->size()) - 1);
  EXPECT_LE(c.rms_m, 0.5);
}

}  // namespace
}  // namespace skygraph
