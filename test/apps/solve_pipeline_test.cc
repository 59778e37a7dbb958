// The solve run behind skygraph_solve: outputs of every mode and format,
// summary.json (read back with nlohmann-json), NLOS marks from a list and
// from a file, configuration errors.
#include "apps/solve_pipeline.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/solution_output.h"
#include "apps/solve_mode.h"

#include "core/geodesy.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

constexpr char kStation[] = "gnss/geonet_0759_20050402";

SolveConfig StationConfig(const std::string& out) {
  const std::string dir = testing::SharedData(kStation);
  SolveConfig c;
  c.obs_path = dir + "/07590920.05o";
  c.nav_paths = {dir + "/07590920.05n"};
  c.modes = {"ls", "wls_esf", "wls_esf_ne"};
  c.snapshot.elevation_mask_deg = 10.0;
  c.out_dir = out;
  auto obs = RinexObsReader::Open(c.obs_path);
  EXPECT_TRUE(obs.ok());
  c.truth = std::make_shared<Truth>(Truth::Static(obs.value()->header().approx_position_ecef_m));
  return c;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string TempOut(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/solve_pipeline_" + name;
  EXPECT_EQ(std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str()), 0);
  return dir;
}

TEST(RunSolve, WritesEveryOutputOfEveryMode) {
  SKYGRAPH_REQUIRE_DATA(kStation);
  const std::string out = TempOut("outputs");
  auto summary = RunSolve(StationConfig(out));
  ASSERT_TRUE(summary.ok()) << summary.message();
  ASSERT_EQ(summary->modes.size(), 3u);
  EXPECT_EQ(summary->epochs, 120);
  for (const ModeSummary& m : summary->modes) {
    EXPECT_EQ(m.epochs, 120) << m.name;
    EXPECT_EQ(m.solved, 120) << m.name;
    EXPECT_EQ(m.truth_solved, 120) << m.name;
    EXPECT_GT(m.error_3d_m.rms, 0.3) << m.name;
    EXPECT_LT(m.error_3d_m.rms, 10.0) << m.name;
    EXPECT_LE(m.error_h_m.rms, m.error_3d_m.rms) << m.name;
    EXPECT_LE(m.error_3d_m.p50, m.error_3d_m.p95) << m.name;
    EXPECT_LE(m.error_3d_m.p95, m.error_3d_m.max) << m.name;
    EXPECT_DOUBLE_EQ(m.pct_3d_below_15m, 100.0) << m.name;
    EXPECT_DOUBLE_EQ(m.pct_3d_above_40m, 0.0) << m.name;
    const std::string csv = ReadAll(out + "/" + m.name + ".csv");
    EXPECT_EQ(csv.rfind("gps_week,gps_tow_s,solution_tow_s,usable,status,x_m,y_m,z_m,", 0), 0u) << m.name;
    EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 121) << m.name;
    const std::string pos = ReadAll(out + "/" + m.name + ".pos");
    EXPECT_NE(pos.find("%  GPST"), std::string::npos) << m.name;
  }
  // Without NLOS marks wls_esf_ne is wls_esf.
  EXPECT_DOUBLE_EQ(summary->modes[1].error_3d_m.rms, summary->modes[2].error_3d_m.rms);
  const nlohmann::ordered_json settings = {{"perception", {{"bus_size_m", "12.8,2.5,4.4"}}}};
  ASSERT_TRUE(WriteSummaryJson(out + "/summary.json", summary.value(), settings).ok());
  const auto json = nlohmann::json::parse(ReadAll(out + "/summary.json"));
  ASSERT_EQ(json["modes"].size(), 3u);
  for (const ModeSummary& m : summary->modes) {
    const nlohmann::json& j = json["modes"][m.name];
    EXPECT_EQ(j["epochs"].get<int>(), m.epochs);
    EXPECT_EQ(j["solved"].get<int>(), m.solved);
    EXPECT_DOUBLE_EQ(j["availability"].get<double>(), m.availability);
    EXPECT_EQ(j["truth_solved"].get<int>(), m.truth_solved);
    EXPECT_DOUBLE_EQ(j["truth_availability"].get<double>(), 1.0);
    EXPECT_DOUBLE_EQ(j["error_3d_m"]["rms"].get<double>(), m.error_3d_m.rms);  // written at full precision
    EXPECT_DOUBLE_EQ(j["error_h_m"]["p95"].get<double>(), m.error_h_m.p95);
    for (const char* key : {"mean", "std", "rms", "p50", "p95", "max"}) EXPECT_TRUE(j["error_3d_m"].contains(key));
    for (const char* key : {"pct_3d_below_15m", "pct_3d_below_30m", "pct_3d_above_40m", "solver_time_s"}) {
      EXPECT_TRUE(j.contains(key)) << key;
    }
  }
  EXPECT_EQ(json["input"]["epochs"].get<int>(), 120);
  for (const char* key : {"epochs_skipped", "event_records", "satellites_without_code", "nav_records",
                          "nav_records_skipped", "nlos_marks_applied", "nlos_marks_unmatched"}) {
    EXPECT_TRUE(json["input"].contains(key)) << key;
  }
  EXPECT_FALSE(json.contains("nlos"));  // no blocked.csv
  EXPECT_GE(json["time_s"]["total"].get<double>(), json["time_s"]["read_nav"].get<double>());
  EXPECT_EQ(json["settings"]["perception"]["bus_size_m"], "12.8,2.5,4.4");
  EXPECT_NE(FormatSummaryTable(summary.value()).find("wls_esf_ne"), std::string::npos);
}

