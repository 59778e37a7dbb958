// report.html of a run directory of skygraph_solve or skygraph_experiment
// (docs/report.md): one self-contained page (inline SVG and CSS, nothing
// fetched) with the paper's Table II per mode, Table III (exclusion.csv of
// --exclusion_sweep), Fig. 6 per mode (satellites used, HDOP, 3D /
// horizontal / vertical error, LiDAR-marked epochs shaded), the CDF of the
// 3D error, the trajectory against the truth (a static log: the scatter
// around it with 1-sigma ellipses), skyplots (Fig. 3 and 5), a top view of a
// LiDAR scan with its clusters and boxes, the effective settings and inputs.
// It reads only what the runs write (and the log's scans).
#pragma once

#include <string>
#include <vector>

#include "core/status.h"

namespace skygraph::report {

struct ReportOptions {
  std::vector<double> skyplot_epochs_tow_s;  // GPS seconds of week (the nearest epoch a scan served); empty: spread
  int skyplots = 4;                          // epochs spread over the log when skyplot_epochs_tow_s is empty
  std::string top_view_scan;                 // lidar/ file name of the top view; "": the first skyplot's scan with a bus
  double top_view_half_width_m = 30.0;       // the top view shows +-this around the LiDAR, metres
  double top_view_cell_m = 0.25;             // points are drawn binned in cells of this size, metres
  std::string Validate() const;              // "" when valid
};

// What the page shows, counted (the tests check the DOM against it).
struct ReportCounts {
  int modes = 0;          // rows of Table II
  int table3_rows = 0;    // rows of Table III (0: no exclusion.csv)
  int charts = 0;         // <svg class="chart">: Fig. 6 panels, CDF, trajectory, top view
  int skyplots = 0;       // <svg class="skyplot">
};

// The HTML of run_dir's report. Errors name the file (and line) that is
// missing or malformed; parts whose files are absent (no LiDAR, no truth)
// are left out with a note.
Result<std::string> RenderReport(const std::string& run_dir, const ReportOptions& options, ReportCounts* counts);
// RenderReport, written to out_path (run_dir/report.html when "").
Status WriteReport(const std::string& run_dir, const ReportOptions& options, const std::string& out_path = "",
                   ReportCounts* counts = nullptr);

// The pieces of the page that other self-contained pages share
// (skygraph_sweep's report.html, docs/sweep.md): the style sheet (inlined in
// <style>), text escaped for HTML (& < > "), and the colour of series k
// (k mod 10 of a ten-colour palette).
const char* PageCss();
std::string HtmlEscape(const std::string& text);
const char* PaletteColor(size_t k);

}  // namespace skygraph::report
