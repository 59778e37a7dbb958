#include "apps/sweep/runner.h"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <map>

#include <nlohmann/json.hpp>

#include "apps/sweep/csv.h"
#include "apps/sweep/process.h"
#include "core/file_util.h"

namespace skygraph::sweep {
namespace {

using Json = nlohmann::ordered_json;

constexpr int kTailLines = 20;       // of stderr kept in status.json
constexpr size_t kTailChars = 4000;

std::string LastLine(const std::string& text) {
  const size_t nl = text.find_last_of('\n');
  return nl == std::string::npos ? text : text.substr(nl + 1);
}

std::string FormatSeconds(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", s);
  return buffer;
}

// The child that runs skygraph_solve for a run.
ChildSpec SolveChild(const std::string& run_dir, const std::string& base_dir, const std::string& solve_bin) {
  ChildSpec spec;
  spec.argv = {solve_bin, "--flagfile=" + run_dir + "/run.flags"};
  spec.cwd = base_dir;
  spec.stdout_path = run_dir + "/stdout.txt";
  spec.stderr_path = run_dir + "/stderr.txt";
  return spec;
}

// The record of a run that ended.
RunRecord RecordOf(const std::string& run_dir, const ChildExit& e) {
  RunRecord r;
  r.exit_status = e.exited ? e.exit_status : -1;
  r.signal = e.signal;
  r.seconds = e.seconds;
  r.max_rss_kb = e.max_rss_kb;
  r.host = HostName();
  r.stderr_tail = TailOfFile(run_dir + "/stderr.txt", kTailLines, kTailChars);
  if (!e.exited) {
    r.state = RunState::kCrashed;
    r.error = "skygraph_solve " + e.Describe();
  } else if (e.exit_status != 0) {
    r.state = RunState::kFailed;
    const std::string last = LastLine(r.stderr_tail);
    r.error = last.empty() ? "skygraph_solve " + e.Describe() : last;
  } else if (!RunDone(run_dir)) {
    r.state = RunState::kFailed;
    r.error = "skygraph_solve ended with status 0 but wrote no summary.json";
  } else {
    r.state = RunState::kOk;
  }
  return r;
}

struct RunJson {
  std::string base_dir, solve_bin;
};

Result<RunJson> ReadRunJson(const std::string& run_dir) {
  const std::string path = run_dir + "/run.json";
  const Json j = Json::parse(ReadWholeFile(path), nullptr, false);
  if (!j.is_object() || !j.contains("base_dir") || !j.contains("solve_bin") || !j["base_dir"].is_string() ||
      !j["solve_bin"].is_string()) {
    return Result<RunJson>::Error(path + ": missing or not a run description (write the plan with skygraph_sweep)");
  }
  return RunJson{j["base_dir"].get<std::string>(), j["solve_bin"].get<std::string>()};
}

std::string ProgressLine(int done, int total, const std::string& id, const RunRecord& r) {
  std::string line = "[" + std::to_string(done) + "/" + std::to_string(total) + "] " + id + ": " +
                     RunStateName(r.state) + " in " + FormatSeconds(r.seconds) + " s";
  if (r.state != RunState::kOk) line += " (" + r.error + ")";
  return line + "\n";
}

}  // namespace

const char* RunStateName(RunState state) {
  switch (state) {
    case RunState::kPending: return "pending";
    case RunState::kOk: return "ok";
    case RunState::kFailed: return "failed";
    case RunState::kCrashed: return "crashed";
  }
  return "?";
}

namespace {

// What a run's summary.json says. skygraph_solve also writes one when bad
// data stopped it ("status": "failed", "error"); summaries from before that
// key count as done.
struct SummaryState {
  bool exists = false;
  bool failed = false;
  std::string error;
};

SummaryState ReadSummaryState(const std::string& run_dir) {
  SummaryState state;
  const std::string path = run_dir + "/summary.json";
  if (!IsFile(path)) return state;
  state.exists = true;
  const Json j = Json::parse(ReadWholeFile(path), nullptr, false);
  if (j.is_object() && j.value("status", "") == "failed") {
    state.failed = true;
    state.error = j.value("error", "");
  }
  return state;
}

}  // namespace

bool RunDone(const std::string& run_dir) {
  const SummaryState summary = ReadSummaryState(run_dir);
  return summary.exists && !summary.failed;
}

RunRecord ReadRunRecord(const std::string& run_dir) {
  RunRecord r;
  const Json j = Json::parse(ReadWholeFile(run_dir + "/status.json"), nullptr, false);
  if (j.is_object()) {
    const std::string state = j.value("status", "");
    for (RunState s : {RunState::kPending, RunState::kOk, RunState::kFailed, RunState::kCrashed}) {
      if (state == RunStateName(s)) r.state = s;
    }
    r.exit_status = j.value("exit_status", -1);
    r.signal = j.value("signal", 0);
    r.seconds = j.value("seconds", 0.0);
    r.max_rss_kb = j.value("max_rss_kb", 0L);
    r.host = j.value("host", "");
    r.error = j.value("error", "");
    r.stderr_tail = j.value("stderr_tail", "");
  }
  // summary.json is what makes a run done, whatever status.json says (a run
  // finished by hand, or status.json lost).
  const SummaryState summary = ReadSummaryState(run_dir);
  if (summary.exists && !summary.failed) {
    r.state = RunState::kOk;
    r.error.clear();
  } else if (r.state == RunState::kOk) {
    r.state = RunState::kPending;  // its outputs were deleted: it runs again
  }
  if (r.state == RunState::kPending && summary.failed) {  // status.json lost: the summary says why
    r.state = RunState::kFailed;
    r.error = summary.error;
  }
  return r;
}

Status WriteRunRecord(const std::string& run_dir, const RunRecord& r) {
  Json j;
  j["status"] = RunStateName(r.state);
  j["exit_status"] = r.exit_status;
  j["signal"] = r.signal;
  j["seconds"] = r.seconds;
  j["max_rss_kb"] = r.max_rss_kb;
  j["host"] = r.host;
  j["error"] = r.error;
  j["stderr_tail"] = r.stderr_tail;
  // Written beside and renamed: --collect may read it while the run ends.
  return WriteFileAtomically(run_dir + "/status.json", j.dump(2) + "\n");
}

Result<RunRecord> RunOne(const std::string& run_dir_arg, bool* skipped) {
  const std::string run_dir = AbsolutePath(run_dir_arg, CurrentDir());
  *skipped = RunDone(run_dir);
  if (*skipped) return ReadRunRecord(run_dir);
  auto run = ReadRunJson(run_dir);
  if (!run.ok()) return run.status();
  std::remove((run_dir + "/status.json").c_str());
  const double start = MonotonicSeconds();
  auto pid = Spawn(SolveChild(run_dir, run->base_dir, run->solve_bin));
  if (!pid.ok()) return pid.status();
  auto exit = WaitChild(&pid.value());
  if (!exit.ok()) return exit.status();
  exit->seconds = MonotonicSeconds() - start;
  const RunRecord record = RecordOf(run_dir, exit.value());
  const Status st = WriteRunRecord(run_dir, record);
  if (!st.ok()) return st;
  return record;
}

std::string LocalOptions::Validate() const { return jobs < 0 ? "--jobs must be >= 0 (0: one per core)" : ""; }

int EffectiveJobs(int jobs) {
  if (jobs > 0) return jobs;
  const long cores = sysconf(_SC_NPROCESSORS_ONLN);
  return cores > 0 ? static_cast<int>(cores) : 1;
}

Result<SweepCounts> RunLocal(const SweepPlan& plan, const LocalOptions& options, std::ostream* progress) {
  SweepCounts counts;
  counts.runs = static_cast<int>(plan.runs.size());
  std::vector<const Run*> queue;
  for (const Run& r : plan.runs) {
    if (RunDone(plan.RunDir(r))) ++counts.skipped;
    else queue.push_back(&r);
  }
  const int total = static_cast<int>(queue.size());
  const int jobs = EffectiveJobs(options.jobs);
  struct Active {
    const Run* run;
    double start_s;
  };
  std::map<pid_t, Active> active;
  size_t next = 0;
  int done = 0;
  while (next < queue.size() || !active.empty()) {
    while (next < queue.size() && static_cast<int>(active.size()) < jobs) {
      const Run* run = queue[next++];
      const std::string dir = plan.RunDir(*run);
      std::remove((dir + "/status.json").c_str());
      auto pid = Spawn(SolveChild(dir, plan.options.base_dir, plan.options.solve_bin));
      if (!pid.ok()) {
        // No child at all (fork failed): recorded as a failed run.
        RunRecord r;
        r.state = RunState::kFailed;
        r.host = HostName();
        r.error = "cannot start skygraph_solve: " + pid.message();
        const Status st = WriteRunRecord(dir, r);
        if (!st.ok()) return st;
        ++counts.failed;
        *progress << ProgressLine(++done, total, run->id, r) << std::flush;
        continue;
      }
      active[pid.value()] = Active{run, MonotonicSeconds()};
    }
    if (active.empty()) continue;
    pid_t pid = -1;
    auto exit = WaitChild(&pid);
    if (!exit.ok()) return exit.status();
    auto it = active.find(pid);
    if (it == active.end()) continue;  // not one of ours
    exit->seconds = MonotonicSeconds() - it->second.start_s;
    const std::string dir = plan.RunDir(*it->second.run);
    const RunRecord r = RecordOf(dir, exit.value());
    const Status st = WriteRunRecord(dir, r);
    if (!st.ok()) return st;
    (r.state == RunState::kOk ? counts.ok : counts.failed)++;
    *progress << ProgressLine(++done, total, it->second.run->id, r) << std::flush;
    active.erase(it);
  }
  return counts;
}

Status WriteRunsCsv(const SweepPlan& plan) {
  std::vector<std::string> header = {"index", "id", "log", "settings"};
  for (const GridAxis& a : plan.options.grid) header.push_back(a.flag);
  for (const char* h : {"status", "exit_status", "signal", "seconds", "max_rss_mb", "host", "error"}) {
    header.push_back(h);
  }
  std::string text = CsvRow(header);
  for (const Run& run : plan.runs) {
    const RunRecord r = ReadRunRecord(plan.RunDir(run));
    std::vector<std::string> row = {std::to_string(run.index), run.id, plan.options.logs[run.log].name,
                                    run.SettingsText()};
    for (const auto& setting : run.settings) row.push_back(setting.second);
    const bool ran = r.exit_status >= 0 || r.signal != 0;
    char rss[32];
    std::snprintf(rss, sizeof(rss), "%.1f", r.max_rss_kb / 1024.0);
    row.push_back(RunStateName(r.state));
    row.push_back(ran && r.exit_status >= 0 ? std::to_string(r.exit_status) : "");
    row.push_back(r.signal != 0 ? std::to_string(r.signal) : "");
    row.push_back(ran ? FormatSeconds(r.seconds) : "");
    row.push_back(ran ? rss : "");
    row.push_back(r.host);
    row.push_back(r.error);
    text += CsvRow(row);
  }
  return WriteFileAtomically(plan.options.out_dir + "/runs.csv", text);
}

StateCounts CountStates(const SweepPlan& plan) {
  StateCounts c;
  for (const Run& run : plan.runs) {
    switch (ReadRunRecord(plan.RunDir(run)).state) {
      case RunState::kPending: ++c.pending; break;
      case RunState::kOk: ++c.ok; break;
      case RunState::kFailed: ++c.failed; break;
      case RunState::kCrashed: ++c.crashed; break;
    }
  }
  return c;
}

}  // namespace skygraph::sweep
