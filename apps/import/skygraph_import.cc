// skygraph_import: a ROS 1 recording (bags + RINEX, or a u-blox .ubx file)
// -> a log directory (docs/skygraph_import.md). Exit codes: 0 done, 1 bad
// data (the message names the file, bag, topic and message index), 2 usage.
#include <cstdio>
#include <iostream>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "apps/flags/progress_flags.h"
#include "apps/import/importer.h"
#include "core/file_util.h"

DEFINE_string(bag, "", "ROS 1 bag file(s), comma-separated");
DEFINE_string(out, "", "log directory to write (must be absent or empty)");
DEFINE_string(obs, "", "RINEX observation file that comes with the bag (plain or .gz): gnss/obs.rnx");
DEFINE_string(nav, "", "RINEX navigation file(s), comma-separated: gnss/nav.rnx (one) or gnss/<name> (several)");
DEFINE_string(ubx, "", "u-blox raw file (RXM-RAWX, RXM-SFRBX) converted with RTKLIB's convbin instead of --obs");
DEFINE_string(convbin, "convbin", "RTKLIB's convbin (Debian package rtklib)");
DEFINE_string(lidar_topic, "/velodyne_points", "sensor_msgs/PointCloud2 topic ('' : no scans)");
DEFINE_string(truth_topic, "", "truth track: novatel_msgs/INSPVAX, novatel_msgs/BESTPOS, sensor_msgs/NavSatFix or ublox_msgs/NavPVT");
DEFINE_string(pose_topic, "", "attitude/heading: novatel_msgs/INSPVAX, nav_msgs/Odometry or geometry_msgs/PoseStamped");
DEFINE_string(utc_to_gpst_s, "", "GPST - UTC in seconds for the ROS stamps ('' : the navigation header's LEAP SECONDS, else the leap second table)");
DEFINE_string(lidar_stamp, "end", "what a scan's header.stamp marks: start, middle or end of the turn (velodyne_driver: end; Ouster: start)");
DEFINE_double(lidar_rate_hz, 10.0, "turns per second (scans without per-point time), Hz");
DEFINE_string(antenna_in_lidar_m, "", "antenna phase centre in the LiDAR frame x,y,z, metres");
DEFINE_string(antenna_calibration, "", "file with T_lidar_antenna (3x4 or 4x4, row-major) instead of --antenna_in_lidar_m");
DEFINE_string(ego_box_m, "", "the vehicle's own footprint xmin,ymin,zmin,xmax,ymax,zmax in the LiDAR frame, metres (rig.flags)");
DEFINE_string(static_heading_deg, "", "heading when there is no pose topic, degrees clockwise from north (rig.flags)");
DEFINE_string(lidar_height_m, "", "LiDAR optical centre above the ground, metres (rig.flags)");
DEFINE_string(lidar_model, "", "free text for rig.flags, e.g. HDL-32E");

