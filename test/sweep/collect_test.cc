// --collect (apps/sweep/collect.h): results.csv from the runs' summary.json
// files, the ranking per log (ties share their places, failed runs last) and
// over all logs (mean rank), on summaries written by hand with known numbers,
// and on real runs (the CSV holds what summary.json says).
#include "apps/sweep/collect.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/file_util.h"
#include "test/sweep/hand_made_sweep.h"
#include "test/sweep/sweep_fixtures.h"

namespace skygraph::sweep {
namespace {

using skygraph::testing::BinDir;
using skygraph::testing::FreshDir;
using skygraph::testing::HandMadeSweep;
using skygraph::testing::ReadCsv;
using skygraph::testing::ReadCsvRecords;
using skygraph::testing::ReadText;
using skygraph::testing::ShortLog;

TEST(SweepCollect, ResultsCsvOneRowPerRunAndMode) {
  const std::string out = FreshDir("collect_hand");
  const SweepPlan plan = HandMadeSweep(out);
  const Collected c = CollectResults(plan);
  ASSERT_EQ(c.rows.size(), 12u);
  EXPECT_TRUE(c.warnings.empty());
  ASSERT_TRUE(WriteResultsCsv(plan, c).ok());
  const auto rows = ReadCsv(out + "/results.csv");
  ASSERT_EQ(rows.size(), 13u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"run_id", "log", "settings", "a", "mode", "status", "epochs",
                                               "availability", "truth_epochs", "mean_3d_m", "rms_3d_m", "p95_3d_m",
                                               "rms_h_m", "nlos_precision", "nlos_recall", "ms_per_epoch", "error"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"A-a_1", "A", "a=1", "1", "window", "ok", "100", "0.990000", "90",
                                               "2.5000", "3.0000", "6.0000", "1.0000", "", "", "5.0000", ""}));
  // The failed run: a row per planned mode, no numbers, its error.
  EXPECT_EQ(rows[5][4], "window");
  EXPECT_EQ(rows[5][5], "failed");
  EXPECT_EQ(rows[5][10], "");
  EXPECT_EQ(rows[5][16], "obs.rnx:12: epoch announces 14 satellites, found 12");
  EXPECT_EQ(rows[6][4], "fgo");
  // NLOS scores where the log has them; no error columns without truth.
  EXPECT_EQ(rows[7][13], "0.750000");
  EXPECT_EQ(rows[7][14], "0.500000");
  EXPECT_EQ(rows[7][15], "2.5000");  // 0.25 s over 100 epochs
  EXPECT_EQ(rows[8][4], "fgo");
  EXPECT_EQ(rows[8][10], "");
  EXPECT_EQ(rows[8][8], "0");
}

TEST(SweepCollect, RankingPerLogAndMeanRankOverLogs) {
  const std::string out = FreshDir("rank_hand");
  const SweepPlan plan = HandMadeSweep(out);
  const Collected c = CollectResults(plan);
  const Ranking r = RankSettings(plan, c, RankMetric::kRms3d);
  const auto find = [&](const std::string& scope, const std::string& mode, const std::string& settings) {
    for (const RankEntry& e : r.entries) {
      if (e.scope == scope && e.mode == mode && e.run->SettingsText() == settings) return e;
    }
    ADD_FAILURE() << scope << " " << mode << " " << settings;
    return RankEntry{};
  };
  EXPECT_EQ(find("A", "window", "a=2").rank, 1.0);
  EXPECT_EQ(find("A", "window", "a=1").rank, 2.0);
  EXPECT_EQ(find("A", "window", "a=3").rank, 3.0);  // failed: last
  EXPECT_TRUE(std::isnan(find("A", "window", "a=3").value));
  EXPECT_EQ(find("B", "window", "a=1").rank, 1.5);  // a tie shares places 1 and 2
  EXPECT_EQ(find("B", "window", "a=2").rank, 1.5);
  EXPECT_EQ(find("B", "window", "a=3").rank, 3.0);
  EXPECT_EQ(find("B", "window", "a=1").position, 1);
  EXPECT_EQ(find("B", "window", "a=2").position, 2);
  EXPECT_EQ(r.unranked, (std::vector<std::string>{"B/fgo"}));  // no truth
  EXPECT_EQ(find("all", "window", "a=2").rank, 1.25);
  EXPECT_EQ(find("all", "window", "a=2").position, 1);
  EXPECT_EQ(find("all", "window", "a=1").rank, 1.75);
  EXPECT_EQ(find("all", "window", "a=1").position, 2);
  EXPECT_EQ(find("all", "window", "a=3").rank, 3.0);
  EXPECT_EQ(find("all", "window", "a=3").logs, 2);
  EXPECT_EQ(find("all", "fgo", "a=2").rank, 1.0);
  EXPECT_EQ(find("all", "fgo", "a=2").logs, 1);
  // By p95 the order is the same here; by mean too.
  const Ranking p95 = RankSettings(plan, c, RankMetric::kP95_3d);
  EXPECT_EQ(p95.entries.size(), r.entries.size());

  ASSERT_TRUE(WriteRanking(plan, c, r).ok());
  const auto csv = ReadCsvRecords(out + "/ranking.csv");
  ASSERT_EQ(csv.size(), 3u + 3u + 3u + 3u + 3u);  // A window, A fgo, B window, all window, all fgo
  EXPECT_EQ(csv[9].at("scope"), "all");
  EXPECT_EQ(csv[9].at("mode"), "window");
  EXPECT_EQ(csv[9].at("position"), "1");
  EXPECT_EQ(csv[9].at("a"), "2");
  EXPECT_EQ(csv[9].at("rank"), "1.250");
  EXPECT_EQ(csv[9].at("logs"), "2");
  const std::string txt = ReadText(out + "/ranking.txt");
  EXPECT_NE(txt.find("6 runs (5 ok, 1 failed, 0 crashed, 0 pending); settings ranked by rms_3d_m"),
            std::string::npos)
      << txt;
  EXPECT_NE(txt.find("all logs, mode window (mean rank over the logs)"), std::string::npos);
  EXPECT_NE(txt.find("not ranked: B/fgo"), std::string::npos);
  // The effect table: log A's window mean rms over a=1 is 3, a=3 has no ok run.
  EXPECT_NE(txt.find("A window --a  1: 3.000 (1)  2: 1.000 (1)  3: -"), std::string::npos) << txt;
}

