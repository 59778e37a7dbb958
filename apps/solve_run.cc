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
  if (config.measurement.iono == IonoModel::kAuto) {
    run->dual_iono = std::make_unique<DualFrequencyIonosphere>(config.measurement.dual_iono);
  }
  auto obs = RinexObsReader::Open(config.obs_path, config.obs_codes);
  if (!obs.ok()) return obs.status();
  run->obs = std::move(obs.value());
  const Eigen::Vector3d& start = run->obs->header().approx_position_ecef_m;  // where the modes start
  LogPaths log;
  if (!config.log_dir.empty()) {
    auto located = LocateLog(config.log_dir);
    if (!located.ok()) return located.status();
    log = located.value();
    if (!log.blocked.empty()) {
      auto blocked = LosMarkStream::Open(log.blocked);
      if (!blocked.ok()) return blocked.status();
      run->blocked = std::move(blocked.value());
    }
  }
  run->truth = config.truth;
  auto listed = ListedMarks::Open(config);
  if (!listed.ok()) return listed.status();
  run->listed = std::move(listed.value());
  auto lidar = LidarMarks::Open(config, log, run->nav, start);
  if (!lidar.ok()) return lidar.status();
  run->lidar = std::move(lidar.value());
  auto modes = OpenModeRuns(config, run->nav, start);
  if (!modes.ok()) return modes.status();
  run->modes = std::move(modes.value());
  for (const auto& mode : run->modes) mode->UseIonoCalibration(run->dual_iono.get());
  return run;
}

Status SolveRun::Finish(RunSummary* summary, InputFaults* faults) {
  summary->obs_stats = obs->stats();
  summary->iono_source = nav.gps_iono_source;
  summary->iono_file = nav.gps_iono_file;
  summary->bds_iono_source = nav.bds_iono_source;
  if (dual_iono) summary->dual_iono_restarts = dual_iono->restarts();
  if (lidar) {
    lidar->CountUnused(faults);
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
  if (summary->has_truth && !summary->modes.empty()) {
    faults->epochs_without_truth = summary->modes.front().epochs - summary->modes.front().truth_epochs;
  }
  summary->nlos_marks_applied = listed.applied() + (lidar ? lidar->applied() : 0);
  summary->nlos_marks_possible_bus = lidar ? lidar->possible_applied() : 0;
  summary->nlos_marks_near_boundary = lidar ? lidar->near_boundary_applied() : 0;
  summary->nlos_possible_kept_by_pseudorange = lidar ? lidar->kept_by_pseudorange() : 0;
  summary->nlos_possible_untested = lidar ? lidar->possible_untested() : 0;
  summary->nlos_possible_strong_late = lidar ? lidar->strong_late_marks() : 0;
  summary->nlos_marks_unmatched = listed.unmatched();
  summary->has_nlos_score = blocked != nullptr;
  // The files read as the run went (docs/architecture.md): one that could not be read to its end fails the run.
  if (blocked && !blocked->error().empty()) return Status::Error(blocked->error());
  if (!listed.error().empty()) return Status::Error(listed.error());
  if (truth && !truth->error().empty()) return Status::Error(truth->error());
  return Status::Ok();
}

}  // namespace skygraph
