#include "core/rinex_obs.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "core/constants.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

using ::skygraph::testing::SharedData;

// ---------------------------------------------------------------------------
// Helpers

struct ReadAll {
  bool opened = false;
  std::string open_error;
  std::vector<ObsEpoch> epochs;
  RinexObsHeader header;
  RinexObsStats stats;
};

// Reads a whole file (with a bound on the number of epochs, so a reader that
// loops fails the test instead of hanging it).
ReadAll ReadFile(const std::string& path, const ObsCodePriority& priority = {}, bool keep = true) {
  ReadAll out;
  Result<std::unique_ptr<RinexObsReader>> reader = RinexObsReader::Open(path, priority);
  if (!reader.ok()) {
    out.open_error = reader.message();
    return out;
  }
  out.opened = true;
  ObsEpoch epoch;
  constexpr int kMaxEpochs = 1000000;
  int n = 0;
  while (n < kMaxEpochs && reader.value()->Next(&epoch)) {
    if (keep) out.epochs.push_back(epoch);
    ++n;
  }
  EXPECT_LT(n, kMaxEpochs) << path;
  out.header = reader.value()->header();
  out.stats = reader.value()->stats();
  return out;
}

const SatObservation* FindSat(const ObsEpoch& epoch, const std::string& sat) {
  for (const SatObservation& s : epoch.sats) {
    if (s.sat.ToString() == sat) return &s;
  }
  return nullptr;
}

bool AnyMessageContains(const RinexObsStats& stats, const std::string& text) {
  return std::any_of(stats.messages.begin(), stats.messages.end(),
                     [&](const std::string& m) { return m.find(text) != std::string::npos; });
}

// True when message contains "name:<line>: ".
bool NamesFileAndLine(const std::string& message, const std::string& name) {
  for (size_t pos = message.find(name + ":"); pos != std::string::npos;
       pos = message.find(name + ":", pos + 1)) {
    size_t i = pos + name.size() + 1;
    const size_t digits = i;
    while (i < message.size() && std::isdigit(static_cast<unsigned char>(message[i]))) ++i;
    if (i > digits && message.compare(i, 2, ": ") == 0) return true;
  }
  return false;
}

std::string AllMessages(const RinexObsStats& stats) {
  std::string s;
  for (const std::string& m : stats.messages) s += m + "\n";
  return s;
}

// A scratch directory for synthetic files, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const ::testing::TestInfo* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::path(::testing::TempDir()) /
            ("rinex_obs_test_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string Write(const std::string& name, const std::string& content) const {
    const std::string p = (path_ / name).string();
    std::ofstream f(p, std::ios::binary);
    f << content;
    return p;
  }

 private:
  std::filesystem::path path_;
};

// A header record: content in columns 1-60, label in 61-80.
std::string H(std::string content, const std::string& label) {
  content.resize(60, ' ');
  return content + label + "\n";
}

std::string Version(const char* version, char system) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%9s           OBSERVATION DATA    %c", version, system);
  return H(buf, "RINEX VERSION / TYPE");
}

std::string FirstObs(int year, const char* time_system) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%6d%6d%6d%6d%6d%13.7f     %-3s", year, 1, 1, 0, 0, 0.0, time_system);
  return H(buf, "TIME OF FIRST OBS");
}

// One observation field: F14.3, LLI, SSI (blank when value is NaN).
std::string F(double value, char lli = ' ', char ssi = ' ') {
  if (std::isnan(value)) return std::string(16, ' ');
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%14.3f%c%c", value, lli, ssi);
  return buf;
}

// "> yyyy mm dd hh mm ss.sssssss  f nnn"
std::string Epoch3(int year, int month, int day, int hour, int minute, double second, int flag, int n) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "> %04d %02d %02d %02d %02d%11.7f  %d%3d\n", year, month, day, hour, minute,
                second, flag, n);
  return buf;
}

// " yy mm dd hh mm ss.sssssss  f nnn" + satellites, 12 per line.
std::string Epoch2(int yy, int month, int day, int hour, int minute, double second, int flag,
                   const std::vector<std::string>& sats) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), " %02d %2d %2d %2d %2d%11.7f  %d%3d", yy, month, day, hour, minute, second,
                flag, static_cast<int>(sats.size()));
  std::string s = buf;
  for (size_t i = 0; i < sats.size(); ++i) {
    if (i > 0 && i % 12 == 0) s += "\n" + std::string(32, ' ');
    s += sats[i];
  }
  return s + "\n";
}

// RINEX 2 observation lines of one satellite: 5 fields per line.
std::string Obs2(const std::vector<double>& values) {
  std::string s;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0 && i % 5 == 0) s += "\n";
    s += F(values[i]);
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s + "\n";
}

GpsTime Gpst(int year, int month, int day, int hour, int minute, double second) {
  CalendarTime c;
  c.year = year;
  c.month = month;
  c.day = day;
  c.hour = hour;
  c.minute = minute;
  c.second = second;
  return GpsTime::FromCalendar(c);
}

// A small RINEX 3 file used by several tests.
std::string SmallRinex3(const char* version = "3.04") {
  std::string s = Version(version, 'M');
  s += H("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
  s += FirstObs(2020, "GPS");
  s += H("", "END OF HEADER");
  for (int k = 0; k < 3; ++k) {
    s += Epoch3(2020, 1, 1, 0, 0, 30.0 * k, 0, 2);
    s += "G01" + F(21000000.0 + k) + F(110000000.0 + k) + F(-1000.5) + F(45.0) + "\n";
    s += "G02" + F(22000000.0 + k) + F(115000000.0 + k) + F(2000.25) + F(40.0) + "\n";
  }
  return s;
}

// ---------------------------------------------------------------------------
// observation.h

TEST(ObservationTest, DefaultCodesFollowTheDocumentedOrder) {
  const auto codes = ObsCodePriority::DefaultCodes();
  EXPECT_EQ(codes[static_cast<int>(GnssSystem::kGps)],
            (std::vector<std::string>{"C1C", "C1P", "C1W", "C1Y", "C1M", "C1N", "C1S", "C1L", "C1X"}));
  EXPECT_EQ(codes[static_cast<int>(GnssSystem::kGlonass)], (std::vector<std::string>{"C1C", "C1P"}));
  EXPECT_EQ(codes[static_cast<int>(GnssSystem::kGalileo)],
            (std::vector<std::string>{"C1C", "C1A", "C1B", "C1X", "C1Z"}));
  EXPECT_EQ(codes[static_cast<int>(GnssSystem::kBeidou)], (std::vector<std::string>{"C2I", "C2Q", "C2X"}));
  EXPECT_EQ(codes[static_cast<int>(GnssSystem::kQzss)],
            (std::vector<std::string>{"C1C", "C1S", "C1L", "C1X", "C1Z"}));
  EXPECT_EQ(codes[static_cast<int>(GnssSystem::kSbas)], (std::vector<std::string>{"C1C"}));
  EXPECT_EQ(ObsCodePriority().codes, codes);
}

TEST(ObservationTest, BandOfCode) {
  EXPECT_EQ(BandOfCode(GnssSystem::kGps, "C1C"), Band::kL1);
  EXPECT_EQ(BandOfCode(GnssSystem::kGps, "C2W"), Band::kL2);
  EXPECT_EQ(BandOfCode(GnssSystem::kGps, "C5Q"), Band::kL5);
  EXPECT_EQ(BandOfCode(GnssSystem::kGalileo, "C1C"), Band::kL1);
  EXPECT_EQ(BandOfCode(GnssSystem::kGalileo, "C5Q"), Band::kL5);
  EXPECT_EQ(BandOfCode(GnssSystem::kGalileo, "C7Q"), Band::kE5b);
  EXPECT_EQ(BandOfCode(GnssSystem::kBeidou, "C2I"), Band::kB1I);
  EXPECT_EQ(BandOfCode(GnssSystem::kBeidou, "C1P"), Band::kB1C);
  EXPECT_EQ(BandOfCode(GnssSystem::kBeidou, "C7I"), Band::kB2I);
  EXPECT_EQ(BandOfCode(GnssSystem::kBeidou, "C6I"), Band::kB3I);
  EXPECT_EQ(BandOfCode(GnssSystem::kGlonass, "C1C"), Band::kG1);
  EXPECT_EQ(BandOfCode(GnssSystem::kGlonass, "C2P"), Band::kG2);
  EXPECT_EQ(BandOfCode(GnssSystem::kQzss, "C1C"), Band::kL1);
  EXPECT_EQ(BandOfCode(GnssSystem::kSbas, "C1C"), Band::kL1);
  EXPECT_EQ(BandOfCode(GnssSystem::kGlonass, "C3Q"), Band::kUnknown);
  EXPECT_EQ(BandOfCode(GnssSystem::kGps, ""), Band::kUnknown);
  EXPECT_STREQ(BandName(Band::kB1I), "B1I");
  EXPECT_STREQ(BandName(Band::kE5b), "E5b");
  EXPECT_STREQ(BandName(Band::kUnknown), "unknown");
}

TEST(ObservationTest, BandFrequencyHz) {
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kL1), 1575.42e6);
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kB1I), 1561.098e6);
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kB1C), 1575.42e6);
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kE5b), 1207.14e6);
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kG1, 0), 1602.0e6);
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kG1, -4), 1602.0e6 - 4 * 0.5625e6);
  EXPECT_DOUBLE_EQ(BandFrequencyHz(Band::kG2, 6), 1246.0e6 + 6 * 0.4375e6);
  EXPECT_EQ(BandFrequencyHz(Band::kUnknown), 0.0);
}

