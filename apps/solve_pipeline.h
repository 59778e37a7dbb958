// The solve run behind skygraph_solve and skygraph_experiment: stream the
// observation file and, per epoch, build the measurement set, mark NLOS
// (the user's list and file, the log's LiDAR), give the epoch to every mode
// and record what comes back (docs/architecture.md, "data flow").
#pragma once

#include "apps/run_summary.h"
#include "apps/solve_config.h"

namespace skygraph {

// Errors name the file (and line) or the bad setting; nothing is written
// after one (the outputs opened so far are closed).
Result<RunSummary> RunSolve(const SolveConfig& config);

}  // namespace skygraph
