#include "apps/report/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "apps/report/svg_plot.h"
#include "core/constants.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/gps_time.h"
#include "core/line_reader.h"
#include "core/solution_io.h"
#include "perception/scan_io.h"

namespace skygraph::report {
namespace {

using Json = nlohmann::ordered_json;  // keeps the modes in the order of the file
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Mode k: colour k mod 10, dashed from the eleventh mode on.
const char* const kPalette[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                "#8c564b", "#e377c2", "#17becf", "#bcbd22", "#7f7f7f"};

std::string Esc(const std::string& text) { return HtmlEscape(text); }

std::string Fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

// A CSV file with a header row: cells by column name.
class Csv {
 public:
  static Result<Csv> Read(const std::string& path) {
    auto reader = LineReader::Open(path);
    if (!reader.ok()) return reader.status();
    Csv csv;
    csv.path_ = path;
    std::string line;
    if (!reader.value()->Next(&line)) return Result<Csv>::Error(path + ":1: empty file, expected a header row");
    const std::vector<std::string> names = SplitFields(line, ',');
    for (size_t i = 0; i < names.size(); ++i) csv.columns_[names[i]] = i;
    while (reader.value()->Next(&line)) {
      if (line.empty()) continue;
      csv.rows_.push_back(SplitFields(line, ','));
      csv.lines_.push_back(reader.value()->line_number());
    }
    if (!reader.value()->error().empty()) return Result<Csv>::Error(reader.value()->error());
    return csv;
  }
  // Every named column must exist (an error naming the file and the column otherwise).
  Status Require(const std::vector<std::string>& names) const {
    for (const std::string& n : names) {
      if (!columns_.count(n)) return Status::Error(path_ + ":1: no column '" + n + "'");
    }
    return Status::Ok();
  }
  size_t size() const { return rows_.size(); }
  bool Has(const std::string& name) const { return columns_.count(name) > 0; }
  const std::string& Text(size_t row, const std::string& name) const {
    static const std::string kEmpty;
    const auto it = columns_.find(name);
    if (it == columns_.end() || it->second >= rows_[row].size()) return kEmpty;
    return rows_[row][it->second];
  }
  // NaN when empty or absent; *bad set when present but not a number.
  double Number(size_t row, const std::string& name, std::string* bad = nullptr) const {
    const std::string& t = Text(row, name);
    if (t.empty()) return kNaN;
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0') {
      if (bad && bad->empty()) *bad = path_ + ":" + std::to_string(lines_[row]) + ": column " + name + ": '" + t + "' is not a number";
      return kNaN;
    }
    return v;
  }