// ---------------------------------------------------------------------------
// Real files. Epoch counts were found independently of this reader by
// counting epoch records with flag 0 or 1 using awk (see SampleCorpus below).

TEST(RinexObsReaderTest, UbloxRinex303) {
  SKYGRAPH_REQUIRE_DATA("gnss/hk_tst_ublox_m8t_20190428/COM3_190428_124409.obs");
  const ReadAll r = ReadFile(SharedData("gnss/hk_tst_ublox_m8t_20190428/COM3_190428_124409.obs"));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_DOUBLE_EQ(r.header.version, 3.03);
  EXPECT_EQ(r.header.file_system, 'M');
  EXPECT_EQ(r.header.time_system, "GPS");
  EXPECT_EQ(r.header.obs_types[static_cast<int>(GnssSystem::kBeidou)],
            (std::vector<std::string>{"C2I", "L2I", "D2I", "S2I"}));
  EXPECT_NEAR(r.header.approx_position_ecef_m.x(), -2419215.8865, 1e-6);
  EXPECT_EQ(r.stats.epochs_read, 1760);
  EXPECT_EQ(r.stats.epochs_skipped, 0);
  EXPECT_EQ(r.stats.satellites_read, 26146);  // sum of the epoch satellite counts (awk)
  EXPECT_TRUE(r.stats.messages.empty()) << AllMessages(r.stats);
  ASSERT_EQ(r.epochs.size(), 1760u);

  const ObsEpoch& first = r.epochs.front();
  EXPECT_EQ(first.time.ToString(4), "2019-04-28 12:44:33.9970 GPST");
  EXPECT_NEAR(first.time - Gpst(2019, 4, 28, 12, 44, 33.997), 0.0, 1e-9);
  EXPECT_EQ(first.flag, 0);
  EXPECT_EQ(first.line, 28);
  ASSERT_EQ(first.sats.size(), 8u);
  const SatObservation* g02 = FindSat(first, "G02");
  ASSERT_NE(g02, nullptr);
  EXPECT_EQ(g02->code, "C1C");
  EXPECT_EQ(g02->band, Band::kL1);
  EXPECT_DOUBLE_EQ(g02->pseudorange_m, 21600712.022);
  EXPECT_DOUBLE_EQ(g02->carrier_cycles, 113512506.876);
  EXPECT_EQ(g02->lli, 3);
  EXPECT_DOUBLE_EQ(g02->doppler_hz, 445.146);
  EXPECT_DOUBLE_EQ(g02->cn0_dbhz, 27.0);
  const SatObservation* g19 = FindSat(first, "G19");  // blank carrier with an LLI
  ASSERT_NE(g19, nullptr);
  EXPECT_FALSE(HasValue(g19->carrier_cycles));
  EXPECT_DOUBLE_EQ(g19->doppler_hz, -964.165);
  const SatObservation* c11 = FindSat(first, "C11");
  ASSERT_NE(c11, nullptr);
  EXPECT_EQ(c11->code, "C2I");
  EXPECT_EQ(c11->band, Band::kB1I);
  EXPECT_DOUBLE_EQ(c11->pseudorange_m, 22238239.302);
  EXPECT_DOUBLE_EQ(c11->cn0_dbhz, 20.0);

  int beidou = 0;
  for (const ObsEpoch& e : r.epochs) {
    for (const SatObservation& s : e.sats) {
      if (s.sat.system() != GnssSystem::kBeidou) continue;
      ++beidou;
      EXPECT_EQ(s.code, "C2I");
    }
  }
  EXPECT_EQ(beidou, 14335);
  EXPECT_EQ(r.epochs.back().time.ToString(4), "2019-04-28 13:13:53.0010 GPST");
}

TEST(RinexObsReaderTest, Rinex210HongKongSatref) {
  SKYGRAPH_REQUIRE_DATA("gnss/hk_satref_hkks_20160420/hkks111a.16o");
  const ReadAll r = ReadFile(SharedData("gnss/hk_satref_hkks_20160420/hkks111a.16o"));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_DOUBLE_EQ(r.header.version, 2.10);
  EXPECT_EQ(r.header.obs_types[0], (std::vector<std::string>{"C1", "C2", "C5", "L1", "L2", "L5", "P2"}));
  EXPECT_DOUBLE_EQ(r.header.interval_s, 5.0);
  EXPECT_EQ(r.stats.epochs_read, 720);
  EXPECT_EQ(r.stats.epochs_skipped, 0);
  EXPECT_EQ(r.stats.event_records, 5);  // five flag-4 comment blocks in the data
  ASSERT_FALSE(r.epochs.empty());
  const ObsEpoch& first = r.epochs.front();
  EXPECT_EQ(first.time.ToString(1), "2016-04-20 00:00:00.0 GPST");
  ASSERT_EQ(first.sats.size(), 11u);
  const SatObservation& g10 = first.sats.front();
  EXPECT_EQ(g10.sat.ToString(), "G10");
  EXPECT_EQ(g10.code, "C1C");
  EXPECT_DOUBLE_EQ(g10.pseudorange_m, 21596693.703);
  EXPECT_DOUBLE_EQ(g10.carrier_cycles, 113491417.922);
  EXPECT_FALSE(HasValue(g10.doppler_hz));
  // Second frequency: C2 (L2C) and P2 on band 2, C5; P2 comes first (RTKLIB's L2 order).
  EXPECT_EQ(g10.code2, "C2P");
  EXPECT_EQ(g10.band2, Band::kL2);
  EXPECT_DOUBLE_EQ(g10.pseudorange2_m, 21596701.480);
  EXPECT_FALSE(HasValue(g10.cn0_2_dbhz));
  const SatObservation* g32 = FindSat(first, "G32");
  ASSERT_NE(g32, nullptr);
  EXPECT_DOUBLE_EQ(g32->pseudorange_m, 23087067.352);
}

TEST(RinexObsReaderTest, Rinex210Geonet) {
  SKYGRAPH_REQUIRE_DATA("gnss/geonet_0759_20050402/07590920.05o");
  const ReadAll r = ReadFile(SharedData("gnss/geonet_0759_20050402/07590920.05o"));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_EQ(r.stats.epochs_read, 120);
  EXPECT_EQ(r.stats.epochs_skipped, 0);
  EXPECT_EQ(r.header.marker_name, "0759");
  ASSERT_FALSE(r.epochs.empty());
  const ObsEpoch& first = r.epochs.front();
  EXPECT_EQ(first.time.ToString(1), "2005-04-02 00:00:00.0 GPST");
  ASSERT_EQ(first.sats.size(), 8u);
  // Types L1 C1 L2 P2; blank system letters ("G 3") and two lines per satellite.
  const SatObservation& g03 = first.sats.front();
  EXPECT_EQ(g03.sat.ToString(), "G03");
  EXPECT_EQ(g03.code, "C1C");
  EXPECT_DOUBLE_EQ(g03.pseudorange_m, 24767686.375);
  EXPECT_DOUBLE_EQ(g03.carrier_cycles, 55923622.160);
  EXPECT_FALSE(HasValue(g03.cn0_dbhz));
}

