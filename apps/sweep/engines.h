// The engines that run a sweep's pending runs elsewhere than in our own
// process pool (apps/sweep/runner.h RunLocal): GNU parallel (on this machine,
// or over machines with its --sshlogin / --slf) and a Slurm job array. Each
// job is `skygraph_sweep --run_one=OUT/runs/<id>` (RunOne), so every engine
// skips done runs and records a failed one the same way; the machines must
// see OUT, the working directory and the binaries at the same paths.
#pragma once

#include <string>
#include <vector>

#include "apps/sweep/sweep_plan.h"
#include "core/status.h"

namespace skygraph::sweep {

// The job of one run: skygraph_sweep --run_one=<run dir>, shell-quoted.
std::string JobCommand(const std::string& sweep_bin, const std::string& run_dir);

struct ParallelOptions {
  int jobs = 0;                 // parallel --jobs per machine (0: one per core of each machine)
  std::string sshlogin;         // passed as --sshlogin (e.g. "4/node1,4/node2,:"; ":" is this machine)
  std::string slf;              // passed as --slf (a file of ssh logins)
  std::string extra_args;       // more options of parallel, split at blanks (e.g. "--retries 2 --delay 0.5")
  std::string program = "parallel";  // GNU parallel (Debian package parallel)
  std::string Validate() const;  // "" when valid
};

// What the parallel engine writes and runs: OUT/jobs.txt (one job a line, the
// pending runs), then parallel --will-cite --jobs N --joblog OUT/parallel.joblog
// [--sshlogin ...] [--slf ...] [extra] with jobs.txt as its input.
struct ParallelInvocation {
  std::string jobs_file;
  int jobs = 0;                   // lines in it
  std::vector<std::string> argv;  // parallel's command line
  std::string CommandLine() const;  // argv shell-quoted, "< jobs.txt"
};
Result<ParallelInvocation> WriteParallelJobs(const SweepPlan& plan, const ParallelOptions& options,
                                             const std::string& sweep_bin);
// Runs parallel (to its end; its output passes through). Its exit status is
// the number of failed jobs (capped at 101 by parallel); what each run did is
// in its record. An error when parallel cannot be started.
Result<int> RunParallel(const ParallelInvocation& invocation, const std::string& cwd);

struct SlurmOptions {
  int max_parallel = 0;         // %M of --array: tasks running at once (0: no limit)
  int cpus_per_task = 1;        // --cpus-per-task
  std::string mem = "4G";       // --mem (per task; skygraph_solve's peak RSS is in runs.csv)
  std::string time = "01:00:00";  // --time per task
  std::string partition;        // --partition ("" : the cluster's default)
  std::string account;          // --account ("" : none)
  std::string job_name = "skygraph_sweep";  // --job-name
  std::string extra;            // more #SBATCH options, ';' separated ("--qos=short;--constraint=avx2")
  bool wait = false;            // sbatch --wait: return when the array has ended
  std::string program = "sbatch";
  std::string Validate() const;  // "" when valid
};

// OUT/slurm/sweep.sbatch: #SBATCH --array=0-N%M (one task per pending run,
// their ids listed in the script), the resources, --output=OUT/slurm/%A_%a.out;
// each task execs the job of its run. tasks: the number of array tasks (0:
// nothing pending, no script written).
struct SlurmScript {
  std::string path;
  int tasks = 0;
};
Result<SlurmScript> WriteSlurmScript(const SweepPlan& plan, const SlurmOptions& options, const std::string& sweep_bin);
// sbatch --parsable [--wait] script: the job id (also written to
// OUT/slurm/job_id). With --wait an array with failed tasks still returns
// its id (the failures are in the runs' records).
Result<std::string> SubmitSlurm(const SlurmScript& script, const SlurmOptions& options, const std::string& cwd);

}  // namespace skygraph::sweep