 private:
  std::string path_;
  std::map<std::string, size_t> columns_;
  std::vector<std::vector<std::string>> rows_;
  std::vector<int> lines_;
};

double Seconds(int week, double tow) { return week * kSecondsPerWeek + tow; }

struct EpochRow {
  double t_s = 0.0;  // GPS seconds since the GPS epoch
  bool usable = false;
  double used = kNaN, hdop = kNaN;
  double e3d = kNaN, eh = kNaN, ev = kNaN, ee = kNaN, en = kNaN;
  double lat_deg = kNaN, lon_deg = kNaN, height_m = kNaN;
  double cee = kNaN, cen = kNaN, cnn = kNaN;
};

struct Mode {
  std::string name;
  std::string csv_path;
  std::string dir;  // where its nlos.csv would be
  std::vector<EpochRow> rows;
  Json nlos;        // {precision, recall} or null
};

Result<std::vector<EpochRow>> ReadEpochCsv(const std::string& path) {
  using R = Result<std::vector<EpochRow>>;
  auto csv = Csv::Read(path);
  if (!csv.ok()) return csv.status();
  const Status st = csv->Require({"gps_week", "gps_tow_s", "usable", "num_used", "hdop", "lat_deg", "lon_deg",
                                  "height_m", "error_3d_m", "error_h_m", "error_v_m"});
  if (!st.ok()) return st;
  std::vector<EpochRow> rows;
  std::string bad;
  for (size_t i = 0; i < csv->size(); ++i) {
    EpochRow r;
    r.t_s = Seconds(static_cast<int>(csv->Number(i, "gps_week", &bad)), csv->Number(i, "gps_tow_s", &bad));
    r.usable = csv->Text(i, "usable") == "1";
    r.used = csv->Number(i, "num_used", &bad);
    r.hdop = r.usable ? csv->Number(i, "hdop", &bad) : kNaN;
    r.e3d = csv->Number(i, "error_3d_m", &bad);
    r.eh = csv->Number(i, "error_h_m", &bad);
    r.ev = csv->Number(i, "error_v_m", &bad);
    r.ee = csv->Number(i, "error_e_m", &bad);
    r.en = csv->Number(i, "error_n_m", &bad);
    if (r.usable) {
      r.lat_deg = csv->Number(i, "lat_deg", &bad);
      r.lon_deg = csv->Number(i, "lon_deg", &bad);
      r.height_m = csv->Number(i, "height_m", &bad);
    }
    r.cee = csv->Number(i, "cov_ee_m2", &bad);
    r.cen = csv->Number(i, "cov_en_m2", &bad);
    r.cnn = csv->Number(i, "cov_nn_m2", &bad);
    if (!bad.empty()) return R::Error(bad);
    if (!std::isfinite(r.t_s)) return R::Error(path + ": row " + std::to_string(i + 2) + ": no time");
    rows.push_back(r);
  }
  return rows;
}

// Table II of one mode, from its epoch CSV (the definitions of summary.json).
struct TableRow {
  int epochs = 0, solved = 0, with_error = 0;
  ErrorStats e3d;
  double rms_h = kNaN, rms_v = kNaN, pct15 = kNaN, pct30 = kNaN, pct40 = kNaN;
};
TableRow TableOf(const std::vector<EpochRow>& rows) {
  TableRow t;
  std::vector<double> e3d;
  double sh = 0, sv = 0;
  int n15 = 0, n30 = 0, n40 = 0;
  for (const EpochRow& r : rows) {
    ++t.epochs;
    t.solved += r.usable;
    if (!r.usable || !std::isfinite(r.e3d)) continue;
    e3d.push_back(r.e3d);
    sh += r.eh * r.eh;
    sv += r.ev * r.ev;
    n15 += r.e3d < 15.0;
    n30 += r.e3d < 30.0;
    n40 += r.e3d > 40.0;
  }
  t.with_error = static_cast<int>(e3d.size());
  if (t.with_error > 0) {
    const double n = t.with_error;
    t.rms_h = std::sqrt(sh / n);
    t.rms_v = std::sqrt(sv / n);
    t.pct15 = 100.0 * n15 / n;
    t.pct30 = 100.0 * n30 / n;
    t.pct40 = 100.0 * n40 / n;
  }
  t.e3d = ComputeErrorStats(std::move(e3d));
  return t;
}

// The epochs (GPS seconds) with at least one "nlos" row in an nlos.csv.
Result<std::set<double>> MarkedEpochs(const std::string& path) {
  std::set<double> out;
  if (!IsFile(path)) return out;
  auto csv = Csv::Read(path);
  if (!csv.ok()) return csv.status();
  const Status st = csv->Require({"gps_week", "gps_tow_s", "state"});
  if (!st.ok()) return st;
  for (size_t i = 0; i < csv->size(); ++i) {
    if (csv->Text(i, "state") != "nlos") continue;
    out.insert(std::round(Seconds(static_cast<int>(csv->Number(i, "gps_week")), csv->Number(i, "gps_tow_s")) * 1000.0) /
               1000.0);
  }
  return out;
}

// Consecutive marked epochs as shaded intervals (each epoch +-half the step), in run time.
std::vector<std::pair<double, double>> Spans(const std::set<double>& epochs, double t0, double step_s) {
  std::vector<std::pair<double, double>> spans;
  for (const double t : epochs) {
    const double a = t - t0 - 0.5 * step_s, b = t - t0 + 0.5 * step_s;
    if (!spans.empty() && a <= spans.back().second + 1e-6) spans.back().second = b;
    else spans.emplace_back(a, b);
  }
  return spans;
}

std::string JsonText(const Json& j) {
  if (j.is_string()) return j.get<std::string>();
  if (j.is_null()) return "";
  return j.dump();
}

// The run: its modes, where their files are, the settings.
struct Run {
  std::string dir;
  std::string program;  // skygraph_solve or skygraph_experiment
  Json summary, experiment;
  std::vector<Mode> modes;
  std::string flags_path, flags_text;
  std::string log_dir;  // "" unknown
};

Result<Json> ReadJson(const std::string& path) {
  const std::string text = ReadWholeFile(path);
  if (text.empty()) return Result<Json>::Error(path + ": missing or empty");
  try {
    return Json::parse(text);
  } catch (const std::exception& e) {
    return Result<Json>::Error(path + ": not JSON: " + e.what());
  }
}

Result<Run> ReadRun(const std::string& dir) {
  using R = Result<Run>;
  Run run;
  run.dir = dir;
  auto summary = ReadJson(dir + "/summary.json");
  if (!summary.ok()) return R::Error(summary.message() + " (a run directory of skygraph_solve or skygraph_experiment)");
  run.summary = summary.value();
  if (!run.summary.contains("modes") || !run.summary["modes"].is_object()) {
    return R::Error(dir + "/summary.json: no \"modes\" object");
  }
  const Json settings = run.summary.value("settings", Json::object());
  if (IsFile(dir + "/experiment.json")) {
    auto experiment = ReadJson(dir + "/experiment.json");
    if (!experiment.ok()) return experiment.status();
    run.experiment = experiment.value();
    run.program = "skygraph_experiment";
    run.log_dir = JsonText(run.experiment.value("log", Json()));
    if (!IsDir(run.log_dir) && IsDir(dir + "/log")) run.log_dir = dir + "/log";
    for (const Json& row : run.experiment.value("rows", Json::array())) {
      Mode m;
      m.name = row.value("mode", "");
      const std::string csv = row.value("csv", m.name + ".csv");
      m.csv_path = dir + "/" + csv;
      const size_t slash = csv.find_last_of('/');
      m.dir = slash == std::string::npos ? dir : dir + "/" + csv.substr(0, slash);
      if (row.contains("nlos")) m.nlos = row["nlos"];
      run.modes.push_back(m);
    }
  } else {
    run.program = "skygraph_solve";
    const Json io = settings.value("skygraph_solve", Json::object());
    run.log_dir = JsonText(io.value("log", Json()));
    const bool scored = run.summary.contains("nlos");
    for (const auto& [name, m] : run.summary["modes"].items()) {
      Mode mode{name, dir + "/" + name + ".csv", dir, {}, Json()};
      // The marks are the run's: the NLOS-excluding modes (*_ne) are the ones they change.
      if (scored && name.find("_ne") != std::string::npos) mode.nlos = run.summary["nlos"];
      run.modes.push_back(mode);
    }
  }
  for (Mode& m : run.modes) {
    auto rows = ReadEpochCsv(m.csv_path);
    if (!rows.ok()) return rows.status();
    m.rows = std::move(rows.value());
  }
  run.flags_path = dir + "/" + run.program + ".flags";
  run.flags_text = ReadWholeFile(run.flags_path);
  return run;
}

// One figure: a caption and its charts.
std::string Figure(const std::string& caption, const std::string& body) {
  return "<figure class=\"plot\">\n" + body + "<figcaption>" + caption + "</figcaption>\n</figure>\n";
}

// ----- the sections -----

std::string TableII(const Run& run, ReportCounts* counts) {
  std::string h =
      "<h2>Table II: positioning results per mode</h2>\n<table class=\"numbers\">\n<tr><th>mode</th><th>epochs</th>"
      "<th>availability</th><th>mean 3D (m)</th><th>std 3D (m)</th><th>RMS 3D (m)</th><th>p95 3D (m)</th>"
      "<th>RMS horizontal (m)</th><th>RMS vertical (m)</th><th>&lt; 15 m</th><th>&lt; 30 m</th><th>&gt; 40 m</th>"
      "<th>NLOS precision</th><th>NLOS recall</th></tr>\n";
  bool any_error = false;
  for (const Mode& m : run.modes) {
    const TableRow t = TableOf(m.rows);
    any_error |= t.with_error > 0;
    std::string prec = "", rec = "";
    if (m.nlos.is_object()) {
      prec = Fmt("%.3f", m.nlos.value("precision", kNaN));
      rec = Fmt("%.3f", m.nlos.value("recall", kNaN));
    }
    h += "<tr><td class=\"name\">" + Esc(m.name) + "</td><td>" + std::to_string(t.epochs) + "</td><td>" +
         Fmt("%.1f %%", t.epochs ? 100.0 * t.solved / t.epochs : kNaN) + "</td><td>" +
         Fmt("%.2f", t.with_error ? t.e3d.mean : kNaN) + "</td><td>" + Fmt("%.2f", t.with_error ? t.e3d.std : kNaN) +
         "</td><td>" + Fmt("%.2f", t.with_error ? t.e3d.rms : kNaN) + "</td><td>" +
         Fmt("%.2f", t.with_error ? t.e3d.p95 : kNaN) + "</td><td>" + Fmt("%.2f", t.rms_h) + "</td><td>" +
         Fmt("%.2f", t.rms_v) + "</td><td>" + Fmt("%.1f %%", t.pct15) + "</td><td>" + Fmt("%.1f %%", t.pct30) +
         "</td><td>" + Fmt("%.1f %%", t.pct40) + "</td><td>" + prec + "</td><td>" + rec + "</td></tr>\n";
    ++counts->modes;
  }
  h += "</table>\n<p class=\"note\">Errors over the usable epochs the truth covers (p95 by linear interpolation); "
       "availability over every epoch read. NLOS precision and recall of the LiDAR marks against the log's "
       "<code>blocked.csv</code>, on the modes that exclude the marked satellites.";
  if (!any_error) h += " No truth: no errors.";
  return h + "</p>\n";
}

std::string TableIII(const Run& run, ReportCounts* counts) {
  const std::string path = run.dir + "/exclusion.csv";
  if (!IsFile(path)) return "";
  auto csv = Csv::Read(path);
  if (!csv.ok() || !csv->Require({"excluded", "mean_3d_m"}).ok()) return "<p class=\"note\">" + Esc(path) + ": unreadable</p>\n";
  std::string h =
      "<h2>Table III: wls_esf with satellites excluded</h2>\n<table class=\"numbers\">\n<tr><th>excluded</th>"
      "<th>availability</th><th>mean 3D (m)</th><th>std 3D (m)</th><th>RMS 3D (m)</th><th>p95 3D (m)</th>"
      "<th>&lt; 15 m</th><th>&lt; 30 m</th><th>&gt; 40 m</th></tr>\n";
  for (size_t i = 0; i < csv->size(); ++i) {
    h += "<tr><td class=\"name\">" + Esc(csv->Text(i, "excluded")) + "</td><td>" +
         Fmt("%.1f %%", 100.0 * csv->Number(i, "availability")) + "</td><td>" + Fmt("%.2f", csv->Number(i, "mean_3d_m")) +
         "</td><td>" + Fmt("%.2f", csv->Number(i, "std_3d_m")) + "</td><td>" + Fmt("%.2f", csv->Number(i, "rms_3d_m")) +
         "</td><td>" + Fmt("%.2f", csv->Number(i, "p95_3d_m")) + "</td><td>" +
         Fmt("%.1f %%", csv->Number(i, "pct_below_15m")) + "</td><td>" + Fmt("%.1f %%", csv->Number(i, "pct_below_30m")) +
         "</td><td>" + Fmt("%.1f %%", csv->Number(i, "pct_above_40m")) + "</td></tr>\n";
    ++counts->table3_rows;
  }
  return h + "</table>\n<p class=\"note\">Each row: <code>wls_esf</code> over the whole log with the satellite(s) "
             "excluded at every epoch (<code>skygraph_experiment --exclusion_sweep</code>, "
             "<code>exclusion.csv</code>); <code>lidar:</code> the satellites the LiDAR marked NLOS at any epoch, "
             "together. Sorted by the mean 3D error.</p>\n";
}

// Fig. 6 of one mode: satellites used, HDOP, errors; LiDAR-marked epochs shaded.
std::string Fig6(const Mode& m, double t0, double step_s, const std::set<double>& marked, const std::string& color,
                 ReportCounts* counts) {
  std::vector<double> t, used, hdop, e3d, eh, ev;
  for (const EpochRow& r : m.rows) {
    t.push_back(r.t_s - t0);
    used.push_back(r.used);
    hdop.push_back(r.hdop);
    e3d.push_back(r.usable ? r.e3d : kNaN);
    eh.push_back(r.usable ? r.eh : kNaN);
    ev.push_back(r.usable ? r.ev : kNaN);
  }
  const auto spans = Spans(marked, t0, step_s);
  const std::string shade = marked.empty() ? "" : "LiDAR-marked epochs (NLOS satellites)";
  const double x1 = t.empty() ? 1.0 : t.back();
  std::string body;
  XyChart a;
  a.title = m.name;
  a.y_label = "satellites used";
  a.height_px = 170;
  a.x_min = 0.0;
  a.x_max = x1;
  a.y_min = 0.0;
  a.shaded = spans;
  a.shaded_label = shade;
  a.series.push_back({"satellites used", color, Series::Style::kStep, t, used, 1.8, false});
  body += RenderXyChart(a);
  XyChart b = a;
  b.title.clear();
  b.y_label = "HDOP";
  b.height_px = 150;
  // A few epochs with a huge HDOP would flatten the rest: the axis ends at
  // 1.2 times the 99th percentile (the chart clips what is above).
  std::vector<double> sorted_hdop;
  for (const double v : hdop) {
    if (std::isfinite(v)) sorted_hdop.push_back(v);
  }
  std::sort(sorted_hdop.begin(), sorted_hdop.end());
  if (!sorted_hdop.empty() && sorted_hdop.back() > 1.2 * PercentileSorted(sorted_hdop, 0.99)) {
    b.y_max = 1.2 * PercentileSorted(sorted_hdop, 0.99);
  }
  b.shaded_label.clear();
  b.y_min.reset();
  b.series = {{"HDOP", color, Series::Style::kLine, t, hdop, 1.8, false}};
  body += RenderXyChart(b);
  XyChart c = a;
  c.title.clear();
  c.height_px = 250;
  c.shaded_label.clear();
  c.x_label = "time since the first epoch (s)";
  c.y_label = "error (m)";
  c.y_min.reset();
  c.series = {{"3D", "#222", Series::Style::kLine, t, e3d, 1.8, false},
              {"horizontal", color, Series::Style::kLine, t, eh, 1.6, false},
              {"vertical (up)", "#888", Series::Style::kLine, t, ev, 1.4, true}};
  body += RenderXyChart(c);
  counts->charts += 3;
  return Figure("Fig. 6 (" + Esc(m.name) + "): satellites used, HDOP (the axis ends at 1.2 times its 99th "
                "percentile when a few epochs exceed that) and the error against the truth over time" +
                    (marked.empty() ? std::string() : "; shaded: epochs where the LiDAR marked a satellite NLOS"),
                body);
}

std::string Cdf(const Run& run, ReportCounts* counts) {
  XyChart c;
  c.title = "CDF of the 3D error";
  c.x_label = "3D error (m)";
  c.y_label = "epochs (%)";
  c.height_px = 380;
  c.y_min = 0.0;
  c.y_max = 100.0;
  c.x_min = 0.0;
  bool any = false;
  for (size_t k = 0; k < run.modes.size(); ++k) {
    std::vector<double> e;
    for (const EpochRow& r : run.modes[k].rows) {
      if (r.usable && std::isfinite(r.e3d)) e.push_back(r.e3d);
    }
    if (e.empty()) continue;
    any = true;
    std::sort(e.begin(), e.end());
    Series s{run.modes[k].name, kPalette[k % 10], Series::Style::kStep, {0.0}, {0.0}, 2.0, k >= 10};
    for (size_t i = 0; i < e.size(); ++i) {
      s.x.push_back(e[i]);
      s.y.push_back(100.0 * (i + 1) / e.size());
    }
    c.series.push_back(s);
  }
  if (!any) return "<p class=\"note\">No truth: no error CDF.</p>\n";
  ++counts->charts;
  return Figure("The share of epochs with a 3D error at most x, every mode (usable epochs the truth covers)",
                RenderXyChart(c));
}

std::string Trajectory(const Run& run, ReportCounts* counts) {
  // The truth of each epoch: the solution less its error (ENU at the truth point).
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  bool have_origin = false;
  std::vector<Eigen::Vector2d> truth_en;  // relative to the origin: of the mode with the most such epochs
  double spread = 0.0;
  for (const Mode& m : run.modes) {
    std::vector<Eigen::Vector2d> mode_truth;
    for (const EpochRow& r : m.rows) {
      if (!r.usable || !std::isfinite(r.lat_deg)) continue;
      const Eigen::Vector3d p = LlhToEcef({r.lat_deg * kDegToRad, r.lon_deg * kDegToRad, r.height_m});
      if (!have_origin) {
        origin = p;
        have_origin = true;
      }
      if (std::isfinite(r.ee) && std::isfinite(r.en)) {
        const Eigen::Vector3d enu = EcefToEnu(p, origin);
        mode_truth.emplace_back(enu.x() - r.ee, enu.y() - r.en);
      }
    }
    if (mode_truth.size() > truth_en.size()) truth_en = std::move(mode_truth);
  }
  if (!have_origin) return "<p class=\"note\">No usable solution: no trajectory.</p>\n";
  if (!truth_en.empty()) {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const auto& q : truth_en) mean += q;
    mean /= truth_en.size();
    for (const auto& q : truth_en) spread = std::max(spread, (q - mean).norm());
  }
  XyChart c;
  c.equal_aspect = true;
  c.height_px = 620;
  c.x_label = "east (m)";
  c.y_label = "north (m)";
  if (!truth_en.empty() && spread < 0.5) {  // a static log: the scatter around the truth
    c.title = "Horizontal error around the (static) truth, with 1-sigma ellipses";
    for (size_t k = 0; k < run.modes.size(); ++k) {
      const Mode& m = run.modes[k];
      Series s{m.name, kPalette[k % 10], Series::Style::kPoints, {}, {}, 2.2, false};
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      int n = 0, ncov = 0;
      for (const EpochRow& r : m.rows) {
        if (!r.usable || !std::isfinite(r.ee)) continue;
        s.x.push_back(r.ee);
        s.y.push_back(r.en);
        mean += Eigen::Vector2d(r.ee, r.en);
        ++n;
        if (std::isfinite(r.cee) && r.cee > 0.0) {
          cov += (Eigen::Matrix2d() << r.cee, r.cen, r.cen, r.cnn).finished();
          ++ncov;
        }
      }
      if (n == 0) continue;
      c.series.push_back(s);
      mean /= n;
      if (ncov > 0) c.ellipses.push_back({mean, cov / ncov, kPalette[k % 10], false});
    }
    c.series.push_back({"truth", "#000", Series::Style::kPoints, {0.0}, {0.0}, 5.0, false});
    c.extra_legend.push_back({"ellipse: mean formal covariance (1 sigma) at the mean error", "#555", false});
    ++counts->charts;
    return Figure("East and north error of every usable epoch against the truth at (0, 0); each mode's ellipse is "
                  "its mean 1-sigma covariance (the solver's, from the .pos) centred on its mean error",
                  RenderXyChart(c));
  }
  c.title = "Trajectory in local ENU against the truth";
  for (size_t k = 0; k < run.modes.size(); ++k) {
    Series s{run.modes[k].name, kPalette[k % 10], Series::Style::kLine, {}, {}, 1.4, k >= 10};
    for (const EpochRow& r : run.modes[k].rows) {
      if (!r.usable) {
        s.x.push_back(kNaN);
        s.y.push_back(kNaN);
        continue;
      }
      const Eigen::Vector3d enu =
          EcefToEnu(LlhToEcef({r.lat_deg * kDegToRad, r.lon_deg * kDegToRad, r.height_m}), origin);
      s.x.push_back(enu.x());
      s.y.push_back(enu.y());
    }
    c.series.push_back(s);
  }
  if (!truth_en.empty()) {
    Series t{"truth", "#000", Series::Style::kLine, {}, {}, 1.4, false};
    for (const auto& q : truth_en) {
      t.x.push_back(q.x());
      t.y.push_back(q.y());
    }
    c.series.push_back(t);
  }
  ++counts->charts;
  return Figure("Every mode's usable positions in the local east-north plane (origin: the first position); the "
                "truth (drawn last) is each epoch's position less its error, from the mode with the most such epochs",
                RenderXyChart(c));
}