TEST(RinexObsReaderTest, Rinex305MgexGzip) {
  const std::string rel = "gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz";
  SKYGRAPH_REQUIRE_DATA(rel);
  const auto start = std::chrono::steady_clock::now();
  Result<std::unique_ptr<RinexObsReader>> reader = RinexObsReader::Open(SharedData(rel));
  ASSERT_TRUE(reader.ok()) << reader.message();
  ObsEpoch epoch;
  ObsEpoch first;
  std::map<GnssSystem, std::set<std::string>> codes;
  int n = 0;
  while (reader.value()->Next(&epoch)) {
    if (n++ == 0) first = epoch;
    for (const SatObservation& s : epoch.sats) codes[s.sat.system()].insert(s.code);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("ESBC00DNK 3.05 gz (33 MB plain): %d epochs read in %.3f s\n", n, seconds);  // printed, not asserted
  const RinexObsReader& rd = *reader.value();
  const RinexObsStats& stats = rd.stats();
  EXPECT_DOUBLE_EQ(rd.header().version, 3.05);
  EXPECT_EQ(rd.header().marker_name, "ESBC00DNK");
  EXPECT_DOUBLE_EQ(rd.header().interval_s, 30.0);
  EXPECT_NEAR(rd.header().antenna_delta_hen_m.x(), 0.216, 1e-9);
  EXPECT_EQ(rd.header().obs_types[static_cast<int>(GnssSystem::kGalileo)].size(), 20u);
  EXPECT_EQ(rd.header().glonass_channels.size(), 23u);
  EXPECT_EQ(rd.header().glonass_channels.at(2), -4);
  EXPECT_EQ(rd.header().glonass_channels.at(24), 2);
  EXPECT_EQ(stats.epochs_read, 2880);
  EXPECT_EQ(stats.epochs_skipped, 0);
  // Sum of the satellite counts of all epoch records (awk): 130799.
  EXPECT_EQ(stats.satellites_read + stats.satellites_without_code, 130799);
  EXPECT_TRUE(stats.messages.empty()) << AllMessages(stats);
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kGlonass, GnssSystem::kGalileo, GnssSystem::kBeidou,
                         GnssSystem::kQzss, GnssSystem::kSbas}) {
    EXPECT_FALSE(codes[sys].empty()) << SystemName(sys);
  }
  EXPECT_EQ(codes[GnssSystem::kGalileo], (std::set<std::string>{"C1C"}));
  EXPECT_EQ(codes[GnssSystem::kBeidou], (std::set<std::string>{"C2I"}));
  EXPECT_EQ(codes[GnssSystem::kGps], (std::set<std::string>{"C1C"}));

  EXPECT_EQ(first.time.ToString(1), "2020-06-25 00:00:00.0 GPST");
  EXPECT_EQ(first.sats.size(), 42u);  // 43 announced; R19 has no C1C/C1P (only band 2)
  const SatObservation* c05 = FindSat(first, "C05");
  ASSERT_NE(c05, nullptr);
  EXPECT_EQ(c05->band, Band::kB1I);
  EXPECT_DOUBLE_EQ(c05->pseudorange_m, 40715949.461);
  EXPECT_DOUBLE_EQ(c05->carrier_cycles, 212018673.071);
  EXPECT_DOUBLE_EQ(c05->doppler_hz, -2.196);
  EXPECT_DOUBLE_EQ(c05->cn0_dbhz, 34.5);
  const SatObservation* e01 = FindSat(first, "E01");
  ASSERT_NE(e01, nullptr);
  EXPECT_DOUBLE_EQ(e01->pseudorange_m, 27616185.992);
  EXPECT_DOUBLE_EQ(e01->carrier_cycles, 145124050.106);
  EXPECT_DOUBLE_EQ(e01->cn0_dbhz, 37.5);
  const SatObservation* g02 = FindSat(first, "G02");
  ASSERT_NE(g02, nullptr);
  EXPECT_DOUBLE_EQ(g02->pseudorange_m, 25847357.745);
  EXPECT_FALSE(HasValue(g02->carrier_cycles));
  EXPECT_DOUBLE_EQ(g02->cn0_dbhz, 22.0);
  // Second frequencies (default priority): G02 has none; E01 E5a (C5Q);
  // C05 (BeiDou-2 GEO) no B3I in this epoch, so B2I (C7I); C19 (BeiDou-3,
  // no B2I signal) B3I (C6I).
  EXPECT_TRUE(g02->code2.empty());
  EXPECT_FALSE(HasValue(g02->pseudorange2_m));
  EXPECT_EQ(e01->code2, "C5Q");
  EXPECT_EQ(e01->band2, Band::kL5);
  EXPECT_DOUBLE_EQ(e01->pseudorange2_m, 27616184.819);
  EXPECT_DOUBLE_EQ(e01->cn0_2_dbhz, 32.5);
  EXPECT_EQ(c05->code2, "C7I");
  EXPECT_EQ(c05->band2, Band::kB2I);
  EXPECT_DOUBLE_EQ(c05->pseudorange2_m, 40715946.882);
  EXPECT_DOUBLE_EQ(c05->cn0_2_dbhz, 38.0);
  const SatObservation* c19 = FindSat(first, "C19");
  ASSERT_NE(c19, nullptr);
  EXPECT_EQ(c19->code2, "C6I");
  EXPECT_EQ(c19->band2, Band::kB3I);
  EXPECT_DOUBLE_EQ(c19->pseudorange2_m, 23804746.558);

  // RTKLIB 2.4.3's second frequencies: E5b for Galileo, B2I for BeiDou
  // (which the BeiDou-3 satellites do not transmit).
  ObsCodePriority rtklib;
  rtklib.second = ObsCodePriority::Rtklib243SecondCodes();
  auto again = RinexObsReader::Open(SharedData(rel), rtklib);
  ASSERT_TRUE(again.ok()) << again.message();
  ASSERT_TRUE(again.value()->Next(&epoch));
  const SatObservation* e01b = FindSat(epoch, "E01");
  ASSERT_NE(e01b, nullptr);
  EXPECT_EQ(e01b->code2, "C7Q");
  EXPECT_EQ(e01b->band2, Band::kE5b);
  EXPECT_DOUBLE_EQ(e01b->pseudorange2_m, 27616184.997);
  EXPECT_DOUBLE_EQ(e01b->cn0_2_dbhz, 40.75);
  const SatObservation* c05b = FindSat(epoch, "C05");
  const SatObservation* c19b = FindSat(epoch, "C19");
  ASSERT_TRUE(c05b != nullptr && c19b != nullptr);
  EXPECT_EQ(c05b->code2, "C7I");
  EXPECT_TRUE(c19b->code2.empty());
}

// ---------------------------------------------------------------------------
// Code selection on synthetic files.

TEST(RinexObsReaderTest, Rinex302BeidouB1IWrittenAsC1IIsMappedToC2I) {
  // No RINEX 3.02 file with BeiDou C1I is among the shared samples (grep for
  // "C1I" finds none), so the file is written here.
  TempDir dir;
  auto make = [](const char* version) {
    std::string s = Version(version, 'M');
    s += H("C    4 C1I L1I D1I S1I", "SYS / # / OBS TYPES");
    s += FirstObs(2016, "GPS");
    s += H("", "END OF HEADER");
    s += Epoch3(2016, 1, 1, 0, 0, 0.0, 0, 1);
    s += "C06" + F(36000000.25) + F(187000000.5, '1') + F(-12.5) + F(41.0) + "\n";
    return s;
  };
  const ReadAll r302 = ReadFile(dir.Write("bds302.rnx", make("3.02")));
  ASSERT_TRUE(r302.opened) << r302.open_error;
  ASSERT_EQ(r302.epochs.size(), 1u);
  ASSERT_EQ(r302.epochs[0].sats.size(), 1u);
  const SatObservation& c06 = r302.epochs[0].sats[0];
  EXPECT_EQ(c06.code, "C2I");
  EXPECT_EQ(c06.band, Band::kB1I);
  EXPECT_DOUBLE_EQ(c06.pseudorange_m, 36000000.25);
  EXPECT_DOUBLE_EQ(c06.carrier_cycles, 187000000.5);
  EXPECT_EQ(c06.lli, 1);
  EXPECT_DOUBLE_EQ(c06.doppler_hz, -12.5);
  EXPECT_DOUBLE_EQ(c06.cn0_dbhz, 41.0);
  // The header keeps the codes as written.
  EXPECT_EQ(r302.header.obs_types[static_cast<int>(GnssSystem::kBeidou)][0], "C1I");

  // In 3.03+ band 1 is B1C, and C1I is none of the B1I priority codes.
  const ReadAll r303 = ReadFile(dir.Write("bds303.rnx", make("3.03")));
  ASSERT_TRUE(r303.opened) << r303.open_error;
  ASSERT_EQ(r303.epochs.size(), 1u);
  EXPECT_TRUE(r303.epochs[0].sats.empty());
  EXPECT_EQ(r303.stats.satellites_without_code, 1);
}

