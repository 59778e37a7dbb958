// The sweep's report.html (apps/sweep/sweep_report.h): on the hand-made
// sweep with known numbers (test/sweep/hand_made_sweep.h) the page fetches
// nothing, its ranking tables hold ranking.csv's rows in ranking.csv's order,
// there is one chart per swept flag whose mean points (read back from their
// data-x / data-y attributes) are the known means, the failed run is in the
// failed table; a non-numeric flag is drawn as named categories and text from
// the input is escaped; skygraph_sweep --collect writes the page unless
// --report=false; and Chromium (where installed) renders it.
#include "apps/sweep/sweep_report.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/file_util.h"
#include "test/sweep/hand_made_sweep.h"
#include "test/sweep/sweep_fixtures.h"

namespace skygraph::sweep {
namespace {

using skygraph::testing::FreshDir;
using skygraph::testing::HandMadeSweep;
using skygraph::testing::ReadCsvRecords;
using skygraph::testing::ReadText;
using skygraph::testing::Sweep;
using skygraph::testing::SummaryMode;
using skygraph::testing::WriteSummary;

size_t Count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

// The page written by the collect steps of the program: results, ranking, report.
std::string CollectAndRender(const SweepPlan& plan, SweepReportCounts* counts) {
  const Collected c = CollectResults(plan);
  const Ranking r = RankSettings(plan, c, RankMetric::kRms3d);
  EXPECT_TRUE(WriteResultsCsv(plan, c).ok());
  EXPECT_TRUE(WriteRanking(plan, c, r).ok());
  EXPECT_TRUE(WriteSweepReport(plan, c, r, counts).ok());
  return ReadText(plan.options.out_dir + "/report.html");
}

// One ranking row of the page.
struct PageRow {
  std::string scope, mode, position, settings, rank, value;
};

std::vector<PageRow> RankingRows(const std::string& html) {
  // Over all logs: position, settings, mean rank, logs, availability, per log the metric;
  // per log: position, settings, rank, metric, availability.
  static const std::regex row(
      "<tr class=\"rank\" data-scope=\"([^\"]*)\" data-mode=\"([^\"]*)\" data-position=\"([0-9]+)\"><td>[0-9]+</td>"
      "<td class=\"name\">([^<]*)</td><td>([^<]*)</td><td>([^<]*)</td>");
  std::vector<PageRow> rows;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), row); it != std::sregex_iterator(); ++it) {
    rows.push_back({(*it)[1], (*it)[2], (*it)[3], (*it)[4], (*it)[5], (*it)[6]});
  }
  return rows;
}

// The (data-x, data-y) of the circles of each <g class="cls"> of the page, in order.
std::vector<std::vector<std::pair<double, double>>> PointGroups(const std::string& html, const std::string& cls) {
  std::vector<std::vector<std::pair<double, double>>> groups;
  static const std::regex point("data-x=\"([^\"]+)\" data-y=\"([^\"]+)\"");
  const std::string open = "<g class=\"" + cls + "\"";
  for (size_t at = html.find(open); at != std::string::npos; at = html.find(open, at + 1)) {
    const size_t end = html.find("</g>", at);
    const std::string body = html.substr(at, end - at);
    std::vector<std::pair<double, double>> g;
    for (auto it = std::sregex_iterator(body.begin(), body.end(), point); it != std::sregex_iterator(); ++it) {
      g.emplace_back(std::stod((*it)[1]), std::stod((*it)[2]));
    }
    groups.push_back(g);
  }
  return groups;
}

