// Per-scan time of the simulator's LiDAR (apps/sim/lidar.h) on three
// scenes, in one run:
//   scan/<scene>   LidarScanner::Scan: the 2.5-D column cast, swept (every
//                  column at its own time), with its reuse of what does not move
//   ray3d/<scene>  the reference: every ray of the turn cast in 3-D against
//                  every box and cylinder within range of one frozen snapshot
//                  (how the simulator cast a scan before the swept scanner)
//   noise/<scene>  range noise and intensities of the scan as written (NoisyScan)
// Scenes: busstop_static (nothing moves: the first scan of a fresh scanner,
// which casts everything), street_dynamic (the car drives: every column
// cast), busstop_static with the bus driving past (static rig: only the
// moving bus is cast per scan). HDL-32E at 0.2 deg (57 600 rays).
// Prints medians as "name: value" lines (milliseconds) and the ratios.
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include "apps/sim/lidar.h"
#include "apps/sim/scenario.h"
#include "apps/sim/scene.h"

namespace {

using namespace skygraph::sim;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct BenchScene {
  std::string name;
  ScenarioOptions options;
  bool fresh_scanner = false;  // time the first scan of a new scanner (nothing moves: later scans are copies)
};

std::vector<BenchScene>& Scenes() {
  static std::vector<BenchScene> scenes;
  return scenes;
}

// The reference: all rays of a frozen turn, each against every object within range.
int RayCast3d(const Scene& scene, const LidarOptions& lo, double t) {
  const SceneSnapshot all = scene.At(t);
  const RigState rig = scene.Rig(t);
  SceneSnapshot near;
  for (const Box& b : all.boxes) {
    if ((b.center_en - rig.lidar_enu_m.head<2>()).norm() - (b.half_length_m + b.half_width_m) <= lo.max_range_m) {
      near.boxes.push_back(b);
    }
  }
  near.cylinders = all.cylinders;
  int hits = 0;
  for (int c = 0; c < lo.Columns(); ++c) {
    const double az = lo.ColumnAzimuth_rad(c);
    for (int b = 0; b < kHdl32Beams; ++b) {
      const double el = Hdl32BeamElevation_rad(b);
      const Eigen::Vector3d d = rig.R_enu_lidar * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      hits += near.Cast3d(rig.lidar_enu_m, d, lo.max_range_m, lo.min_range_m).has_value();
    }
  }
  return hits;
}

void BM_Scan(benchmark::State& state, const BenchScene* s) {
  const Scene scene(s->options);
  const LidarOptions lo = LidarOptionsOf(s->options);
  LidarScanner scanner(scene, lo);
  double t = 1.0;
  for (auto _ : state) {
    if (s->fresh_scanner) {
      LidarScanner fresh(scene, lo);
      benchmark::DoNotOptimize(fresh.Scan(t).range_m.size());
    } else {
      benchmark::DoNotOptimize(scanner.Scan(t).range_m.size());
    }
    t += 0.1;
  }
}

void BM_Ray3d(benchmark::State& state, const BenchScene* s) {
  const Scene scene(s->options);
  const LidarOptions lo = LidarOptionsOf(s->options);
  double t = 1.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(RayCast3d(scene, lo, t));
    t += 0.1;
  }
}

void BM_Noise(benchmark::State& state, const BenchScene* s) {
  const Scene scene(s->options);
  const LidarOptions lo = LidarOptionsOf(s->options);
  LidarScanner scanner(scene, lo);
  const LidarReturns& r = scanner.Scan(1.0);
  Rng rng(1, 3);
  skygraph::perception::Scan scan;
  for (auto _ : state) {
    NoisyScan(r, lo.noise_m, true, &rng, &scan);
    benchmark::DoNotOptimize(scan.points.data());
  }
}

class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.aggregate_name == "median") medians[r.run_name.function_name] = r.GetAdjustedRealTime();  // in the unit: ms
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> medians;  // milliseconds
};

bool Load(const std::string& name, const std::string& file, bool fresh, const std::string& extra = "") {
  auto o = ReadScenarioFile(std::string(SKYGRAPH_SOURCE_DIR) + "/config/scenarios/" + file);
  if (!o.ok()) {
    std::fprintf(stderr, "skipping %s: %s\n", name.c_str(), o.message().c_str());
    return false;
  }
  ScenarioOptions s = o.value();
  s.lidar_azimuth_step_deg = 0.2;
  if (!extra.empty() && !ApplyScenarioFlag(extra, "", 0, &s).ok()) return false;
  Scenes().push_back(BenchScene{name, s, fresh});
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  Load("busstop_static", "busstop_static.flags", true);
  Load("street_dynamic", "street_dynamic.flags", false);
  Load("busstop_bus_passing", "busstop_static.flags", false, "--vehicle=bus,40,6.05,8");
  for (const BenchScene& s : Scenes()) {
    auto opts = [](benchmark::internal::Benchmark* b) {
      b->Unit(benchmark::kMillisecond)->Repetitions(11)->Iterations(1)->UseRealTime()->ReportAggregatesOnly(true);
    };
    opts(benchmark::RegisterBenchmark(("scan/" + s.name).c_str(), BM_Scan, &s));
    opts(benchmark::RegisterBenchmark(("ray3d/" + s.name).c_str(), BM_Ray3d, &s));
    opts(benchmark::RegisterBenchmark(("noise/" + s.name).c_str(), BM_Noise, &s));
  }
  benchmark::Initialize(&argc, argv);
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  for (const BenchScene& s : Scenes()) {
    const auto get = [&](const std::string& what) {
      const auto it = reporter.medians.find(what + "/" + s.name);
      return it == reporter.medians.end() ? -1.0 : it->second;
    };
    const double scan = get("scan"), ray3d = get("ray3d"), noise = get("noise");
    std::printf("%s_scan_ms: %.3f\n%s_ray3d_ms: %.3f\n%s_noise_ms: %.3f\n", s.name.c_str(), scan, s.name.c_str(), ray3d,
                s.name.c_str(), noise);
    if (scan > 0 && ray3d > 0) std::printf("%s_ray3d_over_scan: %.2f\n", s.name.c_str(), ray3d / scan);
  }
  return 0;
}