TEST(RinexObsReaderTest, Rinex400Observations) {
  // No RINEX 4.00 observation file is among the shared samples (only 4.00
  // navigation files), so the file is written here.
  TempDir dir;
  std::string s = Version("4.00", 'M');
  s += H("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
  s += H("C    8 C1P L1P D1P S1P C2I L2I D2I S2I", "SYS / # / OBS TYPES");
  s += H("E    4 C1X L1X D1X S1X", "SYS / # / OBS TYPES");
  s += FirstObs(2023, "GPS");
  s += H("", "END OF HEADER");
  s += Epoch3(2023, 3, 12, 10, 0, 0.0, 0, 3);
  s += "G07" + F(21000000.125) + F(110355000.5) + F(-1500.0) + F(47.0) + "\n";
  s += "C19" + F(22000000.5) + F(115000000.5) + F(10.0) + F(44.0) + F(22000001.0) + F(114563000.25) +
       F(11.0) + F(43.0) + "\n";
  s += "E11" + F(23000000.75) + F(120000000.0) + F(20.0) + F(40.0) + "\n";
  const ReadAll r = ReadFile(dir.Write("v4.rnx", s));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_DOUBLE_EQ(r.header.version, 4.00);
  ASSERT_EQ(r.epochs.size(), 1u);
  ASSERT_EQ(r.epochs[0].sats.size(), 3u);
  EXPECT_EQ(r.epochs[0].sats[0].code, "C1C");
  // B1I (C2I) is chosen over B1C (C1P) by the default BeiDou priority.
  EXPECT_EQ(r.epochs[0].sats[1].code, "C2I");
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[1].pseudorange_m, 22000001.0);
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[1].carrier_cycles, 114563000.25);
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[1].cn0_dbhz, 43.0);
  EXPECT_EQ(r.epochs[0].sats[2].code, "C1X");
  EXPECT_EQ(r.epochs[0].sats[2].band, Band::kL1);
}

TEST(RinexObsReaderTest, Rinex2PriorityMappingAndContinuationLines) {
  TempDir dir;
  // 7 types (two lines per satellite), 14 satellites (a continuation line of
  // the satellite list), C1 and P1 both present.
  std::string s = Version("2.11", 'M');
  s += H("     7    P1    L1    C1    D1    S1    P2    L2", "# / TYPES OF OBSERV");
  s += FirstObs(1999, "GPS");
  s += H(" 23 R01  1 R02 -4 R03  5 R04  6 R05  1 R06 -4 R07  5 R08  6", "GLONASS SLOT / FRQ #");
  s += H("    R09 -2 R10 -7 R11  0 R12 -1 R13 -2 R14 -7 R15  0 R16 -1", "GLONASS SLOT / FRQ #");
  s += H("", "END OF HEADER");
  std::vector<std::string> sats;
  for (int prn = 1; prn <= 10; ++prn)
    sats.push_back("G" + std::string(prn < 10 ? " " : "") + std::to_string(prn));
  sats.insert(sats.end(), {"R02", "R09", "E11", " 12"});
  s += Epoch2(99, 12, 31, 23, 59, 30.0, 0, sats);
  for (int k = 0; k < 14; ++k) {
    const double c1 = (k == 3) ? kMissing : 20000000.0 + k;  // G04: only P1
    const double p1 = 20000000.5 + k;
    s += Obs2({p1, 100000000.0 + k, c1, -100.0 - k, 40.0 + k, p1 + 3.0, 80000000.0 + k});
  }
  const ReadAll r = ReadFile(dir.Write("v2.99o", s));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_EQ(r.header.glonass_channels.size(), 16u);
  EXPECT_EQ(r.header.glonass_channels.at(2), -4);
  EXPECT_EQ(r.header.glonass_channels.at(10), -7);
  ASSERT_EQ(r.epochs.size(), 1u) << AllMessages(r.stats);
  const ObsEpoch& e = r.epochs[0];
  EXPECT_EQ(e.time.ToString(1), "1999-12-31 23:59:30.0 GPST");  // 2-digit year 99 -> 1999
  ASSERT_EQ(e.sats.size(), 14u);
  EXPECT_EQ(e.sats[0].code, "C1C");  // C1 wins over P1
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 20000000.0);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 100000000.0);
  EXPECT_DOUBLE_EQ(e.sats[0].doppler_hz, -100.0);
  EXPECT_DOUBLE_EQ(e.sats[0].cn0_dbhz, 40.0);
  EXPECT_EQ(e.sats[3].code, "C1P");  // C1 blank: P1
  EXPECT_DOUBLE_EQ(e.sats[3].pseudorange_m, 20000003.5);
  EXPECT_DOUBLE_EQ(e.sats[3].carrier_cycles, 100000003.0);  // L1 goes with band 1
  EXPECT_EQ(e.sats[10].sat.ToString(), "R02");
  EXPECT_EQ(e.sats[10].code, "C1C");
  EXPECT_EQ(e.sats[10].band, Band::kG1);
  EXPECT_EQ(e.sats[12].sat.ToString(), "E11");
  EXPECT_EQ(e.sats[12].code, "C1X");
  EXPECT_EQ(e.sats[13].sat.ToString(), "G12");  // blank letter in a mixed file: GPS
  EXPECT_DOUBLE_EQ(e.sats[13].pseudorange_m, 20000013.0);
  EXPECT_DOUBLE_EQ(e.sats[13].cn0_dbhz, 53.0);
}

TEST(RinexObsReaderTest, Rinex3AttributeFallbackAndCustomPriority) {
  TempDir dir;
  std::string s = Version("3.04", 'G');
  s += H("G    6 C1C C1W L1W D1X S1W C2W", "SYS / # / OBS TYPES");
  s += FirstObs(2021, "GPS");
  s += H("", "END OF HEADER");
  s += Epoch3(2021, 6, 1, 0, 0, 0.0, 0, 2);
  s += "G01" + F(21000000.0) + F(21000001.0) + F(110000000.0) + F(-5.0) + F(44.0) + F(21000002.0) + "\n";
  s += "G02" + F(0.0) + F(22000001.0) + F(115000000.0) + F(-6.0) + F(45.0) + "\n";  // C1C zero
  const std::string path = dir.Write("fallback.rnx", s);
  {
    const ReadAll r = ReadFile(path);
    ASSERT_EQ(r.epochs.size(), 1u) << r.open_error << AllMessages(r.stats);
    ASSERT_EQ(r.epochs[0].sats.size(), 2u);
    // No L1C/D1C/S1C: the carrier, Doppler and C/N0 of band 1 are taken.
    EXPECT_EQ(r.epochs[0].sats[0].code, "C1C");
    EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].carrier_cycles, 110000000.0);
    EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].doppler_hz, -5.0);
    EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].cn0_dbhz, 44.0);
    EXPECT_EQ(r.epochs[0].sats[1].code, "C1W");  // zero C1C means missing
    EXPECT_DOUBLE_EQ(r.epochs[0].sats[1].pseudorange_m, 22000001.0);
    // The second frequency: C2W for G01 (no S2 type: no C/N0), none for G02 (field absent).
    EXPECT_EQ(r.epochs[0].sats[0].code2, "C2W");
    EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].pseudorange2_m, 21000002.0);
    EXPECT_FALSE(HasValue(r.epochs[0].sats[0].cn0_2_dbhz));
    EXPECT_TRUE(r.epochs[0].sats[1].code2.empty());
  }
  {
    ObsCodePriority priority;
    priority.codes[static_cast<int>(GnssSystem::kGps)] = {"C2W"};
    const ReadAll r = ReadFile(path, priority);
    ASSERT_EQ(r.epochs.size(), 1u);
    ASSERT_EQ(r.epochs[0].sats.size(), 1u);
    EXPECT_EQ(r.epochs[0].sats[0].code, "C2W");
    EXPECT_EQ(r.epochs[0].sats[0].band, Band::kL2);
    EXPECT_FALSE(HasValue(r.epochs[0].sats[0].carrier_cycles));  // no L2 in the file
    EXPECT_TRUE(r.epochs[0].sats[0].code2.empty());  // the second code must be on another band
    EXPECT_EQ(r.stats.satellites_without_code, 1);
  }
}

