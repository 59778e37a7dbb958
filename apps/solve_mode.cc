#include "apps/solve_mode.h"

#include <algorithm>

#include "apps/graph_solve_modes.h"
#include "apps/snapshot_solve_mode.h"

namespace skygraph {
namespace {

using ModeFactory = std::unique_ptr<SolveMode> (*)(const SolveConfig&, const NavData&, const Eigen::Vector3d&);

template <SnapshotMode kMode>
std::unique_ptr<SolveMode> Snapshot(const SolveConfig& c, const NavData& nav, const Eigen::Vector3d& start) {
  SnapshotOptions o = c.snapshot;
  o.mode = kMode;
  return std::make_unique<SnapshotSolveMode>(o, nav, c.measurement, start);
}

// A graph mode: the run's graph options with its masks and weighting, and
// NLOS exclusion for the *_ne modes (whose snapshot initialisation is wls_esf_ne).
template <typename Mode, bool kNe>
std::unique_ptr<SolveMode> Graph(const SolveConfig& c, const NavData& nav, const Eigen::Vector3d& start) {
  GraphOptions g = c.graph;
  g.snapshot = c.snapshot;
  g.nlos_exclusion = kNe;
  SnapshotOptions init = c.snapshot;
  init.mode = kNe ? SnapshotMode::kWlsEsfNe : SnapshotMode::kWlsEsf;
  return std::make_unique<Mode>(g, init, nav, c.measurement, start);
}

struct ModeEntry {
  const char* name;
  ModeFactory make;
};
const ModeEntry kModes[] = {
    {"ls", Snapshot<SnapshotMode::kLs>},
    {"ls_esf", Snapshot<SnapshotMode::kLsEsf>},
    {"wls_esf", Snapshot<SnapshotMode::kWlsEsf>},
    {"wls_esf_ne", Snapshot<SnapshotMode::kWlsEsfNe>},
    {"fgo", Graph<BatchSolveMode, false>},
    {"fgo_ne", Graph<BatchSolveMode, true>},
    {"window", Graph<WindowSolveMode, false>},
    {"window_ne", Graph<WindowSolveMode, true>},
};

const ModeEntry* Find(const std::string& name) {
  for (const ModeEntry& m : kModes) {
    if (name == m.name) return &m;
  }
  return nullptr;
}

}  // namespace

ModeEpoch FromGraph(const GraphEpochSolution& g) {
  return ModeEpoch{g.sol, EpochDynamics{g.vel_ecef_mps, g.clock_drift_mps, g.num_doppler_used, g.clock_jump}};
}

std::vector<std::string> SolveModeNames() {
  std::vector<std::string> names;
  for (const ModeEntry& m : kModes) names.push_back(m.name);
  return names;
}

bool IsSolveMode(const std::string& name) { return Find(name) != nullptr; }

std::unique_ptr<SolveMode> MakeSolveMode(const std::string& name, const SolveConfig& config, const NavData& nav,
                                         const Eigen::Vector3d& start_ecef_m) {
  const ModeEntry* m = Find(name);
  CHECK(m != nullptr) << "unknown mode " << name << " (SolveConfig::Validate lets none through)";
  return m->make(config, nav, start_ecef_m);
}

}  // namespace skygraph
