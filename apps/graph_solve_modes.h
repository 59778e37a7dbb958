// The factor-graph modes behind the SolveMode interface
// (docs/factor_graph.md): window / window_ne (WindowSolver, one estimate per
// epoch in real time, or as each epoch leaves the window when smoothed) and
// fgo / fgo_ne (BatchSolver over the whole log at the end, or in segments
// as the epochs come with --fgo_segment_epochs). Every epoch's
// states start at its snapshot solution (wls_esf; wls_esf_ne for *_ne).
#pragma once

#include <vector>

#include "apps/snapshot_solve_mode.h"

namespace skygraph {

class WindowSolveMode : public SolveMode {
 public:
  WindowSolveMode(const GraphOptions& graph, const SnapshotOptions& init, const NavData& nav,
                  const MeasurementOptions& measurement, const Eigen::Vector3d& start_ecef_m);
  std::vector<ModeEpoch> AddEpoch(MeasurementSet* set) override;
  std::vector<ModeEpoch> Finish() override;
  bool has_dynamics() const override { return true; }
  const Eigen::Vector3d& position() const override { return init_.position(); }
  std::optional<TdcpStats> tdcp_stats() const override { return window_.tdcp_stats(); }
  std::optional<int> prior_resets() const override { return window_.prior_resets(); }

 private:
  ChainedSnapshotSolver init_;
  WindowSolver window_;
};

class BatchSolveMode : public SolveMode {
 public:
  BatchSolveMode(const GraphOptions& graph, const SnapshotOptions& init, const NavData& nav,
                 const MeasurementOptions& measurement, const Eigen::Vector3d& start_ecef_m);
  // Keeps the epoch; returns nothing (one batch), or a solved segment's
  // epochs (--fgo_segment_epochs).
  std::vector<ModeEpoch> AddEpoch(MeasurementSet* set) override;
  std::vector<ModeEpoch> Finish() override;  // solves the log, or its last segment
  bool has_dynamics() const override { return true; }
  const Eigen::Vector3d& position() const override { return init_.position(); }
  std::optional<TdcpStats> tdcp_stats() const override { return batch_.tdcp_stats(); }
  std::optional<int> prior_resets() const override { return batch_.prior_resets(); }
  // Measurement sets held now (BatchSolver::HeldSets).
  int held_sets() const { return batch_.HeldSets(); }
  // With --iono_fgo_final_scale, Finish gives every held epoch the
  // calibration's scale of the log's end before it solves (iono: the run's
  // calibration, null unless --iono=auto).
  void UseIonoCalibration(const DualFrequencyIonosphere* iono) override { iono_ = iono; }

 private:
  ChainedSnapshotSolver init_;
  BatchSolver batch_;
  bool final_scale_ = false;
  const DualFrequencyIonosphere* iono_ = nullptr;
};

}  // namespace skygraph
