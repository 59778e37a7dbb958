#include "factors/graph_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include "core/constants.h"
#include "core/geodesy.h"
#include "core/progress.h"
#include "factors/clock_drift_factor.h"
#include "factors/clock_factor.h"
#include "factors/doppler_factor.h"
#include "factors/marginal_prior_factor.h"
#include "factors/motion_factor.h"
#include "factors/prior_factor.h"
#include "factors/pseudorange_factor.h"
#include "factors/tdcp_factor.h"

namespace skygraph {
namespace graph_internal {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  if (v.size() % 2 == 1) return v[mid];
  const double hi = v[mid];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + mid));
}

SnapshotOptions WeightingOptions(const GraphOptions& o) {
  SnapshotOptions s = o.snapshot;
  s.mode = SnapshotMode::kWlsEsf;
  return s;
}

std::unique_ptr<ceres::LossFunction> MakeLoss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kNone: return nullptr;
    case RobustLoss::kHuber: return std::make_unique<ceres::HuberLoss>(scale);
    case RobustLoss::kCauchy: return std::make_unique<ceres::CauchyLoss>(scale);
  }
  return nullptr;
}

bool GeometryValid(const Eigen::Vector3d& p) { return p.allFinite() && std::abs(EcefToLlh(p).height_m) < 1.0e5; }

}  // namespace

GraphCore::GraphCore(const GraphOptions& options, const NavData& nav, const MeasurementOptions& mopt)
    : options_(options),
      nav_(&nav),
      mopt_(mopt),
      weighting_(WeightingOptions(options)),
      loss_(MakeLoss(options.robust_loss, options.robust_scale)),
      tdcp_loss_(MakeLoss(options.robust_loss == RobustLoss::kNone ? RobustLoss::kNone : RobustLoss::kCauchy,
                          options.tdcp_robust_scale)),
      motion_loss_(options.motion_robust_scale > 0.0 ? MakeLoss(RobustLoss::kCauchy, options.motion_robust_scale)
                                                     : nullptr) {}

GraphCore::~GraphCore() = default;

void GraphCore::Prepare(Node* node, const Node* prev) const {
  const Eigen::Vector3d p(node->pos[0], node->pos[1], node->pos[2]);
  node->lin_m = p;
  UpdateGeometry(p, *nav_, mopt_, &node->set);
  const SnapshotOptions& so = weighting_.options();
  const int n = static_cast<int>(node->set.meas.size());
  node->rejection.assign(n, Rejection::kNone);
  node->sigma_m.assign(n, 0.0);
  node->pr.clear();
  node->dop.clear();
  std::array<bool, kNumClockGroups> observed{};
  for (int i = 0; i < n; ++i) {
    const Measurement& m = node->set.meas[i];
    // The wls_esf selection (SnapshotSolver): modelled, above the horizon,
    // elevation and C/N0 masks; then the NLOS policy of the *_ne modes.
    Rejection why = Rejection::kNone;
    if (!m.Modelled()) why = m.unavailable;
    else if (m.azel.elevation_rad <= 0.0) why = Rejection::kBelowHorizon;
    else if (m.azel.elevation_rad < so.elevation_mask_deg * kDegToRad) why = Rejection::kElevationMask;
    else if (HasValue(m.cn0_dbhz) && m.cn0_dbhz < so.cn0_mask_dbhz) why = Rejection::kCn0Mask;
    else if (!std::isfinite(m.CorrectedPseudorange()) || !m.sat_pos_rx_frame_m.allFinite()) why = Rejection::kBadValue;
    const bool nlos = options_.nlos_exclusion && m.los.state == LosState::kNlos;
    if (why == Rejection::kNone && nlos && options_.nlos_policy == NlosPolicy::kDrop) why = Rejection::kNlos;
    node->rejection[i] = why;
    if (why != Rejection::kNone) continue;
    const double inflation = nlos ? options_.nlos_inflation : 1.0;
    const double sigma = std::sqrt(weighting_.Variance(m)) * inflation;
    const int g = ClockGroup(m.sat.system());
    node->sigma_m[i] = sigma;
    node->pr.push_back({i, g, m.sat_pos_rx_frame_m, m.CorrectedPseudorange(), sigma});
    observed[g] = true;
    if (options_.use_doppler && HasValue(m.doppler_hz) && m.frequency_hz > 0.0 && std::isfinite(m.doppler_hz) &&
        m.sat_vel_rx_frame_mps.allFinite()) {
      const double rr = -kSpeedOfLight_mps / m.frequency_hz * m.doppler_hz +
                        kSpeedOfLight_mps * m.sat_state.clock_drift_sps;
      const double dsigma =
          options_.doppler_sigma_mps * std::sqrt(PaperVarianceFactor(m.azel.elevation_rad, m.cn0_dbhz, so.paper)) *
          inflation;
      if (std::isfinite(rr)) node->dop.push_back({i, m.sat_pos_rx_frame_m, m.sat_vel_rx_frame_mps, rr, dsigma});
    }
  }
  for (int g = 0; g < kNumClockGroups; ++g) {
    const bool carried = node->linked && !node->clock_jump && options_.use_clock && prev != nullptr && prev->has_clock[g];
    node->has_clock[g] = observed[g] || carried;
  }
}

