#include "apps/sweep/sweep_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <set>
#include <tuple>

#include "apps/report/report.h"
#include "apps/report/svg_plot.h"
#include "apps/sweep/process.h"
#include "apps/sweep/runner.h"

namespace skygraph::sweep {
namespace {

using report::HtmlEscape;

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, v);
  return buffer;
}

// A fraction as a percentage, "-" when unknown.
std::string Percent(double fraction) { return std::isfinite(fraction) ? Fixed(100.0 * fraction, 2) + " %" : "-"; }

// The metric as an axis label, with its unit.
std::string MetricLabel(RankMetric m) {
  switch (m) {
    case RankMetric::kMean3d: return "mean 3D error (m)";
    case RankMetric::kRms3d: return "3D RMS error (m)";
    case RankMetric::kP95_3d: return "p95 3D error (m)";
    case RankMetric::kRmsH: return "horizontal RMS error (m)";
  }
  return "?";
}

std::string SettingsOf(const Run& run) {
  return run.settings.empty() ? "(common settings)" : run.SettingsText();
}

// The modes of the rows, in order of first appearance.
std::vector<std::string> Modes(const Collected& collected) {
  std::vector<std::string> modes;
  for (const ResultRow& r : collected.rows) {
    if (!r.mode.empty() && std::find(modes.begin(), modes.end(), r.mode) == modes.end()) modes.push_back(r.mode);
  }
  return modes;
}

// A flag's values as x positions: the numbers themselves when every value is
// one, else 0, 1, 2, ... (categories, labelled with their names).
struct XAxis {
  bool numeric = true;
  std::vector<double> x;  // per value
};

XAxis XOf(const GridAxis& axis) {
  XAxis out;
  for (const std::string& v : axis.values) {
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    if (v.empty() || end != v.c_str() + v.size() || !std::isfinite(d)) out.numeric = false;
    out.x.push_back(d);
  }
  if (!out.numeric) {
    for (size_t i = 0; i < out.x.size(); ++i) out.x[i] = static_cast<double>(i);
  }
  return out;
}

std::string Header(const SweepPlan& plan, const Collected& collected, const Ranking& ranking) {
  const SweepOptions& o = plan.options;
  const StateCounts states = CountStates(plan);
  std::string h = "<h1>Skygraph sweep</h1>\n<p>skygraph_sweep <code>" + HtmlEscape(o.out_dir) + "</code>: " +
                  std::to_string(plan.runs.size()) + " runs over " + std::to_string(o.logs.size()) + " logs.</p>\n";
  h += "<table class=\"kv\" id=\"sweep\">\n";
  h += "<tr><th>runs</th><td>" + std::to_string(plan.runs.size()) + ": " + std::to_string(states.ok) + " done, " +
       std::to_string(states.failed) + " failed, " + std::to_string(states.crashed) + " crashed, " +
       std::to_string(states.pending) + " missing (not run yet or interrupted)</td></tr>\n";
  for (const LogSpec& log : o.logs) {
    h += "<tr><th>log " + HtmlEscape(log.name) + "</th><td><code>" + (log.flag_file ? "--flagfile=" : "--log=") +
         HtmlEscape(log.path) + "</code></td></tr>\n";
  }
  std::string modes;
  for (const std::string& m : Modes(collected)) modes += (modes.empty() ? "" : ", ") + HtmlEscape(m);
  h += "<tr><th>modes</th><td>" + (modes.empty() ? std::string("none reported") : modes) +
       (o.modes.empty() ? "" : " (<code>--modes=" + HtmlEscape(o.modes) + "</code>)") + "</td></tr>\n";
  for (const GridAxis& a : o.grid) {
    std::string values;
    for (const std::string& v : a.values) values += (values.empty() ? "" : ", ") + HtmlEscape(v);
    h += "<tr><th>grid</th><td><code>--" + HtmlEscape(a.flag) + "</code>: " + values + "</td></tr>\n";
  }
  if (o.grid.empty()) h += "<tr><th>grid</th><td>none (one run per log with the common settings)</td></tr>\n";
  for (const std::string& f : o.flagfiles) {
    h += "<tr><th>common flag file</th><td><code>" + HtmlEscape(f) + "</code></td></tr>\n";
  }
  h += "<tr><th>rank metric</th><td><code>" + std::string(RankMetricName(ranking.metric)) + "</code> (" +
       MetricLabel(ranking.metric) + ", lower first)</td></tr>\n</table>\n";
  return h;
}

