// Solver tests on synthetic logs (test/factors/synthetic_drive.h): the
// window with one epoch and no dynamics is wls_esf, marginalisation matches
// the batch, NLOS drop/inflate, coasting through snapshot failures.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "core/constants.h"
#include "core/geodesy.h"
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

// A biased start is not kept for good: for the first 15 epochs every
// pseudorange says the receiver is 12 m east and 5 m up of where it is (a
// model that was wrong at first, as the ionosphere of --iono=auto before
// its calibration converges). The carrier phase (TDCP) ties the epochs, so
// the marginal prior carries that position on, and the Cauchy loss then
// takes every later, correct pseudorange for an outlier: without the prior
// check the window stays metres off to the end; with it (the default) the
// prior is dropped within a few epochs and the window follows the
// measurements again.
TEST(WindowSolver, InconsistentPriorIsDropped) {
  testing::DriveOptions d;
  d.epochs = 90;
  d.seed = 19;
  d.phase_sigma_m = 0.003;
  Log log;
  log.drive = testing::MakeDrive(d);
  for (int k = 0; k < 15; ++k) {
    DriveEpoch& e = log.drive[k];
    const Eigen::Matrix3d enu = RotationEnuFromEcef(EcefToLlh(e.pos_m));
    const Eigen::Vector3d offset = enu.transpose() * Eigen::Vector3d(12.0, 0.0, 5.0);
    for (Measurement& m : e.set.meas) {
      const Eigen::Vector3d u = (m.sat_state.pos_ecef_m - e.pos_m).normalized();
      m.pseudorange_m -= u.dot(offset);
    }
  }
  Snapshots(&log);
  GraphOptions kept;
  kept.prior_reset_epochs = 0;
  const GraphOptions checked;  // the defaults
  const NavData nav;
  std::vector<GraphEpochSolution> r_kept = RunWindow(kept, log), r_checked;
  WindowSolver w(checked, nav, testing::VacuumOptions());
  for (size_t i = 0; i < log.sets.size(); ++i) {
    for (auto& s : w.AddEpoch(log.sets[i], log.snapshots[i])) r_checked.push_back(s);
  }
  ASSERT_EQ(r_kept.size(), log.sets.size());
  ASSERT_EQ(r_checked.size(), log.sets.size());
  auto tail_rms = [&](const std::vector<GraphEpochSolution>& r) {
    double sq = 0.0;
    for (int k = 60; k < d.epochs; ++k) sq += (r[k].sol.pos_ecef_m - log.drive[k].pos_m).squaredNorm();
    return std::sqrt(sq / (d.epochs - 60));
  };
  const double e_kept = tail_rms(r_kept), e_checked = tail_rms(r_checked);
  std::printf("biased start: epochs 60-89 RMS %.3f m with the prior kept, %.3f m with the check (%d resets)\n",
              e_kept, e_checked, w.prior_resets());
  EXPECT_GT(e_kept, 3.0);
  EXPECT_LT(e_checked, 1.0);
  EXPECT_GE(w.prior_resets(), 1);
  EXPECT_LE(w.prior_resets(), 3);
  // Unbiased, the same drive never drops its prior.
  Log clean;
  clean.drive = testing::MakeDrive(d);
  Snapshots(&clean);
  WindowSolver wc(checked, nav, testing::VacuumOptions());
  for (size_t i = 0; i < clean.sets.size(); ++i) wc.AddEpoch(clean.sets[i], clean.snapshots[i]);
  EXPECT_EQ(wc.prior_resets(), 0);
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

// Segmented fgo (--fgo_segment_epochs): the estimates of a BatchSolver fed
// epoch by epoch, with the largest number of sets it held.
struct Streamed {
  std::vector<GraphEpochSolution> out;
  int returned_before_finish = 0;
  int max_held = 0;
  int segments = 0;
};

Streamed RunBatch(const GraphOptions& o, const Log& log) {
  const NavData nav;
  BatchSolver b(o, nav, testing::VacuumOptions());
  Streamed r;
  for (size_t i = 0; i < log.sets.size(); ++i) {
    for (auto& s : b.AddEpoch(log.sets[i], log.snapshots[i])) r.out.push_back(s);
    r.max_held = std::max(r.max_held, b.HeldSets());
  }
  r.returned_before_finish = static_cast<int>(r.out.size());
  for (auto& s : b.Finish()) r.out.push_back(s);
  r.segments = b.SegmentsSolved();
  return r;
}

GraphOptions Segments(int n, int m) {
  GraphOptions o;
  o.fgo_segment_epochs = n;
  o.fgo_segment_overlap_epochs = m;
  return o;
}

// Max and RMS over the epochs of the 3D distance between two runs' positions.
void PositionDifference(const std::vector<GraphEpochSolution>& a, const std::vector<GraphEpochSolution>& b,
                        double* max_m, double* rms_m) {
  ASSERT_EQ(a.size(), b.size());
  double sq = 0.0;
  *max_m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].sol.time - b[i].sol.time, 0.0) << i;
    ASSERT_EQ(a[i].sol.usable, b[i].sol.usable) << i;
    const double d = (a[i].sol.pos_ecef_m - b[i].sol.pos_ecef_m).norm();
    *max_m = std::max(*max_m, d);
    sq += d * d;
  }
  *rms_m = std::sqrt(sq / a.size());
}