void GraphCore::SelectTdcp(Node* node, const Node* prev, TdcpStats* stats) const {
  node->tdcp.clear();
  // Not across a receiver clock jump: whether the phase jumped with the code is the receiver's choice.
  if (!options_.use_tdcp || !node->linked || node->clock_jump || prev == nullptr ||
      node->dt_s > options_.tdcp_max_dt_s) {
    return;
  }
  // Pairs: the same satellite and signal with carrier phase at both epochs,
  // used (not rejected) at both.
  struct Candidate {
    int prev_index, index;
    double misfit_cycles;  // phase change minus its Doppler prediction (NaN without Doppler)
  };
  std::vector<Candidate> candidates;
  std::vector<double> misfits;
  for (int i = 0; i < static_cast<int>(node->set.meas.size()); ++i) {
    const Measurement& m = node->set.meas[i];
    if (node->rejection[i] != Rejection::kNone || !HasValue(m.carrier_cycles)) continue;
    int k = -1;
    for (int j = 0; j < static_cast<int>(prev->set.meas.size()); ++j) {
      if (prev->set.meas[j].sat == m.sat) k = j;
    }
    if (k < 0 || prev->rejection[k] != Rejection::kNone) continue;
    const Measurement& p = prev->set.meas[k];
    if (!HasValue(p.carrier_cycles) || p.code != m.code || p.frequency_hz != m.frequency_hz) continue;
    ++stats->candidates;
    // RINEX LLI: bit 0 lost lock since the previous epoch; bit 1 a half-cycle
    // ambiguity, whose resolution (or loss) between the epochs moves the
    // phase by half a cycle.
    if ((m.lli & 1) != 0) {
      ++stats->slips_lli;
      ++stats->slips[m.sat];
      continue;
    }
    if (((m.lli ^ p.lli) & 2) != 0) {
      ++stats->slips_half_cycle;
      ++stats->slips[m.sat];
      continue;
    }
    double misfit = kMissing;
    if (HasValue(m.doppler_hz) && HasValue(p.doppler_hz)) {
      // Doppler is minus the phase rate: the trapezoid of the two.
      misfit = (m.carrier_cycles - p.carrier_cycles) + 0.5 * (m.doppler_hz + p.doppler_hz) * node->dt_s;
      misfits.push_back(misfit);
    }
    candidates.push_back({k, i, misfit});
  }
  // What all satellites share (a receiver clock jump applied to the phase,
  // the clock drift's change) is not a slip.
  const double common = misfits.size() >= 3 ? Median(misfits) : 0.0;
  const double threshold = options_.tdcp_slip_cycles * std::max(1.0, node->dt_s);
  for (const Candidate& c : candidates) {
    if (HasValue(c.misfit_cycles) && std::abs(c.misfit_cycles - common) > threshold) {
      ++stats->slips_doppler;
      ++stats->slips[node->set.meas[c.index].sat];
      continue;
    }
    node->tdcp.push_back({c.prev_index, c.index});
    ++stats->used;
  }
}

bool GraphCore::TdcpTerms(const Node& prev, const Node& node, const Node::Tdcp& t, double* d_m,
                          double* sigma_m) const {
  if (node.rejection[t.index] != Rejection::kNone || prev.rejection[t.prev_index] != Rejection::kNone) return false;
  const Measurement& mi = prev.set.meas[t.prev_index];
  const Measurement& mj = node.set.meas[t.index];
  const double lambda = kSpeedOfLight_mps / mj.frequency_hz;
  *d_m = lambda * (mj.carrier_cycles - mi.carrier_cycles) + (mj.sat_clock_m - mi.sat_clock_m) -
         (mj.tropo_m - mi.tropo_m) + (mj.iono_klobuchar_m - mi.iono_klobuchar_m);
  const PaperWeightingOptions& paper = weighting_.options().paper;
  const double w = std::max(PaperVarianceFactor(mi.azel.elevation_rad, mi.cn0_dbhz, paper),
                            PaperVarianceFactor(mj.azel.elevation_rad, mj.cn0_dbhz, paper));
  *sigma_m = options_.tdcp_sigma_m * std::sqrt(w);
  return std::isfinite(*d_m) && std::isfinite(*sigma_m);
}

namespace {

// Weighted least squares x = argmin |W^1/2 (A x - b)| with one pass that
// drops residuals beyond 4 sigma (an undetected slip, an NLOS Doppler).
// Returns false when the system is singular; cov is (A^T W A)^-1 scaled by
// the a-posteriori variance factor (the whitened residuals' sum of squares
// over the degrees of freedom) when there are any: the a-priori sigmas of
// the urban eq. (8) weighting are far larger than a standing receiver's
// scatter.
bool RobustLeastSquares(const Eigen::MatrixXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& sigma,
                        Eigen::VectorXd* x, Eigen::MatrixXd* cov) {
  Eigen::VectorXd w = sigma.cwiseInverse().cwiseAbs2();
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::MatrixXd normal = a.transpose() * w.asDiagonal() * a;
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
    if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > 1e-12)) return false;
    *x = ldlt.solve(a.transpose() * (w.asDiagonal() * b));
    *cov = ldlt.solve(Eigen::MatrixXd::Identity(a.cols(), a.cols()));
    if (pass == 1) break;
    const Eigen::VectorXd r = (a * *x - b).cwiseQuotient(sigma);
    int dropped = 0;
    for (int i = 0; i < r.size(); ++i) {
      if (std::abs(r[i]) > 4.0) {
        w[i] = 0.0;
        ++dropped;
      }
    }
    if (dropped == 0 || a.rows() - dropped < a.cols() + 1) break;
  }
  int used = 0;
  double chi2 = 0.0;
  const Eigen::VectorXd r = a * *x - b;
  for (int i = 0; i < r.size(); ++i) {
    if (w[i] <= 0.0) continue;
    ++used;
    chi2 += w[i] * r[i] * r[i];
  }
  if (used > a.cols()) *cov *= chi2 / (used - a.cols());
  return x->allFinite() && cov->allFinite();
}

}  // namespace

