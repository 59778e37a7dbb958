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
  if (!config.out_dir.empty()) {
    auto csv = OutputFile::Open(config.out_dir + "/nlos.csv");
    if (!csv.ok()) return csv.status();
    marks->csv_ = std::move(csv.value());
    std::fputs(kLosMarkCsvHeader, marks->csv_->get());
  }
  return marks;
}

Status LidarMarks::Mark(MeasurementSet* set) {
  if (!IsPosition(position_)) {
    MeasurementSet copy = *set;
    const EpochSolution first = geometry_solver_.Solve(*nav_, measurement_, Eigen::Vector3d::Zero(), &copy);
    if (first.usable) position_ = first.pos_ecef_m;
  }
  if (!IsPosition(position_)) return Status::Ok();
  UpdateGeometry(position_, *nav_, measurement_, set);
  marks_.clear();
  auto served = marker_->Mark(set, &marks_, MotionFromSet(*set, position_));  // position and Doppler velocity
  if (!served.ok()) return served.status();
  if (served.value()) ++epochs_served_;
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

Status LidarMarks::Close() { return csv_ ? csv_->Close() : Status::Ok(); }

}  // namespace skygraph
