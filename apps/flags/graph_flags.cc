#include "apps/flags/graph_flags.h"

namespace skygraph::flags {

const FlagGroup<GraphOptions>& GraphFlags() {
  using G = GraphOptions;
  static const FlagGroup<G> group(
      "graph", "factor-graph modes fgo, window and their *_ne (factors/graph_options.h GraphOptions)",
      {
          Field("window_epochs", "window modes: epochs in the sliding window", &G::window_epochs),
          Field("marginalize", "window modes: marginalise the oldest epoch into a prior (false: drop it)",
                &G::marginalize),
          Field("prior_reset_epochs",
                "window and fgo modes: drop the window's marginal prior after this many consecutive epochs in which "
                "more than --prior_reset_fraction of the pseudoranges are beyond --prior_reset_sigmas (0: never)",
                &G::prior_reset_epochs),
          Field("prior_reset_fraction", "window and fgo modes: see --prior_reset_epochs", &G::prior_reset_fraction),
          Field("prior_reset_sigmas", "window and fgo modes: see --prior_reset_epochs, |residual| / sigma",
                &G::prior_reset_sigmas),
          Field("smoothed",
                "window modes: report each epoch when it leaves the window (lag window_epochs-1) instead of in "
                "real time",
                &G::smoothed_output),
          Choice("nlos_policy", "*_ne graph modes: drop NLOS satellites, or inflate their sigmas", NlosPolicyName,
                 {NlosPolicy::kDrop, NlosPolicy::kInflate}, &G::nlos_policy),
          Field("nlos_inflation", "--nlos_policy=inflate: factor on the sigma of NLOS pseudoranges and Dopplers",
                &G::nlos_inflation),
          Choice("robust_loss", "graph modes: loss on pseudorange and Doppler residuals: none, huber, cauchy",
                 RobustLossName, {RobustLoss::kNone, RobustLoss::kHuber, RobustLoss::kCauchy}, &G::robust_loss),
          Field("robust_scale", "graph modes: scale of the robust loss, in sigmas", &G::robust_scale),
          Field("doppler", "graph modes: Doppler factors", &G::use_doppler),
          Field("doppler_sigma_mps", "graph modes: sigma of a factor-1 Doppler range rate (eq. (8) scaled), m/s",
                &G::doppler_sigma_mps),
          Custom<G, std::string>(
              "motion",
              "graph modes: motion model between epochs: cv (constant velocity), static, auto (cv, static where a "
              "zero-velocity test finds the receiver standing), none",
              [](const G& o) { return o.use_motion ? std::string(MotionModelName(o.motion)) : std::string("none"); },
              [](const std::string& text, G* o) {
                o->use_motion = text != "none";
                if (o->use_motion && !ParseMotionModel(text, &o->motion)) {
                  return Status::Error("expected cv, static, auto or none");
                }
                return Status::Ok();
              }),
          Field("accel_psd_h", "graph modes: horizontal acceleration PSD, m^2/s^3 (static: random walk PSD)",
                &G::accel_psd_h_m2ps3),
          Field("accel_psd_v", "graph modes: vertical acceleration PSD, m^2/s^3", &G::accel_psd_v_m2ps3),
          Field("motion_robust_scale",
                "graph modes: Cauchy scale on the motion factors (manoeuvres the model does not expect), 0: none",
                &G::motion_robust_scale),
          Field("static_speed_mps", "graph modes, --motion=auto: the receiver stands below this tested speed, m/s",
                &G::static_speed_mps),
          Field("static_min_tdcp",
                "graph modes, --motion=auto: carrier-phase pairs needed to test the speed with TDCP (else Doppler)",
                &G::static_min_tdcp),
          Field("static_psd_h", "graph modes, --motion=auto: horizontal position random walk PSD of static links, m^2/s",
                &G::static_psd_h_m2ps),
          Field("static_psd_v", "graph modes, --motion=auto: vertical position random walk PSD of static links, m^2/s",
                &G::static_psd_v_m2ps),
          Field("tdcp", "graph modes: time-differenced carrier-phase factors between consecutive epochs",
                &G::use_tdcp),
          Field("tdcp_sigma_m", "graph modes: sigma of a factor-1 (eq. (8)) carrier-phase difference, m",
                &G::tdcp_sigma_m),
          Field("tdcp_robust_scale", "graph modes: Cauchy scale on TDCP residuals, sigmas", &G::tdcp_robust_scale),
          Field("tdcp_slip_cycles",
                "graph modes: cycle-slip threshold on the phase change against the Doppler prediction, cycles per "
                "second of epoch interval",
                &G::tdcp_slip_cycles),
          Field("tdcp_max_dt_s", "graph modes: no TDCP factor across a longer epoch interval, s", &G::tdcp_max_dt_s),
          Field("clock_model", "graph modes: clock and clock-drift factors between epochs", &G::use_clock),
          Field("clock_psd", "graph modes: receiver clock (and inter-system bias) random walk PSD, m^2/s",
                &G::clock_psd_m2ps),
          Field("clock_drift_psd", "graph modes: clock drift random walk PSD, m^2/s^3", &G::clock_drift_psd_m2ps3),
          Field("clock_jump_m", "graph modes: a clock change this far from the drift prediction is a jump, m",
                &G::clock_jump_m),
          Field("max_coast_s", "graph modes: epochs without pseudoranges stay usable this long, s", &G::max_coast_s),
          Field("max_solver_iterations", "graph modes: Ceres iterations per solve", &G::max_solver_iterations),
          Field("solver_step_tolerance_m",
                "graph modes: a solve also ends after a successful step whose 2-norm over every state is below "
                "this, m (0: run to the iteration cap or Ceres' tolerances)",
                &G::solver_step_tolerance_m),
          Field("fgo_segment_epochs",
                "fgo modes: solve in segments of this many output epochs joined at marginal priors, holding one "
                "segment in memory (0: one batch over the whole log)",
                &G::fgo_segment_epochs),
          Field("fgo_segment_overlap_epochs",
                "fgo modes with segments: epochs after a segment's output solved with it (their estimates come "
                "from the next segment); less than --fgo_segment_epochs",
                &G::fgo_segment_overlap_epochs),
      });
  return group;
}

Result<GraphOptions> GraphOptionsFromFlags() { return OptionsFromFlags(GraphFlags()); }

}  // namespace skygraph::flags