TEST(BatchSolver, OneSegmentLongerThanTheLogIsTheBatch) {
  const Log log = MakeLog(120, 5);
  const NavData nav;
  const auto batch = BatchSolver(GraphOptions(), nav, testing::VacuumOptions()).Solve(log.sets, log.snapshots);
  const Streamed seg = RunBatch(Segments(1000, 60), log);
  EXPECT_EQ(seg.segments, 1);
  // Before Finish: only the first epochs without a node (no snapshot fix to start from).
  EXPECT_LE(seg.returned_before_finish, 2);
  for (int i = 0; i < seg.returned_before_finish; ++i) EXPECT_FALSE(seg.out[i].sol.usable) << i;
  ASSERT_EQ(seg.out.size(), batch.size());
  for (size_t i = 0; i < batch.size(); ++i) {
    const GraphEpochSolution &a = batch[i], &b = seg.out[i];
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(a.sol.pos_ecef_m[k], b.sol.pos_ecef_m[k]) << i;
      EXPECT_EQ(a.vel_ecef_mps[k], b.vel_ecef_mps[k]) << i;
    }
    for (int g = 0; g < kNumClockGroups; ++g) EXPECT_EQ(a.sol.clock_m[g], b.sol.clock_m[g]) << i;
    EXPECT_EQ(a.clock_drift_mps, b.clock_drift_mps) << i;
    EXPECT_EQ(a.sol.cov_ecef_m2, b.sol.cov_ecef_m2) << i;
    EXPECT_EQ(a.sol.iterations, b.sol.iterations) << i;
    EXPECT_EQ(a.sol.status, b.sol.status) << i;
  }
}

