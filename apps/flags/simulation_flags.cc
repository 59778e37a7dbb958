#include "apps/flags/simulation_flags.h"

#include "apps/sim/family.h"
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

Result<ScenarioSource> ScenarioSourceFromFlags(const std::string& source_dir) {
  ScenarioSource source;
  const Status st = ScenarioFlags().Apply(&source);
  if (!st.ok()) return st;
  if (source.scenario.empty()) return Result<ScenarioSource>::Error("give --scenario=FILE");
  std::string& path = source.scenario;
  if (!PathExists(path) && path[0] != '/' && PathExists(source_dir + "/" + path)) path = source_dir + "/" + path;
  return source;
}

Result<sim::ScenarioOptions> ScenarioFromFlags(const std::string& source_dir) {
  auto source_or = ScenarioSourceFromFlags(source_dir);
  if (!source_or.ok()) return source_or.status();
  const ScenarioSource& source = source_or.value();
  auto scenario = sim::ReadScenarioFile(source.scenario);
  if (!scenario.ok()) return scenario.status();
  sim::ScenarioOptions o = scenario.value();
  for (const std::string& item : SplitList(source.set, '|')) {
    const Status applied = sim::ApplyScenarioFlag(item, "--set: ", 0, &o);
    if (!applied.ok()) return applied;
  }
  if (source.seed >= 0) o.seed = static_cast<uint64_t>(source.seed);
  if (!source.nav.empty()) o.nav = source.nav;
  auto drawn = sim::DrawScenario(o);  // a family's scene (its seed), else the scenario itself
  if (!drawn.ok()) return drawn.status();
  return Validated(drawn.value());
}

}  // namespace skygraph::flags
