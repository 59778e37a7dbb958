// One mode of a solve run: the mode, its output files and its statistics.
// RunSolve's loop gives it every epoch; it times the mode, compares each
// final estimate with the truth and passes it to every output.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "apps/mode_stats.h"
#include "apps/solution_output.h"
#include "apps/solve_mode.h"

namespace skygraph {

class ModeRun {
 public:
  // The mode `name` of the config with its outputs in config.out_dir (none
  // when it is ""); start_ecef_m: the observation header's approximate position.
  static Result<std::unique_ptr<ModeRun>> Open(const std::string& name, const SolveConfig& config, const NavData& nav,
                                               const Eigen::Vector3d& start_ecef_m);
  void AddEpoch(MeasurementSet* set);  // SolveMode::AddEpoch, then records
  // The estimates the mode still holds, then closes the outputs.
  Result<ModeSummary> Finish();
  const SolveMode& mode() const { return *mode_; }
  void UseIonoCalibration(const DualFrequencyIonosphere* iono) { mode_->UseIonoCalibration(iono); }

 private:
  ModeRun(std::string name, std::unique_ptr<SolveMode> mode, const SolveConfig& config);
  void Record(const std::vector<ModeEpoch>& epochs);

  std::string name_;
  std::unique_ptr<SolveMode> mode_;
  std::vector<std::unique_ptr<SolutionOutput>> outputs_;
  ModeStats stats_;
  std::shared_ptr<const Truth> truth_;
  double truth_max_gap_s_;
};

// One ModeRun per name of config.modes, in order.
Result<std::vector<std::unique_ptr<ModeRun>>> OpenModeRuns(const SolveConfig& config, const NavData& nav,
                                                           const Eigen::Vector3d& start_ecef_m);

}  // namespace skygraph
