// skygraph_sweep --collect=OUT (docs/sweep.md): every run's summary.json
// (docs/skygraph_solve.md) merged into OUT/results.csv, one row per run and
// mode, and the settings ranked per log and over all logs (mean rank) into
// OUT/ranking.csv and OUT/ranking.txt.
#pragma once

#include <string>
#include <vector>

#include "apps/sweep/runner.h"
#include "apps/sweep/sweep_plan.h"
#include "core/status.h"

namespace skygraph::sweep {

// One mode of one run. Numbers are NaN where summary.json has none (no
// truth: no errors; no blocked.csv: no NLOS scores; a failed run: nothing).
struct ResultRow {
  const Run* run = nullptr;
  std::string mode;          // "" for a run that never said which modes it had
  RunState state = RunState::kPending;
  std::string error;         // of a run that is not ok
  int epochs = 0;            // modes.<mode>.epochs
  double availability = 0.0;  // modes.<mode>.availability, fraction
  int truth_epochs = 0;
  double mean_3d_m = 0.0, rms_3d_m = 0.0, p95_3d_m = 0.0, rms_h_m = 0.0;  // error_3d_m / error_h_m
  double nlos_precision = 0.0, nlos_recall = 0.0;                        // nlos.*
  double ms_per_epoch = 0.0;  // modes.<mode>.solver_time_s / epochs, milliseconds
};

// The column a ranking sorts by (lower is better).
enum class RankMetric { kMean3d, kRms3d, kP95_3d, kRmsH };
const char* RankMetricName(RankMetric m);  // its results.csv column: mean_3d_m, rms_3d_m, p95_3d_m, rms_h_m
bool ParseRankMetric(const std::string& text, RankMetric* m);
double MetricOf(const ResultRow& row, RankMetric m);

struct CollectOptions {
  RankMetric rank_by = RankMetric::kRms3d;  // what the settings are ranked by
};

struct Collected {
  std::vector<ResultRow> rows;        // runs in plan order, modes in summary.json order
  std::vector<std::string> warnings;  // unreadable summary.json files (their runs are rows with state failed)
};
Collected CollectResults(const SweepPlan& plan);

// OUT/results.csv: run_id,log,settings,<one column per grid flag>,mode,status,
// epochs,availability,truth_epochs,mean_3d_m,rms_3d_m,p95_3d_m,rms_h_m,
// nlos_precision,nlos_recall,ms_per_epoch (empty where NaN), error.
Status WriteResultsCsv(const SweepPlan& plan, const Collected& collected);

// One ranked setting.
struct RankEntry {
  std::string scope;     // a log's name, or "all"
  std::string mode;
  int position = 0;      // 1: best
  const Run* run = nullptr;  // per log: the run; over all logs: a run with these settings (for the columns)
  double rank = 0.0;     // per log: its rank (ties share the mean of their places; runs without the metric
                         // share the last places); over all logs: the mean of its ranks
  double value = 0.0;    // per log: the metric; over all logs: NaN
  double availability = 0.0;  // per log: its availability; over all logs: the mean
  int logs = 0;          // over all logs: how many logs ranked it
};
struct Ranking {
  RankMetric metric = RankMetric::kRms3d;
  std::vector<RankEntry> entries;      // per (log, mode) in plan order, then "all" per mode
  std::vector<std::string> unranked;   // "log/mode" groups without the metric (no truth)
};
Ranking RankSettings(const SweepPlan& plan, const Collected& collected, RankMetric metric);

// The error against one swept flag on one log and mode: per value of the
// flag (grid order), the metric's mean over the ok runs with that value (the
// other flags at each of their values), and how many runs that mean is of.
struct FlagEffect {
  int log = 0;              // into plan.options.logs
  std::string mode;
  size_t axis = 0;          // into plan.options.grid
  std::vector<double> mean;  // per value of the flag; NaN where no ok run has the metric
  std::vector<int> runs;     // per value: the runs of the mean
};
// Per (log, mode) in order of first appearance in collected.rows, then per
// grid axis. What ranking.txt prints and the sweep report plots.
std::vector<FlagEffect> FlagEffects(const SweepPlan& plan, const Collected& collected, RankMetric metric);

// OUT/ranking.csv: scope,mode,position,settings,<grid flags>,rank,<metric>,
// availability,logs. OUT/ranking.txt: the same as tables, and per swept flag
// the metric's mean over the other settings for each of its values.
Status WriteRanking(const SweepPlan& plan, const Collected& collected, const Ranking& ranking);

}  // namespace skygraph::sweep
