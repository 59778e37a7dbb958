#include "apps/flags/report_flags.h"

namespace skygraph::flags {

const FlagGroup<report::ReportOptions>& ReportFlags() {
  using R = report::ReportOptions;
  static const FlagGroup<R> group(
      "report", "report.html (apps/report/report.h ReportOptions, docs/report.md)",
      {
          Custom<R, std::string>(
              "skyplot_epochs",
              "skyplots at these epochs: GPS seconds of week, comma separated (the nearest epoch a scan served); "
              "empty: --skyplots epochs spread over the log",
              [](const R& o) {
                std::string text;
                for (const double t : o.skyplot_epochs_tow_s) text += (text.empty() ? "" : ",") + FormatNumber(t);
                return text;
              },
              [](const std::string& text, R* o) {
                const std::vector<std::string> items = SplitList(text, ',');
                o->skyplot_epochs_tow_s.clear();
                if (items.empty()) return Status::Ok();
                auto numbers = ParseNumberList("skyplot_epochs", text, items.size());
                if (!numbers.ok()) return numbers.status();
                o->skyplot_epochs_tow_s = numbers.value();
                return Status::Ok();
              }),
          Field("skyplots", "number of skyplots spread over the epochs with a bus (without --skyplot_epochs)",
                &R::skyplots),
          Field("top_view_scan", "scan (file name in the log's lidar/) of the top view; empty: the first skyplot's",
                &R::top_view_scan),
          Field("top_view_half_width_m", "the top view shows +-this around the LiDAR, metres",
                &R::top_view_half_width_m),
          Field("top_view_cell_m", "top view: points binned in square cells of this size, metres", &R::top_view_cell_m),
      });
  return group;
}

Result<report::ReportOptions> ReportOptionsFromFlags() { return OptionsFromFlags(ReportFlags()); }

}  // namespace skygraph::flags
