// Factor tests (STYLE.md section 7): zero at the truth, a hand-computed
// value, Jacobians against central differences, sigma scaling, finite output
// on degenerate input; for every functor of factors/.
#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "core/constants.h"
#include "core/geodesy.h"
#include "factors/clock_drift_factor.h"
#include "factors/clock_factor.h"
#include "factors/doppler_factor.h"
#include "factors/marginal_prior_factor.h"
#include "factors/motion_factor.h"
#include "factors/prior_factor.h"
#include "factors/pseudorange_factor.h"
#include "factors/tdcp_factor.h"
#include "test/support/synthetic_sky.h"

namespace skygraph {
namespace {

// Evaluates a cost function at the given blocks.
std::vector<double> Eval(const ceres::CostFunction& f, std::vector<std::vector<double>> x,
                         std::vector<std::vector<double>>* jac = nullptr) {
  std::vector<const double*> p;
  for (auto& b : x) p.push_back(b.data());
  std::vector<double> r(f.num_residuals());
  std::vector<std::vector<double>> j(x.size());
  std::vector<double*> jp;
  for (size_t k = 0; k < x.size(); ++k) {
    j[k].resize(f.num_residuals() * x[k].size());
    jp.push_back(j[k].data());
  }
  EXPECT_TRUE(f.Evaluate(p.data(), r.data(), jac ? jp.data() : nullptr));
  if (jac) *jac = j;
  return r;
}

// Analytic (or automatic) Jacobians against central differences, relative step.
void CheckJacobian(const ceres::CostFunction& f, const std::vector<std::vector<double>>& x, double tol) {
  std::vector<std::vector<double>> j;
  Eval(f, x, &j);
  for (size_t b = 0; b < x.size(); ++b) {
    for (size_t k = 0; k < x[b].size(); ++k) {
      auto xp = x, xm = x;
      const double h = 1e-3;
      xp[b][k] += h;
      xm[b][k] -= h;
      const auto rp = Eval(f, xp), rm = Eval(f, xm);
      for (int r = 0; r < f.num_residuals(); ++r) {
        const double numeric = (rp[r] - rm[r]) / (2 * h);
        EXPECT_NEAR(j[b][r * x[b].size() + k], numeric, tol * (1.0 + std::abs(numeric)))
            << "block " << b << " param " << k << " residual " << r;
      }
    }
  }
}

bool AllFinite(const std::vector<double>& v) {
  for (double x : v) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

const Eigen::Vector3d kRx = testing::HongKongEcef();
const Eigen::Vector3d kSat = kRx + Eigen::Vector3d(1.2e7, -8.0e6, 1.5e7);

std::vector<double> V(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

TEST(PseudorangeFactor, ZeroAtTruth) {
  const double clock = 1234.5;
  const double pc = (kSat - kRx).norm() + clock;
  std::unique_ptr<ceres::CostFunction> f(PseudorangeFactor::Create(kSat, pc, 2.0));
  EXPECT_NEAR(Eval(*f, {V(kRx), {clock}})[0], 0.0, 1e-9);
}

TEST(PseudorangeFactor, HandValue) {
  // Satellite 20,000 km straight "above" along x: range 2e7; clock 10 m;
  // measurement 2e7 + 4 m: residual (2e7 + 10 - 2e7 - 4) / 3 = 2.
  const Eigen::Vector3d rx(0, 0, 0), sat(2.0e7, 0, 0);
  std::unique_ptr<ceres::CostFunction> f(PseudorangeFactor::Create(sat, 2.0e7 + 4.0, 3.0));
  EXPECT_NEAR(Eval(*f, {V(rx), {10.0}})[0], 2.0, 1e-9);
  // Moving the receiver 1 m toward the satellite shortens the range by 1 m.
  EXPECT_NEAR(Eval(*f, {{1.0, 0, 0}, {10.0}})[0], 5.0 / 3.0, 1e-9);
}

TEST(PseudorangeFactor, Jacobian) {
  std::unique_ptr<ceres::CostFunction> f(PseudorangeFactor::Create(kSat, (kSat - kRx).norm() + 7.0, 1.5));
  CheckJacobian(*f, {V(kRx + Eigen::Vector3d(3, -2, 5)), {3.0}}, 1e-6);
}

TEST(PseudorangeFactor, SigmaScaling) {
  const double pc = (kSat - kRx).norm() + 12.0;
  std::unique_ptr<ceres::CostFunction> f1(PseudorangeFactor::Create(kSat, pc, 1.0));
  std::unique_ptr<ceres::CostFunction> f4(PseudorangeFactor::Create(kSat, pc, 4.0));
  const double r1 = Eval(*f1, {V(kRx), {0.0}})[0], r4 = Eval(*f4, {V(kRx), {0.0}})[0];
  EXPECT_NEAR(r1, -12.0, 1e-7);
  EXPECT_NEAR(r4, r1 / 4.0, 1e-9);
}

TEST(PseudorangeFactor, DegenerateReceiverAtSatellite) {
  std::unique_ptr<ceres::CostFunction> f(PseudorangeFactor::Create(kSat, 1.0, 1.0));
  std::vector<std::vector<double>> j;
  EXPECT_TRUE(AllFinite(Eval(*f, {V(kSat), {0.0}}, &j)));
  EXPECT_TRUE(AllFinite(j[0]));
  EXPECT_TRUE(AllFinite(j[1]));
}

// Doppler: the measured range rate from a known velocity and drift.
double RangeRate(const Eigen::Vector3d& sat, const Eigen::Vector3d& sat_vel, const Eigen::Vector3d& rx,
                 const Eigen::Vector3d& v, double drift) {
  constexpr double kW = kOmegaEarthGps_radps / kSpeedOfLight_mps;
  const Eigen::Vector3d e = (sat - rx).normalized();
  return e.dot(sat_vel - v) + drift +
         kW * (sat_vel.y() * rx.x() + sat.y() * v.x() - sat_vel.x() * rx.y() - sat.x() * v.y());
}

TEST(DopplerFactor, ZeroAtTruth) {
  const Eigen::Vector3d sv(1500, -2500, 800), v(10, -3, 0.5);
  const double drift = 65.0;
  std::unique_ptr<ceres::CostFunction> f(
      DopplerFactor::Create(kSat, sv, kRx, RangeRate(kSat, sv, kRx, v, drift), 0.2));
  EXPECT_NEAR(Eval(*f, {V(v), {drift}})[0], 0.0, 1e-9);
}

TEST(DopplerFactor, HandValue) {
  // Satellite on the x axis far away, receiver at the origin: the Earth-rotation
  // term vanishes for a satellite with y = 0 and a receiver at x = y = 0 apart
  // from w/c x_sat v_y. With v = (2, 0, 0), drift 5, sat at rest:
  // rr = e.(0 - v) + 5 = -2 + 5 = 3. Measured 1: residual (3 - 1) / 0.5 = 4.
  const Eigen::Vector3d sat(2.0e7, 0, 0), rx(0, 0, 0);
  std::unique_ptr<ceres::CostFunction> f(DopplerFactor::Create(sat, Eigen::Vector3d::Zero(), rx, 1.0, 0.5));
  EXPECT_NEAR(Eval(*f, {{2.0, 0, 0}, {5.0}})[0], 4.0, 1e-9);
}

TEST(DopplerFactor, JacobianAndSigmaScaling) {
  const Eigen::Vector3d sv(1500, -2500, 800);
  std::unique_ptr<ceres::CostFunction> f1(DopplerFactor::Create(kSat, sv, kRx, 123.0, 1.0));
  std::unique_ptr<ceres::CostFunction> f3(DopplerFactor::Create(kSat, sv, kRx, 123.0, 3.0));
  CheckJacobian(*f1, {{4, 5, -6}, {60.0}}, 1e-7);
  EXPECT_NEAR(Eval(*f3, {{4, 5, -6}, {60.0}})[0], Eval(*f1, {{4, 5, -6}, {60.0}})[0] / 3.0, 1e-9);
}

TEST(DopplerFactor, DegenerateReceiverAtSatellite) {
  std::unique_ptr<ceres::CostFunction> f(DopplerFactor::Create(kSat, Eigen::Vector3d(1, 2, 3), kSat, 0.0, 1.0));
  EXPECT_TRUE(AllFinite(Eval(*f, {{1, 1, 1}, {0.0}})));
}

const Eigen::Matrix3d kRenu = RotationEnuFromEcef(EcefToLlh(kRx));

// TDCP: the phase difference of a satellite moving from kSat to kSat2
// while the receiver moves by dp and its clock by dclk.
const Eigen::Vector3d kSat2 = kSat + Eigen::Vector3d(2500.0, 1200.0, -900.0);

TEST(TdcpFactor, ZeroAtTruth) {
  const Eigen::Vector3d p_i = kRx, p_j = kRx + Eigen::Vector3d(8.0, -3.0, 0.5);
  const double clk_i = 1234.5, clk_j = 1297.1;
  const double d = (kSat2 - p_j).norm() - (kSat - p_i).norm() + clk_j - clk_i;
  std::unique_ptr<ceres::CostFunction> f(TdcpFactor::Create(kSat, kSat2, d, 0.02));
  EXPECT_NEAR(Eval(*f, {V(p_i), {clk_i}, V(p_j), {clk_j}})[0], 0.0, 1e-6);
}

TEST(TdcpFactor, HandValue) {
  // Satellite fixed 20,000 km along x; the receiver moves 1 m toward it
  // (range -1 m), its clock by +3 m; measured 1.5 m: (-1 + 3 - 1.5) / 0.5 = 1.
  const Eigen::Vector3d sat(2.0e7, 0, 0);
  std::unique_ptr<ceres::CostFunction> f(TdcpFactor::Create(sat, sat, 1.5, 0.5));
  EXPECT_NEAR(Eval(*f, {{0, 0, 0}, {10.0}, {1.0, 0, 0}, {13.0}})[0], 1.0, 1e-9);
  // The ambiguity and constant biases cancel: a common clock offset leaves it unchanged.
  EXPECT_NEAR(Eval(*f, {{0, 0, 0}, {510.0}, {1.0, 0, 0}, {513.0}})[0], 1.0, 1e-9);
}

TEST(TdcpFactor, Jacobian) {
  // (sigma 1: with the 1 mm step of the central differences a smaller sigma
  // amplifies the rounding of the 2e7 m ranges beyond the tolerance)
  std::unique_ptr<ceres::CostFunction> f(TdcpFactor::Create(kSat, kSat2, 5.0, 1.0));
  CheckJacobian(*f, {V(kRx + Eigen::Vector3d(1, 2, 3)), {7.0}, V(kRx + Eigen::Vector3d(4, -1, 2)), {9.0}}, 1e-6);
}

TEST(TdcpFactor, SigmaScaling) {
  const std::vector<std::vector<double>> x = {V(kRx), {0.0}, V(kRx + Eigen::Vector3d(1, 1, 1)), {0.2}};
  std::unique_ptr<ceres::CostFunction> f1(TdcpFactor::Create(kSat, kSat2, 0.7, 0.01));
  std::unique_ptr<ceres::CostFunction> f5(TdcpFactor::Create(kSat, kSat2, 0.7, 0.05));
  EXPECT_NEAR(Eval(*f5, x)[0], Eval(*f1, x)[0] / 5.0, 1e-9);
  EXPECT_GT(std::abs(Eval(*f1, x)[0]), 1.0);
}

TEST(TdcpFactor, DegenerateReceiverAtSatellite) {
  std::unique_ptr<ceres::CostFunction> f(TdcpFactor::Create(kSat, kSat, 0.0, 0.01));
  std::vector<std::vector<double>> j;
  EXPECT_TRUE(AllFinite(Eval(*f, {V(kSat), {0.0}, V(kSat), {0.0}}, &j)));
  for (const auto& block : j) EXPECT_TRUE(AllFinite(block));
}

TEST(MotionFactor, ZeroAtTruthConstantVelocity) {
  const Eigen::Vector3d p(kRx), v(10, -5, 1);
  const double dt = 0.5;
  std::unique_ptr<ceres::CostFunction> f(MotionFactor::Create(dt, kRenu, 1.0, 0.1, false));
  for (double r : Eval(*f, {V(p), V(v), V(p + dt * v), V(v)})) EXPECT_NEAR(r, 0.0, 1e-9);
}

TEST(MotionFactor, HandValueOneAxis) {
  // Velocity change only, dt = 1, q = 1 on all axes: info of [dp; dv] per axis
  // is [[12, -6], [-6, 4]]; with dp = 0 (p_j = p_i + v_i dt) and dv = 1 on one
  // axis the cost |r|^2 is 4.
  std::unique_ptr<ceres::CostFunction> f(MotionFactor::Create(1.0, Eigen::Matrix3d::Identity(), 1.0, 1.0, false));
  const auto r = Eval(*f, {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}, {1, 0, 0}});
  double sq = 0;
  for (double x : r) sq += x * x;
  EXPECT_NEAR(sq, 4.0, 1e-9);
  // Position offset of 1 m alone: cost 12.
  const auto r2 = Eval(*f, {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 0, 0}});
  sq = 0;
  for (double x : r2) sq += x * x;
  EXPECT_NEAR(sq, 12.0, 1e-9);
}

TEST(MotionFactor, StaticOption) {
  // Static: e = [p_j - p_i; v_j - v_i], cov diag(dt q): dp = 2 m with q dt = 4 gives cost 1.
  std::unique_ptr<ceres::CostFunction> f(MotionFactor::Create(2.0, Eigen::Matrix3d::Identity(), 2.0, 2.0, true));
  const auto r = Eval(*f, {{0, 0, 0}, {5, 5, 5}, {0, 0, 2}, {5, 5, 5}});
  double sq = 0;
  for (double x : r) sq += x * x;
  EXPECT_NEAR(sq, 1.0, 1e-9);
}

TEST(MotionFactor, JacobianAndSigmaScaling) {
  std::unique_ptr<ceres::CostFunction> f(MotionFactor::Create(1.0, kRenu, 1.0, 0.1, false));
  CheckJacobian(*f, {V(kRx), {1, 2, 3}, V(kRx + Eigen::Vector3d(1.5, 1.0, 3.5)), {1.2, 2.1, 2.8}}, 1e-6);
  // PSD times 4: residuals halve.
  std::unique_ptr<ceres::CostFunction> f4(MotionFactor::Create(1.0, kRenu, 4.0, 0.4, false));
  const std::vector<std::vector<double>> x = {{0, 0, 0}, {0, 0, 0}, {1, 2, 3}, {0.5, 0, 0}};
  const auto r1 = Eval(*f, x), r4 = Eval(*f4, x);
  for (size_t k = 0; k < r1.size(); ++k) EXPECT_NEAR(r4[k], r1[k] / 2.0, 1e-9);
}

TEST(MotionFactor, DegenerateZeroTimeStep) {
  std::unique_ptr<ceres::CostFunction> f(MotionFactor::Create(0.0, kRenu, 1.0, 0.1, false));
  EXPECT_TRUE(AllFinite(Eval(*f, {{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {0, 0, 0}})));
}

TEST(ClockFactor, ZeroHandJacobianScaling) {
  const double dt = 2.0;
  std::unique_ptr<ceres::CostFunction> f(ClockFactor::Create(dt, 0.5));  // sigma = 1
  // Zero at truth: clock advances by the mean drift times dt.
  EXPECT_NEAR(Eval(*f, {{100.0}, {60.0}, {100.0 + dt * 61.0}, {62.0}})[0], 0.0, 1e-9);
  // Hand value: 3 m off with sigma 1.
  EXPECT_NEAR(Eval(*f, {{100.0}, {60.0}, {100.0 + dt * 60.0 + 3.0}, {60.0}})[0], 3.0, 1e-9);
  CheckJacobian(*f, {{10.0}, {1.0}, {13.0}, {2.0}}, 1e-7);
  std::unique_ptr<ceres::CostFunction> f4(ClockFactor::Create(dt, 8.0));  // sigma = 4
  EXPECT_NEAR(Eval(*f4, {{100.0}, {60.0}, {223.0}, {60.0}})[0], 0.75, 1e-9);
  std::unique_ptr<ceres::CostFunction> f0(ClockFactor::Create(0.0, 1.0));
  EXPECT_TRUE(AllFinite(Eval(*f0, {{1.0}, {1.0}, {2.0}, {1.0}})));
}

TEST(ClockDriftFactor, ZeroHandJacobianScaling) {
  std::unique_ptr<ceres::CostFunction> f(ClockDriftFactor::Create(4.0, 0.25));  // sigma = 1
  EXPECT_NEAR(Eval(*f, {{60.0}, {60.0}})[0], 0.0, 1e-12);
  EXPECT_NEAR(Eval(*f, {{60.0}, {62.5}})[0], 2.5, 1e-12);
  CheckJacobian(*f, {{1.0}, {2.0}}, 1e-7);
  std::unique_ptr<ceres::CostFunction> f2(ClockDriftFactor::Create(4.0, 1.0));  // sigma = 2
  EXPECT_NEAR(Eval(*f2, {{60.0}, {62.5}})[0], 1.25, 1e-12);
  std::unique_ptr<ceres::CostFunction> f0(ClockDriftFactor::Create(0.0, 1.0));
  EXPECT_TRUE(AllFinite(Eval(*f0, {{1.0}, {2.0}})));
}

TEST(PriorFactor, ZeroHandJacobianScaling) {
  std::unique_ptr<ceres::CostFunction> f(
      PriorFactor<3>::Create(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2, 4)));
  for (double r : Eval(*f, {{1, 2, 3}})) EXPECT_NEAR(r, 0.0, 1e-12);
  const auto r = Eval(*f, {{2, 4, 7}});
  EXPECT_NEAR(r[0], 1.0, 1e-12);
  EXPECT_NEAR(r[1], 1.0, 1e-12);
  EXPECT_NEAR(r[2], 1.0, 1e-12);
  CheckJacobian(*f, {{0.5, 0.1, 9}}, 1e-7);
}

TEST(MarginalPriorFactor, ReproducesTheQuadratic) {
  // H* and b* of a 2-block problem: the factor's cost must equal
  // 1/2 dx^T H dx + b^T dx + const, and its gradient J^T r = H dx + b.
  Eigen::MatrixXd a = Eigen::MatrixXd::Random(6, 4);
  const Eigen::MatrixXd h = a.transpose() * a + 0.1 * Eigen::MatrixXd::Identity(4, 4);
  const Eigen::VectorXd b = Eigen::VectorXd::Random(4);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Random(4);
  std::unique_ptr<MarginalPriorFactor> f(MarginalPriorFactor::FromInformation({3, 1}, h, b, x0));
  ASSERT_NE(f, nullptr);
  const Eigen::VectorXd dx = Eigen::VectorXd::Random(4);
  const Eigen::VectorXd x = x0 + dx;
  std::vector<std::vector<double>> jac;
  const auto r = Eval(*f, {{x[0], x[1], x[2]}, {x[3]}}, &jac);
  const auto r_at_x0 = Eval(*f, {{x0[0], x0[1], x0[2]}, {x0[3]}});
  double c = 0, c0 = 0;
  for (double v : r) c += 0.5 * v * v;
  for (double v : r_at_x0) c0 += 0.5 * v * v;
  EXPECT_NEAR(c - c0, 0.5 * dx.dot(h * dx) + b.dot(dx), 1e-9);
  CheckJacobian(*f, {{x[0], x[1], x[2]}, {x[3]}}, 1e-7);
  // Rank-deficient information keeps finite output and drops the null space.
  Eigen::MatrixXd hs = Eigen::MatrixXd::Zero(4, 4);
  hs(0, 0) = 2.0;
  std::unique_ptr<MarginalPriorFactor> fs(MarginalPriorFactor::FromInformation({3, 1}, hs, Eigen::VectorXd::Zero(4), x0));
  ASSERT_NE(fs, nullptr);
  EXPECT_EQ(fs->num_residuals(), 1);
  EXPECT_TRUE(AllFinite(Eval(*fs, {{1, 2, 3}, {4}})));
  EXPECT_EQ(MarginalPriorFactor::FromInformation({3, 1}, Eigen::MatrixXd::Zero(4, 4), b, x0), nullptr);
}

}  // namespace
}  // namespace skygraph
