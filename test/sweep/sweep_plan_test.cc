// The sweep's plan (apps/sweep/sweep_plan.h): the grid, the logs, the check
// of every flag against skygraph_solve's --helpxml, the expansion into runs
// and their flag files, and the plan read back.
#include "apps/sweep/sweep_plan.h"

#include <fstream>

#include <gtest/gtest.h>

#include "apps/sweep/process.h"
#include "core/file_util.h"
#include "test/sweep/sweep_fixtures.h"

namespace skygraph::sweep {
namespace {

using skygraph::testing::BinDir;
using skygraph::testing::FreshDir;
using skygraph::testing::ReadText;
using skygraph::testing::ShortLog;

void Write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

const SolveFlags& RealSolveFlags() {
  static const SolveFlags flags = [] {
    auto f = SolveFlags::Query(BinDir() + "/skygraph_solve");
    EXPECT_TRUE(f.ok()) << f.message();
    return f.ok() ? f.value() : SolveFlags();
  }();
  return flags;
}

TEST(SweepGrid, GroupsValuesAndPipes) {
  auto g = ParseGrid("robust_scale=0.3,0.5,1; --window_epochs = 5,10,20 ;systems=G|G,C");
  ASSERT_TRUE(g.ok()) << g.message();
  ASSERT_EQ(g->size(), 3u);
  EXPECT_EQ((*g)[0].flag, "robust_scale");
  EXPECT_EQ((*g)[0].values, (std::vector<std::string>{"0.3", "0.5", "1"}));
  EXPECT_EQ((*g)[1].flag, "window_epochs");
  EXPECT_EQ((*g)[1].values, (std::vector<std::string>{"5", "10", "20"}));
  EXPECT_EQ((*g)[2].values, (std::vector<std::string>{"G", "G,C"}));
  EXPECT_TRUE(ParseGrid("")->empty());
}

TEST(SweepGrid, ErrorsNameTheGroup) {
  EXPECT_EQ(ParseGrid("robust_scale=1;window_epochs").message(),
            "--grid: group 2 'window_epochs': expected flag=v1,v2,...");
  EXPECT_EQ(ParseGrid("robust_scale=1,,2").message(), "--grid: group 1 'robust_scale=1,,2': an empty value");
  EXPECT_EQ(ParseGrid("a=1;;b=2").message(), "--grid: group 2 is empty (groups are flag=v1,v2,... joined by ';')");
  EXPECT_NE(ParseGrid("a=1;a=2").message().find("--a is already swept"), std::string::npos);
  EXPECT_NE(ParseGrid("a=1,2,1").message().find("the value '1' is given twice"), std::string::npos);
  EXPECT_NE(ParseGrid("=1").message().find("no flag name"), std::string::npos);
}

TEST(SweepLogs, DirectoriesFlagFilesNamesAndLists) {
  const std::string dir = FreshDir("logs_entries");
  ASSERT_TRUE(MakeDirs(dir + "/drive_a"));
  Write(dir + "/hk.flags", "--obs=a.obs\n--nav=a.nav\n");
  Write(dir + "/notes.txt", "x");
  auto a = ParseLogEntry("drive_a", dir);
  ASSERT_TRUE(a.ok()) << a.message();
  EXPECT_EQ(a->name, "drive_a");
  EXPECT_EQ(a->path, dir + "/drive_a");
  EXPECT_FALSE(a->flag_file);
  auto hk = ParseLogEntry(dir + "/hk.flags", "/elsewhere");
  ASSERT_TRUE(hk.ok());
  EXPECT_EQ(hk->name, "hk");
  EXPECT_TRUE(hk->flag_file);
  auto named = ParseLogEntry("tst=./hk.flags", dir);
  ASSERT_TRUE(named.ok());
  EXPECT_EQ(named->name, "tst");
  EXPECT_EQ(named->path, dir + "/hk.flags");
  EXPECT_EQ(ParseLogEntry("missing", dir).message(), "missing: no such log directory or flag file");
  EXPECT_NE(ParseLogEntry("notes.txt", dir).message().find("neither a log directory nor"), std::string::npos);

  Write(dir + "/logs.txt", "# two logs\n drive_a \n\nhk=hk.flags\n");
  auto list = ReadLogList(dir + "/logs.txt", dir);
  ASSERT_TRUE(list.ok()) << list.message();
  ASSERT_EQ(list->size(), 2u);
  EXPECT_EQ((*list)[1].name, "hk");
  Write(dir + "/bad.txt", "drive_a\nnope\n");
  EXPECT_EQ(ReadLogList(dir + "/bad.txt", dir).message(), dir + "/bad.txt:2: nope: no such log directory or flag file");
}

TEST(SweepFlags, CheckedAgainstSkygraphSolvesHelpXml) {
  const SolveFlags& f = RealSolveFlags();
  ASSERT_GT(f.size(), 80u);  // every group of skygraph_solve, none of glog's
  EXPECT_TRUE(f.Has("robust_scale"));
  EXPECT_TRUE(f.Has("cluster_tolerance_m"));  // the perception groups
  EXPECT_FALSE(f.Has("logtostderr"));
  EXPECT_EQ(f.Check("robust_scale", "0.3"), "");
  EXPECT_EQ(f.Check("robust_scal", "0.3"), "unknown skygraph_solve flag --robust_scal (did you mean --robust_scale?)");
  EXPECT_EQ(f.Check("zzzzzz", "1"), "unknown skygraph_solve flag --zzzzzz");
  EXPECT_EQ(f.Check("window_epochs", "ten"), "--window_epochs=ten: expected an integer (int32)");
  EXPECT_EQ(f.Check("window_epochs", "99999999999"), "--window_epochs=99999999999: expected an integer (int32)");
  EXPECT_EQ(f.Check("robust_scale", "0.5x"), "--robust_scale=0.5x: expected a number (double)");
  EXPECT_EQ(f.Check("marginalize", "maybe"), "--marginalize=maybe: expected true or false (bool)");
  EXPECT_EQ(f.Check("marginalize", "False"), "");
  EXPECT_EQ(f.Check("nomarginalize", ""), "");
  EXPECT_EQ(f.Check("systems", "G,C"), "");
}

TEST(SweepFlags, FlagFilesFollowNestedFilesInOrder) {
  const std::string dir = FreshDir("flag_files");
  Write(dir + "/inner.flags", "# inner\n--robust_scale=2\n--window_epochs=7\n");
  Write(dir + "/outer.flags", "--robust_scale=1\n  --flagfile=inner.flags\n--doppler=false\nnot a flag line\n");
  auto lines = ReadFlagFile(dir + "/outer.flags", dir);
  ASSERT_TRUE(lines.ok()) << lines.message();
  ASSERT_EQ(lines->size(), 4u);
  EXPECT_EQ((*lines)[1].file, "inner.flags");
  EXPECT_EQ((*lines)[1].line, 2);
  EXPECT_EQ((*lines)[1].name, "robust_scale");
  EXPECT_EQ((*lines)[1].value, "2");
  EXPECT_EQ((*lines)[3].name, "doppler");
  Write(dir + "/loop.flags", "--flagfile=loop.flags\n");
  EXPECT_NE(ReadFlagFile(dir + "/loop.flags", dir).message().find("includes itself"), std::string::npos);
  Write(dir + "/dangling.flags", "--x=1\n--flagfile=gone.flags\n");
  EXPECT_EQ(ReadFlagFile(dir + "/dangling.flags", dir).message(),
            dir + "/dangling.flags:2: gone.flags: cannot read the flag file");
}

SweepOptions TwoLogOptions(const std::string& out) {
  SweepOptions o;
  o.logs = {{"open_sky", ShortLog("open_sky"), false}, {"busstop", ShortLog("busstop_static"), false}};
  o.grid = ParseGrid("robust_scale=0.5,1;window_epochs=5,10").value();
  o.modes = "wls_esf,window";
  o.out_dir = out;
  o.base_dir = SKYGRAPH_SOURCE_DIR;
  o.solve_bin = BinDir() + "/skygraph_solve";
  return o;
}

TEST(SweepFlags, ValidationNamesWhatIsWrong) {
  const std::string dir = FreshDir("validation");
  SweepOptions o = TwoLogOptions(dir + "/out");
  EXPECT_EQ(o.Validate(), "");
  EXPECT_EQ(ValidateFlags(o, RealSolveFlags()), "");
  SweepOptions bad = o;
  bad.grid = ParseGrid("out=a,b").value();
  EXPECT_EQ(ValidateFlags(bad, RealSolveFlags()), "--grid: --out is set by the sweep (each run writes OUT/runs/ID)");
  bad.grid = ParseGrid("obs=a.obs").value();
  EXPECT_NE(ValidateFlags(bad, RealSolveFlags()).find("is an input"), std::string::npos);
  bad.grid = ParseGrid("modes=fgo,window|window").value();
  EXPECT_EQ(ValidateFlags(bad, RealSolveFlags()), "--grid sweeps --modes: do not give --modes as well");
  bad.modes = "";
  EXPECT_EQ(ValidateFlags(bad, RealSolveFlags()), "");
  bad = o;
  Write(dir + "/common.flags", "--doppler_sigma_mps=0.1\n--log=/x\n");
  bad.flagfiles = {dir + "/common.flags"};
  EXPECT_NE(ValidateFlags(bad, RealSolveFlags()).find(dir + "/common.flags:2: --log in a flag file common"),
            std::string::npos);
  bad = o;
  Write(dir + "/nolog.flags", "--robust_scale=1\n");
  bad.logs.push_back({"nolog", dir + "/nolog.flags", true});
  EXPECT_EQ(ValidateFlags(bad, RealSolveFlags()),
            "log nolog: " + dir + "/nolog.flags: a log flag file must give --log or --obs and --nav");
  bad = o;
  bad.logs.push_back(bad.logs[0]);
  EXPECT_NE(bad.Validate().find("two logs are named 'open_sky'"), std::string::npos);
  // The README's Hong Kong flag file (nested --flagfile, paths relative to the source tree) is a valid log.
  SweepOptions hk = o;
  hk.logs = {{"hk", std::string(SKYGRAPH_SOURCE_DIR) + "/config/hk_tst_ublox.flags", true}};
  EXPECT_EQ(ValidateFlags(hk, RealSolveFlags()), "");
}

TEST(SweepPlan, ExpandsLogsTimesGridWithReadableIds) {
  const SweepPlan plan = Expand(TwoLogOptions("/tmp/out"));
  ASSERT_EQ(plan.runs.size(), 8u);
  EXPECT_EQ(plan.runs[0].id, "open_sky-robust_scale_0.5-window_epochs_5");
  EXPECT_EQ(plan.runs[1].id, "open_sky-robust_scale_0.5-window_epochs_10");
  EXPECT_EQ(plan.runs[2].id, "open_sky-robust_scale_1-window_epochs_5");
  EXPECT_EQ(plan.runs[7].id, "busstop-robust_scale_1-window_epochs_10");
  EXPECT_EQ(plan.runs[7].log, 1);
  EXPECT_EQ(plan.runs[7].index, 7);
  EXPECT_EQ(plan.runs[6].SettingsText(), "robust_scale=1;window_epochs=5");
  const std::string flags = plan.RunFlagFile(plan.runs[6]);
  EXPECT_EQ(flags, "# skygraph_sweep run busstop-robust_scale_1-window_epochs_5: log busstop, "
                   "robust_scale=1;window_epochs=5\n--log=" + ShortLog("busstop_static") +
                   "\n--modes=wls_esf,window\n--robust_scale=1\n--window_epochs=5\n--out=/tmp/out/runs/"
                   "busstop-robust_scale_1-window_epochs_5\n--quiet=true\n");
  // Values that differ only in characters a directory name cannot hold.
  SweepOptions o = TwoLogOptions("/tmp/out");
  o.grid = ParseGrid("systems=G,C|G C").value();
  const SweepPlan p = Expand(o);
  EXPECT_EQ(p.runs[0].id, "open_sky-systems_G_C");
  EXPECT_EQ(p.runs[1].id, "open_sky-systems_G_C-1");
  // No grid: one run per log.
  o.grid.clear();
  EXPECT_EQ(Expand(o).runs.size(), 2u);
  EXPECT_EQ(Expand(o).runs[1].id, "busstop");
}

TEST(SweepPlan, WrittenAndReadBackAndGuardedAgainstAnotherSweep) {
  const std::string dir = FreshDir("plan_io");
  SweepOptions o = TwoLogOptions(dir + "/out");
  Write(dir + "/common.flags", "--doppler_sigma_mps=0.1\n");
  o.flagfiles = {dir + "/common.flags"};
  const SweepPlan plan = Expand(o);
  ASSERT_TRUE(WritePlan(plan).ok());
  const std::string run_dir = dir + "/out/runs/" + plan.runs[3].id;
  EXPECT_EQ(ReadText(run_dir + "/run.flags"), plan.RunFlagFile(plan.runs[3]));
  EXPECT_NE(ReadText(run_dir + "/run.flags").find("--flagfile=" + dir + "/common.flags\n"), std::string::npos);
  EXPECT_NE(ReadText(run_dir + "/run.json").find("\"solve_bin\": \"" + o.solve_bin + "\""), std::string::npos);
  auto back = ReadPlan(dir + "/out");
  ASSERT_TRUE(back.ok()) << back.message();
  ASSERT_EQ(back->runs.size(), plan.runs.size());
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    EXPECT_EQ(back->runs[i].id, plan.runs[i].id);
    EXPECT_EQ(back->RunFlagFile(back->runs[i]), plan.RunFlagFile(plan.runs[i]));
  }
  EXPECT_EQ(back->options.flagfiles, o.flagfiles);
  // Rewriting the same plan (a resumed sweep) is fine; other modes in the same directory are not.
  EXPECT_TRUE(WritePlan(plan).ok());
  SweepOptions other = o;
  other.modes = "window";
  const Status st = WritePlan(Expand(other));
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("holds another sweep's run"), std::string::npos) << st.message();
  EXPECT_EQ(ReadPlan(dir + "/nowhere").message(), dir + "/nowhere/sweep.json: no such file (not a sweep directory?)");
}

}  // namespace
}  // namespace skygraph::sweep
