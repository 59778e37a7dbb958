#include "apps/lidar_marks.h"

#include <cstdio>

namespace skygraph {
namespace {
// Satellite directions from the antenna: any position within a few km gives
// them to < 0.01 deg. A position nearer the Earth's centre is none.
bool IsPosition(const Eigen::Vector3d& p) { return p.norm() >= 6.0e6; }
}  // namespace

LidarMarks::LidarMarks(std::unique_ptr<LidarNlosMarker> marker, const SolveConfig& config, const NavData& nav,
                       const Eigen::Vector3d& start_ecef_m)
    : marker_(std::move(marker)),
      nav_(&nav),
      measurement_(config.measurement),
      geometry_solver_(SnapshotOptions{}),
      position_(start_ecef_m) {}

Result<std::unique_ptr<LidarMarks>> LidarMarks::Open(const SolveConfig& config, const LogPaths& log,
                                                     const NavData& nav, const Eigen::Vector3d& start_ecef_m) {
  using R = Result<std::unique_ptr<LidarMarks>>;
  if (config.nlos_method.empty()) return std::unique_ptr<LidarMarks>();
  if (log.lidar_index.empty()) {
    return R::Error(config.log_dir + "/lidar/index.csv: missing (--nlos_method=" + config.nlos_method +
                    " needs the log's LiDAR scans)");
  }
  LidarNlosOptions options = config.lidar;
  options.method = config.nlos_method;
  auto marker = LidarNlosMarker::Open(log, options);
  if (!marker.ok()) return marker.status();
  std::unique_ptr<LidarMarks> marks(new LidarMarks(std::move(marker.value()), config, nav, start_ecef_m));
  const LidarMarks* self = marks.get();
  marks->marker_->SetResidualSource(ResidualsAgainstOthers(&nav, config.measurement, config.snapshot,
                                                           config.lidar.consistency,
                                                           [self] { return self->position_; }));
  if (!config.out_dir.empty()) {
    auto csv = OutputFile::Open(config.out_dir + "/nlos.csv");
    if (!csv.ok()) return csv.status();
    marks->csv_ = std::move(csv.value());
    std::fputs(kLosMarkCsvHeader, marks->csv_->get());
    auto sky = LidarSkyOutput::Open(config.out_dir);
    if (!sky.ok()) return sky.status();
    marks->sky_ = std::move(sky.value());
  }
  return marks;
}

void LidarMarks::Observe(MeasurementSet* set) {
  if (!IsPosition(position_)) {
    MeasurementSet copy = *set;
    const EpochSolution first = geometry_solver_.Solve(*nav_, measurement_, Eigen::Vector3d::Zero(), &copy);
    if (first.usable) position_ = first.pos_ecef_m;
  }
  if (!IsPosition(position_)) return;
  UpdateGeometry(position_, *nav_, measurement_, set);
  marker_->Observe(set->time, MotionFromSet(*set, position_), set);  // position, Doppler velocity, C/N0
}

Status LidarMarks::Mark(MeasurementSet* set, InputFaults* faults) {
  if (!IsPosition(position_)) return Status::Ok();
  UpdateGeometry(position_, *nav_, measurement_, set);
  // The scan and its attitude first: a scan that cannot be read, or no
  // attitude, leaves the epoch unmarked (counted, the index row named).
  const int scan = marker_->MatchScan(set->time);
  if (scan >= 0) {
    const LidarScanEntry& entry = marker_->scans()[scan];
    const std::string row = marker_->index_path() + ":" + std::to_string(entry.line) + ": ";
    if (unreadable_.count(scan)) return Status::Ok();
    // Read, not detected: Mark detects it with the epoch's motion (deskew, tracking).
    if (!marker_->IsDetected(static_cast<size_t>(scan))) {
      auto read = marker_->ReadScanAt(static_cast<size_t>(scan));
      if (!read.ok()) {
        unreadable_.insert(scan);
        ++faults->lidar_scans_unreadable;
        faults->Message(row + read.message() + ": the epochs of this scan are not marked");
        return Status::Ok();
      }
    }
    const size_t dropped = marker_->points_dropped(static_cast<size_t>(scan));
    if (served_.insert(scan).second && dropped > 0) {
      faults->lidar_points_dropped += static_cast<int>(dropped);
      faults->Message(row + entry.path + ": " + std::to_string(dropped) +
                      " points with a NaN or infinite coordinate dropped");
    }
    auto att = marker_->AttitudeAt(entry.time);
    if (!att.ok()) {
      ++faults->lidar_epochs_without_attitude;
      faults->Message(row + att.message() + ": epoch not marked");
      return Status::Ok();
    }
  }
  marks_.clear();
  auto served = marker_->MarkObserved(set, &marks_);
  if (!served.ok()) return served.status();
  if (served.value()) ++epochs_served_;
  if (served.value() && sky_) {
    const LidarEpochReport& seen = marker_->last();
    auto detections = marker_->Detections(static_cast<size_t>(seen.scan));  // cached by Mark
    if (!detections.ok()) return detections.status();
    const std::string& path = marker_->scans()[seen.scan].path;
    sky_->Write(seen, path.substr(path.find_last_of('/') + 1), *detections.value(), marker_->antenna_in_lidar_m());
  }
  for (const LosMark& m : marks_) {
    if (m.state == LosState::kNlos) ++applied_;
    if (csv_) {
      std::fputs(LosMarkCsvRow(m).c_str(), csv_->get());
    }
  }
  return Status::Ok();
}

void LidarMarks::SeeFrom(const Eigen::Vector3d& fix_ecef_m) {
  if (fix_ecef_m.norm() > 6.0e6) position_ = fix_ecef_m;
}

void LidarMarks::CountUnused(InputFaults* faults) const {
  faults->lidar_scans_unused =
      static_cast<int>(marker_->scans().size() - served_.size() - unreadable_.size());
}

Status LidarMarks::Close() {
  if (sky_) {
    const Status st = sky_->Close();
    if (!st.ok()) return st;
  }
  return csv_ ? csv_->Close() : Status::Ok();
}

}  // namespace skygraph