struct SkyEpoch {
  double t_s = 0.0;
  double tow_s = 0.0;
  std::string scan;
  std::vector<SkySat> sats;
  std::map<int, std::vector<std::pair<double, double>>> edges;
};

Result<std::map<double, SkyEpoch>> ReadSky(const std::string& dir) {
  using R = Result<std::map<double, SkyEpoch>>;
  std::map<double, SkyEpoch> out;
  if (!IsFile(dir + "/skyplot.csv")) return out;
  auto sky = Csv::Read(dir + "/skyplot.csv");
  if (!sky.ok()) return sky.status();
  Status st = sky->Require({"gps_week", "gps_tow_s", "scan", "sat", "azimuth_deg", "elevation_deg", "state"});
  if (!st.ok()) return st;
  std::string bad;
  const auto key = [](double t) { return std::round(t * 1000.0) / 1000.0; };
  for (size_t i = 0; i < sky->size(); ++i) {
    const double tow = sky->Number(i, "gps_tow_s", &bad);
    const double t = key(Seconds(static_cast<int>(sky->Number(i, "gps_week", &bad)), tow));
    SkyEpoch& e = out[t];
    e.t_s = t;
    e.tow_s = tow;
    e.scan = sky->Text(i, "scan");
    const std::string cn0 = sky->Text(i, "cn0_dbhz");
    e.sats.push_back({sky->Text(i, "sat"), sky->Number(i, "azimuth_deg", &bad), sky->Number(i, "elevation_deg", &bad),
                      sky->Text(i, "state"),
                      sky->Text(i, "sat") + " " + sky->Text(i, "state") + (cn0.empty() ? "" : ", " + cn0 + " dB-Hz")});
  }
  if (IsFile(dir + "/bus_edges.csv")) {
    auto edges = Csv::Read(dir + "/bus_edges.csv");
    if (!edges.ok()) return edges.status();
    st = edges->Require({"gps_week", "gps_tow_s", "bus", "azimuth_deg", "elevation_deg"});
    if (!st.ok()) return st;
    for (size_t i = 0; i < edges->size(); ++i) {
      const double t = key(Seconds(static_cast<int>(edges->Number(i, "gps_week", &bad)), edges->Number(i, "gps_tow_s", &bad)));
      out[t].edges[static_cast<int>(edges->Number(i, "bus", &bad))].emplace_back(
          edges->Number(i, "azimuth_deg", &bad), edges->Number(i, "elevation_deg", &bad));
    }
  }
  if (!bad.empty()) return R::Error(bad);
  return out;
}

