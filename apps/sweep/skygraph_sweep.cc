// skygraph_sweep: logs x a grid of skygraph_solve settings, run by our own
// process pool, GNU parallel or a Slurm job array, then merged and ranked
// (docs/sweep.md).
#include <unistd.h>

#include <climits>
#include <iostream>

#include "apps/flags/program.h"
#include "apps/sweep/collect.h"
#include "apps/sweep/engines.h"
#include "apps/sweep/process.h"
#include "apps/sweep/runner.h"
#include "apps/sweep/sweep_plan.h"
#include "apps/sweep/sweep_report.h"
#include "core/file_util.h"

namespace skygraph::sweep {
namespace {

using flags::Field;

// What the sweep runs, where, and how.
struct SweepFlags {
  std::string logs;        // log directories or flag files, comma separated (NAME=PATH names one)
  std::string log_list;    // a file of logs, one a line
  std::string grid;        // flag=v1,v2,...;flag=...
  std::string modes;       // --modes of every run ("": the log's, the flag files' or skygraph_solve's default)
  std::string out;         // the sweep's directory
  std::string engine = "local";  // local | parallel | slurm
  int jobs = 0;            // runs at the same time (local, parallel per machine); 0: one per core
  bool dry_run = false;    // write the plan and the jobs file or Slurm script, run nothing
  std::string collect;     // merge the runs of this sweep directory (no sweep)
  std::string run_one;     // run one run directory (what every engine's job executes)
  std::string rank_by = "rms_3d_m";  // mean_3d_m | rms_3d_m | p95_3d_m | rms_h_m
  std::string solve_bin;   // the skygraph_solve to run ("": the one beside this program)
  std::string base_dir;    // working directory of every run ("": the current one)
  bool quiet = false;      // no ranking on stdout
  bool report = true;      // every collect writes OUT/report.html (tables and charts of the ranking)
};

const flags::FlagGroup<SweepFlags>& SweepFlagGroup() {
  static const flags::FlagGroup<SweepFlags> group(
      "skygraph_sweep", "skygraph_sweep: logs, grid, engine and outputs",
      {
          Field("logs", "logs, comma separated: log directories or skygraph_solve flag files (*.flags, e.g. "
                        "config/hk_tst_ublox.flags); NAME=PATH names one",
                &SweepFlags::logs),
          Field("log_list", "a file of logs, one a line (as in --logs; # comments)", &SweepFlags::log_list),
          Field("grid", "the swept skygraph_solve flags: flag=v1,v2,... groups joined by ';' (values split at '|' "
                        "when a group has one: systems=G|G,C)",
                &SweepFlags::grid),
          Field("modes", "--modes of every run (empty: the log flag file's, the common flag files' or the default)",
                &SweepFlags::modes),
          Field("out",
                "the sweep's directory: runs/<id>/, runs.csv, results.csv, ranking.csv, ranking.txt, report.html",
                &SweepFlags::out),
          Field("engine", "local (our process pool), parallel (GNU parallel) or slurm (a job array)",
                &SweepFlags::engine),
          Field("jobs", "runs at the same time (local; parallel: per machine); 0: one per core", &SweepFlags::jobs),
          Field("dry_run", "write the plan and the jobs file or Slurm script, run nothing", &SweepFlags::dry_run),
          Field("collect", "merge the runs of this sweep directory into results.csv and rank them (no sweep)",
                &SweepFlags::collect),
          Field("run_one", "run the run of this directory (OUT/runs/<id>): the job every engine executes",
                &SweepFlags::run_one),
          Field("rank_by", "the results.csv column the settings are ranked by (lower first): mean_3d_m, rms_3d_m, "
                           "p95_3d_m or rms_h_m",
                &SweepFlags::rank_by),
          Field("solve_bin", "the skygraph_solve to run (empty: the one beside skygraph_sweep)",
                &SweepFlags::solve_bin),
          Field("base_dir", "working directory of every run, where relative paths of the flag files hold (empty: "
                            "the current directory)",
                &SweepFlags::base_dir),
          Field("quiet", "do not print the ranking", &SweepFlags::quiet),
          Field("report", "every collect also writes OUT/report.html: the ranking tables, the error against each "
                          "swept flag as charts, the failed runs (docs/sweep.md, Report)",
                &SweepFlags::report),
      });
  return group;
}

const flags::FlagGroup<ParallelOptions>& ParallelFlagGroup() {
  static const flags::FlagGroup<ParallelOptions> group(
      "parallel", "GNU parallel engine (--engine=parallel; apps/sweep/engines.h ParallelOptions)",
      {
          Field("sshlogin", "parallel --sshlogin: machines to spread the runs over (e.g. 2/node1,2/node2,:)",
                &ParallelOptions::sshlogin),
          Field("slf", "parallel --slf: a file of ssh logins", &ParallelOptions::slf),
          Field("parallel_args", "more options of parallel, blank separated (e.g. --retries 2)",
                &ParallelOptions::extra_args),
      });
  return group;
}

const flags::FlagGroup<SlurmOptions>& SlurmFlagGroup() {
  static const flags::FlagGroup<SlurmOptions> group(
      "slurm", "Slurm engine (--engine=slurm; apps/sweep/engines.h SlurmOptions)",
      {
          Field("slurm_max_parallel", "%M of #SBATCH --array=0-N%M: tasks running at once (0: no limit)",
                &SlurmOptions::max_parallel),
          Field("slurm_cpus_per_task", "#SBATCH --cpus-per-task", &SlurmOptions::cpus_per_task),
          Field("slurm_mem", "#SBATCH --mem per task", &SlurmOptions::mem),
          Field("slurm_time", "#SBATCH --time per task", &SlurmOptions::time),
          Field("slurm_partition", "#SBATCH --partition (empty: the cluster's default)", &SlurmOptions::partition),
          Field("slurm_account", "#SBATCH --account (empty: none)", &SlurmOptions::account),
          Field("slurm_job_name", "#SBATCH --job-name", &SlurmOptions::job_name),
          Field("slurm_extra", "more #SBATCH options, ';' separated (--qos=short;--constraint=avx2)",
                &SlurmOptions::extra),
          Field("slurm_wait", "sbatch --wait: return (and collect) when the array has ended", &SlurmOptions::wait),
      });
  return group;
}

const flags::Program& SweepProgram() {
  static const flags::Program program{
      "skygraph_sweep",
      "skygraph_solve over logs x a grid of settings, by a process pool, GNU parallel or Slurm; results merged and "
      "ranked (docs/sweep.md). --flagfile=FILE here is a skygraph_solve flag file common to every run.",
      "skygraph_sweep --logs=DIR1,DIR2,... | --log_list=FILE --grid=\"robust_scale=0.3,0.5,1;window_epochs=5,10,20\" "
      "[--modes=...] [--flagfile=COMMON] [--engine=local|parallel|slurm] [--jobs=N] --out=DIR\n"
      "skygraph_sweep --collect=DIR [--rank_by=rms_3d_m] [--report=false]\n"
      "skygraph_sweep --run_one=DIR/runs/ID",
      {&SweepFlagGroup(), &ParallelFlagGroup(), &SlurmFlagGroup()}};
  return program;
}

// The --flagfile arguments: flag files of skygraph_solve for every run, taken
// off the command line before gflags sees it (its own --flagfile would read
// them as our flags).
std::vector<std::string>& CommonFlagFiles() {
  static std::vector<std::string> files;
  return files;
}

void TakeFlagFiles(int* argc, char** argv) {
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    const std::string a = argv[i];
    std::string value;
    bool taken = false;
    for (const char* prefix : {"--flagfile=", "-flagfile="}) {
      if (a.rfind(prefix, 0) == 0) value = a.substr(std::string(prefix).size()), taken = true;
    }
    if ((a == "--flagfile" || a == "-flagfile") && i + 1 < *argc) value = argv[++i], taken = true;
    if (taken) {
      for (const std::string& f : SplitList(value, ',')) CommonFlagFiles().push_back(f);
    } else {
      argv[kept++] = argv[i];
    }
  }
  *argc = kept;
  argv[kept] = nullptr;
}

std::string SelfPath() {
  char buffer[PATH_MAX];
  const ssize_t n = readlink("/proc/self/exe", buffer, sizeof(buffer) - 1);
  if (n <= 0) return "skygraph_sweep";
  return std::string(buffer, static_cast<size_t>(n));
}

std::string DirOf(const std::string& path) { return path.substr(0, path.find_last_of('/')); }

int Fail(int code, const std::string& message) {
  std::cerr << "skygraph_sweep: " << message << "\n";
  return code;
}

// What a collect writes besides results.csv and the ranking.
struct CollectOutputs {
  bool quiet = false;   // no ranking on stdout
  bool report = true;   // OUT/report.html
};

// results.csv, runs.csv, the ranking of a plan and its report.html; the ranking on stdout.
int Collect(const SweepPlan& plan, RankMetric metric, const CollectOutputs& outputs) {
  Status st = WriteRunsCsv(plan);
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  const Collected collected = CollectResults(plan);
  for (const std::string& w : collected.warnings) std::cerr << "warning: " << w << "\n";
  st = WriteResultsCsv(plan, collected);
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  const Ranking ranking = RankSettings(plan, collected, metric);
  st = WriteRanking(plan, collected, ranking);
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  if (outputs.report) {
    st = WriteSweepReport(plan, collected, ranking);
    if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  }
  if (!outputs.quiet) std::cout << ReadWholeFile(plan.options.out_dir + "/ranking.txt");
  const StateCounts c = CountStates(plan);
  std::cerr << "skygraph_sweep: " << plan.options.out_dir << "/results.csv: " << collected.rows.size() << " rows; "
            << c.ok << " runs ok, " << c.failed << " failed, " << c.crashed << " crashed, " << c.pending
            << " pending\n";
  return flags::kExitOk;
}

// 0 when every run of the plan is ok, 1 when one failed or crashed.
int SweepStatus(const SweepPlan& plan) {
  const StateCounts c = CountStates(plan);
  return c.failed + c.crashed > 0 ? flags::kExitBadData : flags::kExitOk;
}

int Main() {
  SweepFlags f;
  Status st = SweepFlagGroup().Apply(&f);
  if (!st.ok()) return Fail(flags::kExitUsage, st.message());
  ParallelOptions parallel;
  st = ParallelFlagGroup().Apply(&parallel);
  if (!st.ok()) return Fail(flags::kExitUsage, st.message());
  SlurmOptions slurm;
  st = SlurmFlagGroup().Apply(&slurm);
  if (!st.ok()) return Fail(flags::kExitUsage, st.message());
  RankMetric metric;
  if (!ParseRankMetric(f.rank_by, &metric)) {
    return Fail(flags::kExitUsage, "--rank_by=" + f.rank_by + ": expected mean_3d_m, rms_3d_m, p95_3d_m or rms_h_m");
  }
  const CollectOutputs outputs{f.quiet, f.report};
  const int actions = !f.run_one.empty() + !f.collect.empty() + !f.out.empty();
  if (actions != 1) return Fail(flags::kExitUsage, "give one of --out=DIR (a sweep), --collect=DIR or --run_one=DIR");
  const std::string cwd = CurrentDir();

  if (!f.run_one.empty()) {
    bool skipped = false;
    auto record = RunOne(f.run_one, &skipped);
    if (!record.ok()) return Fail(flags::kExitBadData, record.message());
    std::cerr << "skygraph_sweep: " << f.run_one << ": "
              << (skipped ? "done before (summary.json present)" : RunStateName(record->state))
              << (record->error.empty() ? "" : ": " + record->error) << "\n";
    if (record->state == RunState::kOk) return flags::kExitOk;
    return record->signal != 0 ? 128 + record->signal : std::max(record->exit_status, 1);
  }
  if (!f.collect.empty()) {
    auto plan = ReadPlan(f.collect);
    if (!plan.ok()) return Fail(flags::kExitBadData, plan.message());
    return Collect(plan.value(), metric, outputs);
  }

  // A sweep.
  SweepOptions options;
  options.base_dir = f.base_dir.empty() ? cwd : AbsolutePath(f.base_dir, cwd);
  if (!IsDir(options.base_dir)) return Fail(flags::kExitUsage, "--base_dir=" + f.base_dir + ": no such directory");
  options.out_dir = AbsolutePath(f.out, cwd);
  options.modes = f.modes;
  options.solve_bin = f.solve_bin.empty() ? DirOf(SelfPath()) + "/skygraph_solve" : AbsolutePath(f.solve_bin, cwd);
  for (const std::string& file : CommonFlagFiles()) {
    const std::string path = AbsolutePath(file, cwd);
    if (!IsFile(path)) return Fail(flags::kExitUsage, "--flagfile=" + file + ": cannot read the flag file");
    options.flagfiles.push_back(path);
  }
  for (const std::string& entry : SplitList(f.logs, ',')) {
    auto log = ParseLogEntry(entry, cwd);
    if (!log.ok()) return Fail(flags::kExitBadData, "--logs: " + log.message());
    options.logs.push_back(log.value());
  }
  if (!f.log_list.empty()) {
    auto logs = ReadLogList(AbsolutePath(f.log_list, cwd), cwd);
    if (!logs.ok()) return Fail(flags::kExitBadData, "--log_list: " + logs.message());
    options.logs.insert(options.logs.end(), logs->begin(), logs->end());
  }
  auto grid = ParseGrid(f.grid);
  if (!grid.ok()) return Fail(flags::kExitUsage, grid.message());
  options.grid = grid.value();
  std::string invalid = options.Validate();
  if (invalid.empty()) invalid = LocalOptions{f.jobs}.Validate();
  if (invalid.empty() && f.engine == "parallel") invalid = parallel.Validate();
  if (invalid.empty() && f.engine == "slurm") invalid = slurm.Validate();
  if (invalid.empty() && f.engine != "local" && f.engine != "parallel" && f.engine != "slurm") {
    invalid = "--engine=" + f.engine + ": expected local, parallel or slurm";
  }
  if (!invalid.empty()) return Fail(flags::kExitUsage, invalid);
  if (FindProgram(options.solve_bin).empty()) {
    return Fail(flags::kExitBadData, options.solve_bin + ": no skygraph_solve there (--solve_bin)");
  }
  auto solve_flags = SolveFlags::Query(options.solve_bin);
  if (!solve_flags.ok()) return Fail(flags::kExitBadData, solve_flags.message());
  invalid = ValidateFlags(options, solve_flags.value());
  if (!invalid.empty()) return Fail(flags::kExitUsage, invalid);

  const SweepPlan plan = Expand(options);
  st = WritePlan(plan);
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  st = WriteRunsCsv(plan);
  if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  const StateCounts before = CountStates(plan);
  std::cerr << "skygraph_sweep: " << plan.runs.size() << " runs (" << options.logs.size() << " logs x "
            << plan.runs.size() / options.logs.size() << " settings) in " << options.out_dir << "/runs.csv; "
            << before.ok << " done before, " << plan.runs.size() - before.ok << " to run\n";

  if (f.engine == "local") {
    if (f.dry_run) return flags::kExitOk;
    auto counts = RunLocal(plan, LocalOptions{f.jobs}, &std::cerr);
    if (!counts.ok()) return Fail(flags::kExitBadData, counts.message());
    const int collected = Collect(plan, metric, outputs);
    return collected != flags::kExitOk ? collected : SweepStatus(plan);
  }
  const std::string self = SelfPath();
  if (f.engine == "parallel") {
    parallel.jobs = f.jobs;
    auto inv = WriteParallelJobs(plan, parallel, self);
    if (!inv.ok()) return Fail(flags::kExitBadData, inv.message());
    std::cerr << "skygraph_sweep: " << inv->jobs << " jobs in " << inv->jobs_file << ": " << inv->CommandLine() << "\n";
    if (f.dry_run || inv->jobs == 0) return inv->jobs == 0 ? Collect(plan, metric, outputs) : flags::kExitOk;
    auto failed = RunParallel(inv.value(), options.base_dir);
    if (!failed.ok()) return Fail(flags::kExitBadData, failed.message());
    const int collected = Collect(plan, metric, outputs);
    return collected != flags::kExitOk ? collected : SweepStatus(plan);
  }
  auto script = WriteSlurmScript(plan, slurm, self);
  if (!script.ok()) return Fail(flags::kExitBadData, script.message());
  if (script->tasks == 0) {
    std::cerr << "skygraph_sweep: every run is done; nothing to submit\n";
    return Collect(plan, metric, outputs);
  }
  std::cerr << "skygraph_sweep: " << script->path << ": an array of " << script->tasks << " tasks\n";
  if (f.dry_run) return flags::kExitOk;
  auto job = SubmitSlurm(script.value(), slurm, options.base_dir);
  if (!job.ok()) return Fail(flags::kExitBadData, job.message());
  std::cerr << "skygraph_sweep: submitted Slurm job " << job.value() << "\n";
  if (!slurm.wait) {
    std::cerr << "skygraph_sweep: when it has ended: skygraph_sweep --collect=" << options.out_dir << "\n";
    return flags::kExitOk;
  }
  const int collected = Collect(plan, metric, outputs);
  return collected != flags::kExitOk ? collected : SweepStatus(plan);
}

}  // namespace
}  // namespace skygraph::sweep

int main(int argc, char** argv) {
  skygraph::sweep::TakeFlagFiles(&argc, argv);
  return skygraph::flags::RunProgram(skygraph::sweep::SweepProgram(), argc, argv, skygraph::sweep::Main);
}
