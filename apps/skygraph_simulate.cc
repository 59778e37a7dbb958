// skygraph_simulate: writes a simulated log (../shared/docs/log_format.md)
// from a scenario file (config/scenarios/*.flags). docs/simulator.md
// describes the scenario flags and every modelled error.
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "apps/sim/family.h"
#include "apps/sim/simulator.h"

DEFINE_string(scenario, "", "scenario file (config/scenarios/*.flags)");
DEFINE_string(out, "", "log directory to write (created)");
DEFINE_int64(seed, -1, "random seed (of a family: which scene); -1 keeps the scenario's --seed");
DEFINE_string(nav, "", "real RINEX navigation file instead of the synthetic constellation (scenario --nav)");
DEFINE_string(set, "", "scenario flags overriding the file, '|' separated, e.g. \"duration_s=60|lidar=false\"");

namespace skygraph {
namespace {

int Main() {
  if (FLAGS_scenario.empty() || FLAGS_out.empty()) {
    std::cerr << "skygraph_simulate: give --scenario=FILE and --out=DIR\n";
    return 2;
  }
  auto options = sim::ReadScenarioFile(FLAGS_scenario);
  if (!options.ok()) {
    std::cerr << "skygraph_simulate: " << options.message() << "\n";
    return 2;
  }
  sim::ScenarioOptions o = options.value();
  std::stringstream ss(FLAGS_set);
  std::string item;
  while (std::getline(ss, item, '|')) {
    if (item.empty()) continue;
    const Status st = sim::ApplyScenarioFlag(item, "--set: ", 0, &o);
    if (!st.ok()) {
      std::cerr << "skygraph_simulate: " << st.message() << "\n";
      return 2;
    }
  }
  if (FLAGS_seed >= 0) o.seed = static_cast<uint64_t>(FLAGS_seed);
  if (!FLAGS_nav.empty()) o.nav = FLAGS_nav;
  auto drawn = sim::DrawScenario(o);  // a family's scene (--family), else the scenario itself
  if (!drawn.ok()) {
    std::cerr << "skygraph_simulate: " << drawn.message() << "\n";
    return 2;
  }
  auto report = sim::SimulateLog(drawn.value(), FLAGS_out);
  if (!report.ok()) {
    std::cerr << "skygraph_simulate: " << report.message() << "\n";
    return 1;
  }
  std::cout << "skygraph_simulate: " << drawn->name << " -> " << FLAGS_out << ": " << report->Summary() << "\n";
  return 0;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  gflags::SetUsageMessage("skygraph_simulate --scenario=config/scenarios/busstop_static.flags --out=DIR");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return skygraph::Main();
}