// Finish's `revise` changes the held epochs before the batch is solved: a
// log whose pseudoranges all read 2 m / sin(elevation) long (a model error
// known only at the end, as --iono_fgo_final_scale's scale) solved with a
// revise that takes it off is the clean log's batch, within the
// relinearisation's convergence from the biased real-time pass; without the
// revise it is metres off. (With the default Cauchy loss the revised batch
// ends 0.9 m from the clean one: the loss takes the revised pseudoranges for
// outliers of the biased start.)
TEST(BatchSolver, FinishRevisesTheHeldEpochsBeforeTheSolve) {
  const Log clean = MakeLog(60, 5);
  Log biased = clean;
  const auto excess = [](const Measurement& m) { return 2.0 / std::sin(std::max(0.1, m.azel.elevation_rad)); };
  for (MeasurementSet& set : biased.sets) {
    for (Measurement& m : set.meas) m.pseudorange_m += excess(m);
  }
  const NavData nav;
  // Least squares: from the biased real-time pass (5 m off) the Cauchy loss
  // would still count the revised pseudoranges as outliers at first.
  GraphOptions o;
  o.robust_loss = RobustLoss::kNone;
  const auto reference = BatchSolver(o, nav, testing::VacuumOptions()).Solve(clean.sets, clean.snapshots);
  const auto run = [&](bool revise) {
    BatchSolver batch(o, nav, testing::VacuumOptions());
    std::vector<GraphEpochSolution> out;
    for (size_t i = 0; i < biased.sets.size(); ++i) {
      for (auto& e : batch.AddEpoch(biased.sets[i], clean.snapshots[i])) out.push_back(e);
    }
    // The held sets are copies: the revise takes off what was added, with
    // the elevations of the original set of the same time (the same
    // satellites in order). Every epoch with a node is held.
    int revised = 0;
    const auto undo = [&](MeasurementSet* set) {
      for (const MeasurementSet& original : clean.sets) {
        if (original.time - set->time != 0.0) continue;
        for (size_t i = 0; i < set->meas.size(); ++i) set->meas[i].pseudorange_m -= excess(original.meas[i]);
        ++revised;
      }
      return true;
    };
    for (auto& e : revise ? batch.Finish(undo) : batch.Finish()) out.push_back(e);
    if (revise) {
      EXPECT_GE(revised, static_cast<int>(clean.sets.size()) - 2);
    }
    return out;
  };
  double max_m = 0.0, rms_m = 0.0;
  const auto revised_run = run(true);
  PositionDifference(revised_run, reference, &max_m, &rms_m);
  EXPECT_LT(max_m, 0.01);
  PositionDifference(run(false), reference, &max_m, &rms_m);
  EXPECT_GT(rms_m, 1.0);
}

TEST(BatchSolver, SegmentsJoinedAtMarginalPriorsMatchTheBatch) {
  // 400 epochs, segments of 100 output epochs with 30 of overlap: 3 solved
  // as the epochs come, the 4th at Finish. Without a robust loss both
  // problems converge (2 iterations), so the difference is the
  // segmentation's own: the epochs at a segment's end see M epochs of the
  // future instead of the whole log. It falls with the overlap.
  const Log log = MakeLog(400, 21);
  const NavData nav;
  const GraphOptions o = NoRobust();
  const auto batch = BatchSolver(o, nav, testing::VacuumOptions()).Solve(log.sets, log.snapshots);
  GraphOptions os = o;
  os.fgo_segment_epochs = 100;
  os.fgo_segment_overlap_epochs = 30;
  const Streamed seg = RunBatch(os, log);
  EXPECT_EQ(seg.segments, 4);
  EXPECT_GE(seg.returned_before_finish, 300);
  double max_m = 0, rms_m = 0;
  PositionDifference(batch, seg.out, &max_m, &rms_m);
  os.fgo_segment_overlap_epochs = 90;
  double max90_m = 0, rms90_m = 0;
  PositionDifference(batch, RunBatch(os, log).out, &max90_m, &rms90_m);
  std::printf("no robust loss, segments 100+30 vs one batch over 400 epochs: max %.4f m, RMS %.4f m (100+90: max "
              "%.5f m); RMS to truth %.4f vs %.4f m\n",
              max_m, rms_m, max90_m, Rms3d(seg.out, log), Rms3d(batch, log));
  EXPECT_LT(max_m, 0.05);
  EXPECT_LT(rms_m, 0.01);
  EXPECT_LT(max90_m, 0.001);
  for (const auto& s : seg.out) EXPECT_TRUE(s.sol.usable) << s.sol.status;

  // The defaults (Cauchy loss, 10 iterations a pass): neither problem
  // converges fully, so the two differ more, the segments no worse to the truth.
  const auto batch_cauchy = BatchSolver(GraphOptions(), nav, testing::VacuumOptions()).Solve(log.sets, log.snapshots);
  const Streamed seg_cauchy = RunBatch(Segments(100, 30), log);
  PositionDifference(batch_cauchy, seg_cauchy.out, &max_m, &rms_m);
  const double rms_batch = Rms3d(batch_cauchy, log), rms_seg = Rms3d(seg_cauchy.out, log);
  std::printf("defaults, segments 100+30 vs one batch: max %.4f m, RMS %.4f m; RMS to truth %.4f vs %.4f m\n", max_m,
              rms_m, rms_seg, rms_batch);
  EXPECT_LT(max_m, 0.2);
  EXPECT_LT(rms_m, 0.06);
  EXPECT_LT(rms_seg, 1.01 * rms_batch);
}

