// Flags of the simulated scenario (apps/sim/scenario.h ScenarioOptions):
// which scenario file, its overrides, the seed, a real navigation file.
// Shared by skygraph_simulate and skygraph_experiment.
#pragma once

#include <cstdint>
#include <string>

#include "apps/flags/flag_group.h"
#include "apps/sim/scenario.h"

namespace skygraph::flags {

// Where a scenario comes from.
struct ScenarioSource {
  std::string scenario = "config/scenarios/busstop_static.flags";  // scenario file
  std::string set;    // scenario flags overriding the file, '|' separated
  int64_t seed = -1;  // random seed; -1 keeps the scenario's
  std::string nav;    // a real RINEX navigation file instead of the synthetic constellation; "" keeps the scenario's
};

const FlagGroup<ScenarioSource>& ScenarioFlags();

// The flags' scenario source with the file's path resolved (a relative path
// not found from the current directory is looked up in source_dir, the source
// tree the program was built from).
Result<ScenarioSource> ScenarioSourceFromFlags(const std::string& source_dir);

// The scenario file (resolved as above) with --set, --seed and --nav
// applied; a scene family's file (--family) gives the scene its seed draws
// (apps/sim/family.h). Validated; errors name the file and line, or the
// override.
Result<sim::ScenarioOptions> ScenarioFromFlags(const std::string& source_dir);

}  // namespace skygraph::flags