// The skyplot epochs: the ones asked for (nearest), else `count` spread over
// the epochs with a bus (over all served epochs when none has one).
std::vector<const SkyEpoch*> ChooseSkyEpochs(const std::map<double, SkyEpoch>& sky, const ReportOptions& o) {
  std::vector<const SkyEpoch*> all, with_bus, out;
  for (const auto& [t, e] : sky) {
    all.push_back(&e);
    if (!e.edges.empty()) with_bus.push_back(&e);
  }
  if (all.empty()) return out;
  if (!o.skyplot_epochs_tow_s.empty()) {
    for (const double tow : o.skyplot_epochs_tow_s) {
      const SkyEpoch* best = all.front();
      for (const SkyEpoch* e : all) {
        if (std::fabs(e->tow_s - tow) < std::fabs(best->tow_s - tow)) best = e;
      }
      if (std::find(out.begin(), out.end(), best) == out.end()) out.push_back(best);
    }
    return out;
  }
  const std::vector<const SkyEpoch*>& pool = with_bus.empty() ? all : with_bus;
  const int n = std::min<int>(o.skyplots, static_cast<int>(pool.size()));
  for (int k = 0; k < n; ++k) {
    const size_t i = n == 1 ? 0 : static_cast<size_t>(std::llround((pool.size() - 1.0) * k / (n - 1.0)));
    if (std::find(out.begin(), out.end(), pool[i]) == out.end()) out.push_back(pool[i]);
  }
  return out;
}