TEST(BatchSolver, SegmentsWithoutOverlapJoinAtThePriorAlone) {
  // M = 0: a segment's first epoch has the past only through the prior. It
  // matches the batch; a batch over that segment's epochs alone (no prior)
  // does not. A segment's last epoch has no future: the largest differences.
  const Log log = MakeLog(400, 21);
  const NavData nav;
  const GraphOptions o = NoRobust();
  const auto batch = BatchSolver(o, nav, testing::VacuumOptions()).Solve(log.sets, log.snapshots);
  GraphOptions os = o;
  os.fgo_segment_epochs = 100;
  os.fgo_segment_overlap_epochs = 0;
  const Streamed seg = RunBatch(os, log);
  EXPECT_EQ(seg.segments, 4);
  double max_m = 0, rms_m = 0;
  PositionDifference(batch, seg.out, &max_m, &rms_m);
  double max_start_m = 0.0, max_end_m = 0.0;
  for (int k : {100, 200, 300}) {
    max_start_m = std::max(max_start_m, (batch[k].sol.pos_ecef_m - seg.out[k].sol.pos_ecef_m).norm());
    max_end_m = std::max(max_end_m, (batch[k - 1].sol.pos_ecef_m - seg.out[k - 1].sol.pos_ecef_m).norm());
  }
  const std::vector<MeasurementSet> sets(log.sets.begin() + 200, log.sets.begin() + 300);
  const std::vector<EpochSolution> snapshots(log.snapshots.begin() + 200, log.snapshots.begin() + 300);
  const auto alone = BatchSolver(o, nav, testing::VacuumOptions()).Solve(sets, snapshots);
  const double alone_start_m = (alone.front().sol.pos_ecef_m - batch[200].sol.pos_ecef_m).norm();
  std::printf("no robust loss, segments 100+0 vs one batch: max %.4f m, RMS %.4f m; at the segments' first epochs "
              "%.5f m (epoch 200 without the prior %.4f m), last %.4f m\n",
              max_m, rms_m, max_start_m, alone_start_m, max_end_m);
  EXPECT_LT(max_start_m, 0.002);
  EXPECT_GT(alone_start_m, 0.05);
  EXPECT_LT(max_m, 1.0);
  EXPECT_LT(rms_m, 0.15);
  EXPECT_LT(Rms3d(seg.out, log), 1.1 * Rms3d(batch, log));
}

TEST(BatchSolver, SegmentsHoldOneSegmentAndReturnEpochsInOrder) {
  const Log log = MakeLog(300, 4);
  GraphOptions o = Segments(50, 20);
  const Streamed seg = RunBatch(o, log);
  ASSERT_EQ(seg.out.size(), log.sets.size());
  for (size_t i = 0; i < seg.out.size(); ++i) EXPECT_EQ(seg.out[i].sol.time - log.sets[i].time, 0.0) << i;
  // The segment (50 + 20) and the window pass's nodes (10); a batch holds the log.
  std::printf("segments 50+20, window 10: at most %d sets held (one batch: %d)\n", seg.max_held,
              RunBatch(GraphOptions(), log).max_held);
  EXPECT_LE(seg.max_held, 50 + 20 + o.window_epochs);
  EXPECT_EQ(RunBatch(GraphOptions(), log).max_held, 300);
  EXPECT_EQ(seg.returned_before_finish, 250);
}

