// skygraph_sweep as a user runs it, through each engine: the 2 x 2 grid on
// two short logs by the local pool and by GNU parallel (the same results),
// the jobs file and the parallel command line with --sshlogin passed through,
// the Slurm script (--dry_run), and a real single-node Slurm cluster (munged,
// slurmctld and slurmd started here on localhost with a configuration in a
// temporary folder) running a 4-task array; skipped with a message where
// GNU parallel or the daemons are missing or do not start.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <netinet/in.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test/support/test_data.h"
#include "test/sweep/sweep_fixtures.h"

namespace skygraph::testing {
namespace {

const char kGrid[] = "--grid='robust_scale=0.5,1;window_epochs=5,10' --modes=wls_esf,window";

std::string TwoLogs() {
  return "--logs=open_sky=" + ShortLog("open_sky") + ",busstop=" + ShortLog("busstop_static");
}

// results.csv without the column that depends on the machine (ms_per_epoch).
std::vector<std::vector<std::string>> Deterministic(const std::string& path) {
  auto rows = ReadCsv(path);
  if (rows.empty()) return rows;
  const auto it = std::find(rows[0].begin(), rows[0].end(), "ms_per_epoch");
  EXPECT_NE(it, rows[0].end());
  const size_t column = static_cast<size_t>(it - rows[0].begin());
  for (auto& row : rows) {
    if (row.size() > column) row.erase(row.begin() + static_cast<long>(column));
  }
  return rows;
}

// A command whose status does not matter (cleaning up).
void Quietly(const std::string& command) {
  const int status = std::system(command.c_str());
  static_cast<void>(status);
}

// The path of a program on PATH ("" when none).
std::string PathOf(const std::string& program) {
  const std::string s = Shell("command -v " + program).out;
  return s.substr(0, s.find('\n'));
}

bool Have(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

TEST(SweepEngines, LocalAndParallelGiveTheSameResults) {
  if (!Have("parallel")) GTEST_SKIP() << "GNU parallel not installed (Debian package parallel: scripts/install_deps.sh)";
  const std::string local = FreshDir("engine_local"), parallel = FreshDir("engine_parallel");
  const Exec l = Sweep(TwoLogs() + " " + kGrid + " --engine=local --jobs=2 --out=" + local);
  ASSERT_EQ(l.status, 0) << l.err;
  const Exec p = Sweep(TwoLogs() + " " + kGrid + " --engine=parallel --jobs=2 --quiet --out=" + parallel);
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(p.out, "");  // --quiet
  EXPECT_NE(l.out.find("all logs, mode window (mean rank over the logs)"), std::string::npos) << l.out;
  // Every run went through parallel: its job log has the 8 jobs, all with status 0.
  const std::string joblog = ReadText(parallel + "/parallel.joblog");
  int jobs = 0;
  for (size_t at = joblog.find("--run_one="); at != std::string::npos; at = joblog.find("--run_one=", at + 1)) ++jobs;
  EXPECT_EQ(jobs, 8) << joblog;
  EXPECT_EQ(ReadCsv(parallel + "/jobs.txt").size(), 8u);
  const auto runs = ReadCsvRecords(parallel + "/runs.csv");
  ASSERT_EQ(runs.size(), 8u);
  for (const auto& r : runs) EXPECT_EQ(r.at("status"), "ok") << r.at("id");
  const auto a = Deterministic(local + "/results.csv"), b = Deterministic(parallel + "/results.csv");
  ASSERT_EQ(a.size(), 17u);  // header + 8 runs x 2 modes
  EXPECT_EQ(a, b);
  EXPECT_EQ(ReadText(local + "/ranking.csv"), ReadText(parallel + "/ranking.csv"));
  // Resumed through parallel: nothing left to do.
  const Exec again = Sweep(TwoLogs() + " " + kGrid + " --engine=parallel --quiet --out=" + parallel);
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find("8 done before, 0 to run"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("0 jobs in"), std::string::npos) << again.err;
}

TEST(SweepEngines, ParallelJobsFileAndPassThroughOptions) {
  const std::string out = FreshDir("engine_parallel_dry");
  std::ofstream(out + "/hosts") << "2/node1\n2/node2\n";
  const Exec e = Sweep(TwoLogs() + " " + kGrid + " --engine=parallel --dry_run --jobs=3 --sshlogin=4/node1,: --slf=" +
                       out + "/hosts --parallel_args='--retries 2' --out=" + out + "/sweep");
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.err.find("'parallel' '--will-cite' '--jobs' '3' '--joblog' '" + out + "/sweep/parallel.joblog' "
                       "'--sshlogin' '4/node1,:' '--slf' '" + out + "/hosts' '--retries' '2' < '" + out +
                       "/sweep/jobs.txt'"),
            std::string::npos)
      << e.err;
  const std::string jobs = ReadText(out + "/sweep/jobs.txt");
  EXPECT_NE(jobs.find("'" + BinDir() + "/skygraph_sweep' --run_one='" + out +
                      "/sweep/runs/open_sky-robust_scale_0.5-window_epochs_5'\n"),
            std::string::npos)
      << jobs;
  EXPECT_FALSE(PathExists(out + "/sweep/runs/open_sky-robust_scale_0.5-window_epochs_5/summary.json"));
  EXPECT_EQ(Sweep(TwoLogs() + " --engine=parallel --slf=/nonexistent --out=" + out + "/x").status, 2);
}

TEST(SweepEngines, SlurmScriptOneTaskPerPendingRun) {
  const std::string out = FreshDir("engine_slurm_dry");
  const Exec e = Sweep(TwoLogs() + " " + kGrid + " --engine=slurm --dry_run --slurm_max_parallel=3 --slurm_mem=2G "
                       "--slurm_time=00:20:00 --slurm_partition=short --slurm_extra='--qos=low;--nice=10' --out=" + out);
  ASSERT_EQ(e.status, 0) << e.err;
  const std::string script = ReadText(out + "/slurm/sweep.sbatch");
  for (const std::string& line :
       {std::string("#!/bin/bash\n"), std::string("#SBATCH --array=0-7%3\n"), std::string("#SBATCH --cpus-per-task=1\n"),
        std::string("#SBATCH --mem=2G\n"), std::string("#SBATCH --time=00:20:00\n"),
        std::string("#SBATCH --partition=short\n"), "#SBATCH --output=" + out + "/slurm/%A_%a.out\n",
        std::string("#SBATCH --qos=low\n"), std::string("#SBATCH --nice=10\n"),
        std::string("  'busstop-robust_scale_1-window_epochs_10'\n"),
        "exec '" + BinDir() + "/skygraph_sweep' --run_one='" + out + "/runs'/\"${RUNS[$SLURM_ARRAY_TASK_ID]}\"\n"}) {
    EXPECT_NE(script.find(line), std::string::npos) << line << "\n" << script;
  }
  EXPECT_FALSE(PathExists(out + "/slurm/job_id"));
  // bash reads it.
  EXPECT_EQ(std::system(("bash -n " + out + "/slurm/sweep.sbatch").c_str()), 0);
  EXPECT_EQ(Sweep(TwoLogs() + " --engine=slurm --slurm_extra=qos --dry_run --out=" + out + "/x").status, 2);
}

// A free TCP port on localhost (bound, then released).
int FreePort() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(a);
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0 ||
      getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    close(fd);
    return 0;
  }
  close(fd);
  return ntohs(a.sin_port);
}

