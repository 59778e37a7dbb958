#include "apps/snapshot_solve_mode.h"

namespace skygraph {

ChainedSnapshotSolver::ChainedSnapshotSolver(const SnapshotOptions& options, const NavData& nav,
                                             const MeasurementOptions& measurement, const Eigen::Vector3d& start_ecef_m)
    : solver_(options), nav_(&nav), measurement_(measurement), position_(start_ecef_m) {}

EpochSolution ChainedSnapshotSolver::Solve(MeasurementSet* set) {
  EpochSolution sol = solver_.Solve(*nav_, measurement_, position_, set);
  if (sol.usable) position_ = sol.pos_ecef_m;
  return sol;
}

SnapshotSolveMode::SnapshotSolveMode(const SnapshotOptions& options, const NavData& nav,
                                     const MeasurementOptions& measurement, const Eigen::Vector3d& start_ecef_m)
    : snapshot_(options, nav, measurement, start_ecef_m) {}

std::vector<ModeEpoch> SnapshotSolveMode::AddEpoch(MeasurementSet* set) {
  return {ModeEpoch{snapshot_.Solve(set), std::nullopt}};
}

}  // namespace skygraph