TEST(RunSolve, ManualAndFileMarksReachOnlyWlsEsfNe) {
  SKYGRAPH_REQUIRE_DATA(kStation);
  // Exclude one satellite everywhere: wls_esf_ne changes, wls_esf does not.
  SolveConfig base = StationConfig("");
  auto plain = RunSolve(base);
  ASSERT_TRUE(plain.ok());
  SolveConfig excl = base;
  excl.exclude_sats = {SatId(GnssSystem::kGps, 24)};
  auto marked = RunSolve(excl);
  ASSERT_TRUE(marked.ok()) << marked.message();
  EXPECT_GT(marked->nlos_marks_applied, 50);
  EXPECT_DOUBLE_EQ(marked->modes[1].error_3d_m.rms, plain->modes[1].error_3d_m.rms);
  EXPECT_NE(marked->modes[2].error_3d_m.rms, plain->modes[2].error_3d_m.rms);

  // The same marks from a file give the same solution; a satellite that is
  // not tracked is counted as unmatched.
  const std::string dir = TempOut("marks");
  auto obs = RinexObsReader::Open(base.obs_path);
  ASSERT_TRUE(obs.ok());
  std::ofstream f(dir + "/nlos.csv");
  f << "gps_week,gps_tow_s,sat,state,reason\n";
  ObsEpoch epoch;
  while (obs.value()->Next(&epoch)) {
    f << epoch.time.week() << "," << epoch.time.tow_s() << ",G24,nlos,test\n";
    f << epoch.time.week() << "," << epoch.time.tow_s() << ",G32,nlos,test\n";
  }
  f.close();
  SolveConfig by_file = base;
  by_file.nlos_file = dir + "/nlos.csv";
  auto from_file = RunSolve(by_file);
  ASSERT_TRUE(from_file.ok()) << from_file.message();
  EXPECT_EQ(from_file->nlos_marks_applied, marked->nlos_marks_applied);
  EXPECT_GT(from_file->nlos_marks_unmatched, 0);
  EXPECT_DOUBLE_EQ(from_file->modes[2].error_3d_m.rms, marked->modes[2].error_3d_m.rms);
}

// Every output format on a snapshot and a graph mode: the satellite CSV has
// a row per satellite and epoch, the graph mode's CSV its dynamics columns,
// no truth gives no truth keys.
TEST(RunSolve, EveryFormatOfSnapshotAndGraphModes) {
  SKYGRAPH_REQUIRE_DATA(kStation);
  const std::string out = TempOut("formats");
  SolveConfig c = StationConfig(out);
  c.modes = {"wls_esf", "window"};
  c.formats = {"pos", "csv", "sats"};
  c.max_epochs = 20;
  c.truth = nullptr;
  auto summary = RunSolve(c);
  ASSERT_TRUE(summary.ok()) << summary.message();
  const std::string sats = ReadAll(out + "/wls_esf_sats.csv");
  EXPECT_EQ(sats.rfind("gps_week,gps_tow_s,sat,used,rejection,los,elevation_deg,", 0), 0u);
  EXPECT_GT(std::count(sats.begin(), sats.end(), '\n'), 20 * 5);
  const std::string window = ReadAll(out + "/window.csv");
  EXPECT_NE(window.substr(0, window.find('\n')).find(",vel_x_mps,"), std::string::npos);
  EXPECT_EQ(std::count(window.begin(), window.end(), '\n'), 21);
  EXPECT_EQ(ReadAll(out + "/wls_esf.csv").find(",vel_x_mps,"), std::string::npos);
  const auto json = SummaryJson(summary.value());
  EXPECT_EQ(json["modes"]["window"]["epochs"].get<int>(), 20);
  EXPECT_FALSE(json["modes"]["window"].contains("error_3d_m"));
}

TEST(SolveModes, NamesAndFormats) {
  EXPECT_EQ(SolveModeNames(), (std::vector<std::string>{"ls", "ls_esf", "wls_esf", "wls_esf_ne", "fgo", "fgo_ne",
                                                        "window", "window_ne"}));
  EXPECT_TRUE(IsSolveMode("window_ne"));
  EXPECT_FALSE(IsSolveMode("kalman"));
  ASSERT_NE(FindOutputFormat("pos"), nullptr);
  EXPECT_EQ(FindOutputFormat("nmea"), nullptr);
  const SolveConfig defaults;
  EXPECT_EQ(defaults.modes, (std::vector<std::string>{"ls", "ls_esf", "wls_esf", "wls_esf_ne"}));
  EXPECT_EQ(defaults.formats, (std::vector<std::string>{"pos", "csv"}));
}

TEST(RunSolve, BadConfigurationIsAMessage) {
  SolveConfig c;
  EXPECT_NE(RunSolve(c).message().find("no observation file"), std::string::npos);
  c.obs_path = "/nonexistent.obs";
  c.nav_paths = {"/nonexistent.nav"};
  c.modes = {"wls_esf", "kalman"};
  EXPECT_NE(RunSolve(c).message().find("unknown mode 'kalman'"), std::string::npos);
  c.modes = {"wls_esf", "ls", "wls_esf"};
  EXPECT_EQ(RunSolve(c).message(), "mode 'wls_esf' given twice");
  c.modes = {"wls_esf"};
  c.formats = {"pos", "kml"};
  EXPECT_EQ(RunSolve(c).message(), "unknown output format 'kml'");
  c.formats = {"pos"};
  c.nlos_method = "geometric";
  EXPECT_NE(RunSolve(c).message().find("need a log"), std::string::npos);
  c.nlos_method = "";
  EXPECT_NE(RunSolve(c).message().find("/nonexistent.nav"), std::string::npos);
}

}  // namespace
}  // namespace skygraph