void GraphCore::TestStationary(Node* node, const Node* prev) const {
  node->stationary = false;
  node->test_speed_mps = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d p_prev = prev != nullptr ? Eigen::Vector3d(prev->pos[0], prev->pos[1], prev->pos[2])
                                                 : Eigen::Vector3d::Zero();
  Eigen::Vector3d v;
  Eigen::Matrix3d cov;
  bool tested = false;
  if (prev != nullptr && node->linked && static_cast<int>(node->tdcp.size()) >= options_.static_min_tdcp) {
    // Displacement from the previous estimate: -e_j . dp + (c dt_j - c dt_i) = d - (|s_j - p_i| - |s_i - p_i|).
    std::array<int, kNumClockGroups> column;
    column.fill(-1);
    int n_clocks = 0;
    for (const Node::Tdcp& t : node->tdcp) {
      const int g = ClockGroup(node->set.meas[t.index].sat.system());
      if (column[g] < 0) column[g] = 3 + n_clocks++;
    }
    const int n = static_cast<int>(node->tdcp.size());
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n, 3 + n_clocks);
    Eigen::VectorXd b(n), sigma(n);
    int rows = 0;
    for (const Node::Tdcp& t : node->tdcp) {
      double d = 0.0, s = 0.0;
      if (!TdcpTerms(*prev, *node, t, &d, &s)) continue;
      const Eigen::Vector3d& si = prev->set.meas[t.prev_index].sat_pos_rx_frame_m;
      const Eigen::Vector3d& sj = node->set.meas[t.index].sat_pos_rx_frame_m;
      a.block<1, 3>(rows, 0) = -(sj - p_prev).normalized().transpose();
      a(rows, column[ClockGroup(node->set.meas[t.index].sat.system())]) = 1.0;
      b[rows] = d - ((sj - p_prev).norm() - (si - p_prev).norm());
      sigma[rows] = s;
      ++rows;
    }
    Eigen::VectorXd x;
    Eigen::MatrixXd c;
    if (rows >= options_.static_min_tdcp && rows > 3 + n_clocks &&
        RobustLeastSquares(a.topRows(rows), b.head(rows), sigma.head(rows), &x, &c)) {
      v = x.head<3>() / node->dt_s;
      cov = c.topLeftCorner<3, 3>() / (node->dt_s * node->dt_s);
      tested = true;
    }
  }
  if (!tested && options_.use_doppler && node->dop.size() >= 5) {
    // Velocity and drift from the Dopplers: -h . v + c ddt = -k0.
    const int n = static_cast<int>(node->dop.size());
    Eigen::MatrixXd a(n, 4);
    Eigen::VectorXd b(n), sigma(n);
    for (int i = 0; i < n; ++i) {
      const Node::Doppler& d = node->dop[i];
      const DopplerFactor f(d.sat_m, d.sat_vel_mps, node->lin_m, d.range_rate_mps, d.sigma_mps);
      a.block<1, 3>(i, 0) = -f.h().transpose();
      a(i, 3) = 1.0;
      b[i] = -f.k0();
      sigma[i] = d.sigma_mps;
    }
    Eigen::VectorXd x;
    Eigen::MatrixXd c;
    if (RobustLeastSquares(a, b, sigma, &x, &c)) {
      v = x.head<3>();
      cov = c.topLeftCorner<3, 3>();
      tested = true;
    }
  }
  if (!tested) return;
  // Standing: slower than the threshold and the test able to tell (3 sigma
  // of the speed below the threshold).
  node->test_speed_mps = v.norm();
  const double sigma_speed = std::sqrt(std::max(0.0, cov.trace()));
  node->stationary = node->test_speed_mps < options_.static_speed_mps && sigma_speed < options_.static_speed_mps;
}

bool GraphCore::Initialize(Node* node, const Node* prev, TdcpStats* stats) const {
  const double dt = prev != nullptr ? node->set.time - prev->set.time : 0.0;
  node->dt_s = dt;
  node->linked = prev != nullptr && dt > 0.0 && dt <= options_.max_link_dt_s &&
                 (options_.use_motion || options_.use_clock);
  Eigen::Vector3d lin;
  if (node->linked) {
    lin = Eigen::Vector3d(prev->pos[0], prev->pos[1], prev->pos[2]);
    if (HasVelocity()) lin += dt * Eigen::Vector3d(prev->vel[0], prev->vel[1], prev->vel[2]);
    for (int k = 0; k < 3; ++k) node->vel[k] = HasVelocity() ? prev->vel[k] : 0.0;
    node->drift[0] = prev->drift[0];
  } else if (node->snapshot.usable && GeometryValid(node->snapshot.pos_ecef_m)) {
    lin = node->snapshot.pos_ecef_m;
  } else {
    return false;
  }
  if (!GeometryValid(lin)) return false;
  for (int k = 0; k < 3; ++k) node->pos[k] = lin[k];
  node->start = !node->linked;
  node->clock_jump = false;
  Prepare(node, prev);

  // Clocks: per group the median of (P_c - range) at the linearisation point.
  std::array<double, kNumClockGroups> measured;
  measured.fill(std::numeric_limits<double>::quiet_NaN());
  for (int g = 0; g < kNumClockGroups; ++g) {
    std::vector<double> v;
    for (const Node::Pseudorange& p : node->pr) {
      if (p.group == g) v.push_back(p.corrected_m - (p.sat_m - lin).norm());
    }
    measured[g] = Median(v);
  }
  if (node->linked && options_.use_clock) {
    // Receiver clock jump: the measured clocks against the drift prediction.
    std::vector<double> diffs;
    for (int g = 0; g < kNumClockGroups; ++g) {
      if (prev->has_clock[g] && std::isfinite(measured[g])) {
        diffs.push_back(measured[g] - (prev->clock[g] + dt * prev->drift[0]));
      }
    }
    const double jump = Median(diffs);
    if (std::isfinite(jump) && std::abs(jump) > options_.clock_jump_m) {
      node->clock_jump = true;
      Prepare(node, prev);  // no clocks carried across a jump
    }
  }
  for (int g = 0; g < kNumClockGroups; ++g) {
    if (!node->has_clock[g]) continue;
    if (std::isfinite(measured[g])) node->clock[g] = measured[g];
    else if (node->linked) node->clock[g] = prev->clock[g] + dt * prev->drift[0];
  }
  if (!node->linked) {
    // Drift: median of the range rates with the receiver at rest.
    std::vector<double> v;
    for (const Node::Doppler& d : node->dop) {
      const Eigen::Vector3d e = (d.sat_m - lin).normalized();
      v.push_back(d.range_rate_mps - e.dot(d.sat_vel_mps));
    }
    const double drift = Median(v);
    node->drift[0] = std::isfinite(drift) ? drift : 0.0;
    node->start_drift = node->drift[0];
    for (double& x : node->vel) x = 0.0;
  }
  node->since_pr_s = !node->pr.empty() ? 0.0
                     : node->linked    ? prev->since_pr_s + dt
                                       : std::numeric_limits<double>::infinity();
  SelectTdcp(node, prev, stats);
  if (options_.use_motion && options_.motion == MotionModel::kAuto) {
    TestStationary(node, prev);
    node->static_link = node->linked && node->stationary && prev != nullptr && prev->stationary;
  }
  return true;
}

void GraphCore::AddNodeFactors(ceres::Problem* problem, Node* node) const {
  for (const Node::Pseudorange& p : node->pr) {
    problem->AddResidualBlock(PseudorangeFactor::Create(p.sat_m, p.corrected_m, p.sigma_m), loss_.get(), node->pos,
                              &node->clock[p.group]);
  }
  if (!options_.use_doppler) return;
  for (const Node::Doppler& d : node->dop) {
    problem->AddResidualBlock(DopplerFactor::Create(d.sat_m, d.sat_vel_mps, node->lin_m, d.range_rate_mps, d.sigma_mps),
                              loss_.get(), node->vel, node->drift);
  }
}

