// Solver tests on synthetic logs (test/factors/synthetic_drive.h): the
// window with one epoch and no dynamics is wls_esf, marginalisation matches
// the batch, NLOS drop/inflate, coasting through snapshot failures.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/constants.h"
#include "core/snapshot_solver.h"
#include "factors/graph_solver.h"
#include "test/factors/synthetic_drive.h"

namespace skygraph {
namespace {

using testing::DriveEpoch;

struct Log {
  std::vector<DriveEpoch> drive;
  std::vector<MeasurementSet> sets;
  std::vector<EpochSolution> snapshots;
};

// Snapshot (wls_esf, or wls_esf_ne) solutions of every epoch, as the pipeline makes them.
void Snapshots(Log* log, SnapshotMode mode = SnapshotMode::kWlsEsf) {
  const NavData nav;
  SnapshotOptions so;
  so.mode = mode;
  const SnapshotSolver snap(so);
  Eigen::Vector3d last = testing::HongKongEcef() + Eigen::Vector3d(500, -300, 200);
  log->sets.clear();
  log->snapshots.clear();
  for (const DriveEpoch& e : log->drive) {
    MeasurementSet set = e.set;
    const EpochSolution s = snap.Solve(nav, testing::VacuumOptions(), last, &set);
    if (s.usable) last = s.pos_ecef_m;
    log->sets.push_back(set);
    log->snapshots.push_back(s);
  }
}

Log MakeLog(int epochs, unsigned seed = 7) {
  Log log;
  testing::DriveOptions d;
  d.epochs = epochs;
  d.seed = seed;
  log.drive = testing::MakeDrive(d);
  Snapshots(&log);
  return log;
}

std::vector<GraphEpochSolution> RunWindow(const GraphOptions& o, const Log& log) {
  const NavData nav;
  WindowSolver w(o, nav, testing::VacuumOptions());
  std::vector<GraphEpochSolution> out;
  for (size_t i = 0; i < log.sets.size(); ++i) {
    for (auto& s : w.AddEpoch(log.sets[i], log.snapshots[i])) out.push_back(s);
  }
  for (auto& s : w.Flush()) out.push_back(s);
  return out;
}

double Rms3d(const std::vector<GraphEpochSolution>& out, const Log& log) {
  double sq = 0;
  for (size_t i = 0; i < out.size(); ++i) sq += (out[i].sol.pos_ecef_m - log.drive[i].pos_m).squaredNorm();
  return std::sqrt(sq / out.size());
}

GraphOptions NoRobust() {
  GraphOptions o;
  o.robust_loss = RobustLoss::kNone;
  return o;
}

TEST(WindowSolver, OneEpochWithoutDynamicsIsWlsEsf) {
  // A biased satellite makes the residuals non-trivial; a 41 m error of the
  // initialisation makes the graph relinearise.
  Log graph_in = MakeLog(30);
  for (DriveEpoch& e : graph_in.drive) e.set.meas[3].pseudorange_m += 25.0;
  Snapshots(&graph_in);
  std::vector<EpochSolution> init = graph_in.snapshots;
  for (EpochSolution& s : init) s.pos_ecef_m += Eigen::Vector3d(30, -20, 20);
  GraphOptions o = NoRobust();
  o.window_epochs = 1;
  o.use_motion = false;
  o.use_clock = false;
  o.use_doppler = false;
  const NavData nav;
  WindowSolver w(o, nav, testing::VacuumOptions());
  for (size_t i = 0; i < graph_in.sets.size(); ++i) {
    const auto out = w.AddEpoch(graph_in.sets[i], init[i]);
    ASSERT_EQ(out.size(), 1u);
    const EpochSolution& g = out[0].sol;
    const EpochSolution& ref = graph_in.snapshots[i];
    ASSERT_TRUE(ref.usable);
    ASSERT_TRUE(g.usable) << g.status;
    EXPECT_LT((g.pos_ecef_m - ref.pos_ecef_m).norm(), 1e-3) << "epoch " << i;
    EXPECT_NEAR(g.clock_m[0], ref.clock_m[0], 1e-3);
    EXPECT_NEAR(g.clock_m[3], ref.clock_m[3], 1e-3);
    EXPECT_EQ(g.num_used, ref.num_used);
    // The bias moved the solution: the comparison is not trivially at the truth.
    EXPECT_GT((ref.pos_ecef_m - graph_in.drive[i].pos_m).norm(), 0.5);
  }
}

TEST(WindowSolver, MarginalisationMatchesBatchAndBeatsDropping) {
  const Log log = MakeLog(60, 11);
  GraphOptions o = NoRobust();
  o.window_epochs = 10;
  const auto marg = RunWindow(o, log);
  GraphOptions od = o;
  od.marginalize = false;
  const auto drop = RunWindow(od, log);
  const NavData nav;
  const auto batch = BatchSolver(o, nav, testing::VacuumOptions()).Solve(log.sets, log.snapshots);
  ASSERT_EQ(marg.size(), log.sets.size());
  ASSERT_EQ(batch.size(), log.sets.size());
  const Eigen::Vector3d b = batch.back().sol.pos_ecef_m;
  const double d_marg = (marg.back().sol.pos_ecef_m - b).norm();
  const double d_drop = (drop.back().sol.pos_ecef_m - b).norm();
  const double rms_marg = Rms3d(marg, log), rms_drop = Rms3d(drop, log);
  std::printf("window end vs batch: marginalised %.4f m, dropped %.4f m; RMS to truth %.3f vs %.3f m\n", d_marg,
              d_drop, rms_marg, rms_drop);
  EXPECT_LT(d_marg, 0.05);
  EXPECT_GT(d_drop, 2.0 * d_marg);
  EXPECT_GT(d_drop, 0.005);  // dropping is measurably off the batch
  EXPECT_LT(rms_marg, rms_drop);
}

TEST(WindowSolver, NlosDropAndInflate) {
  Log log = MakeLog(40, 5);
  // A reflected signal: +40 m on a 25-degree satellite, marked NLOS.
  for (DriveEpoch& e : log.drive) {
    e.set.meas[4].pseudorange_m += 40.0;
    e.set.meas[4].los.state = LosState::kNlos;
  }
  Snapshots(&log);
  GraphOptions plain = NoRobust();
  GraphOptions drop = plain;
  drop.nlos_exclusion = true;
  drop.nlos_policy = NlosPolicy::kDrop;
  GraphOptions inflate = drop;
  inflate.nlos_policy = NlosPolicy::kInflate;
  inflate.nlos_inflation = 10.0;
  const auto r_plain = RunWindow(plain, log), r_drop = RunWindow(drop, log), r_inflate = RunWindow(inflate, log);
  const double e_plain = Rms3d(r_plain, log), e_drop = Rms3d(r_drop, log), e_inflate = Rms3d(r_inflate, log);
  std::printf("NLOS +40 m: RMS plain %.3f, inflate %.3f, drop %.3f m\n", e_plain, e_inflate, e_drop);
  EXPECT_LT(e_drop, 0.5 * e_plain);
  EXPECT_LT(e_inflate, 0.5 * e_plain);
  for (const auto& s : r_drop) {
    EXPECT_FALSE(s.sol.sats[4].used);
    EXPECT_EQ(s.sol.sats[4].rejection, Rejection::kNlos);
  }
  for (const auto& s : r_inflate) {
    ASSERT_TRUE(s.sol.sats[4].used);
    // Sigma ten times that of the wls_esf weighting of the same satellite.
    EXPECT_NEAR(s.sol.sats[4].sigma_m, 10.0 * r_plain.front().sol.sats[4].sigma_m,
                0.01 * s.sol.sats[4].sigma_m);
  }
}

TEST(WindowSolver, CoastsThroughSnapshotFailures) {
  Log log = MakeLog(40, 3);
  // Epochs 20-24: only three satellites (snapshot fails), the graph carries them.
  for (int k = 20; k < 25; ++k) log.drive[k].set.meas.resize(3);
  Snapshots(&log);
  for (int k = 20; k < 25; ++k) ASSERT_FALSE(log.snapshots[k].usable);
  GraphOptions o;
  const auto out = RunWindow(o, log);
  ASSERT_EQ(out.size(), log.sets.size());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_TRUE(out[i].sol.usable) << i << " " << out[i].sol.status;
    EXPECT_LT((out[i].sol.pos_ecef_m - log.drive[i].pos_m).norm(), 5.0) << i;
    EXPECT_LT((out[i].vel_ecef_mps - log.drive[i].vel_mps).norm(), 0.5) << i;
    EXPECT_NEAR(out[i].clock_drift_mps, log.drive[i].drift_mps, 0.3) << i;
  }
  // Smoothed output: same epochs, in order, lagging the window.
  GraphOptions os = o;
  os.smoothed_output = true;
  const auto smooth = RunWindow(os, log);
  ASSERT_EQ(smooth.size(), log.sets.size());
  for (size_t i = 0; i < smooth.size(); ++i) EXPECT_EQ(smooth[i].sol.time - log.sets[i].time, 0.0);
  EXPECT_LE(Rms3d(smooth, log), Rms3d(out, log));
}

TEST(WindowSolver, ReceiverClockJumpIsDetected) {
  // A 1 ms receiver clock step (as the u-blox of the HK drive makes) from
  // epoch 20 on: the clock factor across it is left out, nothing else moves.
  Log log = MakeLog(40, 9);
  for (int k = 20; k < 40; ++k) {
    for (Measurement& m : log.drive[k].set.meas) m.pseudorange_m += 1e-3 * kSpeedOfLight_mps;
  }
  Snapshots(&log);
  const auto out = RunWindow(GraphOptions(), log);
  ASSERT_EQ(out.size(), log.sets.size());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].clock_jump, i == 20) << i;
    EXPECT_TRUE(out[i].sol.usable) << i << " " << out[i].sol.status;
    EXPECT_LT((out[i].sol.pos_ecef_m - log.drive[i].pos_m).norm(), 5.0) << i;
  }
  EXPECT_NEAR(out[25].sol.clock_m[0] - out[15].sol.clock_m[0], 1e-3 * kSpeedOfLight_mps + 600.0, 5.0);
}