std::string Skyplots(const std::vector<const SkyEpoch*>& epochs, double t0, ReportCounts* counts) {
  if (epochs.empty()) return "";
  std::string body = "<div class=\"row\">\n";
  for (const SkyEpoch* e : epochs) {
    Skyplot p;
    char title[160];
    std::snprintf(title, sizeof(title), "t = %.0f s (GPST tow %.1f s), %s, %zu bus%s", e->t_s - t0, e->tow_s,
                  e->scan.c_str(), e->edges.size(), e->edges.size() == 1 ? "" : "es");
    p.title = title;
    p.sats = e->sats;
    for (const auto& [bus, edge] : e->edges) p.edges.push_back(edge);
    body += RenderSkyplot(p);
    ++counts->skyplots;
  }
  body += "</div>\n";
  return Figure("Skyplots (paper Fig. 3 and 5) from the antenna at chosen epochs: north up, azimuth clockwise, "
                "rings every 30&#176; of elevation; the extended buses' top edges; satellites by line-of-sight "
                "state (<code>skyplot.csv</code>, <code>bus_edges.csv</code>)",
                body);
}

struct BoxRow {
  std::string cls;
  double cx, cy, cz, yaw, length, width, height;
  bool extended;
};

std::vector<Eigen::Vector2d> Footprint(const BoxRow& b) {
  const Eigen::Vector2d c(b.cx, b.cy), l(std::cos(b.yaw), std::sin(b.yaw)), w(-std::sin(b.yaw), std::cos(b.yaw));
  const double hl = 0.5 * b.length, hw = 0.5 * b.width;
  return {c + hl * l + hw * w, c - hl * l + hw * w, c - hl * l - hw * w, c + hl * l - hw * w};
}