TEST(SweepReport, SelfContainedPage) {
  const SweepPlan plan = HandMadeSweep(FreshDir("report_hand"));
  const std::string html = CollectAndRender(plan, nullptr);
  ASSERT_FALSE(html.empty());
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("</html>"), std::string::npos);
  // The only URL is the SVG namespace; nothing is loaded.
  EXPECT_EQ(Count(html, "http://"), Count(html, "http://www.w3.org/2000/svg"));
  EXPECT_EQ(Count(html, "https://"), 0u);
  EXPECT_EQ(Count(html, "src="), 0u);
  EXPECT_EQ(Count(html, "<link"), 0u);
  EXPECT_EQ(Count(html, "<script"), 0u);
  EXPECT_EQ(Count(html, "url("), Count(html, "url(#clip"));
  EXPECT_EQ(Count(html, "<style>"), 1u);
  // The header: the runs by state, the logs, modes, grid and metric.
  EXPECT_NE(html.find("6: 5 done, 1 failed, 0 crashed, 0 missing"), std::string::npos);
  EXPECT_NE(html.find("<th>log A</th><td><code>--log=" + plan.options.logs[0].path + "</code>"), std::string::npos);
  EXPECT_NE(html.find("<th>modes</th><td>window, fgo"), std::string::npos);
  EXPECT_NE(html.find("<th>grid</th><td><code>--a</code>: 1, 2, 3</td>"), std::string::npos);
  EXPECT_NE(html.find("<code>rms_3d_m</code> (3D RMS error (m), lower first)"), std::string::npos);
}

TEST(SweepReport, RankingTablesInTheOrderOfRankingCsv) {
  const SweepPlan plan = HandMadeSweep(FreshDir("report_rank"));
  SweepReportCounts counts;
  const std::string html = CollectAndRender(plan, &counts);
  const auto csv = ReadCsvRecords(plan.options.out_dir + "/ranking.csv");
  ASSERT_EQ(csv.size(), 15u);
  // Per table (scope, mode): the page's rows and ranking.csv's, in order.
  std::map<std::pair<std::string, std::string>, std::vector<std::vector<std::string>>> from_csv, from_page;
  for (const auto& r : csv) {
    from_csv[{r.at("scope"), r.at("mode")}].push_back(
        {r.at("position"), r.at("settings"), r.at("rank"), r.at("scope") == "all" ? "" : r.at("rms_3d_m")});
  }
  const std::vector<PageRow> rows = RankingRows(html);
  ASSERT_EQ(rows.size(), csv.size());
  for (const PageRow& r : rows) {
    // The metric of a failed run is empty in the CSV, "-" on the page.
    const std::string value = r.scope == "all" ? "" : (r.value == "-" ? "" : r.value);
    from_page[{r.scope, r.mode}].push_back({r.position, r.settings, r.rank, value});
  }
  EXPECT_EQ(from_page, from_csv);
  EXPECT_EQ(from_page.size(), 5u);  // A window, A fgo, B window, all window, all fgo
  EXPECT_EQ(counts.ranking_tables, 5);
  EXPECT_EQ(Count(html, "<table class=\"numbers ranking\""), 5u);
  // Over all logs first, window before fgo: the first row is the best mean rank.
  EXPECT_EQ(rows[0].scope, "all");
  EXPECT_EQ(rows[0].mode, "window");
  EXPECT_EQ(rows[0].settings, "a=2");
  EXPECT_EQ(rows[0].rank, "1.250");
  // Its per-log columns: A's and B's rms_3d_m of a=2.
  EXPECT_NE(html.find("<td class=\"name\">a=2</td><td>1.250</td><td>2</td><td>99.00 %</td><td>1.0000</td>"
                      "<td>1.0000</td></tr>"),
            std::string::npos);
  EXPECT_NE(html.find("Not ranked: B/fgo"), std::string::npos);
}