void GraphCore::AddLinkFactors(ceres::Problem* problem, Node* prev, Node* node) const {
  if (!node->linked) return;
  if (options_.use_motion) {
    const Eigen::Matrix3d r_enu_ecef = RotationEnuFromEcef(EcefToLlh(node->lin_m));
    // motion auto: static between two epochs the zero-velocity test finds standing.
    const bool auto_static = options_.motion == MotionModel::kAuto && node->static_link;
    const bool is_static = options_.motion == MotionModel::kStatic || auto_static;
    problem->AddResidualBlock(
        MotionFactor::Create(node->dt_s, r_enu_ecef, auto_static ? options_.static_psd_h_m2ps : options_.accel_psd_h_m2ps3,
                             auto_static ? options_.static_psd_v_m2ps : options_.accel_psd_v_m2ps3, is_static),
        motion_loss_.get(), prev->pos, prev->vel, node->pos, node->vel);
  }
  // Carrier-phase time differences (tdcp_factor.h): the satellite clock,
  // troposphere and broadcast ionosphere changes at the current geometry.
  for (const Node::Tdcp& t : node->tdcp) {
    const int g = ClockGroup(node->set.meas[t.index].sat.system());
    double d = 0.0, sigma = 0.0;
    if (!prev->has_clock[g] || !node->has_clock[g] || !TdcpTerms(*prev, *node, t, &d, &sigma)) continue;
    problem->AddResidualBlock(TdcpFactor::Create(prev->set.meas[t.prev_index].sat_pos_rx_frame_m,
                                                 node->set.meas[t.index].sat_pos_rx_frame_m, d, sigma),
                              tdcp_loss_.get(), prev->pos, &prev->clock[g], node->pos, &node->clock[g]);
  }
  if (options_.use_clock) {
    problem->AddResidualBlock(ClockDriftFactor::Create(node->dt_s, options_.clock_drift_psd_m2ps3), nullptr,
                              prev->drift, node->drift);
    if (!node->clock_jump) {
      for (int g = 0; g < kNumClockGroups; ++g) {
        if (!prev->has_clock[g] || !node->has_clock[g]) continue;
        problem->AddResidualBlock(ClockFactor::Create(node->dt_s, options_.clock_psd_m2ps), nullptr, &prev->clock[g],
                                  prev->drift, &node->clock[g], node->drift);
      }
    }
  }
}

void GraphCore::AddStartPriors(ceres::Problem* problem, Node* node) const {
  if (!node->start) return;
  if (HasVelocity()) {
    problem->AddResidualBlock(
        PriorFactor<3>::Create(Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(options_.init_velocity_sigma_mps)),
        nullptr, node->vel);
  }
  if (HasDrift()) {
    problem->AddResidualBlock(PriorFactor<1>::Create(Eigen::Matrix<double, 1, 1>(node->start_drift),
                                                     Eigen::Matrix<double, 1, 1>(options_.init_drift_sigma_mps)),
                              nullptr, node->drift);
  }
  if (options_.init_position_sigma_m > 0.0 && node->snapshot.usable) {
    problem->AddResidualBlock(PriorFactor<3>::Create(node->snapshot.pos_ecef_m,
                                                     Eigen::Vector3d::Constant(options_.init_position_sigma_m)),
                              nullptr, node->pos);
  }
}

void GraphCore::AddMarginalPrior(ceres::Problem* problem, const MarginalPrior& prior) {
  problem->AddResidualBlock(new MarginalPriorFactor(prior.sizes, prior.s, prior.r0, prior.x0), nullptr, prior.blocks);
}

void GraphCore::Blocks(Node* node, std::vector<double*>* blocks, std::vector<int>* sizes) const {
  blocks->push_back(node->pos);
  sizes->push_back(3);
  if (HasVelocity()) {
    blocks->push_back(node->vel);
    sizes->push_back(3);
  }
  if (HasDrift()) {
    blocks->push_back(node->drift);
    sizes->push_back(1);
  }
  for (int g = 0; g < kNumClockGroups; ++g) {
    if (!node->has_clock[g]) continue;
    blocks->push_back(&node->clock[g]);
    sizes->push_back(1);
  }
}

GraphEpochSolution GraphCore::Unsolved(const MeasurementSet& set, const EpochSolution& snapshot, const std::string& why) {
  GraphEpochSolution out;
  EpochSolution& s = out.sol;
  s.time = set.time;
  s.solution_time = set.time;
  s.usable = false;
  s.status = why;
  s.num_tracked = static_cast<int>(set.meas.size());
  s.sats = snapshot.sats;
  for (SatReport& r : s.sats) {
    r.used = false;
    r.sigma_m = 0.0;
  }
  if (snapshot.pos_ecef_m.allFinite()) s.pos_ecef_m = snapshot.pos_ecef_m;
  return out;
}

