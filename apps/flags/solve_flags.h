// Flags of a solve run (apps/solve_config.h SolveConfig: the modes, the
// listed NLOS marks, the outputs) and the composition of every module's
// flags into a SolveConfig, shared by skygraph_solve and skygraph_experiment.
#pragma once

#include <vector>

#include "apps/flags/flag_group.h"
#include "apps/solve_config.h"

namespace skygraph::flags {

const FlagGroup<SolveConfig>& SolveRunFlags();

// The run's, the measurement's, the snapshot solvers' and the graph's groups.
std::vector<const FlagGroupBase*> SolveFlagGroups();

// A config with every module's options and the run's flags; the inputs
// (obs_path, nav_paths, log_dir, truth, out_dir) are the program's. The
// LiDAR marks: --nlos_method=auto is geometric when log_has_lidar, else none.
Result<SolveConfig> SolveConfigFromFlags(bool log_has_lidar);

}  // namespace skygraph::flags
