// skygraph_detect: LiDAR bus detection (issue 3) on one scan, a directory of
// scans, or a log (docs/log_format.md). Writes DIR/boxes.csv (every cluster's
// measured box, buses' extended boxes), and for a log DIR/nlos.csv (per epoch
// and satellite: state and reason) and SVG skyplots of the epochs with a bus.
// docs/skygraph_detect.md lists the flags and the outputs.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/flags/lidar_nlos_flags.h"
#include "apps/flags/measurement_flags.h"
#include "apps/flags/program.h"
#include "apps/flags/progress_flags.h"
#include "apps/flags/snapshot_flags.h"
#include "apps/lidar_nlos.h"
#include "apps/lidar_sky_output.h"
#include "apps/log_reader.h"
#include "apps/report/svg_plot.h"
#include "core/constants.h"
#include "core/file_util.h"
#include "core/geodesy.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "core/snapshot_solver.h"
#include "core/solution_io.h"
#include "perception/scan_io.h"

namespace skygraph {
namespace {

using perception::DetectionResult;

std::string Basename(const std::string& p) {
  const size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

using flags::Field;

// What skygraph_detect reads and writes.
struct DetectIo {
  std::string input;      // one scan, a directory of scans, or a log
  std::string out;        // output directory
  int max_skyplots = 50;  // at most this many SVG skyplots (epochs with a bus), 0: none
  int max_epochs = 0;     // stop after this many GNSS epochs (0: all)
};

const flags::FlagGroup<DetectIo>& DetectIoFlags() {
  static const flags::FlagGroup<DetectIo> group(
      "skygraph_detect", "skygraph_detect: inputs and outputs",
      {
          Field("input", "one scan (.pcd, KITTI .bin), a directory of scans, or a log directory", &DetectIo::input),
          Field("out", "output directory (created)", &DetectIo::out),
          Field("max_skyplots", "at most this many SVG skyplots (epochs with a bus), 0: none", &DetectIo::max_skyplots),
          Field("max_epochs", "stop after this many GNSS epochs (0: all)", &DetectIo::max_epochs),
      });
  return group;
}

// The receiver positions of a log's epochs come from the snapshot solver
// (measurement and weighting groups); the marks from the LiDAR groups.
const flags::Program& DetectProgram() {
  static const flags::Program program{
      "skygraph_detect",
      "LiDAR bus detection and per-satellite NLOS marks on scans or a log (docs/skygraph_detect.md)",
      "skygraph_detect --input=SCAN.pcd|SCAN.bin --out=OUT\n"
      "skygraph_detect --input=DIR_OF_SCANS --out=OUT\n"
      "skygraph_detect --input=LOG --out=OUT [--nlos_method=paper]",
      flags::Concat(flags::Concat({&DetectIoFlags(), &flags::MeasurementFlags(), &flags::SnapshotFlags()},
                                  flags::LidarMarkFlagGroups()),
                    {&flags::ProgressFlags()})};
  return program;
}

// Everything a run needs from the flags (usage errors).
struct DetectConfig {
  DetectIo io;
  MeasurementOptions measurement;
  SnapshotOptions snapshot;  // wls_esf: the receiver position of each epoch
  LidarNlosOptions lidar;
  ProgressOptions progress;  // bars over the scans and the epochs
};

Result<DetectConfig> ConfigFromFlags() {
  using R = Result<DetectConfig>;
  DetectConfig c;
  const Status st = DetectIoFlags().Apply(&c.io);
  if (!st.ok()) return st;
  if (c.io.input.empty() || c.io.out.empty()) return R::Error("--input and --out are required");
  auto measurement = flags::MeasurementOptionsFromFlags();
  if (!measurement.ok()) return measurement.status();
  auto snapshot = flags::SnapshotOptionsFromFlags();
  if (!snapshot.ok()) return snapshot.status();
  auto lidar = flags::LidarMarkOptionsFromFlags(snapshot->paper.threshold_dbhz);
  if (!lidar.ok()) return lidar.status();
  if (lidar->nlos_method == "none") return R::Error("--nlos_method=none: skygraph_detect marks NLOS (auto, geometric or paper)");
  auto progress = flags::ProgressOptionsFromFlags();
  if (!progress.ok()) return progress.status();
  c.progress = progress.value();
  c.measurement = measurement.value();
  c.snapshot = snapshot.value();
  c.snapshot.mode = SnapshotMode::kWlsEsf;
  c.lidar = lidar->marker;
  return c;
}

// One skyplot (paper Fig. 3 and 5), drawn as the report draws it
// (apps/report/svg_plot.h RenderSkyplot).
Status WriteSkyplot(const std::string& path, const LidarEpochReport& e) {
  report::Skyplot plot;
  plot.title = e.time.ToString() + ", " + std::to_string(e.buses_enu.size()) + " bus(es)";
  for (size_t i = 0; i < e.sats.size(); ++i) {
    const std::string id = e.sats[i].sat.ToString();
    const std::string state = i < e.los.size() ? LosStateName(e.los[i].state) : "unknown";
    plot.sats.push_back({id, e.sats[i].azel.azimuth_rad * kRadToDeg, e.sats[i].azel.elevation_rad * kRadToDeg, state,
                         id + " " + state + (i < e.los.size() ? ": " + e.los[i].reason : "")});
  }
  for (const perception::SkyplotEdge& edge : e.edges) {
    std::vector<std::pair<double, double>> top;
    for (const AzEl& p : edge.top) top.emplace_back(p.azimuth_rad * kRadToDeg, p.elevation_rad * kRadToDeg);
    plot.edges.push_back(top);
  }
  auto file = OutputFile::Open(path);
  if (!file.ok()) return file.status();
  std::fputs(report::RenderSkyplot(plot).c_str(), file.value()->get());
  return file.value()->Close();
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

int RunScans(const std::vector<std::string>& files, const DetectConfig& c, std::FILE* boxes) {
  perception::BusDetector detector(c.lidar.detector);
  int buses = 0, possible = 0;
  ProgressBar bar("detect", "scans", c.progress);
  for (const std::string& path : files) {
    auto scan = perception::ReadScan(path);
    if (!scan.ok()) {
      std::cerr << "skygraph_detect: " << scan.message() << "\n";
      return flags::kExitBadData;
    }
    if (scan.value().nonfinite_dropped > 0) {
      std::cerr << "warning: " << path << ": " << scan.value().nonfinite_dropped << " non-finite points dropped\n";
    }
    const DetectionResult r = detector.Detect(scan.value().points);
    WriteBoxRows(boxes, Basename(path), r);
    buses += r.NumBuses();
    possible += r.NumPossible();
    bar.Clear();
    char z0[32];
    std::snprintf(z0, sizeof(z0), "%.2f", r.ground_z0_m);
    std::cout << Basename(path) << ": " << r.input_points << " points, " << r.detections.size() << " clusters, "
              << r.NumBuses() << " bus(es), " << r.NumPossible() << " possible; ground z0 "
              << z0 << " m\n";
    std::cout.flush();
    bar.Update(static_cast<int64_t>(&path - files.data()) + 1, static_cast<int64_t>(files.size()));
  }
  bar.Finish();
  std::cout << files.size() << " scan(s), " << buses << " bus detection(s), " << possible << " possible bus(es)\n";
  return flags::kExitOk;
}

int RunLog(const DetectConfig& c, std::FILE* boxes) {
  auto paths = LocateLog(c.io.input);
  if (!paths.ok()) {
    std::cerr << "skygraph_detect: " << paths.message() << "\n";
    return flags::kExitBadData;
  }
  auto marker_r = LidarNlosMarker::Open(paths.value(), c.lidar);
  if (!marker_r.ok()) {
    std::cerr << "skygraph_detect: " << marker_r.message() << "\n";
    return flags::kExitBadData;
  }
  LidarNlosMarker& marker = *marker_r.value();
  for (const std::string& w : marker.warnings()) std::cerr << "warning: " << w << "\n";
  // Receiver positions: truth.csv, else the snapshot solver (wls_esf).
  std::unique_ptr<Truth> truth;
  if (!paths->truth.empty()) {
    auto t = Truth::ReadCsv(paths->truth);
    if (!t.ok()) {
      std::cerr << "skygraph_detect: " << t.message() << "\n";
      return flags::kExitBadData;
    }
    truth = std::make_unique<Truth>(std::move(t.value()));
  }
  auto nav = ReadRinexNavFiles(paths->nav);
  if (!nav.ok()) {
    std::cerr << "skygraph_detect: " << nav.message() << "\n";
    return flags::kExitBadData;
  }
  auto obs_r = RinexObsReader::Open(paths->obs);
  if (!obs_r.ok()) {
    std::cerr << "skygraph_detect: " << obs_r.message() << "\n";
    return flags::kExitBadData;
  }
  RinexObsReader& obs = *obs_r.value();
  const MeasurementOptions& mopt = c.measurement;
  const SnapshotSolver solver(c.snapshot);
  Eigen::Vector3d last = obs.header().approx_position_ecef_m;
  // A possible bus's candidates are tested against the fix of the others (step 9).
  marker.SetResidualSource(
      ResidualsAgainstOthers(&nav.value(), mopt, c.snapshot, c.lidar.consistency, [&last] { return last; }));
  std::FILE* nlos = std::fopen((c.io.out + "/nlos.csv").c_str(), "w");
  if (nlos == nullptr) {
    std::cerr << "skygraph_detect: " << c.io.out << "/nlos.csv: cannot write\n";
    return flags::kExitBadData;
  }
  std::fputs(kLosMarkCsvHeader, nlos);
  int epochs = 0, matched = 0, no_position = 0, skyplots = 0, nlos_marks = 0;
  // An epoch is observed at once (the rig's motion) and marked once the
  // epochs up to --lidar_track_lag_s after it are read (the backward pass).
  std::deque<MeasurementSet> pending;
  const auto mark = [&](MeasurementSet* set) -> Status {
    std::vector<LosMark> marks;
    auto r = marker.MarkObserved(set, &marks);
    if (!r.ok()) return r.status();
    if (!r.value()) return Status::Ok();
    ++matched;
    for (const LosMark& m : marks) {
      std::fputs(LosMarkCsvRow(m).c_str(), nlos);
      nlos_marks += m.state == LosState::kNlos ? 1 : 0;
    }
    if (!marker.last().buses_enu.empty() && skyplots < c.io.max_skyplots) {
      char name[96];
      std::snprintf(name, sizeof(name), "/skyplot_%d_%.3f.svg", set->time.week(), set->time.tow_s());
      const Status st = WriteSkyplot(c.io.out + name, marker.last());
      if (!st.ok()) return st;
      ++skyplots;
    }
    return Status::Ok();
  };
  ObsEpoch epoch;
  ProgressBar epoch_bar("epochs", "epochs", c.progress);
  Status failed = Status::Ok();
  while (failed.ok() && obs.Next(&epoch)) {
    if (c.io.max_epochs > 0 && epochs >= c.io.max_epochs) break;
    ++epochs;
    epoch_bar.UpdateFraction(epochs, obs.FractionRead());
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
    marker.Observe(set.time, MotionFromSet(set, pos), &set);
    pending.push_back(std::move(set));
    const GpsTime newest = pending.back().time;
    while (failed.ok() && !pending.empty() && marker.Due(pending.front().time, newest)) {
      failed = mark(&pending.front());
      pending.pop_front();
    }
  }
  for (; failed.ok() && !pending.empty(); pending.pop_front()) failed = mark(&pending.front());
  if (!failed.ok()) {
    std::cerr << "skygraph_detect: " << failed.message() << "\n";
    std::fclose(nlos);
    return flags::kExitBadData;
  }
  epoch_bar.Finish();
  const bool bad = std::ferror(nlos) != 0;
  if (std::fclose(nlos) != 0 || bad) {
    std::cerr << "skygraph_detect: nlos.csv: write error\n";
    return flags::kExitBadData;
  }
  // Every scan's boxes, after the epochs: a scan an epoch used is deskewed with its motion (cached).
  int buses = 0, possible = 0;
  ProgressBar scan_bar("detect", "scans", c.progress);
  for (size_t i = 0; i < marker.scans().size(); ++i) {
    auto det = marker.Detections(i);
    if (!det.ok()) {
      std::cerr << "skygraph_detect: " << det.message() << "\n";
      return flags::kExitBadData;
    }
    WriteBoxRows(boxes, Basename(marker.scans()[i].path), *det.value());
    buses += det.value()->NumBuses();
    possible += det.value()->NumPossible();
    scan_bar.Update(static_cast<int64_t>(i + 1), static_cast<int64_t>(marker.scans().size()));
  }
  scan_bar.Finish();
  for (const std::string& m : obs.stats().messages) std::cerr << "warning: " << m << "\n";
  std::cout << marker.scans().size() << " scan(s), " << buses << " bus detection(s), " << possible
            << " possible bus(es); " << epochs << " epoch(s), "
            << matched << " with a scan, " << no_position << " without a position; " << nlos_marks
            << " NLOS mark(s); " << skyplots << " skyplot(s)\n";
  return flags::kExitOk;
}

int Main() {
  auto config = ConfigFromFlags();
  if (!config.ok()) {
    std::cerr << "skygraph_detect: " << config.message() << "\n";
    return flags::kExitUsage;
  }
  const DetectConfig& c = config.value();
  if (!MakeDirs(c.io.out)) {
    std::cerr << "skygraph_detect: " << c.io.out << ": cannot create the output directory\n";
    return flags::kExitBadData;
  }
  const Status settings = flags::WriteEffectiveFlagFile(c.io.out + "/skygraph_detect.flags", DetectProgram());
  if (!settings.ok()) {
    std::cerr << "skygraph_detect: " << settings.message() << "\n";
    return flags::kExitBadData;
  }
  std::FILE* boxes = std::fopen((c.io.out + "/boxes.csv").c_str(), "w");
  if (boxes == nullptr) {
    std::cerr << "skygraph_detect: " << c.io.out << "/boxes.csv: cannot write\n";
    return flags::kExitBadData;
  }
  std::fputs(kBoxesCsvHeader, boxes);
  int rc = flags::kExitOk;
  const std::string& input = c.io.input;
  if (IsDir(input) && IsFile(input + "/gnss/obs.rnx")) {
    rc = RunLog(c, boxes);
  } else if (IsDir(input)) {
    const std::vector<std::string> files = ScanFiles(input);
    if (files.empty()) {
      std::cerr << "skygraph_detect: " << input << ": no .pcd or .bin scan (and not a log: no gnss/obs.rnx)\n";
      rc = flags::kExitBadData;
    } else {
      rc = RunScans(files, c, boxes);
    }
  } else if (IsFile(input)) {
    rc = RunScans({input}, c, boxes);
  } else {
    std::cerr << "skygraph_detect: " << input << ": no such file or directory\n";
    rc = flags::kExitBadData;
  }
  const bool bad = std::ferror(boxes) != 0;
  if (std::fclose(boxes) != 0 || bad) {
    std::cerr << "skygraph_detect: boxes.csv: write error\n";
    return flags::kExitBadData;
  }
  return rc;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) { return skygraph::flags::RunProgram(skygraph::DetectProgram(), argc, argv, skygraph::Main); }