// A daemon in the foreground, a child of the test: it gets SIGTERM when the
// test process ends in any way (PR_SET_PDEATHSIG), and the destructor stops it.
class Daemon {
 public:
  Daemon(std::vector<std::string> argv, const std::string& log) {
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      setsid();
      if (freopen(log.c_str(), "a", stdout) == nullptr || freopen(log.c_str(), "a", stderr) == nullptr) _exit(127);
      std::vector<char*> args;
      for (std::string& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
  }
  ~Daemon() { Stop(); }
  bool Running() { return pid_ > 0 && waitpid(pid_, nullptr, WNOHANG) == 0; }
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    for (int i = 0; i < 100 && waitpid(pid_, nullptr, WNOHANG) == 0; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (waitpid(pid_, nullptr, WNOHANG) == 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    pid_ = -1;
  }

 private:
  pid_t pid_ = -1;
};

// munged, slurmctld and slurmd of a one-node cluster "skygraphtest" in a
// temporary folder; stopped (and the folder removed) by the destructor.
class LocalSlurm {
 public:
  LocalSlurm() {
    char tmpl[] = "/tmp/skygraph_slurm_XXXXXX";
    dir_ = mkdtemp(tmpl);
    chmod(dir_.c_str(), 0711);  // munged's socket must be reachable
    conf_ = dir_ + "/slurm.conf";
  }
  ~LocalSlurm() {
    Quietly("SLURM_CONF=" + conf_ + " scancel --quiet --full -u root > /dev/null 2>&1");
    slurmd_.reset();
    slurmctld_.reset();
    munged_.reset();
    Quietly("rm -rf " + dir_);
  }
  // "" when the cluster is up (its node idle), else why not.
  std::string Start() {
    for (const char* p : {"munged", "slurmctld", "slurmd", "sbatch", "sinfo", "scancel"}) {
      if (!Have(p)) return std::string(p) + " not installed (Debian packages slurm-wlm and munge)";
    }
    std::string host = Shell("hostname -s").out;
    host = host.substr(0, host.find('\n'));
    const Exec mem = Shell("awk '/MemTotal/ {print int($2 / 2048)}' /proc/meminfo");
    const int memory_mb = std::max(256, std::min(4096, std::atoi(mem.out.c_str())));
    const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
    if (std::system(("dd if=/dev/urandom of=" + dir_ + "/munge.key bs=1024 count=1 2> /dev/null && chmod 400 " +
                     dir_ + "/munge.key && mkdir -p " + dir_ + "/state " + dir_ + "/spool")
                        .c_str()) != 0) {
      return "cannot write the munge key in " + dir_;
    }
    std::ofstream(conf_) << "ClusterName=skygraphtest\n"
                         << "SlurmctldHost=" << host << "(127.0.0.1)\n"
                         << "SlurmctldPort=" << FreePort() << "\nSlurmdPort=" << FreePort() << "\n"
                         << "SlurmUser=root\nSlurmdUser=root\n"
                         << "AuthType=auth/munge\nCredType=cred/munge\nAuthInfo=socket=" << dir_ << "/munge.socket\n"
                         << "StateSaveLocation=" << dir_ << "/state\nSlurmdSpoolDir=" << dir_ << "/spool\n"
                         << "SlurmctldPidFile=" << dir_ << "/slurmctld.pid\nSlurmdPidFile=" << dir_ << "/slurmd.pid\n"
                         << "SlurmctldLogFile=" << dir_ << "/slurmctld.log\nSlurmdLogFile=" << dir_ << "/slurmd.log\n"
                         << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
                         << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
                         << "SelectType=select/cons_tres\nSelectTypeParameters=CR_CPU\n"
                         << "MpiDefault=none\nSwitchType=switch/none\nReturnToService=2\n"
                         << "SlurmctldTimeout=30\nSlurmdTimeout=30\nInactiveLimit=0\nMinJobAge=300\nKillWait=5\n"
                         << "NodeName=" << host << " NodeAddr=127.0.0.1 CPUs=" << cpus << " RealMemory=" << memory_mb
                         << " State=UNKNOWN\n"
                         << "PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP\n";
    munged_ = std::make_unique<Daemon>(
        std::vector<std::string>{PathOf("munged"), "--foreground", "--force", "--key-file=" + dir_ + "/munge.key",
                                 "--socket=" + dir_ + "/munge.socket", "--pid-file=" + dir_ + "/munged.pid",
                                 "--log-file=" + dir_ + "/munged.log", "--seed-file=" + dir_ + "/munged.seed"},
        dir_ + "/munged.out");
    if (!WaitFor([&] { return PathExists(dir_ + "/munge.socket"); }, 10)) return "munged did not start: " + Logs();
    slurmctld_ = std::make_unique<Daemon>(std::vector<std::string>{PathOf("slurmctld"), "-D", "-f", conf_},
                                          dir_ + "/slurmctld.out");
    slurmd_ = std::make_unique<Daemon>(std::vector<std::string>{PathOf("slurmd"), "-D", "-f", conf_},
                                       dir_ + "/slurmd.out");
    const bool idle = WaitFor(
        [&] {
          const Exec s = Shell("SLURM_CONF=" + conf_ + " sinfo --noheader --format=%t 2> /dev/null");
          return s.status == 0 && s.out.rfind("idle", 0) == 0;
        },
        30);
    if (!idle) return "the node did not become idle within 30 s: " + Logs();
    return "";
  }
  const std::string& conf() const { return conf_; }
  std::string Logs() const {
    std::string out;
    for (const char* f : {"munged.log", "slurmctld.log", "slurmd.log", "slurmctld.out", "slurmd.out"}) {
      const std::string text = ReadText(dir_ + "/" + f);
      out += std::string("\n--- ") + f + ":\n" + text.substr(text.size() > 1500 ? text.size() - 1500 : 0);
    }
    return out;
  }

 private:
  template <typename F>
  static bool WaitFor(F ready, int seconds) {
    for (int i = 0; i < 10 * seconds; ++i) {
      if (ready()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  std::string dir_, conf_;
  std::unique_ptr<Daemon> munged_, slurmctld_, slurmd_;
};

TEST(SweepEngines, SlurmArrayOfFourTasksOnALocalCluster) {
  if (geteuid() != 0) GTEST_SKIP() << "the local Slurm cluster runs its daemons as root (SlurmUser=root)";
  LocalSlurm cluster;
  const std::string why = cluster.Start();
  if (!why.empty()) GTEST_SKIP() << "no local Slurm cluster: " << why;
  const std::string out = FreshDir("engine_slurm");
  const std::string args = "--logs=open_sky=" + ShortLog("open_sky") + ",busstop=" + ShortLog("busstop_static") +
                           " --grid='robust_scale=0.5,1' --modes=wls_esf,window --engine=slurm --slurm_wait "
                           "--slurm_mem=256M --slurm_time=00:10:00 --slurm_max_parallel=2 --quiet --out=" + out;
  // timeout: a cluster that dies under it must not leave sbatch --wait waiting.
  const std::string sweep = "SLURM_CONF=" + cluster.conf() + " timeout 300 " + BinDir() + "/skygraph_sweep ";
  const Exec e = Shell(sweep + args);
  ASSERT_EQ(e.status, 0) << e.err << cluster.Logs();
  EXPECT_NE(ReadText(out + "/slurm/sweep.sbatch").find("#SBATCH --array=0-3%2\n"), std::string::npos);
  const std::string job = ReadText(out + "/slurm/job_id");
  ASSERT_FALSE(job.empty());
  EXPECT_NE(e.err.find("submitted Slurm job " + job.substr(0, job.find('\n'))), std::string::npos) << e.err;
  // Four tasks, each its own run, each with its output file.
  const auto runs = ReadCsvRecords(out + "/runs.csv");
  ASSERT_EQ(runs.size(), 4u);
  for (const auto& r : runs) {
    EXPECT_EQ(r.at("status"), "ok") << r.at("id") << ": " << r.at("error");
    const std::string task = out + "/slurm/" + job.substr(0, job.find('\n')) + "_" + r.at("index") + ".out";
    EXPECT_NE(ReadText(task).find(r.at("id") + ": ok"), std::string::npos) << task << ": " << ReadText(task);
  }
  const auto results = ReadCsvRecords(out + "/results.csv");
  ASSERT_EQ(results.size(), 8u);
  for (const auto& r : results) EXPECT_FALSE(r.at("rms_3d_m").empty());
  // The same runs by the local engine give the same numbers.
  const std::string local = FreshDir("engine_slurm_local");
  const std::string local_args = args.substr(0, args.find("--engine=")) + "--quiet --out=" + local;
  ASSERT_EQ(Sweep(local_args).status, 0);
  const auto a = Deterministic(out + "/results.csv"), b = Deterministic(local + "/results.csv");
  EXPECT_EQ(a, b);
  // Resubmitting a done sweep submits nothing.
  const Exec again = Shell(sweep + args);
  EXPECT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.err.find("every run is done; nothing to submit"), std::string::npos) << again.err;
}

}  // namespace
}  // namespace skygraph::testing
