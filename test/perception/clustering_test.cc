// Our grid clusterer against pcl::EuclideanClusterExtraction (Algorithm 1).
#include "perception/clustering.h"

#include <random>

#include <gtest/gtest.h>

#include "perception/bus_detector.h"
#include "perception/scan_io.h"
#include "test/perception/real_scans.h"
#include "test/support/test_data.h"

namespace skygraph::perception {
namespace {

TEST(Clustering, ChainWithinToleranceIsOneCluster) {
  Points p;
  for (int i = 0; i < 30; ++i) p.emplace_back(0.49f * i, 0.0f, 0.0f);  // steps just below 0.5 m
  for (int i = 0; i < 30; ++i) p.emplace_back(30.0f + 0.51f * i, 0.0f, 0.0f);  // just above: singletons
  ClusterOptions o;
  o.min_points = 1;
  const Clusters grid = GridEuclideanClusters(p, o);
  ASSERT_EQ(grid.size(), 31u);
  EXPECT_EQ(grid[0].size(), 30u);
  EXPECT_EQ(grid, PclEuclideanClusters(p, o));
}

TEST(Clustering, SizeFilterAndCanonicalOrder) {
  Points p;
  for (int i = 0; i < 5; ++i) p.emplace_back(10.0f, 0.1f * i, 0.0f);   // 5 points
  for (int i = 0; i < 25; ++i) p.emplace_back(0.0f, 0.1f * i, 0.0f);   // 25 points
  for (int i = 0; i < 40; ++i) p.emplace_back(-5.0f, 0.0f, 0.1f * i);  // 40 points
  ClusterOptions o;
  o.min_points = 20;
  o.max_points = 30;
  const Clusters c = GridEuclideanClusters(p, o);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].front(), 5);
  EXPECT_EQ(c[0].size(), 25u);
  EXPECT_EQ(c, PclEuclideanClusters(p, o));
  EXPECT_TRUE(GridEuclideanClusters({}, o).empty());
}

TEST(Clustering, RandomCloudsMatchPcl) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  for (int trial = 0; trial < 5; ++trial) {
    Points p;
    for (int i = 0; i < 3000; ++i) p.emplace_back(u(rng), u(rng), 0.2f * u(rng));
    ClusterOptions o;
    o.min_points = 2;
    o.tolerance_m = 0.3f + 0.1f * trial;
    EXPECT_EQ(GridEuclideanClusters(p, o), PclEuclideanClusters(p, o)) << "trial " << trial;
  }
}

TEST(Clustering, RealScansMatchPcl) {
  for (const auto& s : skygraph::testing::RealScans()) {
    SKYGRAPH_REQUIRE_DATA(s.pcd);
    auto scan = ReadScan(skygraph::testing::SharedData(s.pcd));
    ASSERT_TRUE(scan.ok()) << scan.message();
    BusDetector detector{skygraph::testing::OptionsFor<DetectorOptions>(s)};
    detector.Detect(scan.value().points);
    const Points& objects = detector.last_objects();
    const ClusterOptions o;
    const Clusters grid = GridEuclideanClusters(objects, o);
    const Clusters pcl = PclEuclideanClusters(objects, o);
    std::printf("%s: %zu object points, %zu grid clusters, %zu pcl clusters\n", s.name, objects.size(), grid.size(),
                pcl.size());
    EXPECT_GT(grid.size(), 5u);
    EXPECT_EQ(grid, pcl) << s.name;
  }
}

TEST(Clustering, MethodNames) {
  ClusterMethod m;
  EXPECT_TRUE(ParseClusterMethod("pcl", &m));
  EXPECT_EQ(m, ClusterMethod::kPcl);
  EXPECT_TRUE(ParseClusterMethod("grid", &m));
  EXPECT_EQ(m, ClusterMethod::kGrid);
  EXPECT_FALSE(ParseClusterMethod("kdtree", &m));
  ClusterOptions bad;
  bad.tolerance_m = 0.0f;
  EXPECT_NE(bad.Validate(), "");
}

}  // namespace
}  // namespace skygraph::perception
