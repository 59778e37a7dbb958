// skygraph_solve: per-epoch positions from a log (docs/log_format.md) or a
// RINEX observation + navigation pair, with the paper's snapshot solvers and
// the factor graphs. docs/skygraph_solve.md lists the flags and the outputs.
#include <iostream>
#include <memory>

#include "apps/flags/lidar_nlos_flags.h"
#include "apps/flags/perception_flags.h"
#include "apps/flags/program.h"
#include "apps/flags/progress_flags.h"
#include "apps/flags/report_flags.h"
#include "apps/flags/solve_flags.h"
#include "apps/log_reader.h"
#include "apps/solve_pipeline.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/rinex_obs.h"

namespace skygraph {
namespace {

using flags::Field;

// What skygraph_solve reads and where it writes.
struct SolveIo {
  std::string log;                     // log directory; its obs, nav, truth, lidar/ and blocked.csv
  std::string obs;                     // RINEX observation file
  std::string nav;                     // RINEX navigation files, comma separated
  std::string truth;                   // truth CSV ("" : LOG/truth.csv when there is a log)
  std::string reference_ecef;          // static reference x,y,z, metres
  bool reference_from_header = false;  // static reference from the observation header
  std::string out;                     // output directory, "" writes nothing but the table
  bool quiet = false;                  // no table on stdout
  bool report = false;                 // OUT/report.html at the end (docs/report.md)
};

const flags::FlagGroup<SolveIo>& SolveIoFlags() {
  static const flags::FlagGroup<SolveIo> group(
      "skygraph_solve", "skygraph_solve: inputs and outputs",
      {
          Field("log", "log directory (docs/log_format.md); alternative to --obs/--nav", &SolveIo::log),
          Field("obs", "RINEX observation file (plain or .gz)", &SolveIo::obs),
          Field("nav", "RINEX navigation file(s), comma separated, merged", &SolveIo::nav),
          Field("truth", "ground truth CSV gps_week,gps_tow_s,lat_deg,lon_deg,height_m (default LOG/truth.csv)",
                &SolveIo::truth),
          Field("reference_ecef", "static reference point x,y,z in metres (instead of --truth)",
                &SolveIo::reference_ecef),
          Field("reference_from_header",
                "static reference = the observation header's APPROX POSITION XYZ raised by ANTENNA: DELTA H",
                &SolveIo::reference_from_header),
          Field("out", "output directory (created); empty writes nothing but the table", &SolveIo::out),
          Field("quiet", "do not print the summary table", &SolveIo::quiet),
          Field("report", "write OUT/report.html at the end: tables, plots, skyplots (docs/report.md)",
                &SolveIo::report),
      });
  return group;
}

const flags::Program& SolveProgram() {
  static const flags::Program program{
      "skygraph_solve",
      "per-epoch positions from a log or a RINEX pair with every requested mode (docs/skygraph_solve.md)",
      "skygraph_solve --log=DIR [--modes=...] [--out=OUT]\n"
      "skygraph_solve --obs=FILE --nav=FILE[,FILE...] [--truth=FILE | --reference_ecef=x,y,z | "
      "--reference_from_header] [--out=OUT]\n"
      "skygraph_solve --flagfile=config/hk_tst_ublox.flags --out=out/hk_tst",
      flags::Concat(flags::Concat(flags::Concat({&SolveIoFlags()}, flags::SolveFlagGroups()), flags::LidarMarkFlagGroups()),
                    {&flags::ReportFlags(), &flags::ProgressFlags()})};
  return program;
}

// The .pos headers list the solve's settings (inputs, run, measurement,
// weighting, graph, LiDAR marks and their decision); the detector's are in
// skygraph_solve.flags and summary.json "settings".
std::vector<std::string> PosHeaderSettings() {
  return flags::SettingLines(flags::Concat(flags::Concat({&SolveIoFlags()}, flags::SolveFlagGroups()),
                                           {&flags::LidarMarkFlags(), &flags::LosFlags()}));
}

int Fail(int code, const std::string& message) {
  std::cerr << "skygraph_solve: " << message << "\n";
  return code;
}

// Bad data (exit status 1): the message on stderr and, with --out, a
// summary.json that says so ("status": "failed", "error": the message, the
// settings; no mode and every count 0, since the run stopped before its
// counts were complete), so that a tool reading the outputs finds why.
int FailData(const std::string& out_dir, const std::string& message) {
  if (!out_dir.empty() && MakeDirs(out_dir)) {
    RunSummary failed;
    failed.error = message;
    const Status written =
        WriteSummaryJson(out_dir + "/summary.json", failed, flags::SettingsJson(SolveProgram().groups));
    if (!written.ok()) std::cerr << "skygraph_solve: " << written.message() << "\n";
  }
  return Fail(flags::kExitBadData, message);
}

// The truth the errors are computed against (none: nullptr). Flag errors are
// usage errors (*usage), file errors data errors.
Result<std::shared_ptr<const Truth>> TruthOf(const SolveIo& io, const std::string& obs_path,
                                             const std::string& log_truth, bool* usage) {
  using R = Result<std::shared_ptr<const Truth>>;
  *usage = true;
  if (!io.reference_ecef.empty()) {
    auto xyz = ParseNumberList("reference_ecef", io.reference_ecef, 3);
    if (!xyz.ok()) return xyz.status();
    const Eigen::Vector3d p(xyz.value()[0], xyz.value()[1], xyz.value()[2]);
    if (p.norm() < 6.0e6) return R::Error("--reference_ecef: expected ECEF x,y,z in metres (|p| >= 6000 km)");
    return std::shared_ptr<const Truth>(std::make_shared<Truth>(Truth::Static(p)));
  }
  *usage = false;
  if (io.reference_from_header) {
    auto obs = RinexObsReader::Open(obs_path);
    if (!obs.ok()) return obs.status();
    const RinexObsHeader& h = obs.value()->header();
    if (h.approx_position_ecef_m.norm() < 6.0e6) {
      return R::Error(obs_path + ": header has no APPROX POSITION XYZ for --reference_from_header");
    }
    const Eigen::Vector3d up = EnuToEcef(Eigen::Vector3d(0, 0, h.antenna_delta_hen_m.x()), h.approx_position_ecef_m);
    return std::shared_ptr<const Truth>(std::make_shared<Truth>(Truth::Static(up)));
  }
  const std::string path = io.truth.empty() ? log_truth : io.truth;
  if (path.empty()) return std::shared_ptr<const Truth>();
  auto truth = Truth::StreamCsv(path);  // checked whole, then read as the modes ask: a day-long file costs little
  if (!truth.ok()) return truth.status();
  return std::shared_ptr<const Truth>(std::make_shared<Truth>(std::move(truth.value())));
}

int Main() {
  SolveIo io;
  Status st = SolveIoFlags().Apply(&io);
  if (!st.ok()) return Fail(flags::kExitUsage, st.message());
  if (io.log.empty() && (io.obs.empty() || io.nav.empty())) {
    return Fail(flags::kExitUsage, "give --log=DIR or --obs=FILE --nav=FILE[,FILE...]");
  }
  LogPaths log;
  if (!io.log.empty()) {
    auto paths = LocateLog(io.log);
    if (!paths.ok()) return FailData(io.out, paths.message());
    log = paths.value();
  }
  auto config_or = flags::SolveConfigFromFlags(!log.lidar_index.empty());
  if (!config_or.ok()) return Fail(flags::kExitUsage, config_or.message());
  SolveConfig config = config_or.value();
  config.log_dir = io.log;
  config.obs_path = io.obs.empty() ? log.obs : io.obs;
  config.nav_paths = io.nav.empty() ? log.nav : SplitList(io.nav, ',');
  config.out_dir = io.out;
  config.settings = PosHeaderSettings();
  bool usage = false;
  auto truth = TruthOf(io, config.obs_path, log.truth, &usage);
  if (!truth.ok()) return usage ? Fail(flags::kExitUsage, truth.message()) : FailData(io.out, truth.message());
  config.truth = truth.value();
  const std::string invalid = config.Validate();
  if (!invalid.empty()) return Fail(flags::kExitUsage, invalid);
  auto report_options = flags::ReportOptionsFromFlags();
  if (!report_options.ok()) return Fail(flags::kExitUsage, report_options.message());
  if (io.report && config.out_dir.empty()) return Fail(flags::kExitUsage, "--report needs --out=DIR");

  if (!config.out_dir.empty()) {
    if (!MakeDirs(config.out_dir)) return Fail(flags::kExitBadData, config.out_dir + ": cannot create the output directory");
    st = flags::WriteEffectiveFlagFile(config.out_dir + "/skygraph_solve.flags", SolveProgram());
    if (!st.ok()) return FailData(config.out_dir, st.message());
  }
  auto summary = RunSolve(config);
  if (!summary.ok()) return FailData(config.out_dir, summary.message());
  for (const std::string& m : summary->obs_stats.messages) std::cerr << "warning: " << m << "\n";
  for (const std::string& m : summary->nav_stats.messages) std::cerr << "warning: " << m << "\n";
  for (const std::string& m : summary->faults.messages) std::cerr << "warning: " << m << "\n";
  if (config.truth && !summary->modes.empty() && summary->modes.front().epochs > 0 &&
      summary->faults.epochs_without_truth == summary->modes.front().epochs) {
    const std::string truth_path = io.truth.empty() ? log.truth : io.truth;
    std::cerr << "warning: " << (truth_path.empty() ? std::string("the reference position") : truth_path)
              << ": covers none of the " << summary->modes.front().epochs << " epochs of " << config.obs_path
              << " (no errors computed)\n";
  }
  if (!config.out_dir.empty()) {
    st = WriteSummaryJson(config.out_dir + "/summary.json", summary.value(),
                          flags::SettingsJson(SolveProgram().groups));
    if (!st.ok()) return Fail(flags::kExitBadData, st.message());
  }
  if (!io.quiet) std::cout << FormatSummaryTable(summary.value());
  if (io.report) {
    st = report::WriteReport(config.out_dir, report_options.value());
    if (!st.ok()) return Fail(flags::kExitBadData, st.message());
    if (!io.quiet) std::cout << "report: " << config.out_dir << "/report.html\n";
  }
  return flags::kExitOk;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) { return skygraph::flags::RunProgram(skygraph::SolveProgram(), argc, argv, skygraph::Main); }
