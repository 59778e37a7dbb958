// The paper's snapshot modes (ls, ls_esf, wls_esf, wls_esf_ne; eq. (7)-(8),
// core/snapshot_solver.h) behind the SolveMode interface, and the chained
// snapshot solve that also initialises every graph epoch.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "apps/solve_mode.h"

namespace skygraph {

// A snapshot solver run epoch after epoch: each epoch starts from the last usable fix.
class ChainedSnapshotSolver {
 public:
  ChainedSnapshotSolver(const SnapshotOptions& options, const NavData& nav, const MeasurementOptions& measurement,
                        const Eigen::Vector3d& start_ecef_m);
  EpochSolution Solve(MeasurementSet* set);  // updates *set's geometry
  const Eigen::Vector3d& position() const { return position_; }

 private:
  SnapshotSolver solver_;
  const NavData* nav_;
  MeasurementOptions measurement_;
  Eigen::Vector3d position_;
};

class SnapshotSolveMode : public SolveMode {
 public:
  SnapshotSolveMode(const SnapshotOptions& options, const NavData& nav, const MeasurementOptions& measurement,
                    const Eigen::Vector3d& start_ecef_m);
  std::vector<ModeEpoch> AddEpoch(MeasurementSet* set) override;
  std::vector<ModeEpoch> Finish() override { return {}; }
  bool has_dynamics() const override { return false; }
  const Eigen::Vector3d& position() const override { return snapshot_.position(); }

 private:
  ChainedSnapshotSolver snapshot_;
};

}  // namespace skygraph
