// A sweep's plan (docs/sweep.md): the logs x the grid of skygraph_solve
// settings expanded into runs, each one skygraph_solve with its own flag file
// under OUT/runs/<id>/, the run list in OUT/runs.csv and the whole plan in
// OUT/sweep.json (what --run_one, the engines and --collect read back).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/status.h"

namespace skygraph::sweep {

// One log of the sweep: a log directory (docs/log_format.md, given to the
// runs as --log) or a flag file of skygraph_solve inputs (given as
// --flagfile: a RINEX pair such as config/hk_tst_ublox.flags).
struct LogSpec {
  std::string name;         // label of its rows in runs.csv and results.csv, part of the run ids
  std::string path;         // absolute
  bool flag_file = false;   // true: --flagfile=path; false: --log=path
};

// One swept flag and its values, in the order given.
struct GridAxis {
  std::string flag;                 // a skygraph_solve flag, without "--"
  std::vector<std::string> values;  // as given
};

// "flag=v1,v2,...;flag=..." (values split at '|' instead when a group has
// one: "systems=G|G,C"). A flag given twice, a value given twice, a group
// without '=' or without values is an error naming the group.
Result<std::vector<GridAxis>> ParseGrid(const std::string& text);

// A log entry of --logs or a line of --log_list: PATH or NAME=PATH; PATH a
// directory or a file ending in ".flags", relative to base_dir; the name
// defaults to the directory's name or the file's name without ".flags".
Result<LogSpec> ParseLogEntry(const std::string& entry, const std::string& base_dir);
// --log_list: one entry a line; blank lines and '#' comments skipped; errors name file:line.
Result<std::vector<LogSpec>> ReadLogList(const std::string& path, const std::string& base_dir);

// skygraph_solve's flags (ours, not glog's or gflags' own) and their gflags
// types ("bool", "int32", "double", "string", ...), read from its --helpxml.
class SolveFlags {
 public:
  static Result<SolveFlags> Query(const std::string& solve_bin);
  static SolveFlags FromHelpXml(const std::string& xml);
  bool Has(const std::string& name) const { return types_.count(name) > 0; }
  size_t size() const { return types_.size(); }
  // "" when --name=value would be accepted by gflags, else why not:
  // "unknown skygraph_solve flag --robust_scal (did you mean --robust_scale?)",
  // "--window_epochs=ten: expected an integer (int32)".
  std::string Check(const std::string& name, const std::string& value) const;

 private:
  std::map<std::string, std::string> types_;
};

// One flag line of a gflags flag file.
struct FlagLine {
  std::string file;  // as opened
  int line = 0;
  std::string name;  // without "--"
  std::string value; // "" for a bare --name
};
// The flag lines of a flag file in the order gflags applies them, nested
// --flagfile files followed in place (relative paths against base_dir, as
// skygraph_solve started there reads them); the --flagfile lines themselves
// are not listed. A file that cannot be read (or nests itself) is an error
// naming the file:line that refers to it.
Result<std::vector<FlagLine>> ReadFlagFile(const std::string& path, const std::string& base_dir);

// What the sweep runs and how.
struct SweepOptions {
  std::vector<LogSpec> logs;               // at least one; names unique
  std::vector<GridAxis> grid;              // empty: one run per log with the common settings
  std::vector<std::string> flagfiles;      // absolute: settings common to every run (before the grid)
  std::string modes;                       // --modes of every run ("": the log's, the flag files' or the default)
  std::string out_dir;                     // absolute: the sweep's directory
  std::string base_dir;                    // absolute: working directory of every run (relative paths in flag files)
  std::string solve_bin;                   // absolute: the skygraph_solve that runs
  std::string Validate() const;            // "" when valid (structure only; flags: ValidateFlags)
};

// The grid's and the flag files' flags against skygraph_solve's: unknown
// names, values of the wrong type, flags the sweep sets itself (--out,
// --quiet) or takes from --logs (--log, --obs, --nav), a log flag file
// without inputs. "" when valid.
std::string ValidateFlags(const SweepOptions& options, const SolveFlags& flags);

struct Run {
  int index = 0;                // position in runs.csv (0-based), the Slurm array index of a full sweep
  std::string id;               // directory name under OUT/runs/: <log>[-<flag>_<value>]...
  int log = 0;                  // into SweepPlan::options.logs
  std::vector<std::pair<std::string, std::string>> settings;  // grid flag -> value, in grid order
  std::string SettingsText() const;  // "robust_scale=0.3;window_epochs=5" ("" without a grid)
};

struct SweepPlan {
  SweepOptions options;
  std::vector<Run> runs;  // logs outer, then the grid's combinations (its first axis slowest)
  std::string RunDir(const Run& run) const { return options.out_dir + "/runs/" + run.id; }
  // The run's flag file: the log, the common flag files, --modes, the
  // run's settings, --out=its directory, --quiet (later flags win).
  std::string RunFlagFile(const Run& run) const;
};

SweepPlan Expand(const SweepOptions& options);

// Writes OUT/sweep.json and every run's run.flags and run.json (OUT/runs.csv:
// WriteRunsCsv, apps/sweep/runner.h). A run directory whose run.flags differs (another sweep's run of the same
// id: other common settings or modes) is an error naming it.
Status WritePlan(const SweepPlan& plan);
// The plan of a sweep directory (its sweep.json).
Result<SweepPlan> ReadPlan(const std::string& out_dir);

}  // namespace skygraph::sweep
