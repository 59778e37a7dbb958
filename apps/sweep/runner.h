// Running the runs of a sweep: one run in the foreground (--run_one, what
// every engine's job executes), the local engine (a process pool of fork/exec
// children), and each run's record (OUT/runs/<id>/status.json) gathered into
// OUT/runs.csv. A run whose summary.json exists is done and is skipped.
#pragma once

#include <ostream>
#include <string>

#include "apps/sweep/sweep_plan.h"
#include "core/status.h"

namespace skygraph::sweep {

enum class RunState {
  kPending,  // not run yet (or its run was interrupted)
  kOk,       // summary.json written
  kFailed,   // skygraph_solve ended with a non-zero status, or without summary.json
  kCrashed,  // skygraph_solve was killed by a signal
};
const char* RunStateName(RunState state);

// What is known of one run (status.json; a run with summary.json and no
// status.json is ok, one with neither pending).
struct RunRecord {
  RunState state = RunState::kPending;
  int exit_status = -1;     // skygraph_solve's exit status (-1: none)
  int signal = 0;           // the signal that ended it (0: none)
  double seconds = 0.0;     // wall time of the run
  long max_rss_kb = 0;      // peak resident set size of skygraph_solve
  std::string host;         // where it ran
  std::string error;        // one line: the last line of its stderr, or how it ended
  std::string stderr_tail;  // the last lines of its stderr
};

RunRecord ReadRunRecord(const std::string& run_dir);
Status WriteRunRecord(const std::string& run_dir, const RunRecord& record);
bool RunDone(const std::string& run_dir);  // summary.json exists and does not say "status": "failed"

// Runs the run of run_dir (its run.json and run.flags, written by WritePlan)
// in the foreground and writes its status.json: skygraph_solve started in
// the sweep's working directory with --flagfile=run_dir/run.flags, stdout and
// stderr to run_dir/stdout.txt and stderr.txt. A done run is not run again
// (*skipped). An error is returned only when the run could not be started
// from run_dir's files; a failed run is a record.
Result<RunRecord> RunOne(const std::string& run_dir, bool* skipped);

struct LocalOptions {
  int jobs = 0;  // runs at the same time (0: one per online core)
  std::string Validate() const;  // "" when valid
};
int EffectiveJobs(int jobs);  // jobs, or the online cores for 0

// What an engine did.
struct SweepCounts {
  int runs = 0;     // in the plan
  int skipped = 0;  // done before (summary.json present)
  int ok = 0;       // run now, summary.json written
  int failed = 0;   // run now, failed or crashed (recorded)
};

// The local engine: every pending run of the plan, --jobs at a time, each a
// child (fork/exec of skygraph_solve) recorded as it ends; one line per run
// on *progress. A failed or crashed run does not stop the others.
Result<SweepCounts> RunLocal(const SweepPlan& plan, const LocalOptions& options, std::ostream* progress);

// OUT/runs.csv: a header, then one row per run of the plan with its record:
// index,id,log,settings,<one column per grid flag>,status,exit_status,signal,
// seconds,max_rss_mb,host,error.
Status WriteRunsCsv(const SweepPlan& plan);

// Counts of the plan's runs by state, from their records.
struct StateCounts {
  int pending = 0, ok = 0, failed = 0, crashed = 0;
};
StateCounts CountStates(const SweepPlan& plan);

}  // namespace skygraph::sweep
