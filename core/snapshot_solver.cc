#include "core/snapshot_solver.h"

#include <cmath>

#include <Eigen/Dense>

#include "core/constants.h"

namespace skygraph {

const char* SnapshotModeName(SnapshotMode mode) {
  switch (mode) {
    case SnapshotMode::kLs: return "ls";
    case SnapshotMode::kLsEsf: return "ls_esf";
    case SnapshotMode::kWlsEsf: return "wls_esf";
    case SnapshotMode::kWlsEsfNe: return "wls_esf_ne";
  }
  return "?";
}

bool ParseSnapshotMode(const std::string& text, SnapshotMode* mode) {
  if (text == "ls") *mode = SnapshotMode::kLs;
  else if (text == "ls_esf") *mode = SnapshotMode::kLsEsf;
  else if (text == "wls_esf") *mode = SnapshotMode::kWlsEsf;
  else if (text == "wls_esf_ne") *mode = SnapshotMode::kWlsEsfNe;
  else return false;
  return true;
}

std::string SnapshotOptions::Validate() const {
  if (!(elevation_mask_deg >= -90.0 && elevation_mask_deg <= 90.0)) return "elevation_mask_deg must be in [-90, 90]";
  if (!(cn0_mask_dbhz >= 0.0 && cn0_mask_dbhz < 100.0)) return "cn0_mask_dbhz must be in [0, 100)";
  if (!(equal_sigma_m > 0.0)) return "equal_sigma_m must be positive";
  if (max_iterations < 1) return "max_iterations must be at least 1";
  if (!(convergence_m > 0.0)) return "convergence_m must be positive";
  if (!(max_gdop > 0.0)) return "max_gdop must be positive";
  return paper.Validate();
}

SnapshotSolver::SnapshotSolver(const SnapshotOptions& options) : options_(options) {}

namespace {
bool Filters(SnapshotMode mode) { return mode != SnapshotMode::kLs; }
bool Weighted(SnapshotMode mode) { return mode == SnapshotMode::kWlsEsf || mode == SnapshotMode::kWlsEsfNe; }
}  // namespace

double SnapshotSolver::Variance(const Measurement& m) const {
  if (!Weighted(options_.mode)) return options_.equal_sigma_m * options_.equal_sigma_m;
  // A dual-frequency ionosphere adds the noise of the second code
  // (docs/weighting.md, "Dual frequency").
  const bool dual = m.iono_from_dual && m.frequency2_hz > 0.0;
  const double gamma = dual ? (m.frequency_hz / m.frequency2_hz) * (m.frequency_hz / m.frequency2_hz) : 0.0;
  const double iono_var = std::isfinite(m.iono_var_m2) ? m.iono_var_m2 : -1.0;  // calibrated auto ionosphere
  switch (options_.weighting) {
    case WeightingModel::kPaper: {
      const double s0 = options_.paper.sigma0_m * options_.paper.sigma0_m;
      double var = s0 * PaperVarianceFactor(m.azel.elevation_rad, m.cn0_dbhz, options_.paper);
      if (dual) {
        const double cn0_2 = HasValue(m.cn0_2_dbhz) ? m.cn0_2_dbhz : m.cn0_dbhz;
        const double var2 = s0 * PaperVarianceFactor(m.azel.elevation_rad, cn0_2, options_.paper);
        var = DualFrequencyCodeVariance(var, var2, gamma, m.iono_dual_noise);
      }
      if (options_.paper.broadcast_errors) {
        var += BroadcastModelVariance(m.sat.system(), m.azel.elevation_rad, m.sat_state.ura_m, m.iono_m,
                                      options_.rtklib, dual, iono_var);
      }
      return var;
    }
    case WeightingModel::kRtklib:
      return RtklibVariance(m.sat.system(), m.azel.elevation_rad, m.sat_state.ura_m, m.iono_m, options_.rtklib,
                            dual, m.iono_dual_noise, iono_var);
    case WeightingModel::kEqual: {
      const double var = options_.equal_sigma_m * options_.equal_sigma_m;
      return dual ? DualFrequencyCodeVariance(var, var, gamma, m.iono_dual_noise) : var;
    }
  }
  return options_.equal_sigma_m * options_.equal_sigma_m;
}

Rejection SnapshotSolver::Select(const Measurement& m, bool geometry_valid) const {
  if (!m.Modelled()) return m.unavailable;
  if (!geometry_valid) return Rejection::kNone;  // far from the surface: no angles yet
  if (m.azel.elevation_rad <= 0.0) return Rejection::kBelowHorizon;
  if (Filters(options_.mode)) {
    if (m.azel.elevation_rad < options_.elevation_mask_deg * kDegToRad) return Rejection::kElevationMask;
    // A missing C/N0 cannot be tested and passes (RINEX 2 files often have none).
    if (HasValue(m.cn0_dbhz) && m.cn0_dbhz < options_.cn0_mask_dbhz) return Rejection::kCn0Mask;
  }
  if (options_.mode == SnapshotMode::kWlsEsfNe && m.los.state == LosState::kNlos) return Rejection::kNlos;
  return Rejection::kNone;
}

EpochSolution SnapshotSolver::Solve(const NavData& nav, const MeasurementOptions& mopt,
                                    const Eigen::Vector3d& initial_ecef, MeasurementSet* set) const {
  EpochSolution sol;
  sol.time = set->time;
  sol.solution_time = set->time;
  sol.num_tracked = static_cast<int>(set->meas.size());
  const int n_all = static_cast<int>(set->meas.size());

  Eigen::Vector3d x = initial_ecef.allFinite() ? initial_ecef : Eigen::Vector3d::Zero();
  std::array<double, kNumClockGroups> clock{};
  std::vector<Rejection> rejection(n_all, Rejection::kNone);
  std::vector<int> used;
  used.reserve(n_all);
  std::array<int, kNumClockGroups> column{};
  int n_clocks = 0;
  bool converged = false;
  bool geometry_ok = true;
  Eigen::MatrixXd h, normal;
  Eigen::VectorXd v, w;

  for (int iter = 0; iter < options_.max_iterations; ++iter) {
    UpdateGeometry(x, nav, mopt, set);
    const bool geometry_valid = std::abs(EcefToLlh(x).height_m) < 1.0e5;
    used.clear();
    column.fill(-1);
    n_clocks = 0;
    for (int i = 0; i < n_all; ++i) {
      rejection[i] = Select(set->meas[i], geometry_valid);
      if (rejection[i] != Rejection::kNone) continue;
      used.push_back(i);
      const int g = ClockGroup(set->meas[i].sat.system());
      if (column[g] < 0) column[g] = 3 + n_clocks++;
    }
    const int n = static_cast<int>(used.size());
    const int n_params = 3 + n_clocks;
    sol.iterations = iter + 1;
    if (n < n_params || n_clocks == 0) {
      sol.status = "too few satellites: " + std::to_string(n) + " for " + std::to_string(std::max(4, n_params)) +
                   " unknowns";
      geometry_ok = false;
      break;
    }
    h.setZero(n, n_params);
    v.resize(n);
    w.resize(n);
    for (int k = 0; k < n; ++k) {
      Measurement& m = set->meas[used[k]];
      const Eigen::Vector3d los = (m.sat_pos_rx_frame_m - x) / m.range_m;
      const int g = ClockGroup(m.sat.system());
      h.block<1, 3>(k, 0) = -los.transpose();
      h(k, column[g]) = 1.0;
      v(k) = m.CorrectedPseudorange() - (m.range_m + clock[g]);
      m.variance_m2 = geometry_valid ? Variance(m) : 100.0;
      w(k) = 1.0 / m.variance_m2;
    }
    normal = h.transpose() * w.asDiagonal() * h;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
    const double rcond = ldlt.rcond();
    if (ldlt.info() != Eigen::Success || !(rcond > 1e-14)) {
      sol.status = "singular geometry";
      geometry_ok = false;
      break;
    }
    const Eigen::VectorXd dx = ldlt.solve(h.transpose() * (w.asDiagonal() * v));
    if (!dx.allFinite()) {
      sol.status = "singular geometry";
      geometry_ok = false;
      break;
    }
    x += dx.head<3>();
    for (int g = 0; g < kNumClockGroups; ++g) {
      if (column[g] >= 0) clock[g] += dx(column[g]);
    }
    if (dx.head<3>().norm() < options_.convergence_m && geometry_valid) {
      converged = true;
      sol.cov_ecef_m2 = ldlt.solve(Eigen::MatrixXd::Identity(n_params, n_params)).topLeftCorner<3, 3>();
      break;
    }
  }
  if (geometry_ok && !converged) sol.status = "no convergence in " + std::to_string(options_.max_iterations) + " iterations";

  // Final geometry at the estimate (used for residuals and the report).
  if (x.allFinite()) UpdateGeometry(x, nav, mopt, set);
  const bool final_geometry_valid = x.allFinite() && std::abs(EcefToLlh(x).height_m) < 1.0e5;
  sol.sats.resize(n_all);
  double sum_sq = 0.0;
  int n_used = 0;
  for (int i = 0; i < n_all; ++i) {
    const Measurement& m = set->meas[i];
    SatReport& r = sol.sats[i];
    r.sat = m.sat;
    r.rejection = rejection[i];
    r.used = converged && rejection[i] == Rejection::kNone;
    r.los = m.los.state;
    r.cn0_dbhz = HasValue(m.cn0_dbhz) ? m.cn0_dbhz : 0.0;
    if (m.Modelled() && final_geometry_valid) {
      r.elevation_deg = m.azel.elevation_rad * kRadToDeg;
      r.azimuth_deg = m.azel.azimuth_rad * kRadToDeg;
      r.iono_m = m.iono_m;
      r.tropo_m = m.tropo_m;
      const int g = ClockGroup(m.sat.system());
      if (column[g] >= 0) r.residual_m = m.CorrectedPseudorange() - (m.range_m + clock[g]);
      if (!std::isfinite(r.residual_m)) r.residual_m = 0.0;
    }
    if (r.used) {
      r.sigma_m = std::sqrt(m.variance_m2);
      sum_sq += r.residual_m * r.residual_m;
      ++n_used;
    }
  }
  sol.num_used = n_used;
  if (!converged || !x.allFinite()) {
    if (!x.allFinite()) sol.status = "solution not finite";
    sol.usable = false;
    sol.pos_ecef_m = x.allFinite() ? x : Eigen::Vector3d::Zero();
    return sol;
  }
  const double height = EcefToLlh(x).height_m;
  sol.pos_ecef_m = x;
  sol.residual_rms_m = n_used > 0 ? std::sqrt(sum_sq / n_used) : 0.0;
  for (int g = 0; g < kNumClockGroups; ++g) {
    sol.clock_estimated[g] = column[g] >= 0;
    sol.clock_m[g] = column[g] >= 0 ? clock[g] : 0.0;
  }
  // Dilution of precision: unweighted geometry in the local ENU frame.
  const Eigen::Matrix3d r_enu_ecef = RotationEnuFromEcef(EcefToLlh(x));
  const int n_params = 3 + n_clocks;
  Eigen::MatrixXd g_enu = Eigen::MatrixXd::Zero(n_used, n_params);
  int k = 0;
  for (int i = 0; i < n_all; ++i) {
    if (!sol.sats[i].used) continue;
    const Measurement& m = set->meas[i];
    const Eigen::Vector3d los_enu = r_enu_ecef * (m.sat_pos_rx_frame_m - x) / m.range_m;
    g_enu.block<1, 3>(k, 0) = -los_enu.transpose();
    g_enu(k, column[ClockGroup(m.sat.system())]) = 1.0;
    ++k;
  }
  const Eigen::MatrixXd q = (g_enu.transpose() * g_enu).ldlt().solve(Eigen::MatrixXd::Identity(n_params, n_params));
  sol.hdop = std::sqrt(std::max(0.0, q(0, 0) + q(1, 1)));
  sol.vdop = std::sqrt(std::max(0.0, q(2, 2)));
  sol.pdop = std::sqrt(std::max(0.0, q(0, 0) + q(1, 1) + q(2, 2)));
  sol.gdop = std::sqrt(std::max(0.0, q.trace()));
  // The reference clock for the time tag: GPS if estimated, else the first group.
  int ref = 0;
  while (ref < kNumClockGroups && !sol.clock_estimated[ref]) ++ref;
  sol.solution_time = set->time - sol.clock_m[ref < kNumClockGroups ? ref : 0] / kSpeedOfLight_mps;
  if (!std::isfinite(sol.gdop) || sol.gdop > options_.max_gdop) {
    sol.status = "singular geometry (GDOP " + std::to_string(sol.gdop) + ")";
    if (!std::isfinite(sol.gdop)) sol.hdop = sol.vdop = sol.pdop = sol.gdop = 0.0;
    return sol;
  }
  if (height < -1000.0 || height > 1.0e5) {
    sol.status = "implausible height " + std::to_string(height) + " m";
    return sol;
  }
  sol.usable = true;
  sol.status = "ok";
  return sol;
}

}  // namespace skygraph
