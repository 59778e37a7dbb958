#include "core/consistency.h"

#include <array>
#include <cmath>

namespace skygraph {

std::string ConsistencyOptions::Validate() const {
  if (!(fault_sigmas > 0.0)) return "fault_sigmas must be > 0";
  if (min_redundancy < 0) return "min_redundancy must be >= 0";
  return "";
}

namespace {

// The fix of *copy's measurements that are not NLOS-marked, its own faults
// left out (marked "fault" in *copy), the largest first; *excluded counts them.
EpochSolution FixWithoutFaults(const SnapshotSolver& solver, const NavData& nav, const MeasurementOptions& measurement,
                               const Eigen::Vector3d& initial_ecef_m, const ConsistencyOptions& options,
                               MeasurementSet* copy, int* excluded) {
  EpochSolution sol = solver.Solve(nav, measurement, initial_ecef_m, copy);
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
    const LineOfSight kept = copy->meas[worst].los;
    copy->meas[worst].los = {LosState::kNlos, "fault"};
    EpochSolution next = solver.Solve(nav, measurement, sol.pos_ecef_m, copy);
    if (!next.usable) {  // the fix without it fails (geometry): stay with the last one
      copy->meas[worst].los = kept;
      break;
    }
    sol = std::move(next);
    ++*excluded;
  }
  return sol;
}

}  // namespace

ConsistencyResult CandidateResiduals(const NavData& nav, const MeasurementOptions& measurement,
                                     const SnapshotOptions& snapshot, const Eigen::Vector3d& initial_ecef_m,
                                     const MeasurementSet& set, const std::vector<size_t>& candidates,
                                     const ConsistencyOptions& options, const std::vector<size_t>& suspects) {
  ConsistencyResult out;
  out.candidates.resize(candidates.size());
  out.suspects.resize(suspects.size());
  SnapshotOptions fix_options = snapshot;
  fix_options.mode = SnapshotMode::kWlsEsfNe;
  const SnapshotSolver solver(fix_options);
  MeasurementSet copy = set;
  for (size_t c : candidates) {
    if (c < copy.meas.size()) copy.meas[c].los = {LosState::kNlos, "candidate"};
  }
  EpochSolution sol = FixWithoutFaults(solver, nav, measurement, initial_ecef_m, options, &copy, &out.excluded);
  out.status = sol.status;
  if (!sol.usable) return out;
  out.used = sol.num_used;
  // The clock groups whose satellites in the fix are all suspects.
  std::array<int, kNumClockGroups> used{}, clean{};
  std::vector<bool> suspect(copy.meas.size(), false);
  for (size_t s : suspects) {
    if (s < suspect.size()) suspect[s] = true;
  }
  for (size_t i = 0; i < sol.sats.size() && i < copy.meas.size(); ++i) {
    if (!sol.sats[i].used) continue;
    const int g = ClockGroup(copy.meas[i].sat.system());
    ++used[g];
    clean[g] += !suspect[i];
  }
  for (size_t k = 0; k < candidates.size(); ++k) {
    const size_t c = candidates[k];
    if (c >= copy.meas.size() || !copy.meas[c].Modelled()) continue;  // a candidate under a mask is tested too
    const int g = ClockGroup(copy.meas[c].sat.system());
    if (!sol.clock_estimated[g]) continue;
    if (options.circular_untested && used[g] > 0 && clean[g] == 0) {
      ++out.circular;  // its clock only from satellites behind the same box: not tested
      out.candidates[k].circular = true;
      continue;
    }
    out.candidates[k].tested = true;
    out.candidates[k].residual_m = sol.sats[c].residual_m;
  }
  // The suspects, each against the fix without any of them.
  if (!options.suspect_residuals || suspects.empty()) return out;
  MeasurementSet pure = copy;
  std::vector<bool> left_out(pure.meas.size(), false);
  bool any = false;
  for (size_t s : suspects) {
    if (s >= pure.meas.size() || pure.meas[s].los.state == LosState::kNlos) continue;
    pure.meas[s].los = {LosState::kNlos, "suspect"};
    left_out[s] = any = true;
  }
  if (!any) return out;
  int excluded = 0;
  const EpochSolution without =
      FixWithoutFaults(solver, nav, measurement, sol.pos_ecef_m, options, &pure, &excluded);
  if (!without.usable) return out;
  out.without_suspects = true;
  for (size_t k = 0; k < suspects.size(); ++k) {
    const size_t c = suspects[k];
    if (c >= pure.meas.size() || !left_out[c] || !pure.meas[c].Modelled()) continue;
    if (!without.clock_estimated[ClockGroup(pure.meas[c].sat.system())]) continue;
    out.suspects[k].tested = true;
    out.suspects[k].residual_m = without.sats[c].residual_m;
  }
  return out;
}

}  // namespace skygraph