Log MakeLog(const testing::DriveOptions& d) {
  Log log;
  log.drive = testing::MakeDrive(d);
  Snapshots(&log);
  return log;
}

TEST(WindowSolver, TdcpTightensTheTrackAndRejectsSlips) {
  // Gaussian noise only, so no robust loss (with Cauchy 0.5 sigma the
  // pseudoranges' own noise is partly treated as outliers).
  testing::DriveOptions d;
  d.epochs = 60;
  d.seed = 13;
  d.phase_sigma_m = 0.003;
  Log log = MakeLog(d);
  GraphOptions off = NoRobust();
  off.use_tdcp = false;
  GraphOptions on = NoRobust();
  on.use_tdcp = true;
  const auto r_off = RunWindow(off, log);
  const NavData nav;
  WindowSolver w(on, nav, testing::VacuumOptions());
  std::vector<GraphEpochSolution> r_on;
  for (size_t i = 0; i < log.sets.size(); ++i) {
    for (auto& s : w.AddEpoch(log.sets[i], log.snapshots[i])) r_on.push_back(s);
  }
  for (auto& s : w.Flush()) r_on.push_back(s);
  const double e_off = Rms3d(r_off, log), e_on = Rms3d(r_on, log);
  std::printf("TDCP: RMS %.3f m without, %.3f m with (%d pairs used of %d)\n", e_off, e_on, w.tdcp_stats().used,
              w.tdcp_stats().candidates);
  EXPECT_LT(e_on, 0.8 * e_off);
  // (A few pairs fail the 1-cycle Doppler test on the 0.1 m/s Doppler noise.)
  EXPECT_GE(r_on[30].num_tdcp_used, 17);
  EXPECT_EQ(r_off[30].num_tdcp_used, 0);
  // Slips: +7 cycles on satellite 2 from epoch 30 on (no flag), the LLI
  // bit on satellite 5 at epoch 40.
  Log slipped = log;
  const SatId s2 = slipped.drive[0].set.meas[2].sat, s5 = slipped.drive[0].set.meas[5].sat;
  for (int k = 30; k < d.epochs; ++k) slipped.drive[k].set.meas[2].carrier_cycles += 7.0;
  slipped.drive[40].set.meas[5].lli = 1;
  Snapshots(&slipped);
  WindowSolver ws(on, nav, testing::VacuumOptions());
  std::vector<GraphEpochSolution> r_slip;
  for (size_t i = 0; i < slipped.sets.size(); ++i) {
    for (auto& s : ws.AddEpoch(slipped.sets[i], slipped.snapshots[i])) r_slip.push_back(s);
  }
  for (auto& s : ws.Flush()) r_slip.push_back(s);
  const TdcpStats& t = ws.tdcp_stats();
  EXPECT_EQ(t.slips_lli, 1);
  EXPECT_GE(t.slips_doppler, 1);
  ASSERT_EQ(t.slips.count(s2), 1u);
  ASSERT_EQ(t.slips.count(s5), 1u);
  EXPECT_GE(t.slips.at(s2), 1);
  EXPECT_EQ(r_slip[30].num_tdcp_used, r_on[30].num_tdcp_used - 1);
  EXPECT_EQ(r_slip[40].num_tdcp_used, r_on[40].num_tdcp_used - 1);
  EXPECT_LT(Rms3d(r_slip, slipped), 1.1 * e_on);
}

