#include "apps/sweep/sweep_plan.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/sweep/process.h"
#include "core/file_util.h"

namespace skygraph::sweep {
namespace {

using Json = nlohmann::ordered_json;

// Flags the sweep sets in every run, and the inputs it takes from --logs.
const std::set<std::string> kSetBySweep = {"out", "quiet"};
const std::set<std::string> kLogInputs = {"log", "obs", "nav"};

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string BaseName(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// A file or directory name made of [A-Za-z0-9._+-] (anything else '_').
std::string Slug(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '+' || c == '-';
    out += keep ? c : '_';
  }
  return out;
}

Status ReadFlagFileInto(const std::string& path, const std::string& base_dir, const std::string& referrer,
                        std::vector<std::string>* open_files, std::vector<FlagLine>* out) {
  const std::string absolute = AbsolutePath(path, base_dir);
  if (std::find(open_files->begin(), open_files->end(), absolute) != open_files->end()) {
    return Status::Error(referrer + "--flagfile=" + path + " includes itself");
  }
  std::ifstream in(absolute);
  if (!in) return Status::Error(referrer + path + ": cannot read the flag file");
  open_files->push_back(absolute);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string text = Trim(line);
    // gflags: a flag line starts with '-'; '#' comments and blank lines are
    // skipped (other lines name the programs the following flags are for:
    // skygraph_solve's files have none).
    if (text.empty() || text[0] != '-') continue;
    const std::string flag = text.substr(text.rfind("--", 0) == 0 ? 2 : 1);
    const size_t eq = flag.find('=');
    FlagLine f{path, number, eq == std::string::npos ? flag : flag.substr(0, eq),
               eq == std::string::npos ? "" : flag.substr(eq + 1)};
    if (f.name == "flagfile") {
      const std::string here = path + ":" + std::to_string(number) + ": ";
      for (const std::string& nested : SplitList(f.value, ',')) {
        const Status st = ReadFlagFileInto(nested, base_dir, here, open_files, out);
        if (!st.ok()) return st;
      }
      continue;
    }
    out->push_back(std::move(f));
  }
  open_files->pop_back();
  return Status::Ok();
}

}  // namespace

Result<std::vector<GridAxis>> ParseGrid(const std::string& text) {
  std::vector<GridAxis> grid;
  int group = 0;
  for (const std::string& raw : SplitFields(text, ';')) {
    ++group;
    const std::string g = Trim(raw);
    if (g.empty()) {
      if (group == 1 && Trim(text).empty()) break;
      return Result<std::vector<GridAxis>>::Error("--grid: group " + std::to_string(group) +
                                                  " is empty (groups are flag=v1,v2,... joined by ';')");
    }
    const auto where = [&] { return "--grid: group " + std::to_string(group) + " '" + g + "': "; };
    const size_t eq = g.find('=');
    if (eq == std::string::npos) return Result<std::vector<GridAxis>>::Error(where() + "expected flag=v1,v2,...");
    GridAxis axis;
    axis.flag = Trim(g.substr(0, eq));
    if (axis.flag.rfind("--", 0) == 0) axis.flag = axis.flag.substr(2);
    if (axis.flag.empty()) return Result<std::vector<GridAxis>>::Error(where() + "no flag name before '='");
    const std::string values = g.substr(eq + 1);
    const char sep = values.find('|') != std::string::npos ? '|' : ',';
    for (const std::string& v : SplitFields(values, sep)) {
      if (v.empty()) return Result<std::vector<GridAxis>>::Error(where() + "an empty value");
      if (std::find(axis.values.begin(), axis.values.end(), v) != axis.values.end()) {
        return Result<std::vector<GridAxis>>::Error(where() + "the value '" + v + "' is given twice");
      }
      axis.values.push_back(v);
    }
    for (const GridAxis& other : grid) {
      if (other.flag == axis.flag) {
        return Result<std::vector<GridAxis>>::Error(where() + "--" + axis.flag + " is already swept");
      }
    }
    grid.push_back(std::move(axis));
  }
  return grid;
}

Result<LogSpec> ParseLogEntry(const std::string& entry, const std::string& base_dir) {
  const std::string e = Trim(entry);
  LogSpec log;
  std::string path = e;
  const size_t eq = e.find('=');
  if (eq != std::string::npos && e.find('/') > eq) {  // NAME=PATH (a '/' before '=' belongs to a path)
    log.name = Trim(e.substr(0, eq));
    path = Trim(e.substr(eq + 1));
    if (log.name.empty()) return Result<LogSpec>::Error("'" + e + "': no name before '='");
  }
  if (path.empty()) return Result<LogSpec>::Error("'" + e + "': no path");
  log.path = AbsolutePath(path, base_dir);
  if (IsDir(log.path)) {
    log.flag_file = false;
  } else if (IsFile(log.path) && EndsWith(log.path, ".flags")) {
    log.flag_file = true;
  } else if (IsFile(log.path)) {
    return Result<LogSpec>::Error(path + ": neither a log directory nor a skygraph_solve flag file (*.flags)");
  } else {
    return Result<LogSpec>::Error(path + ": no such log directory or flag file");
  }
  if (log.name.empty()) {
    log.name = BaseName(log.path);
    if (log.flag_file) log.name = log.name.substr(0, log.name.size() - std::string(".flags").size());
  }
  return log;
}

