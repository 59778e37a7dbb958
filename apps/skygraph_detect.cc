// skygraph_detect: LiDAR bus detection (issue 3) on one scan, a directory of
// scans, or a log (docs/log_format.md). Writes DIR/boxes.csv (every cluster's
// measured box, buses' extended boxes), and for a log DIR/nlos.csv (per epoch
// and satellite: state and reason) and SVG skyplots of the epochs with a bus.
// docs/skygraph_detect.md lists the flags and the outputs.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "apps/lidar_nlos.h"
#include "apps/log_reader.h"
#include "core/constants.h"
#include "core/geodesy.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/snapshot_solver.h"
#include "core/solution_io.h"
#include "perception/scan_io.h"
#include "core/file_util.h"

DEFINE_string(input, "", "one scan (.pcd, KITTI .bin), a directory of scans, or a log directory");
DEFINE_string(out, "", "output directory (created)");
DEFINE_string(method, "geometric", "NLOS decision for a log: geometric (ray vs extended box) or paper (Algorithm 2)");
DEFINE_double(match_tolerance_s, 0.05, "a scan serves the GNSS epoch within this time, seconds");
DEFINE_string(cluster_method, "grid", "clusterer: grid (ours) or pcl (pcl::EuclideanClusterExtraction)");
DEFINE_double(cluster_tolerance_m, 0.5, "Algorithm 1 search radius, metres");
DEFINE_int32(min_cluster_points, 20, "smallest cluster kept, points");
DEFINE_double(max_range_m, 60.0, "points farther (horizontally) are dropped, metres");
DEFINE_string(ego_box_m, "", "override rig.flags: the car's own returns, xmin,ymin,zmin,xmax,ymax,zmax in the LiDAR frame, metres (\"\": the log's, else none)");
DEFINE_double(voxel_m, 0.0, "voxel grid edge before ground removal, metres (0: off)");
DEFINE_double(ground_cell_m, 1.0, "ground grid cell, metres");
DEFINE_double(ground_height_m, 0.25, "points this close above the local ground are ground, metres");
DEFINE_string(bus_length_range_m, "10.5,14.5", "accepted measured length, metres");
DEFINE_string(bus_width_range_m, "0,2.75", "accepted measured width, metres");
DEFINE_string(bus_height_range_m, "2.0,5.0", "accepted measured height, metres");
DEFINE_double(bus_max_bottom_m, 1.0, "a bus's lowest point is at most this above the local ground, metres");
DEFINE_string(bus_size_m, "12.8,2.5,4.4", "real bus size for the extension (Hong Kong double-decker): length,width,height, metres");
DEFINE_double(area_threshold_deg2, 10.0, "paper: S_threshold of Algorithm 2, square degrees of the skyplot (Table I)");
DEFINE_double(snr_threshold_dbhz, 45.0, "paper: SNR_threshold, dB-Hz (Table I)");
DEFINE_double(theta_threshold_deg, 5.0, "paper: theta_thres, degrees from an edge beam (Table I)");
DEFINE_double(margin_deg, 0.5, "geometric: angular margin of the near-boundary state, degrees");
DEFINE_string(antenna_in_lidar_m, "", "override rig.flags: antenna phase centre in the LiDAR frame x,y,z, metres");
DEFINE_string(static_heading_deg, "", "override rig.flags: heading when pose.csv is absent, degrees clockwise from north");
DEFINE_int32(max_skyplots, 50, "at most this many SVG skyplots (epochs with a bus), 0: none");
DEFINE_int32(max_epochs, 0, "stop after this many GNSS epochs (0: all)");

