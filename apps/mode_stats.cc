#include "apps/mode_stats.h"

namespace skygraph {
namespace {
double Pct(int num, size_t den) { return den > 0 ? 100.0 * num / static_cast<double>(den) : 0.0; }
}  // namespace

void ModeStats::Add(bool usable, bool has_truth, const std::optional<TruthError>& error) {
  ++epochs_;
  if (has_truth) ++truth_epochs_;
  if (usable) ++solved_;
  if (error) {
    ++truth_solved_;
    err3d_.push_back(error->e3d_m);
    errh_.push_back(error->horizontal_m);
  }
}

ModeSummary ModeStats::Summary(const std::string& name) const {
  ModeSummary s;
  s.name = name;
  s.epochs = epochs_;
  s.solved = solved_;
  s.availability = epochs_ > 0 ? static_cast<double>(solved_) / epochs_ : 0.0;
  s.truth_epochs = truth_epochs_;
  s.truth_solved = truth_solved_;
  int below15 = 0, below30 = 0, above40 = 0;
  for (const double e : err3d_) {
    below15 += e < 15.0;
    below30 += e < 30.0;
    above40 += e > 40.0;
  }
  s.pct_3d_below_15m = Pct(below15, err3d_.size());
  s.pct_3d_below_30m = Pct(below30, err3d_.size());
  s.pct_3d_above_40m = Pct(above40, err3d_.size());
  s.error_3d_m = ComputeErrorStats(err3d_);
  s.error_h_m = ComputeErrorStats(errh_);
  s.time_s = time_s_;
  return s;
}

}  // namespace skygraph
