#include "apps/sweep/collect.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "apps/sweep/csv.h"
#include "apps/sweep/process.h"
#include "core/file_util.h"

namespace skygraph::sweep {
namespace {

using Json = nlohmann::ordered_json;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double Number(const Json& j, std::initializer_list<const char*> path) {
  const Json* at = &j;
  for (const char* key : path) {
    if (!at->is_object() || !at->contains(key)) return kNaN;
    at = &(*at)[key];
  }
  return at->is_number() ? at->get<double>() : kNaN;
}

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

// The modes a run was asked for: the grid's --modes value, else the sweep's --modes.
std::vector<std::string> PlannedModes(const SweepPlan& plan, const Run& run) {
  for (const auto& [flag, value] : run.settings) {
    if (flag == "modes") return SplitList(value, ',');
  }
  return SplitList(plan.options.modes, ',');
}

ResultRow EmptyRow(const Run& run, const std::string& mode, RunState state, const std::string& error) {
  ResultRow r;
  r.run = &run;
  r.mode = mode;
  r.state = state;
  r.error = error;
  r.availability = r.mean_3d_m = r.rms_3d_m = r.p95_3d_m = r.rms_h_m = kNaN;
  r.nlos_precision = r.nlos_recall = r.ms_per_epoch = kNaN;
  return r;
}

// The run's value of each grid flag, in grid order.
std::vector<std::string> GridColumns(const Run& run) {
  std::vector<std::string> out;
  for (const auto& s : run.settings) out.push_back(s.second);
  return out;
}

}  // namespace

const char* RankMetricName(RankMetric m) {
  switch (m) {
    case RankMetric::kMean3d: return "mean_3d_m";
    case RankMetric::kRms3d: return "rms_3d_m";
    case RankMetric::kP95_3d: return "p95_3d_m";
    case RankMetric::kRmsH: return "rms_h_m";
  }
  return "?";
}

bool ParseRankMetric(const std::string& text, RankMetric* m) {
  for (RankMetric c : {RankMetric::kMean3d, RankMetric::kRms3d, RankMetric::kP95_3d, RankMetric::kRmsH}) {
    if (text == RankMetricName(c)) {
      *m = c;
      return true;
    }
  }
  return false;
}

double MetricOf(const ResultRow& row, RankMetric m) {
  if (row.state != RunState::kOk) return kNaN;
  switch (m) {
    case RankMetric::kMean3d: return row.mean_3d_m;
    case RankMetric::kRms3d: return row.rms_3d_m;
    case RankMetric::kP95_3d: return row.p95_3d_m;
    case RankMetric::kRmsH: return row.rms_h_m;
  }
  return kNaN;
}

Collected CollectResults(const SweepPlan& plan) {
  Collected c;
  for (const Run& run : plan.runs) {
    const std::string dir = plan.RunDir(run);
    const RunRecord record = ReadRunRecord(dir);
    if (record.state != RunState::kOk) {
      const std::vector<std::string> modes = PlannedModes(plan, run);
      const std::string error = record.state == RunState::kPending ? "not run yet" : record.error;
      if (modes.empty()) c.rows.push_back(EmptyRow(run, "", record.state, error));
      for (const std::string& m : modes) c.rows.push_back(EmptyRow(run, m, record.state, error));
      continue;
    }
    const std::string path = dir + "/summary.json";
    const Json j = Json::parse(ReadWholeFile(path), nullptr, false);
    if (!j.is_object() || !j.contains("modes") || !j["modes"].is_object()) {
      c.warnings.push_back(path + ": not a skygraph_solve summary (unreadable JSON or no \"modes\")");
      c.rows.push_back(EmptyRow(run, "", RunState::kFailed, path + ": unreadable"));
      continue;
    }
    const double precision = Number(j, {"nlos", "precision"}), recall = Number(j, {"nlos", "recall"});
    for (const auto& [mode, m] : j["modes"].items()) {
      ResultRow r = EmptyRow(run, mode, RunState::kOk, "");
      const double epochs = Number(m, {"epochs"});
      r.epochs = std::isfinite(epochs) ? static_cast<int>(epochs) : 0;
      r.availability = Number(m, {"availability"});
      const double truth_epochs = Number(m, {"truth_epochs"});
      r.truth_epochs = std::isfinite(truth_epochs) ? static_cast<int>(truth_epochs) : 0;
      r.mean_3d_m = Number(m, {"error_3d_m", "mean"});
      r.rms_3d_m = Number(m, {"error_3d_m", "rms"});
      r.p95_3d_m = Number(m, {"error_3d_m", "p95"});
      r.rms_h_m = Number(m, {"error_h_m", "rms"});
      r.nlos_precision = precision;
      r.nlos_recall = recall;
      const double time_s = Number(m, {"solver_time_s"});
      r.ms_per_epoch = r.epochs > 0 ? 1e3 * time_s / r.epochs : kNaN;
      c.rows.push_back(r);
    }
  }
  return c;
}

Status WriteResultsCsv(const SweepPlan& plan, const Collected& collected) {
  std::vector<std::string> header = {"run_id", "log", "settings"};
  for (const GridAxis& a : plan.options.grid) header.push_back(a.flag);
  for (const char* h : {"mode", "status", "epochs", "availability", "truth_epochs", "mean_3d_m", "rms_3d_m", "p95_3d_m",
                        "rms_h_m", "nlos_precision", "nlos_recall", "ms_per_epoch", "error"}) {
    header.push_back(h);
  }
  std::string text = CsvRow(header);
  for (const ResultRow& r : collected.rows) {
    std::vector<std::string> row = {r.run->id, plan.options.logs[r.run->log].name, r.run->SettingsText()};
    for (const std::string& v : GridColumns(*r.run)) row.push_back(v);
    const bool ok = r.state == RunState::kOk;
    row.push_back(r.mode);
    row.push_back(RunStateName(r.state));
    row.push_back(ok ? std::to_string(r.epochs) : "");
    row.push_back(Fixed(r.availability, 6));
    row.push_back(ok ? std::to_string(r.truth_epochs) : "");
    for (double v : {r.mean_3d_m, r.rms_3d_m, r.p95_3d_m, r.rms_h_m}) row.push_back(Fixed(v, 4));
    for (double v : {r.nlos_precision, r.nlos_recall}) row.push_back(Fixed(v, 6));
    row.push_back(Fixed(r.ms_per_epoch, 4));
    row.push_back(r.error);
    text += CsvRow(row);
  }
  return WriteFileAtomically(plan.options.out_dir + "/results.csv", text);
}

Ranking RankSettings(const SweepPlan& plan, const Collected& collected, RankMetric metric) {
  Ranking ranking;
  ranking.metric = metric;
  // The groups (log, mode) in order of first appearance.
  std::vector<std::pair<int, std::string>> groups;
  for (const ResultRow& r : collected.rows) {
    if (r.mode.empty()) continue;
    const std::pair<int, std::string> g(r.run->log, r.mode);
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  // Over all logs: per mode and settings, the ranks it got.
  struct Overall {
    const Run* run = nullptr;
    double rank_sum = 0.0, availability_sum = 0.0;
    int logs = 0;
  };
  std::map<std::string, std::map<std::string, Overall>> overall;  // mode -> settings -> ranks
  std::vector<std::string> mode_order;
  for (const auto& [log, mode] : groups) {
    std::vector<const ResultRow*> rows;
    // Runs of the log without a row for this mode (failed before writing
    // anything) take part with no value: they rank last.
    std::set<const Run*> seen;
    for (const ResultRow& r : collected.rows) {
      if (r.run->log == log && r.mode == mode) rows.push_back(&r), seen.insert(r.run);
    }
    for (const ResultRow& r : collected.rows) {
      if (r.run->log == log && r.mode.empty() && !seen.count(r.run)) rows.push_back(&r), seen.insert(r.run);
    }
    const auto value = [&](const ResultRow* r) { return MetricOf(*r, metric); };
    if (std::none_of(rows.begin(), rows.end(), [&](const ResultRow* r) { return std::isfinite(value(r)); })) {
      ranking.unranked.push_back(plan.options.logs[log].name + "/" + mode);
      continue;
    }
    std::stable_sort(rows.begin(), rows.end(), [&](const ResultRow* a, const ResultRow* b) {
      const double va = value(a), vb = value(b);
      if (std::isfinite(va) != std::isfinite(vb)) return std::isfinite(va);
      return std::isfinite(va) && va < vb;
    });
    // Fractional ranks: equal values (and every run without a value) share
    // the mean of their places.
    for (size_t i = 0; i < rows.size();) {
      size_t j = i + 1;
      const double vi = value(rows[i]);
      while (j < rows.size() && (std::isfinite(vi) ? value(rows[j]) == vi : !std::isfinite(value(rows[j])))) ++j;
      const double rank = 0.5 * static_cast<double>(i + 1 + j);
      for (size_t k = i; k < j; ++k) {
        RankEntry e;
        e.scope = plan.options.logs[log].name;
        e.mode = mode;
        e.position = static_cast<int>(k + 1);
        e.run = rows[k]->run;
        e.rank = rank;
        e.value = value(rows[k]);
        e.availability = rows[k]->availability;
        ranking.entries.push_back(e);
        if (std::find(mode_order.begin(), mode_order.end(), mode) == mode_order.end()) mode_order.push_back(mode);
        Overall& o = overall[mode][rows[k]->run->SettingsText()];
        if (o.run == nullptr) o.run = rows[k]->run;
        o.rank_sum += rank;
        o.availability_sum += std::isfinite(rows[k]->availability) ? rows[k]->availability : 0.0;
        ++o.logs;
      }
      i = j;
    }
  }
  for (const std::string& mode : mode_order) {
    std::vector<RankEntry> all;
    for (const auto& [settings, o] : overall[mode]) {
      RankEntry e;
      e.scope = "all";
      e.mode = mode;
      e.run = o.run;
      e.rank = o.rank_sum / o.logs;
      e.value = kNaN;
      e.availability = o.availability_sum / o.logs;
      e.logs = o.logs;
      all.push_back(e);
    }
    // Best mean rank first; among equal ones the settings ranked on more logs, then plan order.
    std::stable_sort(all.begin(), all.end(), [](const RankEntry& a, const RankEntry& b) {
      if (a.rank != b.rank) return a.rank < b.rank;
      if (a.logs != b.logs) return a.logs > b.logs;
      return a.run->index < b.run->index;
    });
    for (size_t i = 0; i < all.size(); ++i) all[i].position = static_cast<int>(i + 1);
    ranking.entries.insert(ranking.entries.end(), all.begin(), all.end());
  }
  return ranking;
}

std::vector<FlagEffect> FlagEffects(const SweepPlan& plan, const Collected& collected, RankMetric metric) {
  std::vector<std::pair<int, std::string>> groups;
  for (const ResultRow& r : collected.rows) {
    const std::pair<int, std::string> g(r.run->log, r.mode);
    if (!r.mode.empty() && std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  std::vector<FlagEffect> effects;
  for (const auto& [log, mode] : groups) {
    for (size_t a = 0; a < plan.options.grid.size(); ++a) {
      FlagEffect e;
      e.log = log;
      e.mode = mode;
      e.axis = a;
      for (const std::string& v : plan.options.grid[a].values) {
        double sum = 0.0;
        int n = 0;
        for (const ResultRow& r : collected.rows) {
          if (r.run->log != log || r.mode != mode || r.run->settings[a].second != v) continue;
          const double x = MetricOf(r, metric);
          if (std::isfinite(x)) sum += x, ++n;
        }
        e.mean.push_back(n > 0 ? sum / n : kNaN);
        e.runs.push_back(n);
      }
      effects.push_back(e);
    }
  }
  return effects;
}

Status WriteRanking(const SweepPlan& plan, const Collected& collected, const Ranking& ranking) {
  const std::string metric = RankMetricName(ranking.metric);
  std::vector<std::string> header = {"scope", "mode", "position", "settings"};
  for (const GridAxis& a : plan.options.grid) header.push_back(a.flag);
  for (const std::string& h : {std::string("rank"), metric, std::string("availability"), std::string("logs")}) {
    header.push_back(h);
  }
  std::string csv = CsvRow(header);
  for (const RankEntry& e : ranking.entries) {
    std::vector<std::string> row = {e.scope, e.mode, std::to_string(e.position), e.run->SettingsText()};
    for (const std::string& v : GridColumns(*e.run)) row.push_back(v);
    row.push_back(Fixed(e.rank, 3));
    row.push_back(Fixed(e.value, 4));
    row.push_back(Fixed(e.availability, 6));
    row.push_back(e.scope == "all" ? std::to_string(e.logs) : "");
    csv += CsvRow(row);
  }
  Status st = WriteFileAtomically(plan.options.out_dir + "/ranking.csv", csv);
  if (!st.ok()) return st;

  // The text tables.
  const StateCounts states = CountStates(plan);
  std::string txt = "skygraph_sweep " + plan.options.out_dir + ": " + std::to_string(plan.runs.size()) + " runs (" +
                    std::to_string(states.ok) + " ok, " + std::to_string(states.failed) + " failed, " +
                    std::to_string(states.crashed) + " crashed, " + std::to_string(states.pending) +
                    " pending); settings ranked by " + metric + " (lower first)\n";
  char line[512];
  std::string scope, mode;
  for (const RankEntry& e : ranking.entries) {
    if (e.scope != scope || e.mode != mode) {
      scope = e.scope;
      mode = e.mode;
      if (scope == "all") {
        txt += "\nall logs, mode " + mode + " (mean rank over the logs)\n";
        std::snprintf(line, sizeof(line), "%4s %9s %4s %8s  %s\n", "pos", "mean_rank", "logs", "avail_%", "settings");
      } else {
        txt += "\nlog " + scope + ", mode " + mode + "\n";
        std::snprintf(line, sizeof(line), "%4s %6s %10s %8s  %s\n", "pos", "rank", metric.c_str(), "avail_%",
                      "settings");
      }
      txt += line;
    }
    const std::string settings = e.run->settings.empty() ? "(common settings)" : e.run->SettingsText();
    const std::string avail = Fixed(100.0 * e.availability, 2);
    if (scope == "all") {
      std::snprintf(line, sizeof(line), "%4d %9.3f %4d %8s  %s\n", e.position, e.rank, e.logs, avail.c_str(),
                    settings.c_str());
    } else {
      const std::string v = std::isfinite(e.value) ? Fixed(e.value, 3) : "-";
      std::snprintf(line, sizeof(line), "%4d %6.1f %10s %8s  %s\n", e.position, e.rank, v.c_str(), avail.c_str(),
                    settings.c_str());
    }
    txt += line;
  }
  for (const std::string& g : ranking.unranked) txt += "\nnot ranked: " + g + " (no " + metric + ": no truth?)\n";

  // Each swept flag: the metric's mean over the other settings, per value.
  if (plan.options.grid.size() >= 1) {
    txt += "\neffect of each swept flag: mean " + metric + " over the runs with that value (ok runs)\n";
    for (const FlagEffect& e : FlagEffects(plan, collected, ranking.metric)) {
      const GridAxis& axis = plan.options.grid[e.axis];
      std::string cells;
      for (size_t v = 0; v < axis.values.size(); ++v) {
        cells += "  " + axis.values[v] + ": " +
                 (e.runs[v] > 0 ? Fixed(e.mean[v], 3) + " (" + std::to_string(e.runs[v]) + ")" : "-");
      }
      txt += "  " + plan.options.logs[e.log].name + " " + e.mode + " --" + axis.flag + cells + "\n";
    }
  }
  for (const std::string& w : collected.warnings) txt += "\nwarning: " + w + "\n";
  return WriteFileAtomically(plan.options.out_dir + "/ranking.txt", txt);
}

}  // namespace skygraph::sweep
