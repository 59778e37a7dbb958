#include "apps/flags/simulation_flags.h"

#include "core/file_util.h"

namespace skygraph::flags {

const FlagGroup<ScenarioSource>& ScenarioFlags() {
  using S = ScenarioSource;
  static const FlagGroup<S> group(
      "simulation", "simulated scenario (apps/sim/scenario.h ScenarioOptions; docs/simulator.md)",
      {
          Field("scenario", "scenario file to simulate (config/scenarios/*.flags)", &S::scenario),
          Field("set", "scenario flags overriding the file, '|' separated, e.g. \"duration_s=60|lidar=false\"",
                &S::set),
          Field("seed", "random seed of the simulation; -1 keeps the scenario's", &S::seed),
          Field("nav", "real RINEX navigation file instead of the synthetic constellation (scenario --nav)", &S::nav),
      });
  return group;
}

Result<sim::ScenarioOptions> ScenarioFromFlags(const std::string& source_dir) {
  ScenarioSource source;
  const Status st = ScenarioFlags().Apply(&source);
  if (!st.ok()) return st;
  if (source.scenario.empty()) return Result<sim::ScenarioOptions>::Error("give --scenario=FILE");
  std::string path = source.scenario;
  if (!PathExists(path) && path[0] != '/' && PathExists(source_dir + "/" + path)) path = source_dir + "/" + path;
  auto scenario = sim::ReadScenarioFile(path);
  if (!scenario.ok()) return scenario.status();
  sim::ScenarioOptions o = scenario.value();
  for (const std::string& item : SplitList(source.set, '|')) {
    const Status applied = sim::ApplyScenarioFlag(item, "--set: ", 0, &o);
    if (!applied.ok()) return applied;
  }
  if (source.seed >= 0) o.seed = static_cast<uint64_t>(source.seed);
  if (!source.nav.empty()) o.nav = source.nav;
  return Validated(o);
}

}  // namespace skygraph::flags
