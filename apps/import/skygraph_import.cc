// skygraph_import: a ROS 1 recording (bags + RINEX, or a u-blox .ubx file)
// -> a log directory (docs/skygraph_import.md). Exit codes: 0 done, 1 bad
// data (the message names the file, bag, topic and message index), 2 usage.
#include <cstdio>
#include <iostream>
#include <vector>

#include "apps/flags/import_flags.h"
#include "apps/flags/program.h"
#include "apps/import/importer.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

const flags::Program& ImportProgram() {
  static const flags::Program program{
      "skygraph_import", "a ROS 1 recording (bags + RINEX) or a u-blox .ubx file into a log (docs/skygraph_import.md)",
      "skygraph_import --bag=FILE[,FILE] --out=LOGDIR --obs=OBS --nav=NAV[,NAV] [--lidar_topic=/velodyne_points]\n"
      "                [--truth_topic=T] [--pose_topic=T] [--antenna_in_lidar_m=x,y,z]\n"
      "skygraph_import --ubx=FILE.ubx --nav=NAV --out=LOGDIR",
      {&flags::ImportFlags()}};
  return program;
}

// A usage error (exit 2) or the options.
Result<import::ImportOptions> OptionsFromFlags() {
  using R = Result<import::ImportOptions>;
  auto o = flags::OptionsFromFlags(flags::ImportFlags());
  if (!o.ok()) return o.status();
  // Inputs that do not exist and an output that is in use are usage errors too.
  std::vector<std::string> inputs = o->bags;
  inputs.insert(inputs.end(), o->nav.begin(), o->nav.end());
  for (const std::string& f : {o->obs, o->ubx, o->antenna_calibration}) {
    if (!f.empty()) inputs.push_back(f);
  }
  for (const std::string& f : inputs) {
    if (!IsFile(f)) return R::Error(f + ": no such file");
  }
  return o;
}

int Main() {
  auto options = OptionsFromFlags();
  if (!options.ok()) {
    std::cerr << "skygraph_import: " << options.message() << "\n";
    return flags::kExitUsage;
  }
  if (import::LogDirInUse(options->out_dir)) {
    std::cerr << "skygraph_import: " << options->out_dir << ": exists and is not empty (choose a new log directory)\n";
    return flags::kExitUsage;
  }
  auto report = import::Import(options.value());
  if (!report.ok()) {
    std::cerr << "skygraph_import: " << report.message() << "\n";
    return flags::kExitBadData;
  }
  const import::ImportReport& r = report.value();
  for (const std::string& w : r.warnings) std::cerr << "warning: " << w << "\n";
  std::printf("log: %s\n", options->out_dir.c_str());
  for (const std::string& g : r.gnss_files) std::printf("  %s\n", g.c_str());
  std::printf("GPST - UTC: %d s (%s)\n", r.utc_to_gpst_s, r.leap_source.c_str());
  if (!r.lidar.topic.empty()) {
    std::printf("scans: %zu of %zu messages on %s (%zu empty), %zu points, %zu non-finite points dropped\n",
                r.lidar.written, r.lidar.messages, r.lidar.topic.c_str(), r.lidar.skipped, r.points_written,
                r.points_nonfinite_dropped);
    std::printf("  per-point time: %s; first %s, last %s\n", r.lidar_time_field.empty() ? "none" : r.lidar_time_field.c_str(),
                r.first_scan->ToString().c_str(), r.last_scan->ToString().c_str());
  }
  for (const auto* t : {&r.truth, &r.pose}) {
    if (t->topic.empty()) continue;
    std::printf("%s: %zu rows of %zu messages on %s (%s), %zu without a valid fix or attitude; time: %s\n",
                t == &r.truth ? "truth.csv" : "pose.csv", t->written, t->messages, t->topic.c_str(), t->datatype.c_str(),
                t->skipped, t->time_source.c_str());
  }
  // The effective settings, a flag file that reruns the import.
  const Status written = flags::WriteEffectiveFlagFile(options->out_dir + "/skygraph_import.flags", ImportProgram());
  if (!written.ok()) {
    std::cerr << "skygraph_import: " << written.message() << "\n";
    return flags::kExitBadData;
  }
  std::printf("summary: %s/import.json, settings: %s/skygraph_import.flags\n", options->out_dir.c_str(),
              options->out_dir.c_str());
  return flags::kExitOk;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  return skygraph::flags::RunProgram(skygraph::ImportProgram(), argc, argv, skygraph::Main);
}
