// A day-long log through the `window` mode (issue 12): the thread CPU time
// of every epoch's ModeRun::AddEpoch, as skygraph_solve's loop gives it
// (RunSolve, apps/solve_pipeline.cc, defaults of config/skygraph_solve.flags),
// and the median of the hour ending at 1 h, 6 h and 24 h with their ratios to
// the first hour (the reference of the same run); the process's peak RSS when
// each mark is passed. The log is simulated by (docs/sweep.md)
//   skygraph_simulate --scenario=config/scenarios/busstop_static.flags --set="duration_s=86400|lidar=false" --out=/tmp/day
// and given as the first argument: bench_day_log /tmp/day [--modes=window,...]
// Prints "name: value" lines, then runs the Google Benchmark case (the
// window mode over the log's first 300 epochs).
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "apps/flags/solve_flags.h"
#include "apps/log_reader.h"
#include "core/measurement.h"
#include "apps/solve_run.h"

namespace skygraph {
namespace {

// Thread CPU time in milliseconds: the machine is shared, so wall time
// would count other processes' preemption.
double CpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double PeakRssMiB() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

Result<SolveConfig> DayLogConfig(const std::string& log_dir, const std::string& mode) {
  auto paths = LocateLog(log_dir);
  if (!paths.ok()) return paths.status();
  auto config_or = flags::SolveConfigFromFlags(false);
  if (!config_or.ok()) return config_or.status();
  SolveConfig config = config_or.value();
  config.log_dir = log_dir;
  config.obs_path = paths->obs;
  config.nav_paths = paths->nav;
  config.modes = {mode};
  if (!paths->truth.empty()) {
    auto truth = Truth::StreamCsv(paths->truth);
    if (!truth.ok()) return truth.status();
    config.truth = std::make_shared<Truth>(std::move(truth.value()));
  }
  return config;
}

// Every epoch of the log through one mode; per-epoch CPU ms of the mode, up to max_epochs (0: all).
Result<std::vector<double>> EpochTimes(const SolveConfig& config, int max_epochs,
                                       std::vector<double>* rss_at_hour_mib) {
  RinexNavStats nav_stats;
  auto opened = OpenSolveRun(config, &nav_stats);
  if (!opened.ok()) return opened.status();
  SolveRun& run = *opened.value();
  std::vector<double> ms;
  ObsEpoch epoch;
  while (run.obs->Next(&epoch) && !(max_epochs > 0 && static_cast<int>(ms.size()) >= max_epochs)) {
    MeasurementSet set = BuildMeasurementSet(epoch, run.nav, config.measurement);
    run.listed.Apply(&set);
    const double t0 = CpuMs();
    for (const auto& mode : run.modes) mode->AddEpoch(&set);
    ms.push_back(CpuMs() - t0);
    if (rss_at_hour_mib && ms.size() % 3600 == 0) {
      // Each hour as it ends (a long run on a shared machine shows where it is).
      rss_at_hour_mib->push_back(PeakRssMiB());
      std::printf("hour %zu: epoch median %.4f ms CPU, peak RSS %.1f MiB\n", ms.size() / 3600,
                  Median(std::vector<double>(ms.end() - 3600, ms.end())), rss_at_hour_mib->back());
      std::fflush(stdout);
    }
  }
  RunSummary summary;
  InputFaults faults;
  const Status st = run.Finish(&summary, &faults);
  if (!st.ok()) return st;
  return ms;
}

std::string g_log, g_mode = "window";

int PrintFigures() {
  auto config = DayLogConfig(g_log, g_mode);
  if (!config.ok()) {
    std::fprintf(stderr, "bench_day_log: %s\n", config.message().c_str());
    return 1;
  }
  std::vector<double> rss;
  auto ms = EpochTimes(config.value(), 0, &rss);
  if (!ms.ok()) {
    std::fprintf(stderr, "bench_day_log: %s\n", ms.message().c_str());
    return 1;
  }
  const std::vector<double>& t = ms.value();
  std::printf("mode: %s\nepochs: %zu\n", g_mode.c_str(), t.size());
  const auto hour = [&](int h) {
    const size_t end = std::min(t.size(), static_cast<size_t>(h) * 3600);
    const size_t begin = end >= 3600 ? end - 3600 : 0;
    return Median(std::vector<double>(t.begin() + static_cast<long>(begin), t.begin() + static_cast<long>(end)));
  };
  const double first = hour(1);
  for (int h : {1, 6, 24}) {
    if (static_cast<size_t>(h) * 3600 > t.size()) continue;
    std::printf("epoch_median_cpu_ms_hour_to_%dh: %.4f\n", h, hour(h));
    std::printf("ratio_to_first_hour_%dh: %.3f\n", h, first > 0 ? hour(h) / first : 0.0);
    std::printf("peak_rss_mib_at_%dh: %.1f\n", h, rss[static_cast<size_t>(h) - 1]);
  }
  double total = 0;
  for (double x : t) total += x;
  std::printf("mode_cpu_s_total: %.1f\n", total / 1e3);
  std::fflush(stdout);
  return 0;
}

void BM_WindowFirst300Epochs(benchmark::State& state) {
  auto config = DayLogConfig(g_log, "window");
  if (!config.ok()) {
    state.SkipWithError(config.message().c_str());
    return;
  }
  for (auto _ : state) benchmark::DoNotOptimize(EpochTimes(config.value(), 300, nullptr));
  state.SetItemsProcessed(state.iterations() * 300);
}
BENCHMARK(BM_WindowFirst300Epochs)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace skygraph

int main(int argc, char** argv) {
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--modes=", 8) == 0) {
      skygraph::g_mode = argv[i] + 8;
    } else if (argv[i][0] != '-' && skygraph::g_log.empty()) {
      skygraph::g_log = argv[i];
    } else {
      rest.push_back(argv[i]);
    }
  }
  if (skygraph::g_log.empty()) {
    std::fprintf(stderr, "usage: bench_day_log LOG_DIR [--modes=window] [benchmark flags]\n");
    return 2;
  }
  if (const int rc = skygraph::PrintFigures(); rc != 0) return rc;
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  benchmark::RunSpecifiedBenchmarks();
  return 0;
}