GraphEpochSolution GraphCore::Report(const Node& node) const {
  GraphEpochSolution out;
  EpochSolution& s = out.sol;
  const Eigen::Vector3d p(node.pos[0], node.pos[1], node.pos[2]);
  s.time = node.set.time;
  s.solution_time = node.set.time;
  s.pos_ecef_m = p;
  s.cov_ecef_m2 = node.cov;
  s.num_tracked = static_cast<int>(node.set.meas.size());
  s.num_used = static_cast<int>(node.pr.size());
  s.iterations = node.iterations;
  for (int g = 0; g < kNumClockGroups; ++g) {
    s.clock_estimated[g] = node.has_clock[g];
    s.clock_m[g] = node.has_clock[g] ? node.clock[g] : 0.0;
  }
  out.vel_ecef_mps = HasVelocity() ? Eigen::Vector3d(node.vel[0], node.vel[1], node.vel[2]) : Eigen::Vector3d::Zero();
  out.velocity_estimated = HasVelocity();
  out.clock_drift_mps = HasDrift() ? node.drift[0] : 0.0;
  out.num_doppler_used = static_cast<int>(node.dop.size());
  out.clock_jump = node.clock_jump;
  out.stationary = node.stationary;
  out.test_speed_mps = node.test_speed_mps;
  out.num_tdcp_used = static_cast<int>(node.tdcp.size());

  const int n = static_cast<int>(node.set.meas.size());
  s.sats.resize(n);
  double sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const Measurement& m = node.set.meas[i];
    SatReport& r = s.sats[i];
    r.sat = m.sat;
    r.rejection = node.rejection[i];
    r.used = node.rejection[i] == Rejection::kNone;
    r.los = m.los.state;
    r.cn0_dbhz = HasValue(m.cn0_dbhz) ? m.cn0_dbhz : 0.0;
    if (m.Modelled()) {
      r.elevation_deg = m.azel.elevation_rad * kRadToDeg;
      r.azimuth_deg = m.azel.azimuth_rad * kRadToDeg;
      r.iono_m = m.iono_m;
      r.tropo_m = m.tropo_m;
      const int g = ClockGroup(m.sat.system());
      if (node.has_clock[g]) r.residual_m = m.CorrectedPseudorange() - ((m.sat_pos_rx_frame_m - p).norm() + node.clock[g]);
      if (!std::isfinite(r.residual_m)) r.residual_m = 0.0;
    }
    if (r.used) {
      r.sigma_m = node.sigma_m[i];
      sum_sq += r.residual_m * r.residual_m;
    }
  }
  s.residual_rms_m = s.num_used > 0 ? std::sqrt(sum_sq / s.num_used) : 0.0;
  // Dilution of precision of the used pseudoranges (unweighted, local ENU).
  int n_clocks = 0;
  std::array<int, kNumClockGroups> column{};
  column.fill(-1);
  for (const Node::Pseudorange& pr : node.pr) {
    if (column[pr.group] < 0) column[pr.group] = 3 + n_clocks++;
  }
  const int n_params = 3 + n_clocks;
  if (s.num_used >= n_params && GeometryValid(p)) {
    const Eigen::Matrix3d r_enu_ecef = RotationEnuFromEcef(EcefToLlh(p));
    Eigen::MatrixXd g_enu = Eigen::MatrixXd::Zero(s.num_used, n_params);
    for (int k = 0; k < s.num_used; ++k) {
      const Node::Pseudorange& pr = node.pr[k];
      g_enu.block<1, 3>(k, 0) = -(r_enu_ecef * (pr.sat_m - p).normalized()).transpose();
      g_enu(k, column[pr.group]) = 1.0;
    }
    const Eigen::MatrixXd q =
        (g_enu.transpose() * g_enu).ldlt().solve(Eigen::MatrixXd::Identity(n_params, n_params));
    if (node.cov.isZero()) {
      // Covariance of the epoch's own pseudoranges (weighted), an upper bound of the graph's.
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n_params, n_params);
      for (int k = 0; k < s.num_used; ++k) {
        const Node::Pseudorange& pr = node.pr[k];
        Eigen::VectorXd row = Eigen::VectorXd::Zero(n_params);
        row.head<3>() = -(pr.sat_m - p).normalized();
        row(column[pr.group]) = 1.0;
        h += row * row.transpose() / (pr.sigma_m * pr.sigma_m);
      }
      const Eigen::MatrixXd c = h.ldlt().solve(Eigen::MatrixXd::Identity(n_params, n_params));
      if (c.allFinite()) s.cov_ecef_m2 = c.topLeftCorner<3, 3>();
    }
    if (q.allFinite()) {
      s.hdop = std::sqrt(std::max(0.0, q(0, 0) + q(1, 1)));
      s.vdop = std::sqrt(std::max(0.0, q(2, 2)));
      s.pdop = std::sqrt(std::max(0.0, q(0, 0) + q(1, 1) + q(2, 2)));
      s.gdop = std::sqrt(std::max(0.0, q.trace()));
    }
  }
  int ref = 0;
  while (ref < kNumClockGroups && !s.clock_estimated[ref]) ++ref;
  if (ref < kNumClockGroups) s.solution_time = node.set.time - s.clock_m[ref] / kSpeedOfLight_mps;

  const bool finite = p.allFinite() && out.vel_ecef_mps.allFinite() && std::isfinite(out.clock_drift_mps);
  if (!node.solver_ok || !finite) {
    s.status = "graph solve failed";
  } else if (!GeometryValid(p) || EcefToLlh(p).height_m < -1000.0) {
    s.status = "implausible height " + std::to_string(EcefToLlh(p).height_m) + " m";
  } else if (node.since_pr_s > options_.max_coast_s) {
    s.status = "coasting too long (" + std::to_string(node.since_pr_s) + " s without pseudoranges)";
  } else {
    s.usable = true;
    s.status = node.pr.empty() ? "coasting" : "ok";
  }
  return out;
}

}  // namespace graph_internal

using graph_internal::GraphCore;
using graph_internal::MarginalPrior;
using graph_internal::Node;

namespace {

// The batch's Ceres iterations on a progress bar (the count: the passes
// stop early, so there is no total).
class IterationProgress : public ceres::IterationCallback {
 public:
  explicit IterationProgress(ProgressBar* bar) : bar_(bar) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    bar_->UpdateFraction(++iterations_, -1.0);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  ProgressBar* bar_;
  int iterations_ = 0;
};

// Ends a solve after a successful step smaller than the tolerance
// (GraphOptions::solver_step_tolerance_m). With the Cauchy loss
// Levenberg-Marquardt converges linearly: on the synthetic drive of
// bench_window a warm-started 10-epoch window takes 3-4 steps of
// decimetres, then ~1 cm steps that shrink by ~12 % each until the
// iteration cap (docs/factor_graph.md, "Cost").
class StepTolerance : public ceres::IterationCallback {
 public:
  explicit StepTolerance(double tolerance_m) : tolerance_m_(tolerance_m) {}
  bool active() const { return tolerance_m_ > 0.0; }
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.iteration > 0 && s.step_is_successful && s.step_norm < tolerance_m_) {
      return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  double tolerance_m_;
};

ceres::Solver::Options SolverOptions(const GraphOptions& o, bool batch) {
  ceres::Solver::Options opt;
  // Sparse normal equations for both: dense ones were measured slower
  // (4 ms instead of 1.7 ms an epoch for a 10-epoch window).
  opt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  opt.max_num_iterations = o.max_solver_iterations;
  // A large first trust region and a 1e-6 cost tolerance were measured on the
  // HK drive to save ~5 % of the time at the same accuracy. States are
  // absolute (ECEF ~6.4e6 m, clocks up to ~1e6 m): the relative step
  // tolerance 1e-12 is below 0.01 mm.
  opt.function_tolerance = 1e-6;
  opt.initial_trust_region_radius = 1e8;
  opt.gradient_tolerance = 1e-10;
  opt.parameter_tolerance = 1e-12;
  opt.num_threads = 1;
  // Small window problems: Eigen's sparse Cholesky has less per-solve
  // setup than CHOLMOD (measured 3-5 % faster, docs/factor_graph.md); the
  // batch keeps the default (SuiteSparse).
  if (!batch) opt.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  return opt;
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;  // the solver's loss, shared by the residuals
  po.enable_fast_removal = false;
  return po;
}

// J (dense) and r of the listed residual blocks over the listed parameter blocks.
bool EvaluateDense(ceres::Problem* problem, const std::vector<double*>& blocks, Eigen::MatrixXd* j, Eigen::VectorXd* r) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = 1;
  std::vector<double> residuals;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eo, nullptr, &residuals, nullptr, &crs)) return false;
  j->setZero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) (*j)(row, crs.cols[k]) = crs.values[k];
  }
  *r = Eigen::Map<Eigen::VectorXd>(residuals.data(), static_cast<int>(residuals.size()));
  return j->allFinite() && r->allFinite();
}

