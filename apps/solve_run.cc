#include "apps/solve_run.h"

namespace skygraph {

Result<std::unique_ptr<SolveRun>> OpenSolveRun(const SolveConfig& config, RinexNavStats* nav_stats) {
  using R = Result<std::unique_ptr<SolveRun>>;
  auto run = std::make_unique<SolveRun>();
  auto nav = ReadRinexNavFiles(config.nav_paths, nav_stats);
  if (!nav.ok()) return nav.status();
  run->nav = std::move(nav.value());
  if (run->nav.NumKepler() + run->nav.NumGlonass() == 0) {
    return R::Error(config.nav_paths.front() + ": no usable ephemeris in the navigation file(s)");
  }
  auto obs = RinexObsReader::Open(config.obs_path);
  if (!obs.ok()) return obs.status();
  run->obs = std::move(obs.value());
  const Eigen::Vector3d& start = run->obs->header().approx_position_ecef_m;  // where the modes start
  LogPaths log;
  if (!config.log_dir.empty()) {
    auto located = LocateLog(config.log_dir);
    if (!located.ok()) return located.status();
    log = located.value();
    if (!log.blocked.empty()) {
      auto blocked = LosMarks::ReadCsv(log.blocked);
      if (!blocked.ok()) return blocked.status();
      run->blocked = std::move(blocked.value());
    }
  }
  auto listed = ListedMarks::Open(config);
  if (!listed.ok()) return listed.status();
  run->listed = std::move(listed.value());
  auto lidar = LidarMarks::Open(config, log, run->nav, start);
  if (!lidar.ok()) return lidar.status();
  run->lidar = std::move(lidar.value());
  auto modes = OpenModeRuns(config, run->nav, start);
  if (!modes.ok()) return modes.status();
  run->modes = std::move(modes.value());
  return run;
}

Status SolveRun::Finish(RunSummary* summary) {
  summary->obs_stats = obs->stats();
  if (lidar) {
    const Status st = lidar->Close();
    if (!st.ok()) return st;
    summary->lidar_epochs = lidar->epochs_served();
    summary->lidar_scans_detected = lidar->scans_detected();
  }
  for (const auto& mode : modes) {
    auto m = mode->Finish();  // the smoothed window's and the batch's last estimates
    if (!m.ok()) return m.status();
    summary->modes.push_back(m.value());
  }
  summary->nlos_marks_applied = listed.applied() + (lidar ? lidar->applied() : 0);
  summary->nlos_marks_unmatched = listed.unmatched();
  summary->has_nlos_score = blocked.has_value();
  return Status::Ok();
}

}  // namespace skygraph