// The ranking tables: over all logs per mode, then per log and mode, each
// in the order of ranking.csv.
std::string RankingTables(const SweepPlan& plan, const Ranking& ranking, SweepReportCounts* counts) {
  const std::string metric = RankMetricName(ranking.metric);
  // Per (log, mode, settings): the metric, for the columns of the overall tables.
  std::map<std::tuple<std::string, std::string, std::string>, double> per_log;
  for (const RankEntry& e : ranking.entries) {
    if (e.scope != "all") per_log[{e.scope, e.mode, e.run->SettingsText()}] = e.value;
  }
  // The groups (scope, mode) in ranking.csv order, and their entries.
  std::vector<std::pair<std::string, std::string>> groups;
  std::map<std::pair<std::string, std::string>, std::vector<const RankEntry*>> entries;
  for (const RankEntry& e : ranking.entries) {
    const auto g = std::make_pair(e.scope, e.mode);
    if (!entries.count(g)) groups.push_back(g);
    entries[g].push_back(&e);
  }
  const auto open_table = [&](const std::string& scope, const std::string& mode) {
    ++counts->ranking_tables;
    return "<table class=\"numbers ranking\" data-scope=\"" + HtmlEscape(scope) + "\" data-mode=\"" +
           HtmlEscape(mode) + "\">\n";
  };
  const auto row_open = [&](const RankEntry& e) {
    return "<tr class=\"rank\" data-scope=\"" + HtmlEscape(e.scope) + "\" data-mode=\"" + HtmlEscape(e.mode) +
           "\" data-position=\"" + std::to_string(e.position) + "\"><td>" + std::to_string(e.position) +
           "</td><td class=\"name\">" + HtmlEscape(SettingsOf(*e.run)) + "</td>";
  };

  std::string h = "<h2>Ranking over all logs</h2>\n";
  bool any_all = false;
  for (const auto& g : groups) {
    if (g.first != "all") continue;
    any_all = true;
    h += "<h3>mode " + HtmlEscape(g.second) + "</h3>\n" + open_table(g.first, g.second);
    h += "<tr><th>position</th><th>settings</th><th>mean rank</th><th>logs</th><th>availability</th>";
    for (const LogSpec& log : plan.options.logs) {
      h += "<th>" + HtmlEscape(log.name) + " " + metric + "</th>";
    }
    h += "</tr>\n";
    for (const RankEntry* e : entries[g]) {
      h += row_open(*e) + "<td>" + Fixed(e->rank, 3) + "</td><td>" + std::to_string(e->logs) + "</td><td>" +
           Percent(e->availability) + "</td>";
      for (const LogSpec& log : plan.options.logs) {
        const auto it = per_log.find({log.name, e->mode, e->run->SettingsText()});
        h += "<td>" + (it == per_log.end() ? std::string("-") : Fixed(it->second, 4)) + "</td>";
      }
      h += "</tr>\n";
    }
    h += "</table>\n";
  }
  if (!any_all) h += "<p class=\"note\">Nothing ranked: no run has the metric.</p>\n";
  h += "<p class=\"note\">Mean rank: the mean over the logs of the settings' rank on each log (ties share the "
       "mean of their places; a run without the metric shares the last places). The columns per log are its " +
       metric + " (- : failed, missing or no truth).</p>\n";

  h += "<h2>Ranking per log</h2>\n";
  for (const auto& g : groups) {
    if (g.first == "all") continue;
    h += "<h3>log " + HtmlEscape(g.first) + ", mode " + HtmlEscape(g.second) + "</h3>\n" +
         open_table(g.first, g.second);
    h += "<tr><th>position</th><th>settings</th><th>rank</th><th>" + metric + "</th><th>availability</th></tr>\n";
    for (const RankEntry* e : entries[g]) {
      h += row_open(*e) + "<td>" + Fixed(e->rank, 3) + "</td><td>" + Fixed(e->value, 4) + "</td><td>" +
           Percent(e->availability) + "</td></tr>\n";
    }
    h += "</table>\n";
  }
  for (const std::string& u : ranking.unranked) {
    h += "<p class=\"note\">Not ranked: " + HtmlEscape(u) + " (no " + metric + ": no truth?).</p>\n";
  }
  return h;
}

