// Is a pseudorange consistent with the others of its epoch? (issue 8: the
// signal's second piece of evidence behind a possible bus.)
//
// Each candidate's residual against the weighted least-squares fix of the
// others (core/snapshot_solver.h in wls_esf_ne mode, with the caller's
// masks and weighting): the candidates and every NLOS-marked measurement
// are left out of the fix. The fix excludes its own faults first: while the
// largest normalised residual |v_i| / sigma_i of the measurements it uses
// exceeds fault_sigmas, and the fix keeps at least min_redundancy more
// measurements than unknowns without it, that measurement is left out too
// and the fix solved again (a reflected signal among the others would pull
// the fix, and so the candidates' residuals, towards itself).
//
// The residual of candidate c at the fix x with the clock dt_g of its group:
//   r_c = P_c,corrected - (|p_sat,c - x| + c dt_g)
// A reflected signal travels further than the direct one, so its r_c is
// positive, about its extra path (5-50 m in a street); a direct one's is
// about zero, within its noise and what the fix's own error projects onto
// it. The residual does not depend on the fix's linearisation point: the
// fix is iterated to convergence.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "core/snapshot_solver.h"

namespace skygraph {

struct ConsistencyOptions {
  double fault_sigmas = 3.0;  // a measurement of the fix whose |v| / sigma is larger is left out, the largest first
  int min_redundancy = 1;     // ... while the fix keeps this many more measurements than unknowns without it
  std::string Validate() const;  // "" when valid
};

struct CandidateResidual {
  bool tested = false;      // false: no usable fix of the others, or none of the candidate's clock group in it
  double residual_m = 0.0;  // r_c above, metres (when tested)
};

struct ConsistencyResult {
  std::vector<CandidateResidual> candidates;  // in the order given
  int used = 0;                               // measurements in the final fix of the others
  int excluded = 0;                           // of the others, left out as faults
  std::string status;                         // "ok", or why there is no fix (the snapshot solver's status)
};

// candidates: indices into set.meas (out of range: not tested). snapshot:
// masks and weighting of the fix (its mode is replaced by wls_esf_ne).
// *set is not changed: the fix works on a copy.
ConsistencyResult CandidateResiduals(const NavData& nav, const MeasurementOptions& measurement,
                                     const SnapshotOptions& snapshot, const Eigen::Vector3d& initial_ecef_m,
                                     const MeasurementSet& set, const std::vector<size_t>& candidates,
                                     const ConsistencyOptions& options = {});

}  // namespace skygraph