TEST(RinexObsReaderTest, GarbledSecondFrequencyCodeSkipsTheEpochWithItsLine) {
  TempDir dir;
  std::string s = Version("3.04", 'G');
  s += H("G    4 C1C S1C C5Q S5Q", "SYS / # / OBS TYPES");
  s += FirstObs(2021, "GPS");
  s += H("", "END OF HEADER");
  s += Epoch3(2021, 6, 1, 0, 0, 0.0, 0, 1);                                    // line 5
  s += "G01" + F(21000000.0) + F(44.0) + F(21000003.5) + F(41.0) + "\n";
  s += Epoch3(2021, 6, 1, 0, 0, 1.0, 0, 1);                                    // line 7
  s += "G01" + F(21000000.0) + F(44.0) + "  2100000x.500  " + F(41.0) + "\n";  // line 8
  const std::string path = dir.Write("second.rnx", s);
  const ReadAll r = ReadFile(path);
  ASSERT_EQ(r.epochs.size(), 1u) << r.open_error << AllMessages(r.stats);
  EXPECT_EQ(r.epochs[0].sats[0].code2, "C5Q");
  EXPECT_EQ(r.epochs[0].sats[0].band2, Band::kL5);
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].pseudorange2_m, 21000003.5);
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].cn0_2_dbhz, 41.0);
  EXPECT_EQ(r.stats.epochs_skipped, 1);
  ASSERT_EQ(r.stats.messages.size(), 1u);
  EXPECT_EQ(r.stats.messages[0].rfind(path + ":8: satellite G01: observation 3 is not a number", 0), 0u)
      << r.stats.messages[0];
}

TEST(RinexObsReaderTest, TimeSystemsAreConvertedToGpst) {
  TempDir dir;
  const GpsTime t = Gpst(2020, 1, 1, 0, 0, 0.0);
  const std::vector<std::pair<const char*, double>> cases = {
      {"GPS", 0.0}, {"GAL", 0.0}, {"BDT", 14.0}, {"UTC", 18.0}, {"GLO", 18.0}};
  for (const auto& [name, offset_s] : cases) {
    std::string s = Version("3.04", 'M');
    s += H("G    1 C1C", "SYS / # / OBS TYPES");
    s += FirstObs(2020, name);
    s += H("", "END OF HEADER");
    s += Epoch3(2020, 1, 1, 0, 0, 0.0, 0, 1);
    s += "G01" + F(21000000.0) + "\n";
    const ReadAll r = ReadFile(dir.Write(std::string("ts_") + name + ".rnx", s));
    ASSERT_EQ(r.epochs.size(), 1u) << name << r.open_error;
    EXPECT_EQ(r.header.time_system, name);
    EXPECT_NEAR(r.epochs[0].time - t, offset_s, 1e-9) << name;
  }
  // Unknown time system: a header error naming the line.
  std::string s = Version("3.04", 'M');
  s += H("G    1 C1C", "SYS / # / OBS TYPES");
  s += FirstObs(2020, "XYZ");
  s += H("", "END OF HEADER");
  const std::string path = dir.Write("ts_bad.rnx", s);
  const ReadAll r = ReadFile(path);
  EXPECT_FALSE(r.opened);
  EXPECT_NE(r.open_error.find(path + ":4: unknown time system 'XYZ'"), std::string::npos) << r.open_error;
}

TEST(RinexObsReaderTest, DefaultTimeSystemOfSingleSystemFiles) {
  SKYGRAPH_REQUIRE_DATA("gnss/rinex_parser_samples/georinex/default_time_system2.10o");
  const ReadAll glo = ReadFile(SharedData("gnss/rinex_parser_samples/georinex/default_time_system2.10o"));
  ASSERT_TRUE(glo.opened) << glo.open_error;
  EXPECT_EQ(glo.header.time_system, "GLO");  // "R (GLONASS)" file, blank time system
  ASSERT_EQ(glo.epochs.size(), 1u);
  EXPECT_NEAR(glo.epochs[0].time - Gpst(2010, 3, 5, 0, 0, 30.0), 15.0, 1e-9);  // UTC + 15 s in 2010
  const ReadAll gal = ReadFile(SharedData("gnss/rinex_parser_samples/georinex/default_time_system3.10o"));
  ASSERT_TRUE(gal.opened) << gal.open_error;
  EXPECT_EQ(gal.header.time_system, "GAL");
  ASSERT_EQ(gal.epochs.size(), 1u);
  EXPECT_NEAR(gal.epochs[0].time - Gpst(2010, 3, 5, 0, 0, 30.0), 0.0, 1e-9);
}

TEST(RinexObsReaderTest, EventsPowerFailureClockAndScaleFactor) {
  TempDir dir;
  std::string s = Version("3.04", 'G');
  s += H("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
  s += H("G 0010   1 S1C", "SYS / SCALE FACTOR");
  s += FirstObs(2020, "GPS");
  s += H("", "END OF HEADER");
  s += "> 2020 01 01 00 00  0.0000000  0  1      -0.000123456789\n";
  s += "G01" + F(21000000.0) + F(110000000.0) + F(-5.0) + F(445.0) + "\n";
  s += Epoch3(2020, 1, 1, 0, 0, 30.0, 4, 2);  // header records inside the data
  s += H("A COMMENT", "COMMENT");
  s += H("G    2 C1C S1C", "SYS / # / OBS TYPES");
  s += Epoch3(2020, 1, 1, 0, 1, 0.0, 1, 1);  // power failure
  s += "G01" + F(21000010.0) + F(42.0) + "\n";
  s += ">" + std::string(30, ' ') + "3  1\n";  // event with a blank time
  s += H("NEW SITE", "MARKER NAME");
  s += Epoch3(2020, 1, 1, 0, 1, 30.0, 6, 1);  // cycle slip record
  s += "G01" + F(21000020.0) + F(43.0) + "\n";
  s += Epoch3(2020, 1, 1, 0, 2, 0.0, 0, 1);
  s += "G01" + F(21000030.0) + F(44.0) + "\n";
  const ReadAll r = ReadFile(dir.Write("events.rnx", s));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_EQ(r.stats.epochs_read, 3) << AllMessages(r.stats);
  EXPECT_EQ(r.stats.epochs_skipped, 0);
  EXPECT_EQ(r.stats.event_records, 3);
  EXPECT_EQ(r.stats.power_failure_epochs, 1);
  ASSERT_EQ(r.epochs.size(), 3u);
  EXPECT_DOUBLE_EQ(r.epochs[0].receiver_clock_offset_s, -0.000123456789);
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].cn0_dbhz, 44.5);  // 445 / scale factor 10
  EXPECT_EQ(r.epochs[1].flag, 1);
  EXPECT_EQ(r.header.obs_types[0], (std::vector<std::string>{"C1C", "S1C"}));  // taken over
  ASSERT_EQ(r.epochs[1].sats.size(), 1u);
  EXPECT_DOUBLE_EQ(r.epochs[1].sats[0].pseudorange_m, 21000010.0);
  EXPECT_DOUBLE_EQ(r.epochs[1].sats[0].cn0_dbhz, 42.0);
  EXPECT_DOUBLE_EQ(r.epochs[2].sats[0].pseudorange_m, 21000030.0);
  EXPECT_NEAR(r.epochs[2].time - Gpst(2020, 1, 1, 0, 2, 0.0), 0.0, 1e-9);
}

