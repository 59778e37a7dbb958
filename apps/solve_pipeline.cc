#include "apps/solve_pipeline.h"

#include <chrono>
#include <deque>

#include "apps/input_faults.h"
#include "apps/nlos_score.h"
#include "apps/solve_run.h"

namespace skygraph {
namespace {
using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

Result<RunSummary> RunSolve(const SolveConfig& config) {
  const auto start = Clock::now();
  if (const std::string invalid = config.Validate(); !invalid.empty()) return Result<RunSummary>::Error(invalid);
  RunSummary summary;
  summary.has_truth = config.truth != nullptr;
  auto opened = OpenSolveRun(config, &summary.nav_stats);  // nav, observations, marks, modes and their outputs
  if (!opened.ok()) return opened.status();
  SolveRun& run = *opened.value();
  summary.read_time_s = SecondsSince(start);

  ProgressBar bar("solve", "epochs", config.progress);
  ObsEpoch epoch;
  InputChecks checks(config.obs_path);  // faults beyond the readers' counts (summary.json "faults")
  // An epoch read is observed by the LiDAR marks at once (the rig's motion),
  // and solved once the epochs up to --lidar_track_lag_s after it are read:
  // its marks then use the scans after it too (0: at once).
  std::deque<MeasurementSet> pending;
  const auto solve_epoch = [&](MeasurementSet* set) -> Status {
    // --iono=auto: the smoothed dual-frequency delays calibrate the broadcast
    // model, evaluated where the first mode last was.
    if (run.dual_iono) run.dual_iono->Apply(set, run.nav, config.measurement, run.modes.front()->mode().position());
    if (run.lidar) {
      // The nearest scan's buses (Algorithm 1, eq. (1)-(3), extended as in
      // Fig. 2) in the skyplot: Algorithm 2 or the ray test per satellite.
      const Status st = run.lidar->Mark(set, &checks.faults());
      if (!st.ok()) return st;
      for (const auto& mode : run.modes) run.lidar->SeeFrom(mode->mode().position());
    }
    run.listed.Apply(set);  // --exclude_sats, --nlos_file: after the LiDAR's, so that the user's marks win
    if (run.blocked) ScoreEpoch(*set, run.blocked->At(set->time, config.nlos_time_tolerance_s), &summary.nlos);
    for (const auto& mode : run.modes) mode->AddEpoch(set);  // eq. (7)-(8) snapshot, or the factor graph
    return Status::Ok();
  };
  while (run.obs->Next(&epoch) && !(config.max_epochs > 0 && summary.epochs >= config.max_epochs)) {
    ++summary.epochs;
    if (!checks.InOrder(epoch)) continue;  // duplicated or backwards: counted
    // Transmission time, satellite position and clock, group delay of every tracked satellite.
    pending.push_back(BuildMeasurementSet(epoch, run.nav, config.measurement));
    checks.Count(pending.back());
    if (run.lidar) run.lidar->Observe(&pending.back());
    const GpsTime newest = pending.back().time;
    while (!pending.empty() && (!run.lidar || run.lidar->Due(pending.front().time, newest))) {
      const Status st = solve_epoch(&pending.front());
      if (!st.ok()) return st;
      pending.pop_front();
    }
    bar.UpdateFraction(summary.epochs, config.max_epochs > 0 ? double(summary.epochs) / config.max_epochs
                                                             : run.obs->FractionRead());
  }
  for (; !pending.empty(); pending.pop_front()) {
    const Status st = solve_epoch(&pending.front());
    if (!st.ok()) return st;
  }
  bar.Finish();

  const Status st = run.Finish(&summary, &checks.faults());  // the modes' last estimates, outputs closed
  if (!st.ok()) return st;
  summary.faults = checks.faults();
  summary.total_time_s = SecondsSince(start);
  return summary;
}

}  // namespace skygraph