TEST(SweepReport, OneChartPerSweptFlagWithTheKnownMeans) {
  const SweepPlan plan = HandMadeSweep(FreshDir("report_chart"));
  SweepReportCounts counts;
  const std::string html = CollectAndRender(plan, &counts);
  EXPECT_EQ(counts.charts, 1);
  EXPECT_EQ(Count(html, "<svg class=\"chart\""), 1u);
  EXPECT_NE(html.find(">--a</text>"), std::string::npos);                // x axis: the flag
  EXPECT_NE(html.find("rotate(-90)\" text-anchor=\"middle\">3D RMS error (m)</text>"), std::string::npos);
  EXPECT_NE(html.find(">3D RMS error (m) against --a</text>"), std::string::npos);
  // The mean points, one group per (log, mode): A window, A fgo, B window, B fgo.
  // A window: a=1 3, a=2 1, a=3 failed (no point); A fgo 2, 1; B window 1, 1, 3; B fgo no truth.
  using P = std::vector<std::pair<double, double>>;
  const auto means = PointGroups(html, "mean");
  ASSERT_EQ(means.size(), 4u);
  EXPECT_EQ(means[0], (P{{1, 3}, {2, 1}}));
  EXPECT_EQ(means[1], (P{{1, 2}, {2, 1}}));
  EXPECT_EQ(means[2], (P{{1, 1}, {2, 1}, {3, 3}}));
  EXPECT_TRUE(means[3].empty());
  // Every ok run with the metric is a light point: 4 of A, 3 of B.
  const auto runs = PointGroups(html, "run");
  ASSERT_EQ(runs.size(), 4u);
  EXPECT_EQ(runs[0].size() + runs[1].size() + runs[2].size() + runs[3].size(), 7u);
  EXPECT_EQ(runs[2], (P{{1, 1}, {2, 1}, {3, 3}}));
  EXPECT_NE(html.find("<title>B-a_3 window: 3.0000</title>"), std::string::npos);
  // The means as a table too, as ranking.txt prints them.
  EXPECT_NE(html.find("<td class=\"name\">A</td><td class=\"name\">window</td><td>3.000 (1)</td><td>1.000 (1)</td>"
                      "<td>-</td></tr>"),
            std::string::npos);
  // Two modes: the legend names each series by log and mode.
  EXPECT_NE(html.find(">A window</text>"), std::string::npos);
  EXPECT_NE(html.find(">B fgo</text>"), std::string::npos);
}

TEST(SweepReport, FailedRunInTheFailedTable) {
  const SweepPlan plan = HandMadeSweep(FreshDir("report_failed"));
  SweepReportCounts counts;
  const std::string html = CollectAndRender(plan, &counts);
  EXPECT_EQ(counts.failed_rows, 1);
  EXPECT_EQ(Count(html, "<tr class=\"failed\">"), 1u);
  EXPECT_NE(html.find("<tr class=\"failed\"><td class=\"name\">A-a_3</td><td class=\"name\">A</td><td "
                      "class=\"name\">a=3</td><td class=\"name\">failed</td><td class=\"name\">obs.rnx:12: epoch "
                      "announces 14 satellites, found 12</td></tr>"),
            std::string::npos);
}

// One log, a non-numeric flag whose second value holds <&>, and a third
// flag value that was never run; one run failed with <&> in its error.
SweepPlan CategorySweep(const std::string& out) {
  SweepOptions o;
  const std::string logs = FreshDir("category_logs");
  EXPECT_TRUE(MakeDirs(logs + "/L"));
  o.logs = {{"L", logs + "/L", false}};
  o.grid = {{"motion", {"cv", "x<&>y", "auto"}}, {"b", {"1", "2"}}};
  o.modes = "window";
  o.out_dir = out;
  o.base_dir = "/";
  o.solve_bin = "/bin/false";
  const SweepPlan plan = Expand(o);
  EXPECT_TRUE(WritePlan(plan).ok());
  // motion=cv: 2 and 4 (mean 3); motion=x<&>y: 5, failed; motion=auto: not run.
  WriteSummary(plan.RunDir(plan.runs[0]), {{"window", SummaryMode(2, true)}});
  WriteSummary(plan.RunDir(plan.runs[1]), {{"window", SummaryMode(4, true)}});
  WriteSummary(plan.RunDir(plan.runs[2]), {{"window", SummaryMode(5, true)}});
  RunRecord failed;
  failed.state = RunState::kFailed;
  failed.exit_status = 1;
  failed.error = "bad <value> & more";
  EXPECT_TRUE(WriteRunRecord(plan.RunDir(plan.runs[3]), failed).ok());
  return plan;
}

