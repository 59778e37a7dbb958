// Scenario files of the simulator (config/scenarios/*.flags): every flag and
// ScenarioOptions::Validate; an accepted scenario's ToFlags() reads back.
#include "apps/sim/scenario.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(scenario) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, "_scenario.flags");
  auto scenario = sim::ReadScenarioFile(path);
  if (!scenario.ok()) {
    fuzz::CheckNamesFile(scenario.message(), path);
    return 0;
  }
  FUZZ_CHECK(scenario->Validate().empty(), scenario->Validate());
  const std::string flags = scenario->ToFlags();
  const std::string again = fuzz::WriteTempFile(reinterpret_cast<const uint8_t*>(flags.data()), flags.size(),
                                                "_scenario_again.flags");
  auto reread = sim::ReadScenarioFile(again);
  FUZZ_CHECK(reread.ok(), "ToFlags() of an accepted scenario does not read back: " + reread.message());
  return 0;
}
