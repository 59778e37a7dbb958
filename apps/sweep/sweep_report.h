// OUT/report.html of a sweep (docs/sweep.md, "Report"), written by every
// --collect: one self-contained page (inline CSS and SVG, nothing fetched)
// in the style of a run's report.html (apps/report), with the sweep (runs
// and their states, logs, modes, the grid, the rank metric), the ranking
// over all logs per mode and per log and mode (the numbers of ranking.csv),
// per swept flag a chart of the rank metric against the flag's values (the
// mean of FlagEffects per log and mode, and every run as a light point), and
// the runs that failed or are missing.
#pragma once

#include <string>

#include "apps/sweep/collect.h"
#include "apps/sweep/sweep_plan.h"
#include "core/status.h"

namespace skygraph::sweep {

// What the page shows, counted (the tests check the HTML against it).
struct SweepReportCounts {
  int ranking_tables = 0;  // <table class="numbers ranking">: per mode over all logs, per log and mode
  int charts = 0;          // <svg class="chart">: one per swept flag
  int failed_rows = 0;     // rows of the table of failed, crashed and missing runs
};

std::string RenderSweepReport(const SweepPlan& plan, const Collected& collected, const Ranking& ranking,
                              SweepReportCounts* counts = nullptr);
// RenderSweepReport written to OUT/report.html.
Status WriteSweepReport(const SweepPlan& plan, const Collected& collected, const Ranking& ranking,
                        SweepReportCounts* counts = nullptr);

}  // namespace skygraph::sweep
