#include "core/consistency.h"

#include <cmath>

namespace skygraph {

std::string ConsistencyOptions::Validate() const {
  if (!(fault_sigmas > 0.0)) return "fault_sigmas must be > 0";
  if (min_redundancy < 0) return "min_redundancy must be >= 0";
  return "";
}

ConsistencyResult CandidateResiduals(const NavData& nav, const MeasurementOptions& measurement,
                                     const SnapshotOptions& snapshot, const Eigen::Vector3d& initial_ecef_m,
                                     const MeasurementSet& set, const std::vector<size_t>& candidates,
                                     const ConsistencyOptions& options) {
  ConsistencyResult out;
  out.candidates.resize(candidates.size());
  SnapshotOptions fix_options = snapshot;
  fix_options.mode = SnapshotMode::kWlsEsfNe;
  const SnapshotSolver solver(fix_options);
  MeasurementSet copy = set;
  for (size_t c : candidates) {
    if (c < copy.meas.size()) copy.meas[c].los = {LosState::kNlos, "candidate"};
  }
  EpochSolution sol = solver.Solve(nav, measurement, initial_ecef_m, &copy);
  while (sol.usable) {
    int clocks = 0;
    for (bool e : sol.clock_estimated) clocks += e;
    const int redundancy = sol.num_used - (3 + clocks);
    int worst = -1;
    double worst_z = options.fault_sigmas;
    for (size_t i = 0; i < sol.sats.size(); ++i) {
      const SatReport& r = sol.sats[i];
      if (!r.used || !(r.sigma_m > 0.0)) continue;
      const double z = std::abs(r.residual_m) / r.sigma_m;
      if (z > worst_z) {
        worst_z = z;
        worst = static_cast<int>(i);
      }
    }
    if (worst < 0 || redundancy - 1 < options.min_redundancy) break;
    const LineOfSight kept = copy.meas[worst].los;
    copy.meas[worst].los = {LosState::kNlos, "fault"};
    EpochSolution next = solver.Solve(nav, measurement, sol.pos_ecef_m, &copy);
    if (!next.usable) {  // the fix without it fails (geometry): stay with the last one
      copy.meas[worst].los = kept;
      break;
    }
    sol = std::move(next);
    ++out.excluded;
  }
  out.status = sol.status;
  if (!sol.usable) return out;
  out.used = sol.num_used;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const size_t c = candidates[k];
    if (c >= copy.meas.size() || !copy.meas[c].Modelled()) continue;  // a candidate under a mask is tested too
    if (!sol.clock_estimated[ClockGroup(copy.meas[c].sat.system())]) continue;
    out.candidates[k].tested = true;
    out.candidates[k].residual_m = sol.sats[c].residual_m;
  }
  return out;
}

}  // namespace skygraph
