#include "apps/solve_pipeline.h"

#include <chrono>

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

  ObsEpoch epoch;
  while (run.obs->Next(&epoch) && !(config.max_epochs > 0 && summary.epochs >= config.max_epochs)) {
    ++summary.epochs;
    // Transmission time, satellite position and clock, group delay of every tracked satellite.
    MeasurementSet set = BuildMeasurementSet(epoch, run.nav, config.measurement);
    run.listed.Apply(&set);  // --exclude_sats, --nlos_file
    if (run.lidar) {
      // The nearest scan's buses (Algorithm 1, eq. (1)-(3), extended as in
      // Fig. 2) in the skyplot: Algorithm 2 or the ray test per satellite.
      const Status st = run.lidar->Mark(&set);
      if (!st.ok()) return st;
      for (const auto& mode : run.modes) run.lidar->SeeFrom(mode->mode().position());
    }
    if (run.blocked) ScoreEpoch(set, run.blocked->At(set.time, config.nlos_time_tolerance_s), &summary.nlos);
    for (const auto& mode : run.modes) mode->AddEpoch(&set);  // eq. (7)-(8) snapshot, or the factor graph
  }

  const Status st = run.Finish(&summary);  // the modes' last estimates, outputs closed
  if (!st.ok()) return st;
  summary.total_time_s = SecondsSince(start);
  return summary;
}

}  // namespace skygraph