TEST(RinexObsReaderTest, Rinex2HeaderRecordsInsideTheDataChangeTheTypes) {
  TempDir dir;
  std::string s = Version("2.11", 'G');
  s += H("     2    C1    L1", "# / TYPES OF OBSERV");
  s += FirstObs(2010, "GPS");
  s += H("", "END OF HEADER");
  s += Epoch2(10, 3, 5, 0, 0, 0.0, 0, {"G01"});
  s += Obs2({21000000.0, 110000000.0});
  s += "                            4  1\n";
  s += H("     3    L1    S1    C1", "# / TYPES OF OBSERV");
  s += Epoch2(10, 3, 5, 0, 0, 30.0, 1, {"G01", "G02"});
  s += Obs2({110000001.0, 45.0, 21000001.0});
  s += Obs2({120000001.0, 46.0, 22000001.0});
  const ReadAll r = ReadFile(dir.Write("types.10o", s));
  ASSERT_TRUE(r.opened) << r.open_error;
  ASSERT_EQ(r.epochs.size(), 2u) << AllMessages(r.stats);
  EXPECT_EQ(r.stats.event_records, 1);
  EXPECT_EQ(r.stats.power_failure_epochs, 1);
  EXPECT_DOUBLE_EQ(r.epochs[0].sats[0].pseudorange_m, 21000000.0);
  ASSERT_EQ(r.epochs[1].sats.size(), 2u);
  EXPECT_DOUBLE_EQ(r.epochs[1].sats[1].pseudorange_m, 22000001.0);
  EXPECT_DOUBLE_EQ(r.epochs[1].sats[1].carrier_cycles, 120000001.0);
  EXPECT_DOUBLE_EQ(r.epochs[1].sats[1].cn0_dbhz, 46.0);
}

// ---------------------------------------------------------------------------
// Robustness: the shared sample corpus and synthetic broken files.

// Epoch counts of good sample files, counted independently of this reader:
//   RINEX 3: awk '/^>/ && substr($0,32,1) ~ /[01]/' FILE | wc -l
//   RINEX 2: awk '/END OF HEADER/{h=1;next} h && substr($0,1,1)==" " &&
//                 substr($0,19,1)=="." && substr($0,29,1) ~ /[01]/' FILE | wc -l
// (epoch records with flag 0 or 1; zcat first for .gz).
const std::map<std::string, int>& KnownEpochCounts() {
  static const auto* counts = new std::map<std::string, int>{
      {"georinex/14601736.18o", 3},
      {"georinex/CEDA00USA_R_20182100000_23H_15S_MO.rnx.gz", 4675},
      {"georinex/default_time_system2.10o", 1},
      {"georinex/default_time_system3.10o", 1},
      {"georinex/demo.10o", 2},
      {"georinex/demo3.10o", 2},
      {"georinex/minimal2.10o", 1},
      {"georinex/minimal3.10o", 1},
      {"georinex/rinex2onesat.10o", 2},
      {"georust_v2/AJAC3550.21O", 2},
      {"georust_v2/KOSG0010.95O", 3},
      {"georust_v2/aopr0010.17o", 3},
      {"georust_v2/barq071q.19o", 1},
      {"georust_v2/delf0010.21o", 105},
      {"georust_v2/npaz3550.21o", 129},
      {"georust_v2/wsra0010.21o", 17},
      {"georust_v2/zegv0010.21o", 19},
      {"georust_v3/ACOR00ESP_R_20213550000_01D_30S_MO.rnx", 25},
      {"georust_v3/ALAC00ESP_R_20220090000_01D_30S_MO.rnx", 3},
      {"georust_v3/DUTH0630.22O", 3},
      {"georust_v3/GEOP092I.24o.gz", 599},
      {"georust_v3/LARM0010.22O", 4},
      {"georust_v3/LARM0630.22O", 6},
      {"georust_v3/NOA10630.22O", 4},
      {"georust_v3/VLNS0010.22O", 3},
      {"georust_v3/VLNS0630.22O", 2},
      {"georust_v3/flrs0010.12o", 69},
      {"georust_v3/gps.23O.gz", 216},
      {"georust_v3/pdel0010.21o", 67},
      {"gnss_lib_py/TWTF00TWN_R_20232490000_01D_30S_MO_excerpt.rnx", 5},
      {"gnss_lib_py/pixel6.23o", 48},
      {"gnss_lib_py/rinex_obs_mixed_types.20o", 5},
      {"gnss_lib_py/rinex_obs_single_type_only.22o", 3},
      {"gnss_lib_py/z_tracking.rnx", 2},
  };
  return *counts;
}

TEST(RinexObsReaderTest, SampleCorpusOpensOrReadsWithoutCrashing) {
  SKYGRAPH_REQUIRE_DATA("gnss/rinex_parser_samples");
  const std::filesystem::path root = SharedData("gnss/rinex_parser_samples");
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  EXPECT_EQ(files.size(), 133u);
  int opened = 0;
  int checked_counts = 0;
  for (const std::string& path : files) {
    const std::string name = std::filesystem::path(path).filename().string();
    const std::string rel = std::filesystem::relative(path, root).string();
    const ReadAll r = ReadFile(path, {}, /*keep=*/false);
    if (!r.opened) {
      // "path:line: what was expected"
      EXPECT_NE(r.open_error.find(name), std::string::npos) << r.open_error;
      EXPECT_TRUE(NamesFileAndLine(r.open_error, name)) << r.open_error;
      continue;
    }
    ++opened;
    for (const std::string& m : r.stats.messages) {
      EXPECT_TRUE(NamesFileAndLine(m, name)) << m;
    }
    const auto it = KnownEpochCounts().find(rel);
    if (it != KnownEpochCounts().end()) {
      ++checked_counts;
      EXPECT_EQ(r.stats.epochs_read, it->second) << rel;
      EXPECT_EQ(r.stats.epochs_skipped, 0) << rel << "\n" << AllMessages(r.stats);
    }
  }
  EXPECT_EQ(checked_counts, static_cast<int>(KnownEpochCounts().size()));
  // Observation files not compressed in an unsupported way (.Z, .zip, .bz2,
  // Hatanaka) and with a readable header: all but wrong_obs2_count.10o.
  EXPECT_EQ(opened, 41);
}

TEST(RinexObsReaderTest, BrokenSamplesGiveFileLineMessages) {
  SKYGRAPH_REQUIRE_DATA("gnss/rinex_parser_samples/georinex/badtime.10o");
  const std::string dir = SharedData("gnss/rinex_parser_samples/");
  {  // Seconds written as " 0 .0000000" in the first epoch; the second is fine.
    const ReadAll r = ReadFile(dir + "georinex/badtime.10o");
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 1);
    EXPECT_EQ(r.stats.epochs_skipped, 1);
    EXPECT_TRUE(AnyMessageContains(r.stats, "badtime.10o:5: bad epoch time")) << AllMessages(r.stats);
  }
  {  // "> 23 29" between two good epochs.
    const ReadAll r = ReadFile(dir + "georinex/junk_time_obs3.10o");
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 2);
    EXPECT_EQ(r.stats.epochs_skipped, 1);
    EXPECT_TRUE(AnyMessageContains(r.stats, "junk_time_obs3.10o:10: bad epoch time")) << AllMessages(r.stats);
  }
  {  // "# / TYPES OF OBSERV" announces 6 types and lists 7.
    const ReadAll r = ReadFile(dir + "georinex/wrong_obs2_count.10o");
    EXPECT_FALSE(r.opened);
    EXPECT_NE(r.open_error.find("wrong_obs2_count.10o:2: # / TYPES OF OBSERV announces 6 types"),
              std::string::npos)
        << r.open_error;
  }
  for (const char* blank : {"blank.10o", "blank1st.10o", "blank3.10o", "blank3_1st.10o"}) {
    const ReadAll r = ReadFile(dir + "georinex/" + blank);
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 0) << blank;
    EXPECT_EQ(r.stats.epochs_skipped, 0) << blank;
  }
  {  // The file ends inside the sixth epoch (announces 20 satellites).
    const ReadAll r = ReadFile(dir + "georust_v2/rovn0010.21o");
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 5);
    EXPECT_EQ(r.stats.epochs_skipped, 1);
    EXPECT_TRUE(AnyMessageContains(r.stats, "rovn0010.21o:512: epoch announces 20 satellites, found 19"))
        << AllMessages(r.stats);
  }
  {
    const ReadAll r = ReadFile(dir + "georinex/york0440.15d");
    EXPECT_EQ(r.open_error,
              dir + "georinex/york0440.15d:1: Hatanaka-compressed: decompress with crx2rnx first");
  }
  {
    const ReadAll r = ReadFile(dir + "georust_hatanaka_pairs/ACOR00ESP_R_20213550000_01D_30S_MO.crx");
    EXPECT_NE(r.open_error.find("MO.crx:1: Hatanaka-compressed"), std::string::npos) << r.open_error;
  }
  {
    const ReadAll r = ReadFile(dir + "georinex/brdc2800.15n");
    EXPECT_NE(r.open_error.find("brdc2800.15n:1: not an observation file"), std::string::npos)
        << r.open_error;
  }
  {
    const ReadAll r = ReadFile(dir + "georinex/igs19362.sp3c");
    EXPECT_NE(r.open_error.find("igs19362.sp3c:2: expected the header record 'RINEX VERSION / TYPE'"),
              std::string::npos)
        << r.open_error;
  }
  {
    const ReadAll r = ReadFile(dir + "georinex/blank.sp3");
    EXPECT_NE(r.open_error.find("blank.sp3:1: empty file"), std::string::npos) << r.open_error;
  }
  {
    const ReadAll r = ReadFile(dir + "georinex/ac660270.18o.Z");
    EXPECT_NE(r.open_error.find("ac660270.18o.Z:1: Unix compress"), std::string::npos) << r.open_error;
  }
}

