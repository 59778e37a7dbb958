// The statistics of one mode over a run (summary.json "modes"): epochs,
// usable solutions, errors against the truth, the paper's Table II columns.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "apps/run_summary.h"
#include "apps/solution_output.h"

namespace skygraph {

class ModeStats {
 public:
  // One final estimate: usable or not, covered by the truth or not, its error
  // (present when usable and covered).
  void Add(bool usable, bool has_truth, const std::optional<TruthError>& error);
  void AddTime(double seconds) { time_s_ += seconds; }
  ModeSummary Summary(const std::string& name) const;

 private:
  int epochs_ = 0, solved_ = 0, truth_epochs_ = 0, truth_solved_ = 0;
  std::vector<double> err3d_, errh_;
  double time_s_ = 0.0;
};

}  // namespace skygraph
