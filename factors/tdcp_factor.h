// Time-differenced carrier phase (TDCP) factor: one satellite tracked
// without a cycle slip at consecutive epochs i and j = i + 1.
//
// Carrier phase in metres (RINEX sign: it grows with the range):
//   lambda phi = |s - p| + c dt_g - c dts + T - I + lambda N + e
// The ambiguity N and every constant bias (inter-system, phase offsets)
// cancel in the difference of two epochs:
//   r = ( |s_j - p_j| - |s_i - p_i| + c dt_g,j - c dt_g,i - d ) / sigma
//   d = lambda (phi_j - phi_i) + c (dts_j - dts_i) - (T_j - T_i) + (I_j - I_i)
// s_i, s_j are the satellite's positions at transmission, each rotated into
// the ECEF frame of its own reception instant (Sagnac); d, the satellite
// clock, troposphere and ionosphere changes are computed once by the solver
// (state independent). sigma is the solver's (docs/factor_graph.md,
// "Carrier-phase time differences"): TDCP sigma times the square root of
// the eq. (8) factor of the weaker epoch.
//
// Parameter blocks:
//   0  p_i     [3]  receiver position at epoch i, ECEF, m
//   1  c dt_i  [1]  receiver clock of the satellite's clock group at i, m
//   2  p_j     [3]  receiver position at epoch j, ECEF, m
//   3  c dt_j  [1]  the same clock at j, m
// Residual: 1, dimensionless (whitened).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

namespace skygraph {

class TdcpFactor {
 public:
  TdcpFactor(const Eigen::Vector3d& sat_i_m, const Eigen::Vector3d& sat_j_m, double phase_difference_m,
             double sigma_m)
      : sat_i_(sat_i_m), sat_j_(sat_j_m), d_m_(phase_difference_m), inv_sigma_(1.0 / sigma_m) {}

  template <typename T>
  bool operator()(const T* const p_i, const T* const clock_i, const T* const p_j, const T* const clock_j,
                  T* residual) const {
    residual[0] = (Range(sat_j_, p_j) - Range(sat_i_, p_i) + clock_j[0] - clock_i[0] - T(d_m_)) * T(inv_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& sat_i_m, const Eigen::Vector3d& sat_j_m,
                                     double phase_difference_m, double sigma_m) {
    return new ceres::AutoDiffCostFunction<TdcpFactor, 1, 3, 1, 3, 1>(
        new TdcpFactor(sat_i_m, sat_j_m, phase_difference_m, sigma_m));
  }

 private:
  // |s - p|; the receiver at the satellite (degenerate) gives a tiny range
  // with a finite Jacobian, as in PseudorangeFactor.
  template <typename T>
  static T Range(const Eigen::Vector3d& s, const T* const p) {
    const T dx = T(s.x()) - p[0];
    const T dy = T(s.y()) - p[1];
    const T dz = T(s.z()) - p[2];
    const T range_sq = dx * dx + dy * dy + dz * dz;
    return range_sq > T(1e-12) ? sqrt(range_sq) : T(1e-6);
  }

  Eigen::Vector3d sat_i_, sat_j_;
  double d_m_;
  double inv_sigma_;
};

}  // namespace skygraph