Result<std::vector<LogSpec>> ReadLogList(const std::string& path, const std::string& base_dir) {
  std::ifstream in(path);
  if (!in) return Result<std::vector<LogSpec>>::Error(path + ": cannot read the log list");
  std::vector<LogSpec> logs;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string text = Trim(line);
    if (text.empty() || text[0] == '#') continue;
    auto log = ParseLogEntry(text, base_dir);
    if (!log.ok()) return Result<std::vector<LogSpec>>::Error(path + ":" + std::to_string(number) + ": " + log.message());
    logs.push_back(log.value());
  }
  return logs;
}

SolveFlags SolveFlags::FromHelpXml(const std::string& xml) {
  SolveFlags flags;
  // gflags' --helpxml: <flag><file>F</file><name>N</name>...<type>T</type></flag>;
  // ours are listed under "skygraph: <group title>" (apps/flags/flag_group.h).
  static const std::regex kFlag("<flag><file>skygraph: [^<]*</file><name>([^<]*)</name>.*?<type>([^<]*)</type></flag>");
  for (std::sregex_iterator it(xml.begin(), xml.end(), kFlag), end; it != end; ++it) {
    flags.types_[(*it)[1]] = (*it)[2];
  }
  return flags;
}

Result<SolveFlags> SolveFlags::Query(const std::string& solve_bin) {
  auto run = RunCaptured({solve_bin, "--helpxml"});
  if (!run.ok()) return Result<SolveFlags>::Error(solve_bin + ": " + run.message());
  if (!run->exit.exited || run->exit.exit_status != 0) {
    return Result<SolveFlags>::Error(solve_bin + " --helpxml: " + run->exit.Describe() + ": " + Trim(run->err));
  }
  SolveFlags flags = FromHelpXml(run->out);
  if (flags.size() == 0) return Result<SolveFlags>::Error(solve_bin + " --helpxml lists no skygraph flags");
  return flags;
}

std::string SolveFlags::Check(const std::string& name, const std::string& value) const {
  auto it = types_.find(name);
  if (it == types_.end() && name.rfind("no", 0) == 0) {  // gflags' --noflag for a bool
    auto b = types_.find(name.substr(2));
    if (b != types_.end() && b->second == "bool") return value.empty() ? "" : "--" + name + " takes no value";
  }
  if (it == types_.end()) {
    std::string best;
    size_t best_distance = std::max<size_t>(2, name.size() / 3) + 1;
    for (const auto& [known, type] : types_) {
      const size_t d = EditDistance(name, known);
      if (d < best_distance) best_distance = d, best = known;
    }
    return "unknown skygraph_solve flag --" + name + (best.empty() ? "" : " (did you mean --" + best + "?)");
  }
  const std::string& type = it->second;
  const std::string named = "--" + name + "=" + value + ": ";
  if (type == "bool") {
    static const std::set<std::string> kBool = {"", "true", "false", "t", "f", "1", "0", "yes", "no", "y", "n"};
    return kBool.count(Lower(value)) ? "" : named + "expected true or false (bool)";
  }
  if (type == "string") return "";
  if (value.empty()) return named + "expected a value (" + type + ")";
  errno = 0;
  char* end = nullptr;
  if (type == "double") {
    std::strtod(value.c_str(), &end);
    return *end == '\0' && errno == 0 ? "" : named + "expected a number (double)";
  }
  const bool is_unsigned = type[0] == 'u';
  const long long v = std::strtoll(value.c_str(), &end, 10);
  const bool in_range = type == "int32" ? v >= INT32_MIN && v <= INT32_MAX
                        : type == "uint32" ? v >= 0 && v <= static_cast<long long>(UINT32_MAX)
                                           : !is_unsigned || v >= 0;
  return *end == '\0' && errno == 0 && in_range ? "" : named + "expected an integer (" + type + ")";
}

Result<std::vector<FlagLine>> ReadFlagFile(const std::string& path, const std::string& base_dir) {
  std::vector<FlagLine> lines;
  std::vector<std::string> open_files;
  const Status st = ReadFlagFileInto(path, base_dir, "", &open_files, &lines);
  if (!st.ok()) return st;
  return lines;
}