TEST(RinexObsReaderTest, SyntheticTruncatedFiles) {
  TempDir dir;
  const std::string full = SmallRinex3();
  {  // Cut inside the satellite lines of the last epoch (line 11 is its record).
    const size_t cut = full.rfind("G02");
    const std::string path = dir.Write("cut3.rnx", full.substr(0, cut));
    const ReadAll r = ReadFile(path);
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 2);
    EXPECT_EQ(r.stats.epochs_skipped, 1);
    EXPECT_TRUE(AnyMessageContains(r.stats, path + ":11: epoch announces 2 satellites, found 1"))
        << AllMessages(r.stats);
  }
  {  // Cut inside the epoch record itself.
    const size_t cut = full.rfind("> 2020");
    const std::string path = dir.Write("cut3b.rnx", full.substr(0, cut + 12));
    const ReadAll r = ReadFile(path);
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 2);
    EXPECT_EQ(r.stats.epochs_skipped, 1);
    EXPECT_TRUE(AnyMessageContains(r.stats, path + ":11: bad epoch time")) << AllMessages(r.stats);
  }
  {  // Cut inside the header.
    const std::string path = dir.Write("cut_header.rnx", full.substr(0, full.find("END OF HEADER") - 30));
    const ReadAll r = ReadFile(path);
    EXPECT_FALSE(r.opened);
    EXPECT_NE(r.open_error.find(path + ":4: missing END OF HEADER"), std::string::npos) << r.open_error;
  }
  {  // RINEX 2 cut inside the second line of a satellite.
    std::string s = Version("2.11", 'G');
    s += H("     7    C1    L1    D1    S1    P2    L2    S2", "# / TYPES OF OBSERV");
    s += FirstObs(2010, "GPS");
    s += H("", "END OF HEADER");
    s += Epoch2(10, 3, 5, 0, 0, 0.0, 0, {"G01", "G02"});
    s += Obs2({21000000.0, 110000000.0, -5.0, 45.0, 21000003.0, 86000000.0, 40.0});
    s += Obs2({22000000.0, 120000000.0, -6.0, 46.0, 22000003.0, 96000000.0, 41.0});
    // Drop the last line: the second line of G02.
    const std::string path = dir.Write("cut.10o", s.substr(0, s.rfind('\n', s.size() - 2) + 1));
    const ReadAll r = ReadFile(path);
    ASSERT_TRUE(r.opened) << r.open_error;
    EXPECT_EQ(r.stats.epochs_read, 0);
    EXPECT_EQ(r.stats.epochs_skipped, 1);
    EXPECT_TRUE(AnyMessageContains(r.stats, path + ":5: epoch announces 2 satellites, found 1"))
        << AllMessages(r.stats);
  }
}

TEST(RinexObsReaderTest, SyntheticTruncatedGzipStream) {
  const std::string rel = "gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz";
  SKYGRAPH_REQUIRE_DATA(rel);
  TempDir dir;
  std::ifstream in(SharedData(rel), std::ios::binary);
  std::string head(300000, '\0');
  in.read(&head[0], static_cast<std::streamsize>(head.size()));
  const std::string path = dir.Write("cut.rnx.gz", head);
  const ReadAll r = ReadFile(path, {}, /*keep=*/false);
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_GT(r.stats.epochs_read, 10);
  EXPECT_LT(r.stats.epochs_read, 2880);
  ASSERT_FALSE(r.stats.messages.empty());
  for (const std::string& m : r.stats.messages) EXPECT_EQ(m.find(path + ":"), 0u) << m;
}

TEST(RinexObsReaderTest, SyntheticGarbledRinex3) {
  TempDir dir;
  std::string s = Version("3.04", 'G');
  s += H("G    4 C1C L1C D1C S1C", "SYS / # / OBS TYPES");
  s += FirstObs(2020, "GPS");
  s += H("", "END OF HEADER");
  int line = 4;
  std::map<std::string, int> at;  // what -> line number of the expected message
  auto add = [&](const std::string& text, const std::string& mark = "") {
    s += text;
    line += static_cast<int>(std::count(text.begin(), text.end(), '\n'));
    if (!mark.empty()) at[mark] = line;
  };
  const std::string g01 = "G01" + F(21000000.0) + F(110000000.0) + F(-5.0) + F(45.0) + "\n";
  const std::string g02 = "G02" + F(22000000.0) + F(120000000.0) + F(-6.0) + F(46.0) + "\n";
  add("THIS IS NOT A RINEX LINE\n", "expected an epoch record");
  add("G03 garbage garbage\n");
  add(Epoch3(2020, 1, 1, 0, 0, 0.0, 0, 2) + g01 + g02);  // good
  add(Epoch3(2020, 1, 1, 0, 0, 30.0, 0, 3), "announces 3 satellites, found 2");
  add(g01 + g02);
  add(Epoch3(2020, 1, 1, 0, 1, 0.0, 0, 1) + g01);  // good
  add(Epoch3(2020, 1, 1, 0, 1, 30.0, 0, 1), "announces 1 satellites, found more");
  add(g01 + g02);
  add(Epoch3(2020, 13, 1, 0, 2, 0.0, 0, 1), "bad epoch time");
  add(g01);
  add(Epoch3(2020, 1, 1, 0, 2, 30.0, 0, 2) + g01);
  add("G02  2200000x.000  120000000.000\n", "satellite G02: observation 1 is not a number");
  add(Epoch3(2020, 1, 1, 0, 3, 0.0, 0, 1) + g02);  // good
  add(Epoch3(2020, 1, 1, 0, 3, 30.0, 0, 1));
  add("G?1  21000000.000\n", "expected a satellite record");
  add(std::string("\x01\x02\xff\xfe binary \x7f junk\n"));  // swallowed while resynchronising
  add(Epoch3(2020, 1, 1, 0, 4, 0.0, 9, 1), "epoch flag");
  add(g01);
  add(Epoch3(2020, 1, 1, 0, 4, 30.0, 0, 2) + g01 + g02);  // good
  add(Epoch3(2020, 1, 1, 0, 5, 0.0, 0, 3), "found 2 before the end of the file");
  add(g01 + g02);
  const std::string path = dir.Write("garbled.rnx", s);
  const ReadAll r = ReadFile(path);
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_EQ(r.stats.epochs_read, 4) << AllMessages(r.stats);
  EXPECT_EQ(r.stats.epochs_skipped, 8) << AllMessages(r.stats);
  ASSERT_EQ(r.epochs.size(), 4u);
  EXPECT_NEAR(r.epochs[3].time - Gpst(2020, 1, 1, 0, 4, 30.0), 0.0, 1e-9);
  EXPECT_EQ(r.epochs[3].sats.size(), 2u);
  for (const auto& [what, line_number] : at) {
    const std::string where = path + ":" + std::to_string(line_number) + ": ";
    bool found = false;
    for (const std::string& m : r.stats.messages) {
      found = found || (m.find(where) == 0 && m.find(what) != std::string::npos);
    }
    EXPECT_TRUE(found) << "expected '" << where << "..." << what << "' in\n" << AllMessages(r.stats);
  }
}