TEST(WindowSolver, MotionAutoFindsTheStop) {
  // 10 m/s, standing from epoch 30 to 59, then driving again.
  testing::DriveOptions d;
  d.epochs = 90;
  d.stand_from = 30;
  d.stand_epochs = 30;
  d.seed = 17;
  d.phase_sigma_m = 0.003;
  const Log log = MakeLog(d);
  GraphOptions cv;
  GraphOptions automatic;
  automatic.motion = MotionModel::kAuto;
  const auto r_cv = RunWindow(cv, log), r_auto = RunWindow(automatic, log);
  ASSERT_EQ(r_auto.size(), log.sets.size());
  int standing_found = 0, moving_found = 0;
  double sq_cv = 0.0, sq_auto = 0.0;
  for (int k = 0; k < d.epochs; ++k) {
    const bool standing = k >= 31 && k < 60;  // (epoch 30: the car arrives)
    if (standing) {
      standing_found += r_auto[k].stationary ? 1 : 0;
      sq_cv += (r_cv[k].sol.pos_ecef_m - log.drive[k].pos_m).squaredNorm();
      sq_auto += (r_auto[k].sol.pos_ecef_m - log.drive[k].pos_m).squaredNorm();
    } else if (k < 29 || k > 61) {
      moving_found += r_auto[k].stationary ? 1 : 0;
    }
    EXPECT_FALSE(r_cv[k].stationary);
  }
  std::printf("motion auto: %d of 29 standing epochs found, %d moving ones called standing; standing RMS %.3f m "
              "(cv %.3f m)\n",
              standing_found, moving_found, std::sqrt(sq_auto / 29), std::sqrt(sq_cv / 29));
  EXPECT_GE(standing_found, 25);
  EXPECT_EQ(moving_found, 0);
  EXPECT_LT(sq_auto, sq_cv);
}

TEST(GraphOptions, DefaultIsValidAndChecksFields) {
  GraphOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.window_epochs = 0;
  EXPECT_NE(o.Validate(), "");
  RobustLoss loss;
  EXPECT_TRUE(ParseRobustLoss("huber", &loss));
  EXPECT_EQ(loss, RobustLoss::kHuber);
  EXPECT_FALSE(ParseRobustLoss("tukey", &loss));
  NlosPolicy p;
  EXPECT_TRUE(ParseNlosPolicy("inflate", &p));
  EXPECT_FALSE(ParseNlosPolicy("ignore", &p));
}

}  // namespace
}  // namespace skygraph
