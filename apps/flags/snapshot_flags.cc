#include "apps/flags/snapshot_flags.h"

namespace skygraph::flags {

const FlagGroup<SnapshotOptions>& SnapshotFlags() {
  using S = SnapshotOptions;
  using P = PaperWeightingOptions;
  static const FlagGroup<S> group(
      "snapshot", "snapshot solvers and eq. (8) weighting (core/snapshot_solver.h SnapshotOptions)",
      {
          Field("elevation_mask_deg", "elevation filter of the *_esf modes, degrees (Table I ele_thres)",
                &S::elevation_mask_deg),
          Field("cn0_mask_dbhz", "C/N0 filter of the *_esf modes, dB-Hz (docs/snapshot_solvers.md)", &S::cn0_mask_dbhz),
          Choice("weighting", "variance model of the wls_* modes: paper (eq. 8), rtklib, equal", WeightingModelName,
                 {WeightingModel::kPaper, WeightingModel::kRtklib, WeightingModel::kEqual}, &S::weighting),
          Field("snr_threshold_dbhz",
                "Table I SNR threshold, dB-Hz: eq. (8) T (the factor is 1 at and above it) and Algorithm 2's "
                "SNR_threshold",
                &S::paper, &P::threshold_dbhz),
          Field("weight_a", "eq. (8) a (Table I)", &S::paper, &P::a),
          Field("weight_A", "eq. (8) A (Table I)", &S::paper, &P::A),
          Field("weight_F_dbhz", "eq. (8) F, dB-Hz (Table I)", &S::paper, &P::floor_dbhz),
          Field("paper_broadcast_errors",
                "paper weighting: add the broadcast models' error variance (URA, iono, tropo residuals) to "
                "sigma0^2 W",
                &S::paper, &P::broadcast_errors),
          Custom<S, double>(
              "sigma0_m", "sigma of a factor-1 pseudorange (paper and equal weighting), metres",
              [](const S& o) { return o.paper.sigma0_m; },
              [](const double& v, S* o) {
                o->paper.sigma0_m = v;
                o->equal_sigma_m = v;
                return Status::Ok();
              }),
      });
  return group;
}

Result<SnapshotOptions> SnapshotOptionsFromFlags() { return OptionsFromFlags(SnapshotFlags()); }

}  // namespace skygraph::flags
