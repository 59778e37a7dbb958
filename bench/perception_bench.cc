// Per-scan time of the LiDAR bus detection (issue 3) on the real scans of
// ../shared/data/lidar, in one run:
//   full/<scan>      our whole pipeline (crop, ground, grid clustering, boxes, classes, extension)
//   full_pcl/<scan>  the same pipeline with pcl::EuclideanClusterExtraction as the clusterer
//   cluster_grid/<scan>, cluster_pcl/<scan>  the clustering step alone, on the same non-ground points
//   baseline/<scan>  the MANIFEST's PCL pipeline: crop 3-60 m, 0.2 m VoxelGrid, height-threshold
//                    ground removal, EuclideanClusterExtraction (0.5 m, min 20 points)
// File reading is not timed. Prints medians as "name: value" lines (milliseconds),
// the ratios, and whether both clusterers give the same bus detections.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <pcl/filters/passthrough.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include "perception/bus_detector.h"
#include "perception/scan_io.h"
#include "test/perception/real_scans.h"

namespace {

using namespace skygraph::perception;

struct BenchScan {
  std::string name;
  DetectorOptions options;  // the scan's sensor model and car footprint, as its rig.flags would give them
  Points points;
  float ground_z_m;  // for the baseline's height threshold (MANIFEST)
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud;
};

std::vector<BenchScan>& Scans() {
  static std::vector<BenchScan> scans;
  return scans;
}

bool Load(const std::string& name, const skygraph::testing::RealScan& real, float ground_z,
          const std::string& laser_file = "", int max_laser = 255) {
  auto scan = ReadScan(std::string(SHARED_DATA_DIR) + "/" + real.pcd);
  if (!scan.ok()) {
    std::fprintf(stderr, "skipping %s: %s\n", name.c_str(), scan.message().c_str());
    return false;
  }
  BenchScan b{name, skygraph::testing::OptionsFor<DetectorOptions>(real), {}, ground_z,
              pcl::PointCloud<pcl::PointXYZ>::Ptr(new pcl::PointCloud<pcl::PointXYZ>)};
  if (!laser_file.empty()) {
    std::ifstream in(std::string(SHARED_DATA_DIR) + "/" + laser_file, std::ios::binary);
    std::vector<unsigned char> laser((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (laser.size() != scan.value().points.size()) return false;
    for (size_t i = 0; i < laser.size(); ++i) {
      if (laser[i] <= max_laser) b.points.push_back(scan.value().points[i]);
    }
  } else {
    b.points = scan.value().points;
  }
  for (const auto& p : b.points) b.cloud->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  Scans().push_back(std::move(b));
  return true;
}

void BM_Full(benchmark::State& state, const BenchScan* s, ClusterMethod method) {
  DetectorOptions o = s->options;
  o.cluster_method = method;
  BusDetector detector(o);
  for (auto _ : state) benchmark::DoNotOptimize(detector.Detect(s->points));
}

// The pipeline without the possible-bus path (bus_classifier.h): its cost, in the same run.
void BM_FullNoPossible(benchmark::State& state, const BenchScan* s) {
  DetectorOptions o = s->options;
  o.bus.possible_min_length_m = 0.0;
  BusDetector detector(o);
  for (auto _ : state) benchmark::DoNotOptimize(detector.Detect(s->points));
}

// The pipeline without the blind-occluder test (visibility.h blind_min_beams): its cost, in the same run.
void BM_FullNoBlind(benchmark::State& state, const BenchScan* s) {
  DetectorOptions o = s->options;
  o.visibility.blind_min_beams = 0;
  BusDetector detector(o);
  for (auto _ : state) benchmark::DoNotOptimize(detector.Detect(s->points));
}

// The pipeline without the top continuation (visibility.h top_continuation), the end-on
// edge rule (bus_classifier.h tall_face_edges_seen) and the front band of the face trim
// (bus_detector.h face_front_band_m): their cost, in the same run.
void BM_FullNoTopContinuation(benchmark::State& state, const BenchScan* s) {
  DetectorOptions o = s->options;
  o.visibility.top_continuation = false;
  o.bus.tall_face_edges_seen = false;
  o.merge.face_front_band_m = o.merge.face_band_m;
  BusDetector detector(o);
  for (auto _ : state) benchmark::DoNotOptimize(detector.Detect(s->points));
}

// The pipeline without the split of vehicles in a row (bus_detector.h row_gap_m): its cost.
void BM_FullNoRowSplit(benchmark::State& state, const BenchScan* s) {
  DetectorOptions o = s->options;
  o.merge.row_gap_m = 0.0;
  BusDetector detector(o);
  for (auto _ : state) benchmark::DoNotOptimize(detector.Detect(s->points));
}

void BM_Cluster(benchmark::State& state, const BenchScan* s, ClusterMethod method) {
  BusDetector detector{s->options};
  detector.Detect(s->points);
  const Points objects = detector.last_objects();
  for (auto _ : state) benchmark::DoNotOptimize(EuclideanClusters(objects, ClusterOptions(), method));
}

void BM_Baseline(benchmark::State& state, const BenchScan* s) {
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cropped(new pcl::PointCloud<pcl::PointXYZ>);
    for (const auto& p : *s->cloud) {
      const float r2 = p.x * p.x + p.y * p.y;
      if (r2 >= 9.0f && r2 <= 3600.0f) cropped->push_back(p);
    }
    pcl::PointCloud<pcl::PointXYZ>::Ptr voxels(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setInputCloud(cropped);
    vg.setLeafSize(0.2f, 0.2f, 0.2f);
    vg.filter(*voxels);
    pcl::PointCloud<pcl::PointXYZ>::Ptr objects(new pcl::PointCloud<pcl::PointXYZ>);
    pcl::PassThrough<pcl::PointXYZ> pass;
    pass.setInputCloud(voxels);
    pass.setFilterFieldName("z");
    pass.setFilterLimits(s->ground_z_m + 0.3f, 100.0f);
    pass.filter(*objects);
    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(objects);
    std::vector<pcl::PointIndices> clusters;
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.5);
    ec.setMinClusterSize(20);
    ec.setMaxClusterSize(1000000);
    ec.setSearchMethod(tree);
    ec.setInputCloud(objects);
    ec.extract(clusters);
    benchmark::DoNotOptimize(clusters.size());
  }
}

class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name == "median") {
        medians[r.run_name.function_name] = r.GetAdjustedRealTime() * 1e-6;  // ns -> ms
      }
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> medians;
};

