// NLOS marks the user lists: --exclude_sats (NLOS at every epoch, reason
// "manual") and --nlos_file (per epoch, the nlos.csv layout; any state).
#pragma once

#include <optional>
#include <vector>

#include "apps/log_reader.h"
#include "apps/solve_config.h"
#include "core/measurement.h"

namespace skygraph {

class ListedMarks {
 public:
  // Reads config.nlos_file when given; errors name the file and line.
  static Result<ListedMarks> Open(const SolveConfig& config);
  // Sets the listed states on *set's measurements.
  void Apply(MeasurementSet* set);
  int applied() const { return applied_; }      // satellite-epochs marked NLOS
  int unmatched() const { return unmatched_; }  // file marks whose satellite was not tracked

 private:
  std::vector<SatId> exclude_sats_;
  std::optional<LosMarks> file_;
  double time_tolerance_s_ = 0.0;
  int applied_ = 0;
  int unmatched_ = 0;
};

}  // namespace skygraph
