#include "factors/graph_options.h"

#include <cmath>

namespace skygraph {

const char* NlosPolicyName(NlosPolicy policy) { return policy == NlosPolicy::kDrop ? "drop" : "inflate"; }
bool ParseNlosPolicy(const std::string& text, NlosPolicy* policy) {
  if (text == "drop") *policy = NlosPolicy::kDrop;
  else if (text == "inflate") *policy = NlosPolicy::kInflate;
  else return false;
  return true;
}

const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone: return "none";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
  }
  return "?";
}
bool ParseRobustLoss(const std::string& text, RobustLoss* loss) {
  if (text == "none") *loss = RobustLoss::kNone;
  else if (text == "huber") *loss = RobustLoss::kHuber;
  else if (text == "cauchy") *loss = RobustLoss::kCauchy;
  else return false;
  return true;
}

const char* MotionModelName(MotionModel model) {
  switch (model) {
    case MotionModel::kConstantVelocity: return "cv";
    case MotionModel::kStatic: return "static";
    case MotionModel::kAuto: return "auto";
  }
  return "?";
}
bool ParseMotionModel(const std::string& text, MotionModel* model) {
  if (text == "cv") *model = MotionModel::kConstantVelocity;
  else if (text == "static") *model = MotionModel::kStatic;
  else if (text == "auto") *model = MotionModel::kAuto;
  else return false;
  return true;
}

std::string GraphOptions::Validate() const {
  if (!(nlos_inflation >= 1.0)) return "graph: nlos_inflation must be at least 1";
  if (!(robust_scale > 0.0)) return "graph: robust_scale must be positive";
  if (!(doppler_sigma_mps > 0.0)) return "graph: doppler_sigma_mps must be positive";
  if (!(tdcp_sigma_m > 0.0)) return "graph: tdcp_sigma_m must be positive";
  if (!(tdcp_robust_scale > 0.0)) return "graph: tdcp_robust_scale must be positive";
  if (!(tdcp_slip_cycles > 0.0)) return "graph: tdcp_slip_cycles must be positive";
  if (!(tdcp_max_dt_s > 0.0)) return "graph: tdcp_max_dt_s must be positive";
  if (!(accel_psd_h_m2ps3 > 0.0) || !(accel_psd_v_m2ps3 > 0.0)) return "graph: acceleration PSDs must be positive";
  if (!(motion_robust_scale >= 0.0)) return "graph: motion_robust_scale must be >= 0";
  if (!(static_speed_mps > 0.0)) return "graph: static_speed_mps must be positive";
  if (static_min_tdcp < 3) return "graph: static_min_tdcp must be at least 3";
  if (!(static_psd_h_m2ps > 0.0) || !(static_psd_v_m2ps > 0.0)) return "graph: static PSDs must be positive";
  if (!(clock_psd_m2ps > 0.0) || !(clock_drift_psd_m2ps3 > 0.0)) return "graph: clock PSDs must be positive";
  if (!(clock_jump_m > 0.0)) return "graph: clock_jump_m must be positive";
  if (!(max_link_dt_s > 0.0)) return "graph: max_link_dt_s must be positive";
  if (!(max_coast_s >= 0.0)) return "graph: max_coast_s must be non-negative";
  if (!(init_velocity_sigma_mps > 0.0) || !(init_drift_sigma_mps > 0.0)) return "graph: initial sigmas must be positive";
  if (!(init_position_sigma_m >= 0.0)) return "graph: init_position_sigma_m must be non-negative";
  if (window_epochs < 1) return "graph: window_epochs must be at least 1";
  if (!(relinearize_m > 0.0)) return "graph: relinearize_m must be positive";
  if (max_relinearizations < 0) return "graph: max_relinearizations must be non-negative";
  if (prior_reset_epochs < 0) return "graph: prior_reset_epochs must be >= 0 (0: never)";
  if (!(prior_reset_fraction > 0.0 && prior_reset_fraction <= 1.0)) {
    return "graph: prior_reset_fraction must be in (0, 1]";
  }
  if (!(prior_reset_sigmas > 0.0) || !std::isfinite(prior_reset_sigmas)) {
    return "graph: prior_reset_sigmas must be a finite number > 0";
  }
  if (max_solver_iterations < 1) return "graph: max_solver_iterations must be at least 1";
  if (!(solver_step_tolerance_m >= 0.0) || !std::isfinite(solver_step_tolerance_m)) {
    return "graph: solver_step_tolerance_m must be a finite number >= 0";
  }
  if (fgo_segment_epochs < 0) return "graph: fgo_segment_epochs must be >= 0 (0: one batch)";
  if (fgo_segment_overlap_epochs < 0) return "graph: fgo_segment_overlap_epochs must be >= 0";
  if (fgo_segment_epochs > 0 && fgo_segment_overlap_epochs >= fgo_segment_epochs) {
    return "graph: fgo_segment_overlap_epochs (" + std::to_string(fgo_segment_overlap_epochs) +
           ") must be less than fgo_segment_epochs (" + std::to_string(fgo_segment_epochs) + ")";
  }
  return snapshot.Validate();
}

}  // namespace skygraph