std::string SweepOptions::Validate() const {
  if (logs.empty()) return "no logs: give --logs=DIR1,DIR2,... or --log_list=FILE";
  std::set<std::string> names;
  for (const LogSpec& l : logs) {
    if (!names.insert(l.name).second) {
      return "two logs are named '" + l.name + "' (" + l.path + "): name them with NAME=PATH";
    }
  }
  if (out_dir.empty()) return "no --out=DIR for the sweep";
  if (base_dir.empty() || base_dir[0] != '/') return "the runs' working directory must be an absolute path";
  if (solve_bin.empty()) return "no skygraph_solve to run";
  for (const GridAxis& a : grid) {
    if (a.values.empty()) return "--grid: --" + a.flag + " has no values";
  }
  return "";
}

std::string ValidateFlags(const SweepOptions& options, const SolveFlags& flags) {
  for (const GridAxis& a : options.grid) {
    if (kSetBySweep.count(a.flag)) return "--grid: --" + a.flag + " is set by the sweep (each run writes OUT/runs/ID)";
    if (kLogInputs.count(a.flag)) return "--grid: --" + a.flag + " is an input: give the logs with --logs or --log_list";
    if (a.flag == "modes" && !options.modes.empty()) return "--grid sweeps --modes: do not give --modes as well";
    for (const std::string& v : a.values) {
      const std::string bad = flags.Check(a.flag, v);
      if (!bad.empty()) return "--grid: " + bad;
    }
  }
  if (!options.modes.empty()) {
    const std::string bad = flags.Check("modes", options.modes);
    if (!bad.empty()) return "--modes: " + bad;
  }
  const auto check_file = [&](const std::string& path, bool common) -> std::string {
    auto lines = ReadFlagFile(path, options.base_dir);
    if (!lines.ok()) return lines.message();
    bool log = false, obs = false, nav = false;
    for (const FlagLine& f : lines.value()) {
      const std::string where = f.file + ":" + std::to_string(f.line) + ": ";
      const std::string bad = flags.Check(f.name, f.value);
      if (!bad.empty()) return where + bad;
      if (common && (kSetBySweep.count(f.name) || kLogInputs.count(f.name))) {
        return where + "--" + f.name + " in a flag file common to every run (the sweep sets --out and --quiet, "
                       "the inputs come from --logs)";
      }
      log |= f.name == "log" && !f.value.empty();
      obs |= f.name == "obs" && !f.value.empty();
      nav |= f.name == "nav" && !f.value.empty();
    }
    if (!common && !log && !(obs && nav)) return path + ": a log flag file must give --log or --obs and --nav";
    return "";
  };
  for (const std::string& f : options.flagfiles) {
    const std::string bad = check_file(f, true);
    if (!bad.empty()) return "--flagfile: " + bad;
  }
  for (const LogSpec& l : options.logs) {
    if (!l.flag_file) continue;
    const std::string bad = check_file(l.path, false);
    if (!bad.empty()) return "log " + l.name + ": " + bad;
  }
  return "";
}

std::string Run::SettingsText() const {
  std::string out;
  for (const auto& [flag, value] : settings) out += (out.empty() ? "" : ";") + flag + "=" + value;
  return out;
}

std::string SweepPlan::RunFlagFile(const Run& run) const {
  const LogSpec& log = options.logs[run.log];
  std::string out = "# skygraph_sweep run " + run.id + ": log " + log.name +
                    (run.settings.empty() ? "" : ", " + run.SettingsText()) + "\n";
  out += (log.flag_file ? "--flagfile=" : "--log=") + log.path + "\n";
  for (const std::string& f : options.flagfiles) out += "--flagfile=" + f + "\n";
  if (!options.modes.empty()) out += "--modes=" + options.modes + "\n";
  for (const auto& [flag, value] : run.settings) out += "--" + flag + "=" + value + "\n";
  out += "--out=" + RunDir(run) + "\n--quiet=true\n";
  return out;
}

SweepPlan Expand(const SweepOptions& options) {
  SweepPlan plan;
  plan.options = options;
  size_t combinations = 1;
  for (const GridAxis& a : options.grid) combinations *= a.values.size();
  std::set<std::string> ids;
  for (size_t l = 0; l < options.logs.size(); ++l) {
    for (size_t c = 0; c < combinations; ++c) {
      Run run;
      run.index = static_cast<int>(plan.runs.size());
      run.log = static_cast<int>(l);
      // Mixed radix, the first axis the slowest.
      size_t rest = c, stride = combinations;
      std::string id = Slug(options.logs[l].name);
      for (const GridAxis& a : options.grid) {
        stride /= a.values.size();
        const std::string& value = a.values[rest / stride];
        rest %= stride;
        run.settings.emplace_back(a.flag, value);
        id += "-" + Slug(a.flag) + "_" + Slug(value);
      }
      // Two values that differ only in characters a name cannot hold.
      if (!ids.insert(id).second) {
        id += "-" + std::to_string(run.index);
        ids.insert(id);
      }
      run.id = id;
      plan.runs.push_back(std::move(run));
    }
  }
  return plan;
}

