// One interface for a solve mode: the epoch loop of RunSolve gives every
// epoch to every mode and records what comes back, with no branch on the
// kind of mode. Behind it: the paper's snapshot solvers (ls, ls_esf,
// wls_esf, wls_esf_ne; apps/snapshot_solve_mode.h), the sliding window
// (window, window_ne) and the batch (fgo, fgo_ne) factor graphs. A new
// solver is one new class and one line in kModes (solve_mode.cc).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "apps/solve_config.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/snapshot_solver.h"
#include "factors/graph_solver.h"

namespace skygraph {

// The states a graph mode estimates beyond the snapshot's.
struct EpochDynamics {
  Eigen::Vector3d vel_ecef_mps = Eigen::Vector3d::Zero();
  double clock_drift_mps = 0.0;  // c * receiver clock drift
  int num_doppler_used = 0;
  bool clock_jump = false;       // a receiver clock jump was detected before this epoch
  int num_tdcp_used = 0;         // carrier-phase differences to the previous epoch
  bool stationary = false;       // the zero-velocity test found the receiver standing (--motion=auto)
  double test_speed_mps = 0.0;   // the speed of that test (NaN: not tested)
};

// One epoch's final estimate of a mode.
struct ModeEpoch {
  EpochSolution solution;
  std::optional<EpochDynamics> dynamics;  // graph modes
};
ModeEpoch FromGraph(const GraphEpochSolution& g);

class SolveMode {
 public:
  virtual ~SolveMode() = default;
  // One epoch: *set is its measurement set with the line-of-sight marks.
  // Snapshot modes solve it in place (its geometry, and the atmosphere cache
  // the next mode starts from, are theirs); graph modes solve a copy.
  // Returns the estimates that became final: this epoch's, an earlier one's
  // (smoothed window), or none (batch).
  virtual std::vector<ModeEpoch> AddEpoch(MeasurementSet* set) = 0;
  // The estimates still held (the smoothed window's last epochs, the batch).
  virtual std::vector<ModeEpoch> Finish() = 0;
  // Its estimates carry EpochDynamics (the epoch CSV's extra columns).
  virtual bool has_dynamics() const = 0;
  // Where its next epoch starts: the last usable fix, else the start position.
  virtual const Eigen::Vector3d& position() const = 0;
  // Graph modes: the carrier-phase pairs and cycle slips so far (after Finish: of the run).
  virtual std::optional<TdcpStats> tdcp_stats() const { return std::nullopt; }
  // Graph modes: times the window dropped its marginal prior as inconsistent (summary.json "prior_resets").
  virtual std::optional<int> prior_resets() const { return std::nullopt; }
  // --iono=auto: the run's calibration, for a mode that looks at the whole
  // log at its end (fgo with --iono_fgo_final_scale); null without auto.
  virtual void UseIonoCalibration(const DualFrequencyIonosphere* /*iono*/) {}
};

// The names SolveConfig::modes accepts, in the order of the documentation.
std::vector<std::string> SolveModeNames();
bool IsSolveMode(const std::string& name);

// The mode `name` (IsSolveMode) of a run on nav, starting at start_ecef_m
// (the observation header's approximate position; zero when it has none).
std::unique_ptr<SolveMode> MakeSolveMode(const std::string& name, const SolveConfig& config, const NavData& nav,
                                         const Eigen::Vector3d& start_ecef_m);

}  // namespace skygraph
