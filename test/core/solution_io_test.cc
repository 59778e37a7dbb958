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

// A truth file of n samples at 1 Hz from tow 1000, with gaps at 1500-1504 (4 s missing).
std::string TruthFile(const std::string& name, int n) {
  const std::string path = TempPath(name);
  std::ofstream out(path);
  out << "gps_week,gps_tow_s,lat_deg,lon_deg,height_m\n";
  for (int k = 0; k < n; ++k) {
    if (k > 500 && k < 505) continue;
    out << "2051," << 1000 + k << ",22.3," << 114.1 + 1e-6 * k << "," << 10.0 + 0.01 * k << "\n";
  }
  return path;
}

TEST(Truth, StreamedGivesWhatTheWholeFileGivesHoldingAFewMinutes) {
  const std::string path = TruthFile("truth_day.csv", 5000);
  auto all = Truth::ReadCsv(path);
  auto stream = Truth::StreamCsv(path);
  ASSERT_TRUE(all.ok() && stream.ok()) << stream.message();
  EXPECT_EQ(stream->size(), all->size());
  EXPECT_EQ(stream->begin_time(), all->begin_time());
  EXPECT_EQ(stream->end_time(), all->end_time());
  // A solve's pattern: real-time epochs, the smoothed window 9 s behind, off-grid and beyond the ends.
  size_t most_held = 0;
  int compared = 0, found = 0;
  for (double tow = 990.0; tow < 6010.0; tow += 0.75) {
    for (double lag : {0.0, 9.0}) {
      Eigen::Vector3d a, b;
      const bool ha = all->At(GpsTime(2051, tow - lag), &a), hb = stream->At(GpsTime(2051, tow - lag), &b);
      ASSERT_EQ(ha, hb) << tow - lag;
      if (ha) {
        EXPECT_EQ(a, b) << tow - lag;
        ++found;
      }
      ++compared;
    }
    most_held = std::max(most_held, stream->held());
  }
  EXPECT_GT(found, 12000);
  EXPECT_LT(found, compared);  // the gap and the ends have no truth
  EXPECT_LE(most_held, 610u);  // kStreamKeep_s at 1 Hz, of 4996 samples
  EXPECT_EQ(stream->rereads(), 0);
  // A batch mode at the end asks from the start again: the file is read again once.
  for (double tow = 1000.0; tow < 6000.0; tow += 1.0) {
    Eigen::Vector3d a, b;
    const bool has = all->At(GpsTime(2051, tow), &a);
    ASSERT_EQ(has, stream->At(GpsTime(2051, tow), &b)) << tow;
    if (has) {
      EXPECT_EQ(a, b);
    }
  }
  EXPECT_EQ(stream->rereads(), 1);
  EXPECT_TRUE(stream->error().empty());
}

TEST(Truth, StreamedFileCheckedWhenOpenedAndReadErrorsKept) {
  const std::string bad = TempPath("truth_stream_bad.csv");
  std::ofstream(bad) << "2051,100,22.3,114.1,10\n2051,101,22.3,114.1,12\n2051,100.5,22.3,114.1,12\n";
  auto b = Truth::StreamCsv(bad);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("truth_stream_bad.csv:3: rows are not in increasing time order"), std::string::npos)
      << b.message();
  EXPECT_NE(Truth::StreamCsv(TempPath("missing.csv")).message().find("missing.csv"), std::string::npos);
  // The file disappears after the stream has passed its start: the next read from the start fails, kept as error().
  const std::string path = TruthFile("truth_vanishing.csv", 2000);
  auto s = Truth::StreamCsv(path);
  ASSERT_TRUE(s.ok());
  Eigen::Vector3d p;
  EXPECT_TRUE(s->At(GpsTime(2051, 1900.0), &p));
  ASSERT_EQ(std::remove(path.c_str()), 0);
  EXPECT_FALSE(s->At(GpsTime(2051, 1000.0), &p));
  EXPECT_NE(s->error().find("truth_vanishing.csv: cannot be read again"), std::string::npos) << s->error();
  EXPECT_FALSE(s->At(GpsTime(2051, 1950.0), &p));
}

TEST(ErrorStats, AccumulatedOneAtATimeAsComputedFromTheWholeVector) {
  ErrorAccumulator small;
  for (double e : {3.0, 1.0, 4.0, 2.0}) small.Add(e);
  const ErrorStats s = small.Stats();
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.p50, 2.5);
  EXPECT_NEAR(s.p95, 3.85, 1e-12);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  EXPECT_EQ(ErrorAccumulator().Stats().count, 0);
  // Errors of a day: every statistic as ComputeErrorStats gives it; the
  // percentiles within the single-precision rounding of the kept errors.
  ErrorAccumulator day;
  std::vector<double> all;
  uint64_t x = 88172645463325252ull;
  for (int k = 0; k < 86400; ++k) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    const double e = 0.5 + 40.0 * static_cast<double>(x % 1000003) / 1000003.0 * ((x >> 40) % 7 == 0 ? 3.0 : 1.0);
    day.Add(e);
    all.push_back(e);
  }
  const ErrorStats a = day.Stats(), b = ComputeErrorStats(all);
  EXPECT_EQ(a.count, b.count);
  EXPECT_EQ(a.max, b.max);
  EXPECT_NEAR(a.mean, b.mean, 1e-12 * b.mean);
  EXPECT_NEAR(a.rms, b.rms, 1e-12 * b.rms);
  EXPECT_NEAR(a.std, b.std, 1e-10 * b.std);
  EXPECT_NEAR(a.p50, b.p50, 1e-7 * b.p50);
  EXPECT_NEAR(a.p95, b.p95, 1e-7 * b.p95);
  EXPECT_NE(a.p50, a.p95);
  // Stats() reorders the kept errors only: asking twice gives the same.
  const ErrorStats again = day.Stats();
  EXPECT_EQ(again.p50, a.p50);
  EXPECT_EQ(again.p95, a.p95);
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
