// Running a sweep's runs (apps/sweep/runner.h): the local engine on a 2 x 2
// grid over two short logs with the real skygraph_solve, each run's settings
// reaching it, resuming, a failed and a crashed run recorded without stopping
// the others, --run_one, and runs.csv.
#include "apps/sweep/runner.h"

#include <sys/stat.h>

#include <csignal>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "apps/sweep/process.h"
#include "core/file_util.h"
#include "test/sweep/sweep_fixtures.h"

namespace skygraph::sweep {
namespace {

using skygraph::testing::BinDir;
using skygraph::testing::BrokenLog;
using skygraph::testing::FreshDir;
using skygraph::testing::ReadCsvRecords;
using skygraph::testing::ReadText;
using skygraph::testing::ShortLog;

SweepOptions Options(const std::string& out) {
  SweepOptions o;
  o.logs = {{"open_sky", ShortLog("open_sky"), false}, {"busstop", ShortLog("busstop_static"), false}};
  o.grid = ParseGrid("robust_scale=0.5,1;window_epochs=5,10").value();
  o.modes = "wls_esf,window";
  o.out_dir = out;
  o.base_dir = SKYGRAPH_SOURCE_DIR;
  o.solve_bin = BinDir() + "/skygraph_solve";
  return o;
}

nlohmann::json Summary(const std::string& run_dir) { return nlohmann::json::parse(ReadText(run_dir + "/summary.json")); }

double MTime(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(stat(path.c_str(), &st), 0) << path;
  return static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
}

TEST(SweepLocal, TwoByTwoGridOnTwoLogsEveryRunWithItsSettings) {
  const std::string out = FreshDir("local_2x2");
  const SweepPlan plan = Expand(Options(out));
  ASSERT_TRUE(WritePlan(plan).ok());
  std::ostringstream progress;
  auto counts = RunLocal(plan, LocalOptions{2}, &progress);
  ASSERT_TRUE(counts.ok()) << counts.message();
  EXPECT_EQ(counts->runs, 8);
  EXPECT_EQ(counts->ok, 8) << progress.str();
  EXPECT_EQ(counts->failed, 0);
  EXPECT_EQ(counts->skipped, 0);
  EXPECT_NE(progress.str().find("[8/8] "), std::string::npos) << progress.str();
  for (const ::skygraph::sweep::Run& run : plan.runs) {
    const std::string dir = plan.RunDir(run);
    const nlohmann::json s = Summary(dir);
    // The run's own settings reached skygraph_solve, and only the requested modes ran.
    EXPECT_DOUBLE_EQ(s["settings"]["graph"]["robust_scale"].get<double>(), std::stod(run.settings[0].second));
    EXPECT_EQ(s["settings"]["graph"]["window_epochs"].get<int>(), std::stoi(run.settings[1].second));
    EXPECT_EQ(s["modes"].size(), 2u);
    EXPECT_EQ(s["modes"]["window"]["epochs"].get<int>(), 20);
    const RunRecord r = ReadRunRecord(dir);
    EXPECT_EQ(r.state, RunState::kOk);
    EXPECT_EQ(r.exit_status, 0);
    EXPECT_GT(r.max_rss_kb, 1000);  // skygraph_solve's own peak (glog, Ceres, PCL loaded), not ours
    EXPECT_GT(r.seconds, 0.0);
  }
  // The window's settings matter: its errors differ between the four settings of a log.
  const double a = Summary(plan.RunDir(plan.runs[0]))["modes"]["window"]["error_3d_m"]["rms"];
  const double b = Summary(plan.RunDir(plan.runs[3]))["modes"]["window"]["error_3d_m"]["rms"];
  EXPECT_NE(a, b);
  // One run equals skygraph_solve run by hand with the same flags.
  const std::string by_hand = FreshDir("local_by_hand");
  const auto e = skygraph::testing::Shell(BinDir() + "/skygraph_solve --log=" + ShortLog("busstop_static") +
                                          " --modes=wls_esf,window --robust_scale=1 --window_epochs=5 --quiet --out=" +
                                          by_hand);
  ASSERT_EQ(e.status, 0) << e.err;
  const auto solutions = [](const std::string& pos) {  // the .pos file from its column header on
    const std::string text = ReadText(pos);
    return text.substr(std::min(text.find("\n%  GPST"), text.size()));
  };
  EXPECT_GT(solutions(by_hand + "/window.pos").size(), 20u * 100u);
  EXPECT_EQ(solutions(by_hand + "/window.pos"), solutions(plan.RunDir(plan.runs[6]) + "/window.pos"));

  ASSERT_TRUE(WriteRunsCsv(plan).ok());
  const auto rows = ReadCsvRecords(out + "/runs.csv");
  ASSERT_EQ(rows.size(), 8u);
  EXPECT_EQ(rows[5].at("id"), "busstop-robust_scale_0.5-window_epochs_10");
  EXPECT_EQ(rows[5].at("log"), "busstop");
  EXPECT_EQ(rows[5].at("settings"), "robust_scale=0.5;window_epochs=10");
  EXPECT_EQ(rows[5].at("robust_scale"), "0.5");
  EXPECT_EQ(rows[5].at("window_epochs"), "10");
  EXPECT_EQ(rows[5].at("status"), "ok");
  EXPECT_EQ(rows[5].at("exit_status"), "0");
  EXPECT_EQ(rows[5].at("error"), "");
}

TEST(SweepLocal, ResumesSkippingRunsWithSummaryJson) {
  const std::string out = FreshDir("local_resume");
  SweepOptions o = Options(out);
  o.logs.resize(1);
  const SweepPlan plan = Expand(o);
  ASSERT_TRUE(WritePlan(plan).ok());
  std::ostringstream progress;
  ASSERT_EQ(RunLocal(plan, LocalOptions{2}, &progress)->ok, 4);
  std::vector<double> before;
  for (const ::skygraph::sweep::Run& r : plan.runs) before.push_back(MTime(plan.RunDir(r) + "/summary.json"));
  // Nothing to do the second time.
  auto again = RunLocal(plan, LocalOptions{2}, &progress);
  EXPECT_EQ(again->skipped, 4);
  EXPECT_EQ(again->ok, 0);
  // A run whose outputs are gone runs again, the others are left as they are.
  ASSERT_EQ(std::remove((plan.RunDir(plan.runs[2]) + "/summary.json").c_str()), 0);
  EXPECT_EQ(ReadRunRecord(plan.RunDir(plan.runs[2])).state, RunState::kPending);
  auto third = RunLocal(plan, LocalOptions{2}, &progress);
  EXPECT_EQ(third->skipped, 3);
  EXPECT_EQ(third->ok, 1);
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    if (i == 2) continue;
    EXPECT_EQ(MTime(plan.RunDir(plan.runs[i]) + "/summary.json"), before[i]) << i;
  }
  EXPECT_TRUE(RunDone(plan.RunDir(plan.runs[2])));
  // --run_one on a done run does nothing.
  bool skipped = false;
  auto one = RunOne(plan.RunDir(plan.runs[1]), &skipped);
  ASSERT_TRUE(one.ok());
  EXPECT_TRUE(skipped);
  EXPECT_EQ(MTime(plan.RunDir(plan.runs[1]) + "/summary.json"), before[1]);
}

// A skygraph_solve stand-in: answers --helpxml with the real one's flags,
// dies of SIGSEGV on the log named crash, runs the real one otherwise.
std::string CrashingSolve(const std::string& dir) {
  const std::string path = dir + "/crashing_solve.sh";
  std::ofstream(path) << "#!/bin/sh\n"
                         "case \"$*\" in *--helpxml*) exec '" << BinDir() << "/skygraph_solve' \"$@\";; esac\n"
                         "flags=${1#--flagfile=}\n"
                         "if grep -q '^--log=.*/crash$' \"$flags\"; then echo 'about to crash' >&2; kill -SEGV $$; fi\n"
                         "exec '" << BinDir() << "/skygraph_solve' \"$@\"\n";
  EXPECT_EQ(chmod(path.c_str(), 0755), 0);
  return path;
}

TEST(SweepLocal, FailedAndCrashedRunsAreRecordedAndTheOthersGoOn) {
  const std::string out = FreshDir("local_failures");
  const std::string crash = skygraph::testing::Tmp() + "/logs/crash";
  ASSERT_EQ(std::system(("rm -rf " + crash + " && cp -r " + ShortLog("open_sky") + " " + crash).c_str()), 0);
  SweepOptions o = Options(out);
  o.logs = {{"broken", BrokenLog(), false}, {"crash", crash, false}, {"open_sky", ShortLog("open_sky"), false}};
  o.grid = ParseGrid("robust_scale=0.5,1").value();
  o.solve_bin = CrashingSolve(FreshDir("local_failures_bin"));
  const SweepPlan plan = Expand(o);
  ASSERT_TRUE(WritePlan(plan).ok());
  std::ostringstream progress;
  auto counts = RunLocal(plan, LocalOptions{2}, &progress);
  ASSERT_TRUE(counts.ok()) << counts.message();
  EXPECT_EQ(counts->ok, 2) << progress.str();
  EXPECT_EQ(counts->failed, 4) << progress.str();
  const RunRecord broken = ReadRunRecord(plan.RunDir(plan.runs[0]));
  EXPECT_EQ(broken.state, RunState::kFailed);
  EXPECT_EQ(broken.exit_status, 1);
  EXPECT_EQ(broken.signal, 0);
  EXPECT_NE(broken.error.find("gnss/nav.rnx: missing"), std::string::npos) << broken.error;
  EXPECT_NE(broken.stderr_tail.find("nav.rnx"), std::string::npos);
  const RunRecord crashed = ReadRunRecord(plan.RunDir(plan.runs[2]));
  EXPECT_EQ(crashed.state, RunState::kCrashed);
  EXPECT_EQ(crashed.signal, SIGSEGV);
  EXPECT_EQ(crashed.exit_status, -1);
  EXPECT_NE(crashed.error.find("killed by signal 11"), std::string::npos) << crashed.error;
  EXPECT_EQ(crashed.stderr_tail, "about to crash");
  EXPECT_EQ(ReadRunRecord(plan.RunDir(plan.runs[4])).state, RunState::kOk);
  EXPECT_EQ(ReadRunRecord(plan.RunDir(plan.runs[5])).state, RunState::kOk);
  ASSERT_TRUE(WriteRunsCsv(plan).ok());
  const auto rows = ReadCsvRecords(out + "/runs.csv");
  ASSERT_EQ(rows.size(), 6u);
  EXPECT_EQ(rows[1].at("status"), "failed");
  EXPECT_EQ(rows[1].at("exit_status"), "1");
  EXPECT_NE(rows[1].at("error").find("nav.rnx: missing"), std::string::npos);
  EXPECT_EQ(rows[3].at("status"), "crashed");
  EXPECT_EQ(rows[3].at("signal"), "11");
  EXPECT_EQ(rows[3].at("exit_status"), "");
  const StateCounts c = CountStates(plan);
  EXPECT_EQ(c.ok, 2);
  EXPECT_EQ(c.failed, 2);
  EXPECT_EQ(c.crashed, 2);
  // A failed run is tried again by the next sweep (no summary.json), a done one is not.
  auto again = RunLocal(plan, LocalOptions{1}, &progress);
  EXPECT_EQ(again->skipped, 2);
  EXPECT_EQ(again->failed, 4);
}

TEST(SweepLocal, RunOneRecordsAndAMissingDescriptionIsAnError) {
  const std::string out = FreshDir("run_one");
  SweepOptions o = Options(out);
  o.logs.resize(1);
  o.grid.clear();
  const SweepPlan plan = Expand(o);
  ASSERT_TRUE(WritePlan(plan).ok());
  bool skipped = true;
  auto r = RunOne(plan.RunDir(plan.runs[0]), &skipped);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(skipped);
  EXPECT_EQ(r->state, RunState::kOk);
  EXPECT_EQ(ReadRunRecord(plan.RunDir(plan.runs[0])).host, HostName());
  EXPECT_TRUE(IsFile(plan.RunDir(plan.runs[0]) + "/stdout.txt"));
  const std::string empty = FreshDir("run_one_empty");
  auto none = RunOne(empty, &skipped);
  EXPECT_FALSE(none.ok());
  EXPECT_NE(none.message().find("run.json: missing or not a run description"), std::string::npos);
}

TEST(SweepProcess, ChildExitAndHelpers) {
  auto ok = RunCaptured({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"});
  ASSERT_TRUE(ok.ok());
  EXPECT_TRUE(ok->exit.exited);
  EXPECT_EQ(ok->exit.exit_status, 3);
  EXPECT_EQ(ok->exit.ShellStatus(), 3);
  EXPECT_EQ(ok->out, "out\n");
  EXPECT_EQ(ok->err, "err\n");
  auto killed = RunCaptured({"/bin/sh", "-c", "kill -ABRT $$"});
  ASSERT_TRUE(killed.ok());
  EXPECT_FALSE(killed->exit.exited);
  EXPECT_EQ(killed->exit.signal, SIGABRT);
  EXPECT_EQ(killed->exit.ShellStatus(), 128 + SIGABRT);
  auto missing = RunCaptured({"/nonexistent/program"});
  ASSERT_TRUE(missing.ok());
  EXPECT_EQ(missing->exit.exit_status, 127);
  EXPECT_NE(missing->err.find("cannot execute /nonexistent/program"), std::string::npos);
  EXPECT_EQ(ShellQuote("it's a b"), "'it'\\''s a b'");
  EXPECT_EQ(AbsolutePath("a/./b//", "/x"), "/x/a/b");
  EXPECT_EQ(AbsolutePath("../shared", "/w/wt"), "/w/wt/../shared");
  EXPECT_EQ(AbsolutePath("/abs", "/x"), "/abs");
  const std::string dir = FreshDir("tail");
  std::ofstream(dir + "/t.txt") << "1\n2\n3\n4\n\n";
  EXPECT_EQ(TailOfFile(dir + "/t.txt", 2, 100), "3\n4");
  EXPECT_EQ(TailOfFile(dir + "/t.txt", 10, 3), "3\n4");
  EXPECT_EQ(TailOfFile(dir + "/none.txt", 10, 100), "");
  EXPECT_EQ(FindProgram("sh").empty(), false);
  EXPECT_EQ(FindProgram("no_such_program_skygraph"), "");
}

}  // namespace
}  // namespace skygraph::sweep
