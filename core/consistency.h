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
// Suspects are the satellites a possible bus's box blocks whose C/N0 did
// not make them candidates. They stay in the fix (leaving them all out
// costs the fix the geometry of the box's part of the sky, and direct
// signals then look late: family seed 8139), but a candidate whose clock
// group's satellites in the fix are all suspects is not tested
// (circular_untested): a box that hides several reflections hides them
// all, and against the reflections the C/N0 let through a reflected
// candidate is only as late as its lateness less theirs, about zero (family
// seed 12012: G20 17.2 m late, 0.9 m against G07, the only other GPS
// satellite above the mask, 17.6 m late behind the same box). Each suspect
// also gets its residual against the fix without any of them (for
// LosOptions::possible.strong_min_excess_m), where that fix can be had.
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
  bool circular_untested = true;  // a candidate whose clock group in the fix is all suspects is not tested
  bool suspect_residuals = true;  // also solve the fix without the suspects for their own residuals
  std::string Validate() const;  // "" when valid
};

struct CandidateResidual {
  bool tested = false;      // false: no usable fix of the others, or none of the candidate's clock group in it
  bool circular = false;    // not tested as its clock group in the fix is all suspects (circular_untested)
  double residual_m = 0.0;  // r_c above, metres (when tested)
};

struct ConsistencyResult {
  std::vector<CandidateResidual> candidates;  // in the order given
  // The suspects' residuals against the fix without them all, in the order
  // given (suspect_residuals): tested when that fix could be had and has
  // their clock group.
  std::vector<CandidateResidual> suspects;
  int used = 0;                               // measurements in the final fix of the others
  int excluded = 0;                           // of the others, left out as faults
  int circular = 0;                           // candidates not tested: their clock group in the fix all suspects
  bool without_suspects = false;              // the suspects' own fix (without them all) could be had
  std::string status;                         // "ok", or why there is no fix (the snapshot solver's status)
};

// candidates, suspects: indices into set.meas (out of range: a candidate
// is not tested, a suspect ignored). snapshot: masks and weighting of the
// fix (its mode is replaced by wls_esf_ne). set is not changed: the fix
// works on a copy.
ConsistencyResult CandidateResiduals(const NavData& nav, const MeasurementOptions& measurement,
                                     const SnapshotOptions& snapshot, const Eigen::Vector3d& initial_ecef_m,
                                     const MeasurementSet& set, const std::vector<size_t>& candidates,
                                     const ConsistencyOptions& options = {},
                                     const std::vector<size_t>& suspects = {});

}  // namespace skygraph