namespace skygraph {
namespace {

using perception::DetectionResult;
using perception::Detection;
using perception::OrientedBox;

std::string Basename(const std::string& p) {
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

Result<LidarNlosOptions> OptionsFromFlags() {
  using R = Result<LidarNlosOptions>;
  LidarNlosOptions o;
  o.method = FLAGS_method;
  o.match_tolerance_s = FLAGS_match_tolerance_s;
  perception::DetectorOptions& d = o.detector;
  if (!perception::ParseClusterMethod(FLAGS_cluster_method, &d.cluster_method)) {
    return R::Error("--cluster_method: expected grid or pcl");
  }
  d.cluster.tolerance_m = static_cast<float>(FLAGS_cluster_tolerance_m);
  d.cluster.min_points = FLAGS_min_cluster_points;
  d.crop.max_range_m = static_cast<float>(FLAGS_max_range_m);
  if (!FLAGS_ego_box_m.empty()) {
    auto ego = ParseNumberList("ego_box_m", FLAGS_ego_box_m, 6);
    if (!ego.ok()) return ego.status();
    perception::AxisBox box;
    for (int i = 0; i < 3; ++i) {
      box.min_m[i] = static_cast<float>(ego.value()[i]);
      box.max_m[i] = static_cast<float>(ego.value()[i + 3]);
    }
    d.crop.ego_box = box;
  }
  d.voxel_m = static_cast<float>(FLAGS_voxel_m);
  d.ground.cell_m = static_cast<float>(FLAGS_ground_cell_m);
  d.ground.height_m = static_cast<float>(FLAGS_ground_height_m);
  auto len = ParseNumberList("bus_length_range_m", FLAGS_bus_length_range_m, 2);
  auto wid = ParseNumberList("bus_width_range_m", FLAGS_bus_width_range_m, 2);
  auto hei = ParseNumberList("bus_height_range_m", FLAGS_bus_height_range_m, 2);
  auto size = ParseNumberList("bus_size_m", FLAGS_bus_size_m, 3);
  for (const auto* r : {&len, &wid, &hei, &size}) {
    if (!r->ok()) return r->status();
  }
  d.bus.min_length_m = len.value()[0];
  d.bus.max_length_m = len.value()[1];
  d.bus.min_width_m = wid.value()[0];
  d.bus.max_width_m = wid.value()[1];
  d.bus.min_height_m = hei.value()[0];
  d.bus.max_height_m = hei.value()[1];
  d.bus.max_bottom_above_ground_m = FLAGS_bus_max_bottom_m;
  d.bus_size.length_m = size.value()[0];
  d.bus_size.width_m = size.value()[1];
  d.bus_size.height_m = size.value()[2];
  o.los.paper.area_threshold_deg2 = FLAGS_area_threshold_deg2;
  o.los.paper.snr_threshold_dbhz = FLAGS_snr_threshold_dbhz;
  o.los.paper.theta_threshold_deg = FLAGS_theta_threshold_deg;
  o.los.margin_deg = FLAGS_margin_deg;
  if (!FLAGS_antenna_in_lidar_m.empty()) {
    auto a = ParseNumberList("antenna_in_lidar_m", FLAGS_antenna_in_lidar_m, 3);
    if (!a.ok()) return a.status();
    o.antenna_in_lidar_m = Eigen::Vector3d(a.value()[0], a.value()[1], a.value()[2]);
  }
  if (!FLAGS_static_heading_deg.empty()) {
    auto h = ParseNumberList("static_heading_deg", FLAGS_static_heading_deg, 1);
    if (!h.ok()) return h.status();
    o.static_heading_deg = h.value()[0];
  }
  const std::string invalid = o.Validate();
  if (!invalid.empty()) return R::Error(invalid);
  return o;
}

void WriteBox(std::FILE* f, const std::string& scan, const char* cls, const OrientedBox& b, int points, int extended) {
  std::fprintf(f, "%s,%s,%.3f,%.3f,%.3f,%.4f,%.3f,%.3f,%.3f,%d,%d\n", scan.c_str(), cls, b.center_m.x(), b.center_m.y(),
               b.center_m.z(), b.yaw_rad, b.length_m, b.width_m, b.height_m, points, extended);
}

void WriteBoxes(std::FILE* f, const std::string& scan, const DetectionResult& r) {
  for (const Detection& d : r.detections) WriteBox(f, scan, d.bus ? "bus" : "other", d.box, d.points, 0);
  for (const Detection& d : r.detections) {
    if (d.bus) WriteBox(f, scan, "bus", d.extended, d.points, 1);
  }
}

// One skyplot (paper Fig. 3 and 5): north up, azimuth clockwise, elevation
// rings every 30 deg; the buses' top edges filled down to the horizon.
Status WriteSkyplot(const std::string& path, const LidarEpochReport& e) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  constexpr double kC = 220.0, kR = 200.0;
  auto xy = [&](double az, double el, double* x, double* y) {
    const double r = kR * (kPi / 2 - std::max(el, 0.0)) / (kPi / 2);
    *x = kC + r * std::sin(az);
    *y = kC - r * std::cos(az);
  };
  std::fprintf(f, "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"440\" height=\"470\" font-family=\"sans-serif\" font-size=\"11\">\n");
  std::fprintf(f, "<rect width=\"440\" height=\"470\" fill=\"white\"/>\n");
  for (int el = 0; el < 90; el += 30) {
    std::fprintf(f, "<circle cx=\"%.0f\" cy=\"%.0f\" r=\"%.1f\" fill=\"none\" stroke=\"#bbb\"/>\n", kC, kC, kR * (90 - el) / 90.0);
  }
  std::fprintf(f, "<text x=\"%.0f\" y=\"14\" text-anchor=\"middle\">N</text>\n", kC);
  std::fprintf(f, "<text x=\"430\" y=\"%.0f\" text-anchor=\"end\">E</text>\n", kC + 4);
  for (size_t i = 0; i < e.edges.size(); ++i) {
    const perception::SkyplotEdge& edge = e.edges[i];
    if (edge.top.empty()) continue;
    std::fprintf(f, "<polygon fill=\"#4060a0\" fill-opacity=\"0.35\" stroke=\"#203060\" stroke-width=\"1.5\" points=\"");
    double x, y;
    for (const AzEl& p : edge.top) {
      xy(p.azimuth_rad, p.elevation_rad, &x, &y);
      std::fprintf(f, "%.1f,%.1f ", x, y);
    }
    for (auto it = edge.top.rbegin(); it != edge.top.rend(); ++it) {
      xy(it->azimuth_rad, 0.0, &x, &y);
      std::fprintf(f, "%.1f,%.1f ", x, y);
    }
    std::fprintf(f, "\"/>\n");
  }
  for (size_t i = 0; i < e.sats.size(); ++i) {
    const char* color = "#888";
    switch (e.los[i].state) {
      case LosState::kLos: color = "#2a2"; break;
      case LosState::kNlos: color = "#d22"; break;
      case LosState::kNearBoundary: color = "#e90"; break;
      default: break;
    }
    double x, y;
    xy(e.sats[i].azel.azimuth_rad, e.sats[i].azel.elevation_rad, &x, &y);
    std::fprintf(f, "<circle cx=\"%.1f\" cy=\"%.1f\" r=\"7\" fill=\"%s\"><title>%s %s</title></circle>\n", x, y, color,
                 e.sats[i].sat.ToString().c_str(), e.los[i].reason.c_str());
    std::fprintf(f, "<text x=\"%.1f\" y=\"%.1f\">%s</text>\n", x + 8, y - 6, e.sats[i].sat.ToString().c_str());
  }
  std::fprintf(f, "<text x=\"8\" y=\"458\">%s  buses %zu  (green LOS, red NLOS, orange near boundary)</text>\n",
               e.time.ToString().c_str(), e.buses_enu.size());
  std::fprintf(f, "</svg>\n");
  return std::fclose(f) == 0 ? Status::Ok() : Status::Error(path + ": write error");
}

// Scans of a directory (.pcd/.bin), sorted by name.
std::vector<std::string> ScanFiles(const std::string& dir) {
  std::vector<std::string> out;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string path = dir + "/" + e->d_name;
      if (perception::IsScanFile(path) && IsFile(path)) out.push_back(path);
    }
    ::closedir(d);
  }
  std::sort(out.begin(), out.end());
  return out;
}