bool Inside(const BoxRow& b, const Eigen::Vector3f& p) {
  const double dx = p.x() - b.cx, dy = p.y() - b.cy;
  const double u = dx * std::cos(b.yaw) + dy * std::sin(b.yaw), v = -dx * std::sin(b.yaw) + dy * std::cos(b.yaw);
  return std::fabs(u) <= 0.5 * b.length + 0.05 && std::fabs(v) <= 0.5 * b.width + 0.05 &&
         std::fabs(p.z() - b.cz) <= 0.5 * b.height + 0.05;
}

std::string TopView(const Run& run, const std::vector<const SkyEpoch*>& sky, const ReportOptions& o,
                    ReportCounts* counts) {
  const std::string boxes_path = run.dir + "/boxes.csv";
  if (!IsFile(boxes_path)) return "";
  auto csv = Csv::Read(boxes_path);
  if (!csv.ok()) return "<p class=\"note\">" + Esc(csv.message()) + "</p>\n";
  if (!csv->Require({"scan", "class", "cx", "cy", "cz", "yaw_rad", "length_m", "width_m", "height_m", "extended"}).ok()) {
    return "<p class=\"note\">" + Esc(boxes_path) + ": not the boxes.csv layout</p>\n";
  }
  std::string scan = o.top_view_scan;
  if (scan.empty()) {
    for (const SkyEpoch* e : sky) {
      if (!e->edges.empty()) {
        scan = e->scan;
        break;
      }
    }
  }
  if (scan.empty()) {
    for (size_t i = 0; i < csv->size() && scan.empty(); ++i) {
      if (csv->Text(i, "class") == "bus") scan = csv->Text(i, "scan");
    }
  }
  if (scan.empty() && csv->size() > 0) scan = csv->Text(0, "scan");
  if (scan.empty()) return "";
  std::vector<BoxRow> boxes;
  for (size_t i = 0; i < csv->size(); ++i) {
    if (csv->Text(i, "scan") != scan) continue;
    boxes.push_back({csv->Text(i, "class"), csv->Number(i, "cx"), csv->Number(i, "cy"), csv->Number(i, "cz"),
                     csv->Number(i, "yaw_rad"), csv->Number(i, "length_m"), csv->Number(i, "width_m"),
                     csv->Number(i, "height_m"), csv->Text(i, "extended") == "1"});
  }
  XyChart c;
  c.title = "Top view of LiDAR scan " + scan + " (LiDAR frame)";
  c.x_label = "x, forward (m)";
  c.y_label = "y, left (m)";
  c.equal_aspect = true;
  c.height_px = 700;
  c.cell_size = o.top_view_cell_m;
  const double hw = o.top_view_half_width_m;
  c.x_min = -hw;
  c.x_max = hw;
  c.y_min = -hw;
  c.y_max = hw;
  std::string note;
  const std::string scan_path = run.log_dir.empty() ? "" : run.log_dir + "/lidar/" + scan;
  auto points = scan_path.empty() ? Result<perception::Scan>::Error("the run names no log")
                                  : perception::ReadScan(scan_path);
  if (points.ok()) {
    // Binned points: a cell takes the colour of the measured box (cluster) its
    // first point is in, grey otherwise (ground, cropped, unclustered).
    std::map<std::pair<int, int>, int> cells;
    std::vector<const BoxRow*> measured;
    for (const BoxRow& b : boxes) {
      if (!b.extended) measured.push_back(&b);
    }
    for (const auto& p : points->points) {
      if (std::fabs(p.x()) > hw || std::fabs(p.y()) > hw) continue;
      const std::pair<int, int> key(static_cast<int>(std::floor(p.x() / c.cell_size)),
                                    static_cast<int>(std::floor(p.y() / c.cell_size)));
      int label = -1;
      for (size_t k = 0; k < measured.size(); ++k) {
        if (Inside(*measured[k], p)) {
          label = static_cast<int>(k);
          break;
        }
      }
      auto it = cells.find(key);
      if (it == cells.end()) cells.emplace(key, label);
      else if (it->second < 0 && label >= 0) it->second = label;
    }
    for (const auto& [key, label] : cells) {
      const std::string color = label < 0                          ? "#c8c8c8"
                                : measured[label]->cls == "bus" ? "#1f4e9c"
                                                                : kPalette[(label + 1) % 10];
      c.cells.push_back({(key.first + 0.5) * c.cell_size, (key.second + 0.5) * c.cell_size, color});
    }
    note = std::to_string(points->points.size()) + " points in " + std::to_string(c.cells.size()) + " cells of " +
           Fmt("%.2f", c.cell_size) + " m";
  } else {
    note = "scan not drawn: " + points.message();
  }
  for (const BoxRow& b : boxes) {
    Polygon p;
    p.corners = Footprint(b);
    if (b.extended) {
      p.stroke = "#d62728";
      p.dashed = true;
    } else {
      p.stroke = b.cls == "bus" ? "#1f4e9c" : "#555";
    }
    c.polygons.push_back(p);
  }
  c.series.push_back({"LiDAR", "#000", Series::Style::kPoints, {0.0}, {0.0}, 4.0, false});
  c.extra_legend = {{"ground / unclustered", "#c8c8c8", true},
                    {"clusters (a colour each, in their measured boxes)", kPalette[1], true},
                    {"bus cluster and box", "#1f4e9c", true},
                    {"measured box", "#555", false},
                    {"extended bus box", "#d62728", false}};
  ++counts->charts;
  return Figure("A LiDAR scan from above: points binned (" + Esc(note) + "), every cluster's measured box and "
                "each bus's box extended to its real size (<code>boxes.csv</code>)",
                RenderXyChart(c));
}