TEST(RinexObsReaderTest, SyntheticGarbledRinex2) {
  TempDir dir;
  std::string s = Version("2.11", 'G');
  s += H("     2    C1    L1", "# / TYPES OF OBSERV");
  s += FirstObs(2010, "GPS");
  s += H("", "END OF HEADER");
  std::vector<std::string> sats14;
  for (int prn = 1; prn <= 14; ++prn)
    sats14.push_back(prn < 10 ? "G0" + std::to_string(prn) : "G" + std::to_string(prn));
  s += Epoch2(10, 3, 5, 0, 0, 0.0, 0, sats14);  // line 5-6: announces 14, 12 follow
  for (int k = 0; k < 12; ++k) s += Obs2({21000000.0 + k, 110000000.0 + k});
  s += Epoch2(10, 3, 5, 0, 0, 30.0, 0, {"G01", "G02"});  // line 19: good
  s += Obs2({21000000.0, 110000000.0});
  s += Obs2({22000000.0, 120000000.0});
  s += Epoch2(10, 3, 5, 0, 1, 0.0, 0, {"G01"});  // line 22: one announced, two follow
  s += Obs2({21000000.0, 110000000.0});
  s += Obs2({22000000.0, 120000000.0});
  s += Epoch2(10, 3, 5, 0, 1, 30.0, 0, {"G01"});  // line 25: non-numeric field
  s += "  2100000#.000  110000000.000\n";
  s += Epoch2(10, 3, 5, 0, 1, 45.0, 0, {"G01"});  // line 27: bad field on line 1 of 1
  s += "  21000000.000  1100000-0.000\n";
  s += Epoch2(10, 3, 5, 0, 2, 0.0, 0, {"G01"});  // line 29: good
  s += Obs2({21000000.0, 110000000.0});
  const std::string path = dir.Write("garbled.10o", s);
  const ReadAll r = ReadFile(path);
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_EQ(r.stats.epochs_read, 2) << AllMessages(r.stats);
  EXPECT_EQ(r.stats.epochs_skipped, 4) << AllMessages(r.stats);
  EXPECT_TRUE(AnyMessageContains(r.stats, path + ":5: epoch announces 14 satellites, found 12"))
      << AllMessages(r.stats);
  EXPECT_TRUE(AnyMessageContains(r.stats, path + ":22: epoch announces 1 satellites, but more"))
      << AllMessages(r.stats);
  EXPECT_TRUE(AnyMessageContains(r.stats, path + ":26: satellite G01: observation 1 is not a number"))
      << AllMessages(r.stats);
  ASSERT_EQ(r.epochs.size(), 2u);
  EXPECT_EQ(r.epochs[0].sats.size(), 2u);
  EXPECT_EQ(r.epochs[0].line, 19);
  EXPECT_TRUE(AnyMessageContains(r.stats, path + ":28: satellite G01: observation 2 is not a number"))
      << AllMessages(r.stats);
  EXPECT_EQ(r.epochs[1].line, 29);

  // A bad field on the second line of a satellite names that line.
  std::string s2 = Version("2.11", 'G');
  s2 += H("     7    C1    L1    P2    L2    D2    S1    D1", "# / TYPES OF OBSERV");
  s2 += H("", "END OF HEADER");
  s2 += Epoch2(10, 3, 5, 0, 0, 0.0, 0, {"G01"});  // line 4
  s2 += Obs2({21000000.0, 110000000.0, 21000003.0, 86000000.0, -4.0}) + "        4x.000\n";
  const std::string path2 = dir.Write("garbled2.10o", s2);
  const ReadAll r2 = ReadFile(path2);
  ASSERT_TRUE(r2.opened) << r2.open_error;
  EXPECT_EQ(r2.stats.epochs_skipped, 1);
  EXPECT_TRUE(AnyMessageContains(r2.stats, path2 + ":6: satellite G01: observation 6 is not a number"))
      << AllMessages(r2.stats);
}

TEST(RinexObsReaderTest, HeaderErrorsNameFileAndLine) {
  TempDir dir;
  struct Case {
    std::string name;
    std::string content;
    std::string expected;  // after "path:"
  };
  const std::string types = H("G    1 C1C", "SYS / # / OBS TYPES");
  const std::vector<Case> cases = {
      {"empty.rnx", "", "1: empty file"},
      {"noend.rnx", Version("3.04", 'G') + types + FirstObs(2020, "GPS"), "3: missing END OF HEADER"},
      {"epoch_in_header.rnx", Version("3.04", 'G') + types + Epoch3(2020, 1, 1, 0, 0, 0.0, 0, 0),
       "3: missing END OF HEADER: epoch record inside the header"},
      {"v5.rnx", Version("5.00", 'G') + types + H("", "END OF HEADER"), "1: unsupported RINEX version 5.00"},
      {"v1.rnx", Version("1.00", 'G') + types + H("", "END OF HEADER"), "1: unsupported RINEX version 1.00"},
      {"noversion.rnx", H("     x.yz           OBSERVATION DATA    G", "RINEX VERSION / TYPE"),
       "1: expected the RINEX version"},
      {"nav.rnx", H("     3.04           N: GNSS NAV DATA    M", "RINEX VERSION / TYPE"),
       "1: not an observation file"},
      {"crinex.crx", H("3.0                 COMPACT RINEX FORMAT", "CRINEX VERS   / TYPE"),
       "1: Hatanaka-compressed: decompress with crx2rnx first"},
      {"notypes.rnx", Version("3.04", 'G') + H("", "END OF HEADER"),
       "2: header has no 'SYS / # / OBS TYPES'"},
      {"shorttypes.rnx",
       Version("3.04", 'G') + H("G    3 C1C L1C", "SYS / # / OBS TYPES") + H("", "END OF HEADER"),
       "2: SYS / # / OBS TYPES of system G announces 3 types, lists 2"},
      {"badsys.rnx", Version("3.04", 'G') + H("X    1 C1C", "SYS / # / OBS TYPES") + H("", "END OF HEADER"),
       "2: SYS / # / OBS TYPES: unknown system 'X'"},
      {"garbage.rnx", "\x89PNG\r\n\x1a\n garbage", "1: expected the header record 'RINEX VERSION / TYPE'"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.Write(c.name, c.content);
    const ReadAll r = ReadFile(path);
    EXPECT_FALSE(r.opened) << c.name;
    EXPECT_EQ(r.open_error.find(path + ":" + c.expected), 0u) << c.name << ": " << r.open_error;
  }
  const ReadAll missing = ReadFile(dir.Write("x", "") + ".does_not_exist");
  EXPECT_FALSE(missing.opened);
  EXPECT_NE(missing.open_error.find("x.does_not_exist"), std::string::npos);
}

TEST(RinexObsReaderTest, MessagesAreCappedButAllBadEpochsCounted) {
  TempDir dir;
  std::string s = Version("3.04", 'G');
  s += H("G    1 C1C", "SYS / # / OBS TYPES");
  s += H("", "END OF HEADER");
  for (int k = 0; k < 60; ++k) {
    s += Epoch3(2020, 1, 1, 0, 0, 0.0, 0, 2);  // announces 2, one follows
    s += "G01" + F(21000000.0) + "\n";
  }
  s += Epoch3(2020, 1, 1, 0, 0, 0.0, 0, 1) + "G01" + F(21000000.0) + "\n";
  const ReadAll r = ReadFile(dir.Write("many.rnx", s));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_EQ(r.stats.epochs_skipped, 60);
  EXPECT_EQ(r.stats.epochs_read, 1);
  EXPECT_EQ(r.stats.messages.size(), RinexObsStats::kMaxMessages);
}

TEST(RinexObsReaderTest, NulBytesAndLongLinesDoNotCrash) {
  TempDir dir;
  std::string s = SmallRinex3();
  s += std::string("G01 \0\0\0 nul bytes\n", 19);
  s += std::string(200000, 'x') + "\n";
  s += Epoch3(2020, 1, 1, 0, 5, 0.0, 0, 1) + "G01" + F(21000000.0) + "\n";
  const ReadAll r = ReadFile(dir.Write("nul.rnx", s));
  ASSERT_TRUE(r.opened) << r.open_error;
  EXPECT_GE(r.stats.epochs_read, 3);
  EXPECT_GE(r.stats.epochs_skipped, 1);
}

}  // namespace
}  // namespace skygraph
