// Options of the factor-graph solvers (fgo batch, window sliding window and
// their *_ne variants). Defaults are the ones docs/factor_graph.md chose by
// measurement; a default-constructed struct is valid.
#pragma once

#include <string>

#include "core/progress.h"

#include "core/snapshot_solver.h"

namespace skygraph {

// What the *_ne modes do with satellites marked NLOS.
enum class NlosPolicy { kDrop, kInflate };
const char* NlosPolicyName(NlosPolicy policy);
bool ParseNlosPolicy(const std::string& text, NlosPolicy* policy);

enum class RobustLoss { kNone, kHuber, kCauchy };
const char* RobustLossName(RobustLoss loss);
bool ParseRobustLoss(const std::string& text, RobustLoss* loss);

// Motion between epochs: constant velocity, static (the receiver stands
// still), or auto: constant velocity, static over the epochs a
// zero-velocity test finds the receiver standing (docs/factor_graph.md).
enum class MotionModel { kConstantVelocity, kStatic, kAuto };
const char* MotionModelName(MotionModel model);
bool ParseMotionModel(const std::string& text, MotionModel* model);

struct GraphOptions {
  // Measurement selection and pseudorange weighting: the wls_esf ones
  // (elevation and C/N0 masks, eq. (8) variance). The mode field is ignored.
  SnapshotOptions snapshot;
  bool nlos_exclusion = false;            // *_ne: apply nlos_policy to satellites marked NLOS
  NlosPolicy nlos_policy = NlosPolicy::kDrop;
  double nlos_inflation = 10.0;           // inflate: sigma of an NLOS pseudorange/Doppler times this
  RobustLoss robust_loss = RobustLoss::kCauchy;  // on every pseudorange and Doppler residual
  double robust_scale = 0.5;              // of the whitened residual (units of sigma)
  bool use_doppler = true;                // Doppler factors
  double doppler_sigma_mps = 0.05;        // sigma of a factor-1 Doppler range rate (scaled by eq. (8) like the pseudorange), m/s
  bool use_motion = true;                 // motion factors between consecutive epochs
  MotionModel motion = MotionModel::kConstantVelocity;
  double accel_psd_h_m2ps3 = 1.0;         // horizontal acceleration white-noise PSD, m^2/s^3 (static: random walk PSDs)
  double accel_psd_v_m2ps3 = 0.1;         // vertical, m^2/s^3
  double motion_robust_scale = 0.0;       // Cauchy scale on the motion factors' whitened norm (a manoeuvre the
                                          // model does not expect), 0: none
  // Zero-velocity test of motion auto: the epoch's velocity from its TDCP
  // displacements (at least static_min_tdcp of them), else from its Dopplers.
  double static_speed_mps = 0.1;          // below this tested speed (and its a-posteriori sigma below it) it stands, m/s
  int static_min_tdcp = 5;                // TDCP pairs needed to test with the carrier phase
  double static_psd_h_m2ps = 1e-4;        // static links: horizontal position random walk PSD, m^2/s
  double static_psd_v_m2ps = 1e-4;        // static links: vertical, m^2/s
  bool use_tdcp = true;                   // time-differenced carrier-phase factors between consecutive epochs
  double tdcp_sigma_m = 0.03;             // sigma of a factor-1 (eq. (8)) carrier-phase difference, m
  double tdcp_robust_scale = 1.0;         // Cauchy scale on TDCP residuals, sigmas (robust_loss none: no loss)
  double tdcp_slip_cycles = 1.0;          // a phase change this far from the Doppler prediction (less the epoch's
                                          // common part) is a cycle slip, cycles per second of epoch interval
  double tdcp_max_dt_s = 5.0;             // no TDCP factor across a longer interval (Doppler prediction), s
  bool use_clock = true;                  // clock and clock-drift factors between consecutive epochs
  double clock_psd_m2ps = 1.0;            // bias (and inter-system bias) random walk PSD, m^2/s
  double clock_drift_psd_m2ps3 = 1.0;     // drift random walk PSD, m^2/s^3
  double clock_jump_m = 100.0;            // a clock change this far from the drift prediction is a jump (no clock factor)
  double max_link_dt_s = 60.0;            // no motion/clock factor across a gap longer than this, s
  double max_coast_s = 30.0;              // epochs without pseudoranges stay usable this long after the last one, s
  double init_velocity_sigma_mps = 30.0;  // prior on the first epoch's velocity (zero mean), m/s
  double init_drift_sigma_mps = 1000.0;   // prior on the first epoch's clock drift, m/s
  double init_position_sigma_m = 0.0;     // prior on the first epoch's position at its snapshot fix (0: none), m
  int window_epochs = 10;                 // window: epochs in the sliding window (1: snapshot-like)
  bool marginalize = true;                // window: marginalise the oldest epoch (false: drop it)
  // window: the marginal prior is dropped (the window's epochs solved again
  // from the start priors) when, in prior_reset_epochs consecutive epochs,
  // more than prior_reset_fraction of the newest epoch's pseudoranges are
  // beyond prior_reset_sigmas sigmas at the window's estimate and at most
  // 1 - prior_reset_fraction at the epoch's snapshot fix: the prior holds an
  // estimate that the measurements, agreeing among themselves, no longer
  // support (a biased start, a model that changed), which a redescending
  // loss would otherwise keep for good.
  int prior_reset_epochs = 10;            // 0: never
  double prior_reset_fraction = 0.6;      // of the newest epoch's used pseudoranges
  double prior_reset_sigmas = 3.0;        // |residual| / sigma
  bool smoothed_output = false;           // window: report each epoch when it leaves the window (lag N-1)
  double relinearize_m = 20.0;            // rebuild an epoch's geometry when its estimate moved more than this, m
  int max_relinearizations = 3;           // per solve (window) or per batch
  int max_solver_iterations = 10;         // Ceres iterations per solve
  double solver_step_tolerance_m = 0.03;  // a solve also ends after a successful step whose 2-norm over every
                                          // state (positions, clocks in m; velocities, drifts in m/s) is below
                                          // this (0: only Ceres' own tolerances and the iteration cap)
  bool compute_covariance = true;         // window: exact marginal covariance of the newest position (+~0.2 ms an
                                          // epoch); false: the epoch's own pseudorange information (an upper bound)
  // fgo in segments (docs/factor_graph.md, "Segmented fgo"): each segment solves
  // fgo_segment_epochs + fgo_segment_overlap_epochs nodes with, on its first
  // node, the marginal prior of everything before it; its first
  // fgo_segment_epochs are output, the overlap is solved again by the next
  // segment. Memory and time per segment stay those of a segment's length.
  int fgo_segment_epochs = 0;             // fgo: epochs output per segment (0: one batch over the whole log), epochs
  int fgo_segment_overlap_epochs = 60;    // fgo segments: epochs past a segment's output solved with it (< segment), epochs
  ProgressOptions progress;               // batch (fgo): its bars on stderr (the window pass, the iterations)
  std::string Validate() const;           // "" when valid
};

}  // namespace skygraph