// One chart per swept flag: per (log, mode) the mean of the metric over the
// other settings at each value, a line through the means, and every run's
// value as a light point; then the means as a table.
std::string EffectCharts(const SweepPlan& plan, const Collected& collected, const Ranking& ranking,
                         SweepReportCounts* counts) {
  const SweepOptions& o = plan.options;
  if (o.grid.empty()) return "";
  const std::vector<FlagEffect> effects = FlagEffects(plan, collected, ranking.metric);
  const bool several_modes = Modes(collected).size() > 1;
  const std::string metric = RankMetricName(ranking.metric);
  std::string h = "<h2>The error against each swept flag</h2>\n";
  for (size_t a = 0; a < o.grid.size(); ++a) {
    const GridAxis& axis = o.grid[a];
    const XAxis xs = XOf(axis);
    report::XyChart chart;
    chart.title = MetricLabel(ranking.metric) + " against --" + axis.flag;
    chart.x_label = "--" + axis.flag;
    chart.y_label = MetricLabel(ranking.metric);
    chart.height_px = 340;
    if (xs.numeric) {
      const double lo = *std::min_element(xs.x.begin(), xs.x.end());
      const double hi = *std::max_element(xs.x.begin(), xs.x.end());
      const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(0.5 * std::fabs(lo), 0.5);
      chart.x_min = lo - pad;
      chart.x_max = hi + pad;
    } else {
      for (size_t v = 0; v < axis.values.size(); ++v) chart.x_categories.emplace_back(xs.x[v], axis.values[v]);
      chart.x_min = -0.5;
      chart.x_max = static_cast<double>(axis.values.size()) - 0.5;
    }
    std::vector<report::Series> runs, lines, means;
    std::string table = "<table class=\"numbers effect\" data-flag=\"" + HtmlEscape(axis.flag) +
                        "\">\n<tr><th>log</th><th>mode</th>";
    for (const std::string& v : axis.values) table += "<th>" + HtmlEscape(v) + "</th>";
    table += "</tr>\n";
    size_t k = 0;
    for (const FlagEffect& e : effects) {
      if (e.axis != a) continue;
      const std::string color = report::PaletteColor(k);
      const bool dashed = k >= 10;
      ++k;
      const std::string& log = o.logs[e.log].name;
      const std::string name = several_modes ? log + " " + e.mode : log;
      report::Series points;
      points.style = report::Series::Style::kPoints;
      points.color = color;
      points.width = 3.5;
      points.opacity = 0.4;
      points.svg_class = "run";
      points.data_values = true;
      for (const ResultRow& r : collected.rows) {
        if (r.run->log != e.log || r.mode != e.mode) continue;
        const double y = MetricOf(r, ranking.metric);
        if (!std::isfinite(y)) continue;
        const auto& values = axis.values;
        const size_t v = std::find(values.begin(), values.end(), r.run->settings[a].second) - values.begin();
        if (v >= values.size()) continue;
        points.x.push_back(xs.x[v]);
        points.y.push_back(y);
        points.titles.push_back(r.run->id + " " + e.mode + ": " + Fixed(y, 4));
      }
      runs.push_back(points);
      // The means, joined in x order.
      std::vector<size_t> order(axis.values.size());
      for (size_t v = 0; v < order.size(); ++v) order[v] = v;
      std::stable_sort(order.begin(), order.end(), [&](size_t i, size_t j) { return xs.x[i] < xs.x[j]; });
      report::Series line;
      line.name = name;
      line.color = color;
      line.dashed = dashed;
      line.width = 2.0;
      line.svg_class = "mean-line";
      report::Series mean;
      mean.style = report::Series::Style::kPoints;
      mean.color = color;
      mean.width = 5.0;
      mean.opacity = 1.0;
      mean.svg_class = "mean";
      mean.data_values = true;
      for (const size_t v : order) {
        line.x.push_back(xs.x[v]);
        line.y.push_back(e.mean[v]);
        mean.x.push_back(xs.x[v]);
        mean.y.push_back(e.mean[v]);
        mean.titles.push_back(name + ": --" + axis.flag + "=" + axis.values[v] + ": mean " + Fixed(e.mean[v], 4) +
                              " over " + std::to_string(e.runs[v]) + " runs");
      }
      lines.push_back(line);
      means.push_back(mean);
      table += "<tr><td class=\"name\">" + HtmlEscape(log) + "</td><td class=\"name\">" + HtmlEscape(e.mode) + "</td>";
      for (size_t v = 0; v < axis.values.size(); ++v) {
        table += "<td>" + (e.runs[v] > 0 ? Fixed(e.mean[v], 3) + " (" + std::to_string(e.runs[v]) + ")" : "-") +
                 "</td>";
      }
      table += "</tr>\n";
    }
    table += "</table>\n";
    for (auto* group : {&runs, &lines, &means}) chart.series.insert(chart.series.end(), group->begin(), group->end());
    chart.extra_legend.push_back({"each run (light points)", "#c8c8c8", true, false});
    ++counts->charts;
    h += "<figure class=\"plot\">\n" + report::RenderXyChart(chart) + "<figcaption>" +
         HtmlEscape(MetricLabel(ranking.metric)) + " against <code>--" + HtmlEscape(axis.flag) +
         "</code>: per log" + (several_modes ? " and mode" : "") + ", the mean of " + metric +
         " over the ok runs with each value (the other flags at each of their values), joined by a line; every "
         "run's " + metric + " as a light point. " +
         (xs.numeric ? "The values on a numeric axis." : "The values as evenly spaced categories.") +
         " The means, with the number of runs:</figcaption>\n</figure>\n" + table;
  }
  return h;
}