// H = J^T J of the whole problem over the listed blocks (sparse product, dense result).
bool EvaluateInformation(ceres::Problem* problem, const std::vector<double*>& blocks, Eigen::MatrixXd* h) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  eo.num_threads = 1;
  ceres::CRSMatrix crs;
  if (!problem->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return false;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(crs.values.size());
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) t.emplace_back(row, crs.cols[k], crs.values[k]);
  }
  Eigen::SparseMatrix<double> j(crs.num_rows, crs.num_cols);
  j.setFromTriplets(t.begin(), t.end());
  const Eigen::SparseMatrix<double> jtj = j.transpose() * j;
  *h = Eigen::MatrixXd(jtj);
  return h->allFinite();
}

// Marginalises `oldest` onto `next` (docs/factor_graph.md, "Solvers"): every
// factor touching oldest (its pseudoranges and Dopplers, its start priors,
// `prior` on its blocks when given, its links to next) is linearised at the
// current states, and the Schur complement on next's blocks is the returned
// prior. nullptr when no factor links the two (a chain break) or the
// information is not finite. The window calls it as its oldest epoch
// leaves; segmented fgo along each segment's output epochs.
std::unique_ptr<MarginalPrior> Marginalize(const GraphCore& core, const MarginalPrior* prior, Node* oldest,
                                           Node* next) {
  std::unique_ptr<MarginalPrior> out;
  ceres::Problem problem(ProblemOptions());
  if (prior != nullptr) GraphCore::AddMarginalPrior(&problem, *prior);
  core.AddNodeFactors(&problem, oldest);
  core.AddStartPriors(&problem, oldest);
  core.AddLinkFactors(&problem, oldest, next);
  // Columns: the oldest node's blocks (marginalised), then the blocks of
  // the next node that these factors touch (kept). A block no factor
  // touches (velocity without Doppler or motion) carries no information.
  std::vector<double*> oldest_blocks, all;
  std::vector<int> oldest_sizes;
  core.Blocks(oldest, &oldest_blocks, &oldest_sizes);
  int n_marg = 0;
  for (size_t k = 0; k < oldest_blocks.size(); ++k) {
    if (!problem.HasParameterBlock(oldest_blocks[k])) continue;
    all.push_back(oldest_blocks[k]);
    n_marg += oldest_sizes[k];
  }
  std::vector<double*> next_blocks, kept_blocks;
  std::vector<int> next_sizes, kept_sizes;
  core.Blocks(next, &next_blocks, &next_sizes);
  int n_kept = 0;
  for (size_t k = 0; k < next_blocks.size(); ++k) {
    if (!problem.HasParameterBlock(next_blocks[k])) continue;
    kept_blocks.push_back(next_blocks[k]);
    kept_sizes.push_back(next_sizes[k]);
    all.push_back(next_blocks[k]);
    n_kept += next_sizes[k];
  }
  Eigen::MatrixXd j;
  Eigen::VectorXd r;
  if (n_kept > 0 && n_marg > 0 && EvaluateDense(&problem, all, &j, &r)) {
    const Eigen::MatrixXd h = j.transpose() * j;
    const Eigen::VectorXd b = j.transpose() * r;
    const Eigen::MatrixXd hmm = h.topLeftCorner(n_marg, n_marg);
    const Eigen::MatrixXd hkm = h.bottomLeftCorner(n_kept, n_marg);
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(hmm);
    // Regularised inverse of H_mm: the marginalised states are observable
    // by construction; the tiny ridge keeps a degenerate epoch finite.
    const Eigen::MatrixXd hmm_inv =
        ldlt.info() == Eigen::Success
            ? Eigen::MatrixXd(ldlt.solve(Eigen::MatrixXd::Identity(n_marg, n_marg)))
            : Eigen::MatrixXd((hmm + 1e-9 * Eigen::MatrixXd::Identity(n_marg, n_marg))
                                  .ldlt()
                                  .solve(Eigen::MatrixXd::Identity(n_marg, n_marg)));
    const Eigen::MatrixXd h_star = h.bottomRightCorner(n_kept, n_kept) - hkm * hmm_inv * hkm.transpose();
    const Eigen::VectorXd b_star = b.tail(n_kept) - hkm * (hmm_inv * b.head(n_marg));
    Eigen::VectorXd x0(n_kept);
    int o = 0;
    for (size_t k = 0; k < kept_blocks.size(); ++k) {
      for (int q = 0; q < kept_sizes[k]; ++q) x0[o++] = kept_blocks[k][q];
    }
    std::unique_ptr<MarginalPriorFactor> f(MarginalPriorFactor::FromInformation(kept_sizes, h_star, b_star, x0));
    if (f && h_star.allFinite() && b_star.allFinite()) {
      out = std::make_unique<MarginalPrior>();
      out->blocks = kept_blocks;
      out->sizes = kept_sizes;
      out->s = f->sqrt_information();
      out->r0 = f->r0();
      out->x0 = x0;
    }
  }
  return out;
}

}  // namespace

WindowSolver::WindowSolver(const GraphOptions& options, const NavData& nav, const MeasurementOptions& mopt)
    : core_(options, nav, mopt) {}

WindowSolver::~WindowSolver() = default;