std::string Settings(const Run& run) {
  std::string h = "<h2>Settings and inputs</h2>\n<table class=\"kv\">\n";
  const auto row = [&](const std::string& k, const std::string& v) {
    if (!v.empty()) h += "<tr><th>" + Esc(k) + "</th><td><code>" + Esc(v) + "</code></td></tr>\n";
  };
  row("run directory", run.dir);
  row("program", run.program);
  row("log", run.log_dir);
  const Json settings = run.summary.value("settings", Json::object());
  if (settings.contains("skygraph_solve")) {
    const Json& io = settings["skygraph_solve"];
    for (const char* k : {"obs", "nav", "truth", "reference_ecef"}) row(k, JsonText(io.value(k, Json())));
  }
  if (settings.contains("skygraph_experiment")) row("scenario", JsonText(settings.value("scenario", Json::object()).value("scenario", Json())));
  if (run.summary.contains("input")) {
    const Json& in = run.summary["input"];
    row("epochs read", JsonText(in.value("epochs", Json())));
    row("epochs skipped", JsonText(in.value("epochs_skipped", Json())));
    row("NLOS marks applied", JsonText(in.value("nlos_marks_applied", Json())));
  }
  h += "</table>\n";
  if (!run.flags_text.empty()) {
    h += "<p>Effective settings (<code>" + Esc(run.flags_path) + "</code>, reruns the job with "
         "<code>--flagfile</code>):</p>\n<pre class=\"flags\">" + Esc(run.flags_text) + "</pre>\n";
  }
  return h;
}