TEST(BatchSolver, NoPriorAcrossAChainBreak) {
  // A 100 s gap (longer than max_link_dt_s) after epoch 130: a new graph
  // segment inside the second fgo segment. Another after epoch 199, whose
  // first 3 epochs have no measurements: not in the graph (no fix to start
  // from), returned in order as unusable.
  Log log = MakeLog(320, 8);
  for (size_t k = 131; k < log.drive.size(); ++k) log.drive[k].set.time += 100.0;
  for (size_t k = 200; k < log.drive.size(); ++k) log.drive[k].set.time += 100.0;
  for (int k = 200; k < 203; ++k) log.drive[k].set.meas.clear();
  Snapshots(&log);
  const NavData nav;
  const GraphOptions o = NoRobust();
  const auto batch = BatchSolver(o, nav, testing::VacuumOptions()).Solve(log.sets, log.snapshots);
  GraphOptions os = o;
  os.fgo_segment_epochs = 100;
  os.fgo_segment_overlap_epochs = 30;
  const Streamed seg = RunBatch(os, log);
  EXPECT_EQ(seg.segments, 3);  // 317 nodes: 100, 100, then 117 at Finish
  double max_m = 0, rms_m = 0;
  PositionDifference(batch, seg.out, &max_m, &rms_m);
  std::printf("no robust loss, segments 100+30 with chain breaks: max %.4f m, RMS %.4f m\n", max_m, rms_m);
  EXPECT_LT(max_m, 0.05);
  for (int k = 200; k < 203; ++k) EXPECT_FALSE(seg.out[k].sol.usable) << k;
  for (int k : {130, 131, 199, 203}) EXPECT_TRUE(seg.out[k].sol.usable) << k << " " << seg.out[k].sol.status;
}

TEST(GraphOptions, DefaultIsValidAndChecksFields) {
  GraphOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.window_epochs = 0;
  EXPECT_NE(o.Validate(), "");
  o.window_epochs = 10;
  o.fgo_segment_epochs = -1;
  EXPECT_EQ(o.Validate(), "graph: fgo_segment_epochs must be >= 0 (0: one batch)");
  o.fgo_segment_epochs = 100;
  o.fgo_segment_overlap_epochs = 100;
  EXPECT_EQ(o.Validate(), "graph: fgo_segment_overlap_epochs (100) must be less than fgo_segment_epochs (100)");
  o.fgo_segment_overlap_epochs = -1;
  EXPECT_EQ(o.Validate(), "graph: fgo_segment_overlap_epochs must be >= 0");
  o.fgo_segment_overlap_epochs = 0;
  EXPECT_EQ(o.Validate(), "");
  o.fgo_segment_epochs = 0;
  o.fgo_segment_overlap_epochs = 60;  // no segments: the overlap is not used
  EXPECT_EQ(o.Validate(), "");
  o.prior_reset_epochs = -1;
  EXPECT_EQ(o.Validate(), "graph: prior_reset_epochs must be >= 0 (0: never)");
  o.prior_reset_epochs = 0;
  EXPECT_EQ(o.Validate(), "");
  o.prior_reset_fraction = 0.0;
  EXPECT_EQ(o.Validate(), "graph: prior_reset_fraction must be in (0, 1]");
  o.prior_reset_fraction = 0.6;
  o.prior_reset_sigmas = std::nan("");
  EXPECT_EQ(o.Validate(), "graph: prior_reset_sigmas must be a finite number > 0");
  o.prior_reset_sigmas = 3.0;
  EXPECT_EQ(o.Validate(), "");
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
