#include "apps/solve_config.h"

#include <algorithm>

#include "apps/solution_output.h"
#include "apps/solve_mode.h"

namespace skygraph {

std::string SolveConfig::Validate() const {
  if (obs_path.empty()) return "no observation file given";
  if (nav_paths.empty()) return "no navigation file given";
  if (modes.empty()) return "no mode given";
  for (size_t i = 0; i < modes.size(); ++i) {
    if (!IsSolveMode(modes[i])) {
      std::string names;
      for (const std::string& n : SolveModeNames()) names += (names.empty() ? "" : ", ") + n;
      return "unknown mode '" + modes[i] + "' (" + names + ")";
    }
    if (std::find(modes.begin(), modes.begin() + i, modes[i]) != modes.begin() + i) {
      return "mode '" + modes[i] + "' given twice";
    }
  }
  for (const std::string& f : formats) {
    if (FindOutputFormat(f) == nullptr) return "unknown output format '" + f + "'";
  }
  if (!nlos_method.empty()) {
    if (nlos_method != "paper" && nlos_method != "geometric") {
      return "unknown NLOS method '" + nlos_method + "' (paper, geometric)";
    }
    if (log_dir.empty()) return "NLOS marks from LiDAR (--nlos_method) need a log (--log)";
  }
  if (!(nlos_time_tolerance_s >= 0.0)) return "nlos_time_tolerance_s must be >= 0";
  if (!(truth_max_gap_s >= 0.0)) return "truth_max_gap_s must be >= 0";
  std::string v = measurement.Validate();
  if (!v.empty()) return v;
  if (!nlos_method.empty()) {
    v = lidar.Validate();
    if (!v.empty()) return v;
  }
  v = graph.Validate();
  if (!v.empty()) return v;
  return snapshot.Validate();
}

}  // namespace skygraph
