#include "core/solution_io.h"

#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "core/constants.h"
#include "core/geodesy.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

std::string TempPath(const std::string& name) { return ::testing::TempDir() + "/" + name; }

TEST(PosFile, WriteThenReadBackXyzAndLlh) {
  for (PosFormat format : {PosFormat::kXyz, PosFormat::kLlh}) {
    const std::string path = TempPath(format == PosFormat::kXyz ? "a_xyz.pos" : "a_llh.pos");
    auto w = PosWriter::Open(path, format, {"program : test"});
    ASSERT_TRUE(w.ok()) << w.message();
    PosRecord r;
    r.time = GpsTime(2051, 45874.0);
    r.pos_ecef_m = Eigen::Vector3d(-2419238.2866, 5385485.8124, 2405339.1459);
    r.num_sats = 8;
    r.cov_ecef_m2 = Eigen::Matrix3d::Identity() * 4.0;
    w.value()->Write(r);
    r.time = GpsTime(2051, 45875.0);
    w.value()->Write(r);
    ASSERT_TRUE(w.value()->Close().ok());
    auto back = ReadRtklibPos(path);
    ASSERT_TRUE(back.ok()) << back.message();
    ASSERT_EQ(back->size(), 2u);
    EXPECT_NEAR(((*back)[0].pos_ecef_m - r.pos_ecef_m).norm(), 0.0, format == PosFormat::kXyz ? 1e-4 : 2e-3);
    EXPECT_EQ((*back)[1].time, GpsTime(2051, 45875.0));
    EXPECT_EQ((*back)[0].num_sats, 8);
  }
}

TEST(PosFile, ReadsRtklibReference) {
  SKYGRAPH_REQUIRE_DATA("gnss/hk_tst_ublox_m8t_20190428/rtklib_spp.pos");
  auto pos = ReadRtklibPos(testing::SharedData("gnss/hk_tst_ublox_m8t_20190428/rtklib_spp.pos"));
  ASSERT_TRUE(pos.ok()) << pos.message();
  EXPECT_EQ(pos->size(), 623u);  // grep -vc '^%' rtklib_spp.pos
  EXPECT_EQ(pos->front().time, GpsTime(2051, 45874.0));
  EXPECT_NEAR(pos->front().pos_ecef_m.x(), -2419238.2866, 1e-4);
}

TEST(PosFile, GarbledLineNamesFileAndLine) {
  const std::string path = TempPath("bad.pos");
  std::ofstream(path) << "% header\n2051 45874.000 1 2 3 5 8\n2051 garbage\n";
  auto pos = ReadRtklibPos(path);
  ASSERT_FALSE(pos.ok());
  EXPECT_NE(pos.message().find("bad.pos:3:"), std::string::npos) << pos.message();
}

TEST(Truth, ReadsHeaderlessGroundTruthAndInterpolates) {
  const std::string path = TempPath("truth.csv");
  std::ofstream(path) << "gps_week,gps_tow_s,lat_deg,lon_deg,height_m\n"
                         "2051,100,22.3,114.1,10\n2051,101,22.3,114.1,12\n";
  auto t = Truth::ReadCsv(path);
  ASSERT_TRUE(t.ok()) << t.message();
  EXPECT_EQ(t->size(), 2u);
  Eigen::Vector3d p;
  ASSERT_TRUE(t->At(GpsTime(2051, 100.5), &p));
  EXPECT_NEAR(EcefToLlh(p).height_m, 11.0, 1e-6);
  EXPECT_FALSE(t->At(GpsTime(2051, 99.0), &p));
  EXPECT_FALSE(t->At(GpsTime(2051, 105.0), &p));
  const std::string bad = TempPath("truth_bad.csv");
  std::ofstream(bad) << "2051,100,22.3,114.1,10\n2051,101,north,114.1,12\n";
  auto b = Truth::ReadCsv(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("truth_bad.csv:2:"), std::string::npos) << b.message();
  EXPECT_FALSE(Truth::ReadCsv(TempPath("missing.csv")).ok());
}

TEST(Truth, ReadsUrbanNavGroundTruth) {
  SKYGRAPH_REQUIRE_DATA("gnss/hk_tst_ublox_m8t_20190428/groundTruth_TST.csv");
  auto t = Truth::ReadCsv(testing::SharedData("gnss/hk_tst_ublox_m8t_20190428/groundTruth_TST.csv"));
  ASSERT_TRUE(t.ok()) << t.message();
  EXPECT_EQ(t->size(), 485u);
  EXPECT_EQ(t->begin_time(), GpsTime(2051, 46701.0));
  EXPECT_EQ(t->end_time(), GpsTime(2051, 47185.0));
}

TEST(ErrorStats, KnownValues) {
  const ErrorStats s = ComputeErrorStats({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.p50, 2.5);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_NEAR(s.std, std::sqrt(1.25), 1e-12);
  EXPECT_NEAR(s.p95, 3.85, 1e-12);
  EXPECT_EQ(ComputeErrorStats({}).count, 0);
}


// Times out of range are errors naming the line (fuzz_truth, fuzz_rtklib_pos
// found them overflowing the int week).
TEST(Truth, TimesOutOfRangeNameTheLine) {
  const std::string path = TempPath("truth_range.csv");
  for (const char* row : {"2051,1e18,22.3,114.1,10", "1e12,100,22.3,114.1,10", "-1,100,22.3,114.1,10",
                          "2051.5,100,22.3,114.1,10"}) {
    std::ofstream(path) << "2051,99,22.3,114.1,10\n" << row << "\n";
    auto t = Truth::ReadCsv(path);
    ASSERT_FALSE(t.ok()) << row;
    EXPECT_NE(t.message().find("truth_range.csv:2: expected a whole GPS week"), std::string::npos) << t.message();
  }
}

TEST(PosFile, BadTimesAndCountsNameTheLine) {
  const std::string path = TempPath("bad_times.pos");
  for (const char* row : {"2051 1e300 1 2 3 5 8", "2019/04/28 99999999999:00:00 22.3 114.1 5 5 8",
                          "2019/02/30 12:00:00 22.3 114.1 5 5 8", "2051 100 1 2 3 5 1e300"}) {
    std::ofstream(path) << "%  GPST x-ecef(m)\n" << row << "\n";
    auto r = ReadRtklibPos(path);
    ASSERT_FALSE(r.ok()) << row;
    EXPECT_NE(r.message().find("bad_times.pos:2: expected"), std::string::npos) << r.message();
  }
}

}  // namespace
}  // namespace skygraph