void WindowSolver::Solve() {
  ceres::Problem problem(ProblemOptions());
  if (prior_) GraphCore::AddMarginalPrior(&problem, *prior_);
  for (size_t i = 0; i < window_.size(); ++i) {
    Node* node = window_[i].get();
    core_.AddNodeFactors(&problem, node);
    if (i == 0) core_.AddStartPriors(&problem, node);
    else core_.AddLinkFactors(&problem, window_[i - 1].get(), node);
  }
  ceres::Solver::Summary summary;
  ceres::Solver::Options solver_options = SolverOptions(core_.options(), false);
  StepTolerance stop(core_.options().solver_step_tolerance_m);
  if (stop.active()) solver_options.callbacks.push_back(&stop);
  ceres::Solve(solver_options, &problem, &summary);
  Node* newest = window_.back().get();
  newest->iterations = static_cast<int>(summary.iterations.size());
  newest->solver_ok = summary.IsSolutionUsable();
  // Marginal covariance of the newest position.
  std::vector<double*> blocks;
  std::vector<int> sizes;
  int offset = 0, newest_offset = 0;
  for (auto& n : window_) {
    if (n.get() == newest) newest_offset = offset;
    std::vector<double*> node_blocks;
    std::vector<int> node_sizes;
    core_.Blocks(n.get(), &node_blocks, &node_sizes);
    for (size_t k = 0; k < node_blocks.size(); ++k) {
      // A block no residual touches (velocity without Doppler or motion) is not in the problem.
      if (!problem.HasParameterBlock(node_blocks[k])) continue;
      blocks.push_back(node_blocks[k]);
      sizes.push_back(node_sizes[k]);
      offset += node_sizes[k];
    }
  }
  newest->cov.setZero();
  Eigen::MatrixXd h;
  if (core_.options().compute_covariance && EvaluateInformation(&problem, blocks, &h)) {
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(h);
    if (ldlt.info() == Eigen::Success) {
      Eigen::MatrixXd e = Eigen::MatrixXd::Zero(h.rows(), 3);
      for (int k = 0; k < 3; ++k) e(newest_offset + k, k) = 1.0;
      const Eigen::MatrixXd c = ldlt.solve(e);
      if (c.allFinite()) newest->cov = c.middleRows(newest_offset, 3);
    }
  }
}

void WindowSolver::RemoveOldest(std::vector<GraphEpochSolution>* out) {
  Node* oldest = window_.front().get();
  if (core_.options().smoothed_output) out->push_back(core_.Report(*oldest));
  if (window_.size() >= 2) {
    Node* next = window_[1].get();
    std::unique_ptr<MarginalPrior> prior;
    if (core_.options().marginalize) prior = Marginalize(core_, prior_.get(), oldest, next);
    if (!prior) {
      // Dropping the old state: the next node restarts with the start priors.
      next->RestartChain();
    }
    prior_ = std::move(prior);
  } else {
    prior_.reset();
  }
  if (archive_) archived_.push_back(std::move(window_.front()));
  window_.pop_front();
}

void WindowSolver::Restart(std::vector<GraphEpochSolution>* out) {
  for (auto& n : window_) {
    if (core_.options().smoothed_output) out->push_back(core_.Report(*n));
    if (archive_) archived_.push_back(std::move(n));
  }
  window_.clear();
  prior_.reset();
}

void WindowSolver::ArchiveWindow() {
  for (auto& n : window_) archived_.push_back(std::move(n));
  window_.clear();
  prior_.reset();
}

std::vector<GraphEpochSolution> WindowSolver::AddEpoch(const MeasurementSet& set, const EpochSolution& snapshot) {
  std::vector<GraphEpochSolution> out;
  auto node = std::make_unique<Node>();
  node->set = set;
  node->snapshot = snapshot;
  Node* prev = window_.empty() ? nullptr : window_.back().get();
  if (!core_.Initialize(node.get(), prev, &tdcp_stats_)) {
    Restart(&out);
    out.push_back(GraphCore::Unsolved(set, snapshot, "no initial fix (snapshot: " + snapshot.status + ")"));
    return out;
  }
  if (!node->linked && !window_.empty()) Restart(&out);
  window_.push_back(std::move(node));
  ++nodes_added_;
  while (static_cast<int>(window_.size()) > core_.options().window_epochs) RemoveOldest(&out);
  Solve();
  Node* newest = window_.back().get();
  for (int r = 0; r < core_.options().max_relinearizations; ++r) {
    const Eigen::Vector3d p(newest->pos[0], newest->pos[1], newest->pos[2]);
    if ((p - newest->lin_m).norm() <= core_.options().relinearize_m) break;
    core_.Prepare(newest, window_.size() >= 2 ? window_[window_.size() - 2].get() : nullptr);
    Solve();
  }
  const GraphOptions& o = core_.options();
  if (o.prior_reset_epochs > 0 && prior_) {
    // The window's estimate leaves most pseudoranges far off, and the
    // epoch's own snapshot fix explains most of them: the measurements
    // agree with each other and not with the prior (in an urban canyon,
    // where NLOS leaves both far off, the prior is kept).
    const bool inconsistent = newest->snapshot.usable &&
                              OutlierFraction(*newest, nullptr) > o.prior_reset_fraction &&
                              OutlierFraction(*newest, &newest->snapshot) <= 1.0 - o.prior_reset_fraction;
    inconsistent_epochs_ = inconsistent ? inconsistent_epochs_ + 1 : 0;
    if (inconsistent_epochs_ >= o.prior_reset_epochs) {
      // The prior disagrees with the last epochs' measurements: drop it, as
      // when an epoch cannot be marginalised, and solve the window again.
      prior_.reset();
      window_.front()->RestartChain();
      inconsistent_epochs_ = 0;
      ++prior_resets_;
      Solve();
    }
  } else {
    inconsistent_epochs_ = 0;
  }
  if (!o.smoothed_output) out.push_back(core_.Report(*newest));
  return out;
}

double WindowSolver::OutlierFraction(const Node& node, const EpochSolution* at) const {
  if (node.pr.empty()) return 0.0;
  const Eigen::Vector3d p = at != nullptr ? at->pos_ecef_m : Eigen::Vector3d(node.pos[0], node.pos[1], node.pos[2]);
  int beyond = 0;
  for (const Node::Pseudorange& pr : node.pr) {
    const double clock = at != nullptr ? at->clock_m[pr.group] : node.clock[pr.group];
    const double r = pr.corrected_m - ((pr.sat_m - p).norm() + clock);
    if (!(std::abs(r) <= core_.options().prior_reset_sigmas * pr.sigma_m)) ++beyond;
  }
  return static_cast<double>(beyond) / node.pr.size();
}

std::vector<GraphEpochSolution> WindowSolver::Flush() {
  std::vector<GraphEpochSolution> out;
  Restart(&out);
  return out;
}

BatchSolver::BatchSolver(const GraphOptions& options, const NavData& nav, const MeasurementOptions& mopt)
    : options_(options), nav_(&nav), mopt_(mopt), core_(options, nav, mopt), window_([&options] {
        GraphOptions w = options;
        w.smoothed_output = false;
        return w;
      }(), nav, mopt) {
  window_.set_archive(true);
}

BatchSolver::~BatchSolver() = default;

void BatchSolver::TakeArchive() {
  std::vector<std::unique_ptr<Node>>* archive = window_.archive();
  for (auto& n : *archive) nodes_.push_back(std::move(n));
  archive->clear();
}