const char kCss[] =
    "body{font-family:sans-serif;margin:0 auto;max-width:1240px;padding:12px 20px;color:#222;background:#fff}"
    "h1{font-size:24px;margin:8px 0}h2{font-size:19px;margin:26px 0 8px;border-bottom:1px solid #ccc}"
    "table{border-collapse:collapse;font-size:13px;margin:6px 0}th,td{border:1px solid #ccc;padding:2px 6px}"
    "table.numbers td{white-space:nowrap}table.numbers th{font-size:12px}"
    "table.numbers td{text-align:right;font-variant-numeric:tabular-nums}table.numbers td.name{text-align:left}"
    "th{background:#f0f0f0}table.kv th{text-align:left}"
    "svg{max-width:100%;height:auto;display:block}figure{margin:10px 0 18px}"
    "figcaption{font-size:13px;color:#555;margin-top:4px}.row{display:flex;flex-wrap:wrap;gap:8px}"
    ".row svg{max-width:49%}.note{font-size:13px;color:#555}"
    "pre.flags{font-size:12px;column-count:3;column-gap:24px;background:#f7f7f7;padding:8px;white-space:pre-wrap}";

}  // namespace

const char* PageCss() { return kCss; }

std::string HtmlEscape(const std::string& text) { return XmlEscape(text); }

const char* PaletteColor(size_t k) { return kPalette[k % 10]; }

std::string ReportOptions::Validate() const {
  if (skyplots < 0 || skyplots > 50) return "report: skyplots must be 0..50";
  if (!(top_view_half_width_m > 1.0)) return "report: top_view_half_width_m must be > 1 m";
  if (!(top_view_cell_m > 0.01)) return "report: top_view_cell_m must be > 0.01 m";
  for (const double t : skyplot_epochs_tow_s) {
    if (!(t >= 0.0 && t < kSecondsPerWeek)) return "report: skyplot_epochs are GPS seconds of week, 0..604800";
  }
  return "";
}

Result<std::string> RenderReport(const std::string& run_dir, const ReportOptions& options, ReportCounts* counts) {
  if (const std::string invalid = options.Validate(); !invalid.empty()) return Result<std::string>::Error(invalid);
  ReportCounts local;
  if (counts == nullptr) counts = &local;
  *counts = ReportCounts();
  auto run_or = ReadRun(run_dir);
  if (!run_or.ok()) return run_or.status();
  const Run& run = run_or.value();
  double t0 = std::numeric_limits<double>::infinity(), step = 1.0;
  for (const Mode& m : run.modes) {
    if (!m.rows.empty()) t0 = std::min(t0, m.rows.front().t_s);
    if (m.rows.size() > 1) step = (m.rows.back().t_s - m.rows.front().t_s) / (m.rows.size() - 1);
  }
  if (!std::isfinite(t0)) t0 = 0.0;
  auto sky = ReadSky(run.dir);
  if (!sky.ok()) return sky.status();
  const std::vector<const SkyEpoch*> sky_epochs = ChooseSkyEpochs(sky.value(), options);

  // The nearest whole second: a receiver epoch is often a few ms before it (45873.997 s).
  const double t0_whole_s = std::round(t0);
  const CalendarTime start = GpsTime(static_cast<int>(t0_whole_s / kSecondsPerWeek),
                                     t0_whole_s - std::floor(t0_whole_s / kSecondsPerWeek) * kSecondsPerWeek)
                                 .ToUtc();
  char when[96];
  std::snprintf(when, sizeof(when), "%04d-%02d-%02d %02d:%02d:%02.0f UTC", start.year, start.month, start.day,
                start.hour, start.minute, std::round(start.second));
  std::string h = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Skygraph report: " +
                  Esc(run.dir) + "</title>\n<style>" + kCss + "</style>\n</head>\n<body>\n";
  h += "<h1>Skygraph report</h1>\n<p>" + Esc(run.program) + " run <code>" + Esc(run.dir) + "</code>: " +
       std::to_string(run.modes.size()) + " modes, first epoch " + when + ".</p>\n";
  h += TableII(run, counts);
  h += TableIII(run, counts);
  h += "<h2>Error distribution</h2>\n" + Cdf(run, counts);
  h += "<h2>Trajectory</h2>\n" + Trajectory(run, counts);
  if (!sky_epochs.empty() || IsFile(run.dir + "/boxes.csv")) {
    h += "<h2>LiDAR: skyplots and a scan</h2>\n";
    h += Skyplots(sky_epochs, t0, counts);
    h += TopView(run, sky_epochs, options, counts);
  } else {
    h += "<p class=\"note\">No LiDAR marks in this run (no skyplot.csv, boxes.csv).</p>\n";
  }
  h += "<h2>Over time (Fig. 6)</h2>\n";
  for (size_t k = 0; k < run.modes.size(); ++k) {
    auto marked = MarkedEpochs(run.modes[k].dir + "/nlos.csv");
    if (!marked.ok()) return marked.status();
    if (marked->empty()) {
      auto main_marks = MarkedEpochs(run.dir + "/nlos.csv");
      if (!main_marks.ok()) return main_marks.status();
      marked = main_marks;
    }
    h += Fig6(run.modes[k], t0, step, marked.value(), kPalette[k % 10], counts);
  }
  h += Settings(run);
  h += "</body>\n</html>\n";
  return h;
}

Status WriteReport(const std::string& run_dir, const ReportOptions& options, const std::string& out_path,
                   ReportCounts* counts) {
  auto html = RenderReport(run_dir, options, counts);
  if (!html.ok()) return html.status();
  const std::string path = out_path.empty() ? run_dir + "/report.html" : out_path;
  auto file = OutputFile::Open(path);
  if (!file.ok()) return file.status();
  std::fputs(html.value().c_str(), file.value()->get());
  return file.value()->Close();
}

}  // namespace skygraph::report
