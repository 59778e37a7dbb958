#include "apps/sweep/engines.h"

#include <sstream>

#include "apps/sweep/process.h"
#include "apps/sweep/runner.h"
#include "core/file_util.h"

namespace skygraph::sweep {
namespace {

std::vector<const Run*> PendingRuns(const SweepPlan& plan) {
  std::vector<const Run*> pending;
  for (const Run& r : plan.runs) {
    if (!RunDone(plan.RunDir(r))) pending.push_back(&r);
  }
  return pending;
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r\n") - b + 1);
}

}  // namespace

std::string JobCommand(const std::string& sweep_bin, const std::string& run_dir) {
  return ShellQuote(sweep_bin) + " --run_one=" + ShellQuote(run_dir);
}

std::string ParallelOptions::Validate() const {
  if (jobs < 0) return "--jobs must be >= 0 (0: one per core)";
  if (!slf.empty() && !IsFile(slf)) return "--slf=" + slf + ": no such file";
  return "";
}

std::string ParallelInvocation::CommandLine() const {
  std::string out;
  for (const std::string& a : argv) out += (out.empty() ? "" : " ") + ShellQuote(a);
  return out + " < " + ShellQuote(jobs_file);
}

Result<ParallelInvocation> WriteParallelJobs(const SweepPlan& plan, const ParallelOptions& options,
                                             const std::string& sweep_bin) {
  ParallelInvocation inv;
  inv.jobs_file = plan.options.out_dir + "/jobs.txt";
  std::string text;
  for (const Run* r : PendingRuns(plan)) {
    text += JobCommand(sweep_bin, plan.RunDir(*r)) + "\n";
    ++inv.jobs;
  }
  const Status st = WriteFileAtomically(inv.jobs_file, text);
  if (!st.ok()) return st;
  // --jobs 0 in parallel means "as many as possible"; ours means one per core,
  // which is parallel's 100%.
  inv.argv = {options.program, "--will-cite", "--jobs", options.jobs > 0 ? std::to_string(options.jobs) : "100%",
              "--joblog", plan.options.out_dir + "/parallel.joblog"};
  if (!options.sshlogin.empty()) inv.argv.insert(inv.argv.end(), {"--sshlogin", options.sshlogin});
  if (!options.slf.empty()) inv.argv.insert(inv.argv.end(), {"--slf", options.slf});
  std::istringstream extra(options.extra_args);
  for (std::string a; extra >> a;) inv.argv.push_back(a);
  return inv;
}

Result<int> RunParallel(const ParallelInvocation& invocation, const std::string& cwd) {
  if (FindProgram(invocation.argv[0]).empty()) {
    return Result<int>::Error(invocation.argv[0] + ": GNU parallel not found (Debian package parallel)");
  }
  ChildSpec spec;
  spec.argv = invocation.argv;
  spec.cwd = cwd;
  spec.stdin_path = invocation.jobs_file;
  auto pid = Spawn(spec);
  if (!pid.ok()) return pid.status();
  auto exit = WaitChild(&pid.value());
  if (!exit.ok()) return exit.status();
  if (!exit->exited) return Result<int>::Error("parallel " + exit->Describe());
  if (exit->exit_status == 127) return Result<int>::Error(invocation.argv[0] + ": cannot be executed");
  return exit->exit_status;
}

std::string SlurmOptions::Validate() const {
  if (max_parallel < 0) return "--slurm_max_parallel must be >= 0 (0: no limit)";
  if (cpus_per_task < 1) return "--slurm_cpus_per_task must be >= 1";
  if (mem.empty() || time.empty()) return "--slurm_mem and --slurm_time need a value";
  for (const std::string& s : {mem, time, partition, account, job_name}) {
    if (s.find_first_of(" \t\n'\"") != std::string::npos) return "a Slurm option holds a blank or a quote: '" + s + "'";
  }
  for (const std::string& line : SplitList(extra, ';')) {
    if (Trim(line).rfind("-", 0) != 0) return "--slurm_extra: '" + line + "' is not an sbatch option (--name=value)";
  }
  return "";
}

Result<SlurmScript> WriteSlurmScript(const SweepPlan& plan, const SlurmOptions& o, const std::string& sweep_bin) {
  SlurmScript script;
  const std::string dir = plan.options.out_dir + "/slurm";
  if (!MakeDirs(dir)) return Result<SlurmScript>::Error(dir + ": cannot create the directory");
  script.path = dir + "/sweep.sbatch";
  const std::vector<const Run*> pending = PendingRuns(plan);
  script.tasks = static_cast<int>(pending.size());
  if (pending.empty()) return script;
  std::string s = "#!/bin/bash\n";
  s += "# skygraph_sweep: one array task per pending run of " + plan.options.out_dir + " (docs/sweep.md)\n";
  s += "#SBATCH --job-name=" + o.job_name + "\n";
  s += "#SBATCH --array=0-" + std::to_string(script.tasks - 1) +
       (o.max_parallel > 0 ? "%" + std::to_string(o.max_parallel) : "") + "\n";
  s += "#SBATCH --cpus-per-task=" + std::to_string(o.cpus_per_task) + "\n";
  s += "#SBATCH --mem=" + o.mem + "\n";
  s += "#SBATCH --time=" + o.time + "\n";
  if (!o.partition.empty()) s += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.account.empty()) s += "#SBATCH --account=" + o.account + "\n";
  s += "#SBATCH --output=" + dir + "/%A_%a.out\n";
  for (const std::string& line : SplitList(o.extra, ';')) s += "#SBATCH " + Trim(line) + "\n";
  s += "set -euo pipefail\n";
  s += "RUNS=(\n";
  for (const Run* r : pending) s += "  " + ShellQuote(r->id) + "\n";
  s += ")\n";
  s += "exec " + ShellQuote(sweep_bin) + " --run_one=" + ShellQuote(plan.options.out_dir + "/runs") +
       "/\"${RUNS[$SLURM_ARRAY_TASK_ID]}\"\n";
  const Status st = WriteFileAtomically(script.path, s);
  if (!st.ok()) return st;
  return script;
}

Result<std::string> SubmitSlurm(const SlurmScript& script, const SlurmOptions& o, const std::string& cwd) {
  if (FindProgram(o.program).empty()) {
    return Result<std::string>::Error(o.program + ": not found (Debian package slurm-client)");
  }
  std::vector<std::string> argv = {o.program, "--parsable"};
  if (o.wait) argv.push_back("--wait");
  argv.push_back(script.path);
  auto run = RunCaptured(argv, cwd);
  if (!run.ok()) return run.status();
  // --parsable prints "jobid[;cluster]"; with --wait a failed task makes the status non-zero.
  const std::string first = Trim(run->out.substr(0, run->out.find('\n')));
  const std::string id = first.substr(0, first.find(';'));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    return Result<std::string>::Error("sbatch " + script.path + ": " + run->exit.Describe() + ": " + Trim(run->err));
  }
  const Status st = WriteFileAtomically(script.path.substr(0, script.path.rfind('/')) + "/job_id", id + "\n");
  if (!st.ok()) return st;
  return id;
}

}  // namespace skygraph::sweep