namespace skygraph {
namespace {

// A usage error (exit 2) or the options.
Result<import::ImportOptions> OptionsFromFlags() {
  using R = Result<import::ImportOptions>;
  import::ImportOptions o;
  o.bags = SplitList(FLAGS_bag, ',');
  o.out_dir = FLAGS_out;
  o.obs = FLAGS_obs;
  o.nav = SplitList(FLAGS_nav, ',');
  o.ubx = FLAGS_ubx;
  o.convbin = FLAGS_convbin;
  o.lidar_topic = FLAGS_lidar_topic;
  o.truth_topic = FLAGS_truth_topic;
  o.pose_topic = FLAGS_pose_topic;
  o.lidar_stamp = FLAGS_lidar_stamp;
  o.lidar_rate_hz = FLAGS_lidar_rate_hz;
  o.antenna_calibration = FLAGS_antenna_calibration;
  o.lidar_model = FLAGS_lidar_model;
  auto progress = flags::ProgressOptionsFromFlags();
  if (!progress.ok()) return progress.status();
  o.progress = progress.value();
  if (!FLAGS_utc_to_gpst_s.empty()) {
    auto v = ParseNumberList("utc_to_gpst_s", FLAGS_utc_to_gpst_s, 1);
    if (!v.ok()) return v.status();
    if (v.value()[0] != static_cast<int>(v.value()[0])) return R::Error("--utc_to_gpst_s must be a whole number of seconds");
    o.utc_to_gpst_s = static_cast<int>(v.value()[0]);
  }
  if (!FLAGS_antenna_in_lidar_m.empty()) {
    auto v = ParseNumberList("antenna_in_lidar_m", FLAGS_antenna_in_lidar_m, 3);
    if (!v.ok()) return v.status();
    o.antenna_in_lidar_m = Eigen::Vector3d(v.value()[0], v.value()[1], v.value()[2]);
  }
  if (!FLAGS_ego_box_m.empty()) {
    auto v = ParseNumberList("ego_box_m", FLAGS_ego_box_m, 6);
    if (!v.ok()) return v.status();
    std::array<double, 6> box;
    for (int i = 0; i < 6; ++i) box[i] = v.value()[i];
    o.ego_box_m = box;
  }
  for (const auto& [name, text, target] : {std::tuple{"static_heading_deg", &FLAGS_static_heading_deg, &o.static_heading_deg},
                                          std::tuple{"lidar_height_m", &FLAGS_lidar_height_m, &o.lidar_height_m}}) {
    if (text->empty()) continue;
    auto v = ParseNumberList(name, *text, 1);
    if (!v.ok()) return v.status();
    *target = v.value()[0];
  }
  if (const std::string invalid = o.Validate(); !invalid.empty()) return R::Error(invalid);
  // Inputs that do not exist and an output that is in use are usage errors too.
  std::vector<std::string> inputs = o.bags;
  inputs.insert(inputs.end(), o.nav.begin(), o.nav.end());
  for (const std::string& f : {o.obs, o.ubx, o.antenna_calibration}) {
    if (!f.empty()) inputs.push_back(f);
  }
  for (const std::string& f : inputs) {
    if (!IsFile(f)) return R::Error(f + ": no such file");
  }
  return o;
}

// gflags exits with 1 on an unknown flag; a usage error here is 2.
bool UnknownFlag(int argc, char** argv, std::string* name) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("-", 0) != 0 || a == "--") continue;
    a = a.substr(a.rfind("--", 0) == 0 ? 2 : 1);
    a = a.substr(0, a.find('='));
    gflags::CommandLineFlagInfo info;
    if (gflags::GetCommandLineFlagInfo(a.c_str(), &info)) continue;
    if (a.rfind("no", 0) == 0 && gflags::GetCommandLineFlagInfo(a.substr(2).c_str(), &info) && info.type == "bool") continue;
    *name = argv[i];
    return true;
  }
  return false;
}

int Main(int argc) {
  if (argc > 1) {
    std::cerr << "skygraph_import: unexpected argument (flags only; see --help)\n";
    return 2;
  }
  auto options = OptionsFromFlags();
  if (!options.ok()) {
    std::cerr << "skygraph_import: " << options.message() << "\n";
    return 2;
  }
  if (import::LogDirInUse(options->out_dir)) {
    std::cerr << "skygraph_import: " << options->out_dir << ": exists and is not empty (choose a new log directory)\n";
    return 2;
  }
  auto report = import::Import(options.value());
  if (!report.ok()) {
    std::cerr << "skygraph_import: " << report.message() << "\n";
    return 1;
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
  if (std::FILE* f = std::fopen((options->out_dir + "/skygraph_import.flags").c_str(), "w")) {
    std::vector<gflags::CommandLineFlagInfo> flags;
    gflags::GetAllFlags(&flags);
    for (const auto& flag : flags) {
      if (flag.filename.find("skygraph_import") != std::string::npos) {
        std::fprintf(f, "--%s=%s\n", flag.name.c_str(), flag.current_value.c_str());
      }
    }
    std::fclose(f);
  }
  std::printf("summary: %s/import.json, settings: %s/skygraph_import.flags\n", options->out_dir.c_str(),
              options->out_dir.c_str());
  return 0;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "skygraph_import --bag=FILE[,FILE] --out=LOGDIR --obs=OBS --nav=NAV[,NAV] [--lidar_topic=/velodyne_points] "
      "[--truth_topic=T] [--pose_topic=T] [--antenna_in_lidar_m=x,y,z]   |   --ubx=FILE.ubx --out=LOGDIR");
  skygraph::flags::ProgressFlags().Register();  // --progress, shared by every program
  std::string unknown;
  if (skygraph::UnknownFlag(argc, argv, &unknown)) {
    std::cerr << "skygraph_import: unknown flag " << unknown << " (see --help)\n";
    return 2;
  }
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return skygraph::Main(argc);
}