std::vector<GraphEpochSolution> BatchSolver::AddEpoch(const MeasurementSet& set, const EpochSolution& snapshot) {
  // Initialisation: the real-time window pass, keeping every node.
  const int before = window_.NumNodes();
  std::vector<GraphEpochSolution> r = window_.AddEpoch(set, snapshot);
  Pending p;
  p.has_node = window_.NumNodes() > before;
  if (!p.has_node && !r.empty()) p.unsolved = std::move(r.back());
  pending_.push_back(std::move(p));
  TakeArchive();
  std::vector<GraphEpochSolution> out;
  const size_t n = static_cast<size_t>(options_.fgo_segment_epochs);
  if (n == 0) return out;  // one batch: everything at Finish
  const size_t m = static_cast<size_t>(options_.fgo_segment_overlap_epochs);
  // The segment and the node after its output (the next segment's first,
  // onto which the output is marginalised).
  if (nodes_.size() >= n + std::max<size_t>(m, 1)) {
    SolveSegment(n + m, false);
    Release(n, true, &out);
  } else {
    Release(0, false, &out);  // the epochs without a node before the first held one
  }
  return out;
}

std::vector<GraphEpochSolution> BatchSolver::Finish(const std::function<bool(MeasurementSet*)>& revise) {
  window_.ArchiveWindow();
  TakeArchive();
  if (revise) {
    // Revised sets: their factor terms again, at the present estimates.
    for (size_t i = 0; i < nodes_.size(); ++i) {
      Node* node = nodes_[i].get();
      if (!revise(&node->set)) continue;
      const Node* prev = !node->linked ? nullptr : i > 0 ? nodes_[i - 1].get() : &before_;
      core_.Prepare(node, prev);
    }
  }
  std::vector<GraphEpochSolution> out;
  if (!nodes_.empty()) SolveSegment(nodes_.size(), true);
  Release(nodes_.size(), false, &out);
  prior_.reset();
  joined_ = false;
  return out;
}

void BatchSolver::SolveSegment(size_t count, bool progress) {
  count = std::min(count, nodes_.size());
  for (size_t i = 0; i < count; ++i) {
    if (i == 0 && joined_) continue;  // the join decided (Release)
    nodes_[i]->start = !nodes_[i]->linked;
    if (nodes_[i]->start) nodes_[i]->start_drift = nodes_[i]->drift[0];
  }
  int iterations = 0;
  bool ok = false;
  // The iterations bar at Finish only: during the epoch loop the solve's own bar is drawn.
  ProgressOptions bar_options = options_.progress;
  if (!progress) bar_options.mode = ProgressMode::kOff;
  ProgressBar solve_bar("fgo solve", "iterations", bar_options);
  IterationProgress bar_callback(&solve_bar);
  for (int pass = 0; pass <= options_.max_relinearizations; ++pass) {
    ceres::Problem problem(ProblemOptions());
    if (prior_) GraphCore::AddMarginalPrior(&problem, *prior_);
    for (size_t i = 0; i < count; ++i) {
      core_.AddNodeFactors(&problem, nodes_[i].get());
      // The first node's link to the epoch before it is in the prior.
      if (i > 0 && nodes_[i]->linked) core_.AddLinkFactors(&problem, nodes_[i - 1].get(), nodes_[i].get());
      else core_.AddStartPriors(&problem, nodes_[i].get());
    }
    ceres::Solver::Summary summary;
    ceres::Solver::Options solver_options = SolverOptions(options_, true);
    if (solve_bar.drawing()) solver_options.callbacks.push_back(&bar_callback);
    StepTolerance stop(options_.solver_step_tolerance_m);
    if (stop.active()) solver_options.callbacks.push_back(&stop);
    ceres::Solve(solver_options, &problem, &summary);
    iterations += static_cast<int>(summary.iterations.size());
    ok = summary.IsSolutionUsable();
    bool moved = false;
    for (size_t i = 0; i < count; ++i) {
      Node* node = nodes_[i].get();
      const Eigen::Vector3d p(node->pos[0], node->pos[1], node->pos[2]);
      if ((p - node->lin_m).norm() > options_.relinearize_m) {
        const Node* prev = !node->linked ? nullptr : i > 0 ? nodes_[i - 1].get() : &before_;
        core_.Prepare(node, prev);
        moved = true;
      }
    }
    if (!moved) break;
  }
  for (size_t i = 0; i < count; ++i) {
    nodes_[i]->iterations = iterations;
    nodes_[i]->solver_ok = ok;
  }
  ++segments_;
}

void BatchSolver::Release(size_t node_count, bool marginalize, std::vector<GraphEpochSolution>* out) {
  size_t released = 0;
  while (!pending_.empty()) {
    if (!pending_.front().has_node) {
      out->push_back(std::move(pending_.front().unsolved));
      pending_.pop_front();
      continue;
    }
    if (released == node_count) break;
    Node* node = nodes_.front().get();
    out->push_back(core_.Report(*node));
    if (marginalize && nodes_.size() >= 2) {
      // Everything up to this node, linearised at the segment's solution,
      // onto the next node (docs/factor_graph.md, "Segmented fgo").
      Node* next = nodes_[1].get();
      prior_ = Marginalize(core_, prior_.get(), node, next);
      if (!prior_ && next->linked) {
        // As the window does when it cannot marginalise: the next node restarts.
        next->RestartChain();
      }
    } else {
      prior_.reset();
    }
    before_.has_clock = node->has_clock;
    nodes_.pop_front();
    pending_.pop_front();
    ++released;
  }
  if (released > 0 && !nodes_.empty()) {
    // The next segment's first node: the prior, or (a chain break, or no
    // prior) the start priors; no prior across a break.
    Node* front = nodes_.front().get();
    joined_ = true;
    if (!front->linked) front->start = true;
    else front->start = prior_ == nullptr;
  }
}

std::vector<GraphEpochSolution> BatchSolver::Solve(const std::vector<MeasurementSet>& sets,
                                                   const std::vector<EpochSolution>& snapshots,
                                                   TdcpStats* tdcp_stats) const {
  BatchSolver batch(options_, *nav_, mopt_);
  std::vector<GraphEpochSolution> out;
  out.reserve(sets.size());
  for (size_t i = 0; i < sets.size(); ++i) {
    for (GraphEpochSolution& s : batch.AddEpoch(sets[i], snapshots[i])) out.push_back(std::move(s));
  }
  for (GraphEpochSolution& s : batch.Finish()) out.push_back(std::move(s));
  if (tdcp_stats != nullptr) *tdcp_stats = batch.tdcp_stats();
  return out;
}

}  // namespace skygraph
