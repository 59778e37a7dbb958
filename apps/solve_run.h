// What a solve run holds open (RunSolve, apps/solve_pipeline.h): the
// navigation data (every file merged), the observation file as a stream of
// epochs, the log's blocked.csv (the truth of the NLOS score), the NLOS
// marks (listed, LiDAR) and every mode with its outputs.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "apps/lidar_marks.h"
#include "apps/listed_marks.h"
#include "apps/log_reader.h"
#include "apps/mode_run.h"
#include "apps/run_summary.h"
#include "apps/solve_config.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"

namespace skygraph {

struct SolveRun {
  NavData nav;
  std::unique_ptr<RinexObsReader> obs;
  std::optional<LosMarks> blocked;    // the log's blocked.csv
  ListedMarks listed;                 // --exclude_sats, --nlos_file
  std::unique_ptr<LidarMarks> lidar;  // nullptr without LiDAR marks
  std::vector<std::unique_ptr<ModeRun>> modes;

  // The modes' last estimates, every output closed, the run's counts in *summary.
  Status Finish(RunSummary* summary);
};

// Opens everything in the order nav, observations, log, marks, modes;
// errors name the file (and line). Skipped navigation records are counted in
// *nav_stats. (Held by pointer: the modes point to nav.)
Result<std::unique_ptr<SolveRun>> OpenSolveRun(const SolveConfig& config, RinexNavStats* nav_stats);

}  // namespace skygraph
