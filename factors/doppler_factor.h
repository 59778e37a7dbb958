// Doppler factor: receiver velocity and clock drift against the satellite's
// velocity along the line of sight (one satellite at one epoch).
//
// Measured range rate, corrected for the satellite clock drift:
//   rr = -lambda D + c ddts                      (RINEX: D > 0 when approaching)
// Model (with the Earth-rotation term of the range rate, as RTKLIB's resdop):
//   rr = e . (v_sat - v_rx) + c ddt + w/c (v_sat,y x_rx - v_sat,x y_rx + y_sat v_rx,x - x_sat v_rx,y)
// e is the unit line of sight receiver -> satellite at the epoch's
// linearisation point (a position error of 50 m turns e by 2.5e-6 rad: below
// 1 cm/s). Everything but v_rx and c ddt is precomputed:
//   k0 = e . v_sat + w/c (v_sat,y x_rx - v_sat,x y_rx) - rr,   h = e - w/c (y_sat, -x_sat, 0)
//   r  = ( k0 - h . v_rx + c ddt ) / sigma
//
// Parameter blocks:
//   0  v_rx  [3]  receiver velocity, ECEF, m/s
//   1  c ddt [1]  receiver clock drift (common to all clock groups), m/s
// Residual: 1, dimensionless (whitened).
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "core/constants.h"

namespace skygraph {

class DopplerFactor {
 public:
  // sat_pos/sat_vel: satellite state in the ECEF frame of reception;
  // receiver_m: the linearisation point; range_rate_mps = -lambda D + c ddts.
  DopplerFactor(const Eigen::Vector3d& sat_pos_m, const Eigen::Vector3d& sat_vel_mps, const Eigen::Vector3d& receiver_m,
                double range_rate_mps, double sigma_mps)
      : inv_sigma_(1.0 / sigma_mps) {
    const Eigen::Vector3d d = sat_pos_m - receiver_m;
    const double n = d.norm();
    const Eigen::Vector3d e = n > 1e-6 ? Eigen::Vector3d(d / n) : Eigen::Vector3d::Zero();
    constexpr double kW = kOmegaEarthGps_radps / kSpeedOfLight_mps;
    k0_ = e.dot(sat_vel_mps) + kW * (sat_vel_mps.y() * receiver_m.x() - sat_vel_mps.x() * receiver_m.y()) -
          range_rate_mps;
    h_ = e - kW * Eigen::Vector3d(sat_pos_m.y(), -sat_pos_m.x(), 0.0);
  }

  template <typename T>
  bool operator()(const T* const v_rx, const T* const drift_mps, T* residual) const {
    residual[0] = (T(k0_) - (T(h_.x()) * v_rx[0] + T(h_.y()) * v_rx[1] + T(h_.z()) * v_rx[2]) + drift_mps[0]) *
                  T(inv_sigma_);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& sat_pos_m, const Eigen::Vector3d& sat_vel_mps,
                                     const Eigen::Vector3d& receiver_m, double range_rate_mps, double sigma_mps) {
    return new ceres::AutoDiffCostFunction<DopplerFactor, 1, 3, 1>(
        new DopplerFactor(sat_pos_m, sat_vel_mps, receiver_m, range_rate_mps, sigma_mps));
  }

  // The linear model's terms (r sigma = k0 - h . v_rx + c ddt), for the solver's zero-velocity test.
  double k0() const { return k0_; }
  const Eigen::Vector3d& h() const { return h_; }

 private:
  double inv_sigma_;
  double k0_ = 0.0;
  Eigen::Vector3d h_ = Eigen::Vector3d::Zero();
};

}  // namespace skygraph