Status WritePlan(const SweepPlan& plan) {
  const SweepOptions& o = plan.options;
  if (!MakeDirs(o.out_dir + "/runs")) return Status::Error(o.out_dir + "/runs: cannot create the directory");
  Json sweep;
  sweep["out_dir"] = o.out_dir;
  sweep["base_dir"] = o.base_dir;
  sweep["solve_bin"] = o.solve_bin;
  sweep["modes"] = o.modes;
  sweep["flagfiles"] = o.flagfiles;
  sweep["logs"] = Json::array();
  for (const LogSpec& l : o.logs) sweep["logs"].push_back({{"name", l.name}, {"path", l.path}, {"flag_file", l.flag_file}});
  sweep["grid"] = Json::array();
  for (const GridAxis& a : o.grid) sweep["grid"].push_back({{"flag", a.flag}, {"values", a.values}});
  sweep["runs"] = Json::array();
  for (const Run& r : plan.runs) sweep["runs"].push_back({{"index", r.index}, {"id", r.id}, {"log", r.log}});
  for (const Run& r : plan.runs) {
    const std::string dir = plan.RunDir(r);
    const std::string flags = plan.RunFlagFile(r);
    if (IsFile(dir + "/run.flags") && ReadWholeFile(dir + "/run.flags") != flags) {
      return Status::Error(dir + "/run.flags: this run directory holds another sweep's run (other common flag files, "
                                 "modes or log path): use another --out or delete the directory");
    }
    if (!MakeDirs(dir)) return Status::Error(dir + ": cannot create the directory");
    Status st = WriteFileAtomically(dir + "/run.flags", flags);
    if (!st.ok()) return st;
    Json run;
    run["id"] = r.id;
    run["index"] = r.index;
    run["log"] = o.logs[r.log].name;
    run["settings"] = r.SettingsText();
    run["base_dir"] = o.base_dir;
    run["solve_bin"] = o.solve_bin;
    st = WriteFileAtomically(dir + "/run.json", run.dump(2) + "\n");
    if (!st.ok()) return st;
  }
  return WriteFileAtomically(o.out_dir + "/sweep.json", sweep.dump(2) + "\n");
}

Result<SweepPlan> ReadPlan(const std::string& out_dir) {
  const std::string path = out_dir + "/sweep.json";
  if (!IsFile(path)) return Result<SweepPlan>::Error(path + ": no such file (not a sweep directory?)");
  Json j = Json::parse(ReadWholeFile(path), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return Result<SweepPlan>::Error(path + ": not valid JSON");
  try {
    SweepOptions o;
    o.out_dir = j.at("out_dir").get<std::string>();
    o.base_dir = j.at("base_dir").get<std::string>();
    o.solve_bin = j.at("solve_bin").get<std::string>();
    o.modes = j.at("modes").get<std::string>();
    o.flagfiles = j.at("flagfiles").get<std::vector<std::string>>();
    for (const Json& l : j.at("logs")) {
      o.logs.push_back({l.at("name").get<std::string>(), l.at("path").get<std::string>(), l.at("flag_file").get<bool>()});
    }
    for (const Json& a : j.at("grid")) {
      o.grid.push_back({a.at("flag").get<std::string>(), a.at("values").get<std::vector<std::string>>()});
    }
    const std::string invalid = o.Validate();
    if (!invalid.empty()) return Result<SweepPlan>::Error(path + ": " + invalid);
    SweepPlan plan = Expand(o);
    // The plan is re-expanded from its definition; the stored run list must agree.
    const Json& runs = j.at("runs");
    bool same = runs.size() == plan.runs.size();
    for (size_t i = 0; same && i < plan.runs.size(); ++i) same = runs[i].at("id").get<std::string>() == plan.runs[i].id;
    if (!same) return Result<SweepPlan>::Error(path + ": its run list does not match its logs and grid");
    // Read where it is now (a sweep directory copied elsewhere is collected there).
    plan.options.out_dir = AbsolutePath(out_dir, CurrentDir());
    return plan;
  } catch (const Json::exception& e) {
    return Result<SweepPlan>::Error(path + ": " + e.what());
  }
}

}  // namespace skygraph::sweep