std::string FailedRuns(const Collected& collected, const SweepPlan& plan, SweepReportCounts* counts) {
  std::string rows;
  std::set<const Run*> seen;
  for (const ResultRow& r : collected.rows) {
    if (r.state == RunState::kOk || seen.count(r.run)) continue;
    seen.insert(r.run);
    ++counts->failed_rows;
    rows += "<tr class=\"failed\"><td class=\"name\">" + HtmlEscape(r.run->id) + "</td><td class=\"name\">" +
            HtmlEscape(plan.options.logs[r.run->log].name) + "</td><td class=\"name\">" +
            HtmlEscape(SettingsOf(*r.run)) + "</td><td class=\"name\">" + RunStateName(r.state) +
            "</td><td class=\"name\">" + HtmlEscape(r.error) + "</td></tr>\n";
  }
  std::string h = "<h2>Failed and missing runs</h2>\n";
  if (rows.empty()) return h + "<p class=\"note\">None: every run is done.</p>\n";
  h += "<table class=\"numbers failed\">\n<tr><th>run</th><th>log</th><th>settings</th><th>status</th>"
       "<th>error</th></tr>\n" + rows + "</table>\n";
  h += "<p class=\"note\">Their output: <code>runs/&lt;run&gt;/stderr.txt</code>; running the sweep again runs "
       "them (and only them).</p>\n";
  for (const std::string& w : collected.warnings) h += "<p class=\"note\">Warning: " + HtmlEscape(w) + "</p>\n";
  return h;
}

}  // namespace

std::string RenderSweepReport(const SweepPlan& plan, const Collected& collected, const Ranking& ranking,
                              SweepReportCounts* counts) {
  SweepReportCounts local;
  if (counts == nullptr) counts = &local;
  *counts = SweepReportCounts();
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Skygraph sweep: " +
                  HtmlEscape(plan.options.out_dir) + "</title>\n<style>" + report::PageCss() +
                  "h3{font-size:15px;margin:14px 0 4px}</style>\n</head>\n<body>\n";
  h += Header(plan, collected, ranking);
  h += RankingTables(plan, ranking, counts);
  h += EffectCharts(plan, collected, ranking, counts);
  h += FailedRuns(collected, plan, counts);
  h += "<p class=\"note\">The numbers: <code>results.csv</code> (every run and mode), <code>ranking.csv</code>, "
       "<code>ranking.txt</code>, <code>runs.csv</code> beside this page (docs/sweep.md).</p>\n";
  h += "</body>\n</html>\n";
  return h;
}

Status WriteSweepReport(const SweepPlan& plan, const Collected& collected, const Ranking& ranking,
                        SweepReportCounts* counts) {
  return WriteFileAtomically(plan.options.out_dir + "/report.html",
                             RenderSweepReport(plan, collected, ranking, counts));
}

}  // namespace skygraph::sweep