TEST(SweepReport, CategoriesByNameAndInputEscaped) {
  const SweepPlan plan = CategorySweep(FreshDir("report_category"));
  SweepReportCounts counts;
  const std::string html = CollectAndRender(plan, &counts);
  EXPECT_EQ(counts.charts, 2);
  // Input text is escaped wherever it appears; the raw text appears nowhere.
  EXPECT_EQ(html.find("x<&>y"), std::string::npos);
  EXPECT_EQ(html.find("<value>"), std::string::npos);
  EXPECT_NE(html.find("motion=x&lt;&amp;&gt;y;b=1"), std::string::npos);  // settings in the tables
  EXPECT_NE(html.find("bad &lt;value&gt; &amp; more"), std::string::npos);  // the failed run's error
  // The categories: x at 0, 1, 2 labelled with the names (escaped), in grid order.
  EXPECT_NE(html.find("text-anchor=\"middle\">cv</text>"), std::string::npos);
  EXPECT_NE(html.find("text-anchor=\"middle\">x&lt;&amp;&gt;y</text>"), std::string::npos);
  EXPECT_NE(html.find("text-anchor=\"middle\">auto</text>"), std::string::npos);
  using P = std::vector<std::pair<double, double>>;
  const auto means = PointGroups(html, "mean");
  ASSERT_EQ(means.size(), 2u);  // --motion, --b (one log, one mode)
  EXPECT_EQ(means[0], (P{{0, 3}, {1, 5}}));  // auto: no run, no point
  EXPECT_EQ(means[1], (P{{1, 3.5}, {2, 4}}));  // b numeric: (2 + 5) / 2, 4
  EXPECT_EQ(counts.failed_rows, 3);  // the failed run and the two of motion=auto (missing)
  EXPECT_NE(html.find("<td class=\"name\">pending</td><td class=\"name\">not run yet</td>"), std::string::npos);
}

TEST(SweepReport, CollectWritesItUnlessReportFalse) {
  const SweepPlan plan = HandMadeSweep(FreshDir("report_program"));
  const std::string page = plan.options.out_dir + "/report.html";
  auto e = Sweep("--collect=" + plan.options.out_dir + " --quiet");
  EXPECT_EQ(e.status, 0) << e.err;
  const std::string html = ReadText(page);
  EXPECT_EQ(Count(html, "<svg class=\"chart\""), 1u);
  EXPECT_EQ(RankingRows(html).size(), 15u);
  ASSERT_EQ(std::remove(page.c_str()), 0);
  e = Sweep("--collect=" + plan.options.out_dir + " --quiet --report=false");
  EXPECT_EQ(e.status, 0) << e.err;
  EXPECT_FALSE(IsFile(page));
  EXPECT_TRUE(IsFile(plan.options.out_dir + "/ranking.csv"));
}

TEST(SweepReport, ChromiumRendersIt) {
  if (std::system("command -v chromium > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << "chromium not installed (scripts/install_deps.sh installs it): the browser test is skipped";
  }
  const SweepPlan plan = CategorySweep(FreshDir("report_chromium"));
  CollectAndRender(plan, nullptr);
  const std::string dom = plan.options.out_dir + "_dom.html";
  const std::string profile = plan.options.out_dir + "_chromium_profile";
  ASSERT_EQ(std::system(("rm -rf " + profile + " && mkdir -p " + profile).c_str()), 0);
  const std::string cmd =
      "timeout 180 chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update --disable-sync --hide-scrollbars "
      "--user-data-dir=" + profile + " --window-size=1280,2400 --dump-dom file://" + plan.options.out_dir +
      "/report.html > " + dom + " 2> /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string html = ReadText(dom);
  // The browser's DOM: the tables and the two charts with their circles.
  EXPECT_EQ(Count(html, "<svg class=\"chart\""), 2u);
  EXPECT_EQ(Count(html, "<table class=\"numbers ranking\""), 2u);  // L window, all window
  EXPECT_EQ(Count(html, "<tr class=\"failed\">"), 3u);
  EXPECT_NE(html.find("x&lt;&amp;&gt;y"), std::string::npos);
}

}  // namespace
}  // namespace skygraph::sweep
