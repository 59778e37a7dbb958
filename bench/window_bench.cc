// Per-epoch solve time of the sliding-window solver (10- and 30-epoch
// windows, 20 satellites, Doppler, TDCP, motion and clock factors, Cauchy
// loss; references of the same run: no TDCP, no solver step tolerance)
// and the batch time for 1,800 epochs, on the synthetic drive of the
// factor-graph tests. Prints "name: value" lines, then runs the Google
// Benchmark cases.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include <time.h>

#include <benchmark/benchmark.h>

#include "core/snapshot_solver.h"
#include "factors/graph_solver.h"
#include "test/factors/synthetic_drive.h"

namespace skygraph {
namespace {

using Clock = std::chrono::steady_clock;

// Thread CPU time in milliseconds: the machine is shared, so wall time
// would count other processes' preemption.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

struct Prepared {
  std::vector<MeasurementSet> sets;
  std::vector<EpochSolution> snapshots;
};

Prepared Prepare(int epochs) {
  testing::DriveOptions d;
  d.epochs = epochs;
  d.phase_sigma_m = 0.003;  // carrier phase: the default graph has TDCP factors
  const auto drive = testing::MakeDrive(d);
  const NavData nav;
  const MeasurementOptions mopt = testing::VacuumOptions();
  SnapshotOptions so;
  so.mode = SnapshotMode::kWlsEsf;
  const SnapshotSolver snap(so);
  Prepared p;
  Eigen::Vector3d last = testing::HongKongEcef();
  for (const auto& e : drive) {
    MeasurementSet set = e.set;
    const EpochSolution s = snap.Solve(nav, mopt, last, &set);
    if (s.usable) last = s.pos_ecef_m;
    p.sets.push_back(set);
    p.snapshots.push_back(s);
  }
  return p;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

std::vector<double> WindowTimes(const Prepared& p, int window, bool covariance, bool tdcp = true,
                                double step_tolerance_m = GraphOptions().solver_step_tolerance_m) {
  const NavData nav;
  GraphOptions o;
  o.solver_step_tolerance_m = step_tolerance_m;
  o.window_epochs = window;
  o.compute_covariance = covariance;
  o.use_tdcp = tdcp;
  WindowSolver w(o, nav, testing::VacuumOptions());
  std::vector<double> ms;
  for (size_t i = 0; i < p.sets.size(); ++i) {
    const double t0 = CpuMs();
    benchmark::DoNotOptimize(w.AddEpoch(p.sets[i], p.snapshots[i]));
    ms.push_back(CpuMs() - t0);
  }
  // The first window fill is not the steady state.
  ms.erase(ms.begin(), ms.begin() + std::min<size_t>(ms.size(), static_cast<size_t>(window)));
  return ms;
}

void PrintFigures() {
  const Prepared p = Prepare(1800);
  for (int window : {10, 30}) {
    const std::vector<double> ms = WindowTimes(p, window, true);
    std::printf("window%d_epoch_median_cpu_ms: %.3f\n", window, Percentile(ms, 0.5));
    std::printf("window%d_epoch_p95_cpu_ms: %.3f\n", window, Percentile(ms, 0.95));
    const std::vector<double> nc = WindowTimes(p, window, false);
    std::printf("window%d_epoch_median_cpu_ms_no_covariance: %.3f\n", window, Percentile(nc, 0.5));
    // The reference of the same run: the same window without TDCP factors.
    const double no_tdcp = Percentile(WindowTimes(p, window, true, false), 0.5);
    std::printf("window%d_epoch_median_cpu_ms_no_tdcp: %.3f (TDCP / no TDCP: %.2f)\n", window, no_tdcp,
                Percentile(ms, 0.5) / no_tdcp);
    // And without the step tolerance (every solve runs to the iteration cap, as before it).
    const double capped = Percentile(WindowTimes(p, window, true, true, 0.0), 0.5);
    std::printf("window%d_epoch_median_cpu_ms_step_tolerance_0: %.3f (default / tolerance 0: %.2f)\n", window, capped,
                Percentile(ms, 0.5) / capped);
  }
  const NavData nav;
  GraphOptions o;
  BatchSolver batch(o, nav, testing::VacuumOptions());
  const double t0 = CpuMs();
  const auto t0_wall = Clock::now();
  const auto out = batch.Solve(p.sets, p.snapshots);
  std::printf("fgo_batch_1800_epochs_cpu_s: %.3f\n", (CpuMs() - t0) / 1e3);
  std::printf("fgo_batch_1800_epochs_wall_s: %.3f\n", std::chrono::duration<double>(Clock::now() - t0_wall).count());
  std::printf("fgo_batch_usable_epochs: %zu\n", static_cast<size_t>(std::count_if(
      out.begin(), out.end(), [](const GraphEpochSolution& s) { return s.sol.usable; })));
  std::printf("satellites_per_epoch: %zu\n", p.sets.front().meas.size());
  std::fflush(stdout);
}

void BM_WindowEpoch(benchmark::State& state) {
  const int window = static_cast<int>(state.range(0));
  const Prepared p = Prepare(200);
  const NavData nav;
  GraphOptions o;
  o.window_epochs = window;
  for (auto _ : state) {
    state.PauseTiming();
    WindowSolver w(o, nav, testing::VacuumOptions());
    state.ResumeTiming();
    for (size_t i = 0; i < p.sets.size(); ++i) benchmark::DoNotOptimize(w.AddEpoch(p.sets[i], p.snapshots[i]));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(p.sets.size()));
}
BENCHMARK(BM_WindowEpoch)->Arg(10)->Arg(30)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  skygraph::PrintFigures();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
