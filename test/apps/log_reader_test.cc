// The log directory (../shared/docs/log_format.md): locating its files,
// reading NLOS marks, parsing satellite lists.
#include "apps/log_reader.h"

#include <cstdlib>
#include <fstream>

#include <gtest/gtest.h>

namespace skygraph {
namespace {

std::string MakeDir(const std::string& name) {
  const std::string dir = ::testing::TempDir() + "/log_reader_" + name;
  EXPECT_EQ(std::system(("rm -rf " + dir + " && mkdir -p " + dir + "/gnss").c_str()), 0);
  return dir;
}

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

const char* kNavHeader =
    "     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
    "                                                            END OF HEADER\n";

TEST(LocateLog, FindsTheFilesOfTheLayout) {
  const std::string dir = MakeDir("full");
  Write(dir + "/gnss/obs.rnx", "obs");
  Write(dir + "/gnss/nav.rnx", kNavHeader);
  Write(dir + "/truth.csv", "gps_week,gps_tow_s,lat_deg,lon_deg,height_m\n");
  Write(dir + "/rig.flags", "--antenna_in_lidar_m=0,0,0.3\n");
  auto p = LocateLog(dir);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(p->obs, dir + "/gnss/obs.rnx");
  ASSERT_EQ(p->nav.size(), 1u);
  EXPECT_EQ(p->truth, dir + "/truth.csv");
  EXPECT_EQ(p->rig_flags, dir + "/rig.flags");
  EXPECT_EQ(p->pose, "");
  EXPECT_EQ(p->lidar_index, "");
  EXPECT_EQ(p->blocked, "");
}

TEST(LocateLog, SeveralNavigationFilesAreFoundByTheirHeader) {
  const std::string dir = MakeDir("multinav");
  Write(dir + "/gnss/obs.rnx", "obs");
  Write(dir + "/gnss/b.19n", kNavHeader);
  Write(dir + "/gnss/a.19b", kNavHeader);
  Write(dir + "/gnss/notes.txt", "not a navigation file\n");
  auto p = LocateLog(dir);
  ASSERT_TRUE(p.ok()) << p.message();
  ASSERT_EQ(p->nav.size(), 2u);
  EXPECT_EQ(p->nav[0], dir + "/gnss/a.19b");
}

TEST(LocateLog, MissingFilesAreNamed) {
  EXPECT_NE(LocateLog("/nonexistent/log").message().find("/nonexistent/log: not a log directory"),
            std::string::npos);
  const std::string dir = MakeDir("empty");
  EXPECT_NE(LocateLog(dir).message().find(dir + "/gnss/obs.rnx: missing"), std::string::npos);
  Write(dir + "/gnss/obs.rnx", "obs");
  EXPECT_NE(LocateLog(dir).message().find("gnss/nav.rnx: missing"), std::string::npos);
}

TEST(LosMarks, ReadsBothLayoutsAndLooksUpTheNearestEpoch) {
  const std::string dir = MakeDir("marks");
  Write(dir + "/nlos.csv",
        "gps_week,gps_tow_s,sat,state,reason\n"
        "2051,100.0,G05,nlos,bus 0\n"
        "2051,100.0,C07,los,\n"
        "2051,101.0,G05,near_boundary,edge\n");
  auto marks = LosMarks::ReadCsv(dir + "/nlos.csv");
  ASSERT_TRUE(marks.ok()) << marks.message();
  EXPECT_EQ(marks->size(), 3u);
  const auto at = marks->At(GpsTime(2051, 100.02));
  ASSERT_EQ(at.size(), 2u);
  EXPECT_EQ(at[0]->state, LosState::kNlos);
  EXPECT_EQ(at[0]->reason, "bus 0");
  EXPECT_EQ(at[1]->reason, dir + "/nlos.csv:3");  // no reason: the file and line
  EXPECT_TRUE(marks->At(GpsTime(2051, 100.5)).empty());
  EXPECT_EQ(marks->At(GpsTime(2051, 100.99))[0]->state, LosState::kNearBoundary);

  // blocked.csv: three columns, every row NLOS.
  Write(dir + "/blocked.csv", "gps_week,gps_tow_s,sat\n2051,100.0,G05\n");
  auto blocked = LosMarks::ReadCsv(dir + "/blocked.csv");
  ASSERT_TRUE(blocked.ok());
  EXPECT_EQ(blocked->marks()[0].state, LosState::kNlos);
}

TEST(LosMarks, BadRowsNameFileAndLine) {
  const std::string dir = MakeDir("badmarks");
  Write(dir + "/a.csv", "gps_week,gps_tow_s,sat\n2051,100.0,G05\n2051,abc,G05\n");
  EXPECT_NE(LosMarks::ReadCsv(dir + "/a.csv").message().find("a.csv:3: expected gps_week,gps_tow_s,sat"),
            std::string::npos);
  Write(dir + "/b.csv", "2051,100.0,X99\n");
  EXPECT_NE(LosMarks::ReadCsv(dir + "/b.csv").message().find("b.csv:1: bad satellite 'X99'"), std::string::npos);
  Write(dir + "/c.csv", "2051,100.0,G05,blocked\n");
  EXPECT_NE(LosMarks::ReadCsv(dir + "/c.csv").message().find("bad state 'blocked'"), std::string::npos);
  Write(dir + "/d.csv", "2051,101.0,G05\n2051,100.0,G05\n");
  EXPECT_NE(LosMarks::ReadCsv(dir + "/d.csv").message().find("d.csv:2: rows are not in time order"),
            std::string::npos);
  EXPECT_FALSE(LosMarks::ReadCsv(dir + "/missing.csv").ok());
}

TEST(LosMarks, WrittenRowsReadBackWithFiveFields) {
  const std::string dir = MakeDir("rows");
  LosMark m;
  m.time = GpsTime(2002, 111600.5);
  m.sat = *SatId::Parse("C07");
  m.state = LosState::kNlos;
  m.reason = "bus 0: below the top edge, S 880.3 deg2 > 10.0, C/N0 31.0 < 45.0";
  const std::string row = LosMarkCsvRow(m);
  EXPECT_EQ(row, "2002,111600.500,C07,nlos,bus 0: below the top edge; S 880.3 deg2 > 10.0; C/N0 31.0 < 45.0\n");
  Write(dir + "/nlos.csv", std::string(kLosMarkCsvHeader) + row);
  auto marks = LosMarks::ReadCsv(dir + "/nlos.csv");
  ASSERT_TRUE(marks.ok()) << marks.message();
  ASSERT_EQ(marks->size(), 1u);
  EXPECT_EQ(marks->marks()[0].sat, m.sat);
  EXPECT_EQ(marks->marks()[0].state, LosState::kNlos);
  EXPECT_EQ(marks->marks()[0].reason, "bus 0: below the top edge; S 880.3 deg2 > 10.0; C/N0 31.0 < 45.0");
}

TEST(ParseSatList, ParsesAndNamesTheBadEntry) {
  auto sats = ParseSatList("G23,G26, C07");
  ASSERT_TRUE(sats.ok());
  ASSERT_EQ(sats->size(), 3u);
  EXPECT_EQ((*sats)[2].ToString(), "C07");
  EXPECT_TRUE(ParseSatList("")->empty());
  EXPECT_NE(ParseSatList("G23,K1").message().find("bad satellite 'K1'"), std::string::npos);
}


TEST(LosMarks, TimesOutOfRangeNameTheLine) {
  const std::string dir = MakeDir("rangemarks");
  for (const char* row : {"2051,1e18,G05", "99999999999,100,G05", "-3,100,G05", "2051,-1,G05"}) {
    Write(dir + "/m.csv", std::string("gps_week,gps_tow_s,sat\n") + row + "\n");
    const std::string m = LosMarks::ReadCsv(dir + "/m.csv").message();
    EXPECT_NE(m.find("m.csv:2: expected a whole GPS week"), std::string::npos) << row << ": " << m;
  }
}

}  // namespace
}  // namespace skygraph
