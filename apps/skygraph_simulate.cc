// skygraph_simulate: writes a simulated log (../shared/docs/log_format.md)
// from a scenario file (config/scenarios/*.flags). docs/simulator.md
// describes the scenario flags and every modelled error.
#include <iostream>

#include "apps/flags/program.h"
#include "apps/flags/simulation_flags.h"
#include "apps/sim/simulator.h"

namespace skygraph {
namespace {

using flags::Field;

struct SimulateIo {
  std::string out;  // log directory to write
};

const flags::FlagGroup<SimulateIo>& SimulateIoFlags() {
  static const flags::FlagGroup<SimulateIo> group(
      "skygraph_simulate", "skygraph_simulate: output",
      {Field("out", "log directory to write (created)", &SimulateIo::out)});
  return group;
}

const flags::Program& SimulateProgram() {
  static const flags::Program program{
      "skygraph_simulate", "write a simulated log from a scenario file (docs/simulator.md)",
      "skygraph_simulate --scenario=config/scenarios/busstop_static.flags --out=DIR [--seed=N] [--set=\"a=1|b=2\"]",
      {&SimulateIoFlags(), &flags::ScenarioFlags()}};
  return program;
}

int Main() {
  SimulateIo io;
  const Status st = SimulateIoFlags().Apply(&io);
  if (!st.ok() || io.out.empty()) {
    std::cerr << "skygraph_simulate: " << (st.ok() ? "give --out=DIR" : st.message()) << "\n";
    return flags::kExitUsage;
  }
  auto o = flags::ScenarioFromFlags(SKYGRAPH_SOURCE_DIR);
  if (!o.ok()) {
    std::cerr << "skygraph_simulate: " << o.message() << "\n";
    return flags::kExitUsage;
  }
  auto report = sim::SimulateLog(o.value(), io.out);
  if (!report.ok()) {
    std::cerr << "skygraph_simulate: " << report.message() << "\n";
    return flags::kExitBadData;
  }
  std::cout << "skygraph_simulate: " << o->name << " -> " << io.out << ": " << report->Summary() << "\n";
  return flags::kExitOk;
}

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  return skygraph::flags::RunProgram(skygraph::SimulateProgram(), argc, argv, skygraph::Main);
}