int RunScans(const std::vector<std::string>& files, const LidarNlosOptions& o, std::FILE* boxes) {
  perception::BusDetector detector(o.detector);
  int buses = 0;
  for (const std::string& path : files) {
    auto scan = perception::ReadScan(path);
    if (!scan.ok()) {
      std::cerr << "skygraph_detect: " << scan.message() << "\n";
      return 1;
    }
    if (scan.value().nonfinite_dropped > 0) {
      std::cerr << "warning: " << path << ": " << scan.value().nonfinite_dropped << " non-finite points dropped\n";
    }
    const DetectionResult r = detector.Detect(scan.value().points);
    WriteBoxes(boxes, Basename(path), r);
    buses += r.NumBuses();
    std::cout << Basename(path) << ": " << r.input_points << " points, " << r.detections.size() << " clusters, "
              << r.NumBuses() << " bus(es)\n";
  }
  std::cout << files.size() << " scan(s), " << buses << " bus detection(s)\n";
  return 0;
}

int RunLog(const std::string& dir, const LidarNlosOptions& o, std::FILE* boxes) {
  auto paths = LocateLog(dir);
  if (!paths.ok()) {
    std::cerr << "skygraph_detect: " << paths.message() << "\n";
    return 1;
  }
  auto marker_r = LidarNlosMarker::Open(paths.value(), o);
  if (!marker_r.ok()) {
    std::cerr << "skygraph_detect: " << marker_r.message() << "\n";
    return 1;
  }
  LidarNlosMarker& marker = *marker_r.value();
  for (const std::string& w : marker.warnings()) std::cerr << "warning: " << w << "\n";
  // Receiver positions: truth.csv, else the snapshot solver (wls_esf).
  std::unique_ptr<Truth> truth;
  if (!paths->truth.empty()) {
    auto t = Truth::ReadCsv(paths->truth);
    if (!t.ok()) {
      std::cerr << "skygraph_detect: " << t.message() << "\n";
      return 1;
    }
    truth = std::make_unique<Truth>(std::move(t.value()));
  }
  auto nav = ReadRinexNavFiles(paths->nav);
  if (!nav.ok()) {
    std::cerr << "skygraph_detect: " << nav.message() << "\n";
    return 1;
  }
  auto obs_r = RinexObsReader::Open(paths->obs);
  if (!obs_r.ok()) {
    std::cerr << "skygraph_detect: " << obs_r.message() << "\n";
    return 1;
  }
  RinexObsReader& obs = *obs_r.value();
  const MeasurementOptions mopt;
  SnapshotOptions sopt;
  sopt.mode = SnapshotMode::kWlsEsf;
  const SnapshotSolver solver(sopt);
  Eigen::Vector3d last = obs.header().approx_position_ecef_m;
  std::FILE* nlos = std::fopen((FLAGS_out + "/nlos.csv").c_str(), "w");
  if (nlos == nullptr) {
    std::cerr << "skygraph_detect: " << FLAGS_out << "/nlos.csv: cannot write\n";
    return 1;
  }
  std::fputs("gps_week,gps_tow_s,sat,state,reason\n", nlos);
  int epochs = 0, matched = 0, no_position = 0, skyplots = 0, nlos_marks = 0;
  ObsEpoch epoch;
  while (obs.Next(&epoch)) {
    if (FLAGS_max_epochs > 0 && epochs >= FLAGS_max_epochs) break;
    ++epochs;
    if (marker.MatchScan(epoch.time) < 0) continue;
    MeasurementSet set = BuildMeasurementSet(epoch, nav.value(), mopt);
    Eigen::Vector3d pos;
    if (truth && truth->At(epoch.time, &pos)) {
      UpdateGeometry(pos, nav.value(), mopt, &set);
    } else {
      const EpochSolution sol = solver.Solve(nav.value(), mopt, last, &set);  // updates the geometry
      if (!sol.usable) {
        ++no_position;
        continue;
      }
      last = pos = sol.pos_ecef_m;
    }
    std::vector<LosMark> marks;
    auto r = marker.Mark(&set, &marks, MotionFromSet(set, pos));
    if (!r.ok()) {
      std::cerr << "skygraph_detect: " << r.message() << "\n";
      std::fclose(nlos);
      return 1;
    }
    if (!r.value()) continue;
    ++matched;
    for (const LosMark& m : marks) {
      std::string reason = m.reason;
      std::replace(reason.begin(), reason.end(), ',', ';');
      std::fprintf(nlos, "%d,%.3f,%s,%s,%s\n", m.time.week(), m.time.tow_s(), m.sat.ToString().c_str(),
                   LosStateName(m.state), reason.c_str());
      nlos_marks += m.state == LosState::kNlos ? 1 : 0;
    }
    if (!marker.last().buses_enu.empty() && skyplots < FLAGS_max_skyplots) {
      char name[96];
      std::snprintf(name, sizeof(name), "/skyplot_%d_%.3f.svg", set.time.week(), set.time.tow_s());
      const Status st = WriteSkyplot(FLAGS_out + name, marker.last());
      if (!st.ok()) {
        std::cerr << "skygraph_detect: " << st.message() << "\n";
        std::fclose(nlos);
        return 1;
      }
      ++skyplots;
    }
  }
  const bool bad = std::ferror(nlos) != 0;
  if (std::fclose(nlos) != 0 || bad) {
    std::cerr << "skygraph_detect: nlos.csv: write error\n";
    return 1;
  }
  // Every scan's boxes, after the epochs: a scan an epoch used is deskewed with its motion (cached).
  int buses = 0;
  for (size_t i = 0; i < marker.scans().size(); ++i) {
    auto det = marker.Detections(i);
    if (!det.ok()) {
      std::cerr << "skygraph_detect: " << det.message() << "\n";
      return 1;
    }
    WriteBoxes(boxes, Basename(marker.scans()[i].path), *det.value());
    buses += det.value()->NumBuses();
  }
  for (const std::string& m : obs.stats().messages) std::cerr << "warning: " << m << "\n";
  std::cout << marker.scans().size() << " scan(s), " << buses << " bus detection(s); " << epochs << " epoch(s), "
            << matched << " with a scan, " << no_position << " without a position; " << nlos_marks
            << " NLOS mark(s); " << skyplots << " skyplot(s)\n";
  return 0;
}