// Same buses (count, centre within 1 cm, same size) from both clusterers.
bool SameBuses(const BenchScan& s, int* buses, int* possible) {
  DetectorOptions og = s.options, op = s.options;
  op.cluster_method = ClusterMethod::kPcl;
  BusDetector dg(og), dp(op);
  const DetectionResult a = dg.Detect(s.points), b = dp.Detect(s.points);
  *buses = a.NumBuses();
  *possible = a.NumPossible();
  if (a.NumBuses() != b.NumBuses() || a.detections.size() != b.detections.size()) return false;
  for (size_t i = 0; i < a.detections.size(); ++i) {
    const Detection &x = a.detections[i], &y = b.detections[i];
    if (x.bus != y.bus || (x.box.center_m - y.box.center_m).norm() > 0.01 || x.points != y.points) return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const auto& real = skygraph::testing::RealScans();
  Load("av2_bus", real[0], -0.35f);
  Load("av2_upper_vlp32c", real[0], -0.35f, "lidar/av2_adcf7d18_bus/315973157959879000.laser_number.u8", 31);
  Load("nuscenes_hdl32e", real[1], -1.9f);
  Load("kitti_000008", real[2], -1.73f);
  if (Scans().empty()) {
    std::fprintf(stderr, "no scan found under %s/lidar\n", SHARED_DATA_DIR);
    return 1;
  }
  for (const BenchScan& s : Scans()) {
    const BenchScan* p = &s;
    auto opts = [](benchmark::internal::Benchmark* b) {
      b->Unit(benchmark::kNanosecond)->Repetitions(21)->Iterations(1)->UseRealTime()->ReportAggregatesOnly(true);
    };
    opts(benchmark::RegisterBenchmark(("full/" + s.name).c_str(), BM_Full, p, ClusterMethod::kGrid));
    opts(benchmark::RegisterBenchmark(("full_no_possible/" + s.name).c_str(), BM_FullNoPossible, p));
    opts(benchmark::RegisterBenchmark(("full_no_blind/" + s.name).c_str(), BM_FullNoBlind, p));
    opts(benchmark::RegisterBenchmark(("full_no_top/" + s.name).c_str(), BM_FullNoTopContinuation, p));
    opts(benchmark::RegisterBenchmark(("full_no_row/" + s.name).c_str(), BM_FullNoRowSplit, p));
    opts(benchmark::RegisterBenchmark(("full_pcl/" + s.name).c_str(), BM_Full, p, ClusterMethod::kPcl));
    opts(benchmark::RegisterBenchmark(("cluster_grid/" + s.name).c_str(), BM_Cluster, p, ClusterMethod::kGrid));
    opts(benchmark::RegisterBenchmark(("cluster_pcl/" + s.name).c_str(), BM_Cluster, p, ClusterMethod::kPcl));
    opts(benchmark::RegisterBenchmark(("baseline/" + s.name).c_str(), BM_Baseline, p));
  }
  benchmark::Initialize(&argc, argv);
  MedianCollector reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  for (const BenchScan& s : Scans()) {
    auto get = [&](const std::string& what) {
      const auto it = reporter.medians.find(what + "/" + s.name);
      return it == reporter.medians.end() ? -1.0 : it->second;
    };
    const double full = get("full"), full_pcl = get("full_pcl"), cg = get("cluster_grid"), cp = get("cluster_pcl"),
                 base = get("baseline");
    int buses = 0, possible = 0;
    const bool same = SameBuses(s, &buses, &possible);
    std::printf("%s_points: %zu\n", s.name.c_str(), s.points.size());
    if (full > 0) std::printf("%s_full_ms: %.3f\n", s.name.c_str(), full);
    const double no_possible = get("full_no_possible");
    if (no_possible > 0) std::printf("%s_full_no_possible_ms: %.3f\n", s.name.c_str(), no_possible);
    if (full > 0 && no_possible > 0) std::printf("%s_full_over_no_possible: %.3f\n", s.name.c_str(), full / no_possible);
    const double no_blind = get("full_no_blind");
    if (no_blind > 0) std::printf("%s_full_no_blind_ms: %.3f\n", s.name.c_str(), no_blind);
    const double no_top = get("full_no_top");
    if (no_top > 0) std::printf("%s_full_no_top_ms: %.3f\n", s.name.c_str(), no_top);
    if (full > 0 && no_blind > 0) std::printf("%s_full_over_no_blind: %.3f\n", s.name.c_str(), full / no_blind);
    if (full > 0 && no_top > 0) std::printf("%s_full_over_no_top: %.3f\n", s.name.c_str(), full / no_top);
    const double no_row = get("full_no_row");
    if (no_row > 0) std::printf("%s_full_no_row_ms: %.3f\n", s.name.c_str(), no_row);
    if (full > 0 && no_row > 0) std::printf("%s_full_over_no_row: %.3f\n", s.name.c_str(), full / no_row);
    if (full_pcl > 0) std::printf("%s_full_pcl_clustering_ms: %.3f\n", s.name.c_str(), full_pcl);
    if (cg > 0) std::printf("%s_cluster_grid_ms: %.3f\n", s.name.c_str(), cg);
    if (cp > 0) std::printf("%s_cluster_pcl_ms: %.3f\n", s.name.c_str(), cp);
    if (cg > 0 && cp > 0) std::printf("%s_cluster_speedup: %.2f\n", s.name.c_str(), cp / cg);
    if (base > 0) std::printf("%s_pcl_baseline_ms: %.3f\n", s.name.c_str(), base);
    if (full > 0 && base > 0) std::printf("%s_baseline_over_full: %.2f\n", s.name.c_str(), base / full);
    std::printf("%s_buses: %d\n", s.name.c_str(), buses);
    std::printf("%s_possible_buses: %d\n", s.name.c_str(), possible);
    std::printf("%s_same_bus_detections: %d\n", s.name.c_str(), same ? 1 : 0);
  }
  return 0;
}
