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
    below15_ += error->e3d_m < 15.0;
    below30_ += error->e3d_m < 30.0;
    above40_ += error->e3d_m > 40.0;
    err3d_.Add(error->e3d_m);
    errh_.Add(error->horizontal_m);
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
  const size_t n = static_cast<size_t>(err3d_.count());
  s.pct_3d_below_15m = Pct(below15_, n);
  s.pct_3d_below_30m = Pct(below30_, n);
  s.pct_3d_above_40m = Pct(above40_, n);
  s.error_3d_m = err3d_.Stats();
  s.error_h_m = errh_.Stats();
  s.time_s = time_s_;
  return s;
}

}  // namespace skygraph