int Main() {
  if (FLAGS_input.empty() || FLAGS_out.empty()) {
    std::cerr << "skygraph_detect: --input and --out are required\n";
    return 2;
  }
  auto options = OptionsFromFlags();
  if (!options.ok()) {
    std::cerr << "skygraph_detect: " << options.message() << "\n";
    return 2;
  }
  if (!MakeDirs(FLAGS_out)) {
    std::cerr << "skygraph_detect: " << FLAGS_out << ": cannot create the output directory\n";
    return 2;
  }
  // The effective settings next to the outputs.
  if (std::FILE* f = std::fopen((FLAGS_out + "/skygraph_detect.flags").c_str(), "w")) {
    std::vector<gflags::CommandLineFlagInfo> flags;
    gflags::GetAllFlags(&flags);
    for (const auto& fl : flags) {
      if (fl.filename.find("skygraph_detect") != std::string::npos) std::fprintf(f, "--%s=%s\n", fl.name.c_str(), fl.current_value.c_str());
    }
    std::fclose(f);
  }
  std::FILE* boxes = std::fopen((FLAGS_out + "/boxes.csv").c_str(), "w");
  if (boxes == nullptr) {
    std::cerr << "skygraph_detect: " << FLAGS_out << "/boxes.csv: cannot write\n";
    return 1;
  }
  std::fputs("scan,class,cx,cy,cz,yaw_rad,length_m,width_m,height_m,points,extended\n", boxes);
  int rc = 0;
  if (IsDir(FLAGS_input) && IsFile(FLAGS_input + "/gnss/obs.rnx")) {
    rc = RunLog(FLAGS_input, options.value(), boxes);
  } else if (IsDir(FLAGS_input)) {
    const std::vector<std::string> files = ScanFiles(FLAGS_input);
    if (files.empty()) {
      std::cerr << "skygraph_detect: " << FLAGS_input << ": no .pcd or .bin scan (and not a log: no gnss/obs.rnx)\n";
      rc = 1;
    } else {
      rc = RunScans(files, options.value(), boxes);
    }
  } else if (IsFile(FLAGS_input)) {
    rc = RunScans({FLAGS_input}, options.value(), boxes);
  } else {
    std::cerr << "skygraph_detect: " << FLAGS_input << ": no such file or directory\n";
    rc = 2;
  }
  const bool bad = std::ferror(boxes) != 0;
  if (std::fclose(boxes) != 0 || bad) {
    std::cerr << "skygraph_detect: boxes.csv: write error\n";
    return 1;
  }
  return rc;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  gflags::SetUsageMessage("skygraph_detect --input=SCAN|DIR|LOG --out=DIR [--method=geometric|paper] ...");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return skygraph::Main();
}