TEST(SweepCollect, UnreadableSummaryIsAWarningAndAFailedRow) {
  const std::string out = FreshDir("collect_garbled");
  const SweepPlan plan = HandMadeSweep(out);
  std::ofstream(plan.RunDir(plan.runs[4]) + "/summary.json") << "{\"modes\": ";
  const Collected c = CollectResults(plan);
  ASSERT_EQ(c.warnings.size(), 1u);
  EXPECT_NE(c.warnings[0].find(plan.RunDir(plan.runs[4]) + "/summary.json: not a skygraph_solve summary"),
            std::string::npos);
  int failed = 0;
  for (const ResultRow& r : c.rows) failed += r.run == &plan.runs[4] && r.state == RunState::kFailed;
  EXPECT_EQ(failed, 1);
}

TEST(SweepCollect, RealRunsResultsEqualTheirSummaries) {
  const std::string out = FreshDir("collect_real");
  SweepOptions o;
  o.logs = {{"open_sky", ShortLog("open_sky"), false}, {"busstop", ShortLog("busstop_static"), false}};
  o.grid = ParseGrid("doppler_sigma_mps=0.05,0.5").value();
  o.modes = "wls_esf,window";
  o.out_dir = out;
  o.base_dir = SKYGRAPH_SOURCE_DIR;
  o.solve_bin = BinDir() + "/skygraph_solve";
  const SweepPlan plan = Expand(o);
  ASSERT_TRUE(WritePlan(plan).ok());
  std::ostringstream progress;
  ASSERT_EQ(RunLocal(plan, LocalOptions{2}, &progress)->ok, 4) << progress.str();
  const Collected c = CollectResults(plan);
  ASSERT_TRUE(WriteResultsCsv(plan, c).ok());
  const auto rows = ReadCsvRecords(out + "/results.csv");
  ASSERT_EQ(rows.size(), 8u);
  for (const auto& row : rows) {
    const nlohmann::json s = nlohmann::json::parse(ReadText(out + "/runs/" + row.at("run_id") + "/summary.json"));
    const nlohmann::json& m = s["modes"][row.at("mode")];
    EXPECT_NEAR(std::stod(row.at("rms_3d_m")), m["error_3d_m"]["rms"].get<double>(), 5e-5);
    EXPECT_NEAR(std::stod(row.at("mean_3d_m")), m["error_3d_m"]["mean"].get<double>(), 5e-5);
    EXPECT_NEAR(std::stod(row.at("p95_3d_m")), m["error_3d_m"]["p95"].get<double>(), 5e-5);
    EXPECT_NEAR(std::stod(row.at("rms_h_m")), m["error_h_m"]["rms"].get<double>(), 5e-5);
    EXPECT_NEAR(std::stod(row.at("availability")), m["availability"].get<double>(), 5e-7);
    EXPECT_NEAR(std::stod(row.at("ms_per_epoch")), 1e3 * m["solver_time_s"].get<double>() / 20.0, 5e-5);
    EXPECT_EQ(row.at("epochs"), "20");
    EXPECT_NEAR(std::stod(row.at("nlos_recall")), s["nlos"]["recall"].get<double>(), 5e-7);
  }
  // The Doppler sigma changes the window's errors, not wls_esf's.
  EXPECT_EQ(rows[0].at("rms_3d_m"), rows[2].at("rms_3d_m"));  // wls_esf, both sigmas
  EXPECT_NE(rows[1].at("rms_3d_m"), rows[3].at("rms_3d_m"));  // window
}

}  // namespace
}  // namespace skygraph::sweep
