// skygraph_report: report.html of a run directory of skygraph_solve or
// skygraph_experiment (docs/report.md): Table II and III, Fig. 6 per mode,
// the error CDF, the trajectory, skyplots and a LiDAR top view, the settings.
#include <iostream>

#include "apps/flags/program.h"
#include "apps/flags/progress_flags.h"
#include "apps/flags/report_flags.h"
#include "apps/report/report.h"

namespace skygraph {
namespace {

using flags::Field;

struct ReportIo {
  std::string run;  // the run directory
  std::string out;  // the page ("" : RUN/report.html)
};

const flags::FlagGroup<ReportIo>& ReportIoFlags() {
  static const flags::FlagGroup<ReportIo> group(
      "skygraph_report", "skygraph_report: input and output",
      {
          Field("run", "output directory of skygraph_solve or skygraph_experiment", &ReportIo::run),
          Field("out", "the page to write (default RUN/report.html)", &ReportIo::out),
      });
  return group;
}

const flags::Program& ReportProgram() {
  static const flags::Program program{
      "skygraph_report",
      "report.html of a run of skygraph_solve or skygraph_experiment: tables, plots, skyplots (docs/report.md)",
      "skygraph_report --run=DIR [--out=FILE] [--skyplot_epochs=TOW,TOW,...]",
      {&ReportIoFlags(), &flags::ReportFlags(), &flags::ProgressFlags()}};
  return program;
}

int Main() {
  ReportIo io;
  const Status st = ReportIoFlags().Apply(&io);
  if (!st.ok() || io.run.empty()) {
    std::cerr << "skygraph_report: " << (st.ok() ? "give --run=DIR" : st.message()) << "\n";
    return flags::kExitUsage;
  }
  auto options = flags::ReportOptionsFromFlags();
  if (!options.ok()) {
    std::cerr << "skygraph_report: " << options.message() << "\n";
    return flags::kExitUsage;
  }
  report::ReportCounts counts;
  const Status written = report::WriteReport(io.run, options.value(), io.out, &counts);
  if (!written.ok()) {
    std::cerr << "skygraph_report: " << written.message() << "\n";
    return flags::kExitBadData;
  }
  std::cout << "skygraph_report: " << (io.out.empty() ? io.run + "/report.html" : io.out) << ": " << counts.modes
            << " modes, " << counts.table3_rows << " Table III rows, " << counts.charts << " charts, "
            << counts.skyplots << " skyplots\n";
  return flags::kExitOk;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  return skygraph::flags::RunProgram(skygraph::ReportProgram(), argc, argv, skygraph::Main);
}
