// RINEX navigation reader: known counts on real files, hand-checked field
// values of one record per system, merging, ionosphere and leap seconds, the
// public parser samples, and truncated / garbled synthetic files.
//
// Record counts were obtained independently of the reader, with awk on the
// lines after END OF HEADER:
//   RINEX 3:  awk '/END OF HEADER/{h=1;next} h && /^[A-Z]/{print substr($0,1,1)}' F | sort | uniq -c
//   RINEX 2:  awk '/END OF HEADER/{h=1;next} h && substr($0,1,3)!="   " && NF>0' F | wc -l
//   RINEX 4:  zcat F | grep '^>' | awk '{print $2, substr($3,1,1), $4}' | sort | uniq -c
// Duplicates (same satellite, toe, week and IODE/AODE) were counted with awk
// in the same way (hksc1180.19b: C05 twice at two toes).
#include "core/rinex_nav.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "test/support/test_data.h"

namespace skygraph {
namespace {

using ::skygraph::testing::SharedData;

constexpr char kHkscGps[] = "gnss/hk_tst_ublox_m8t_20190428/hksc1180.19n";
constexpr char kHkscBds[] = "gnss/hk_tst_ublox_m8t_20190428/hksc1180.19b";
constexpr char kEsbc[] = "gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_MN.rnx";
constexpr char kBrdc[] = "gnss/rtklib_brdc_sp3_20100701/brdc1820.10n";
constexpr char kSamples[] = "gnss/rinex_parser_samples";

const KeplerEphemeris* FindKepler(const NavData& nav, SatId sat, int toe_week, double toe_tow_s,
                                  int data_source = -1) {
  for (const KeplerEphemeris& eph : nav.kepler(sat)) {
    if (eph.toe.week() == toe_week && std::fabs(eph.toe.tow_s() - toe_tow_s) < 1e-6 &&
        (data_source < 0 || eph.data_source == data_source)) {
      return &eph;
    }
  }
  return nullptr;
}

const GlonassEphemeris* FindGlonass(const NavData& nav, SatId sat, int toe_week, double toe_tow_s) {
  for (const GlonassEphemeris& eph : nav.glonass(sat)) {
    if (eph.toe.week() == toe_week && std::fabs(eph.toe.tow_s() - toe_tow_s) < 1e-6) return &eph;
  }
  return nullptr;
}

size_t CountKepler(const NavData& nav, GnssSystem system) {
  size_t n = 0;
  for (int prn = 1; prn <= 63; ++prn) n += nav.kepler(SatId(system, prn)).size();
  return n;
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

// Writes lines [0, n) of `lines` (all when n < 0) to a temporary file.
std::string WriteTemp(const std::string& name, const std::vector<std::string>& lines, int n = -1) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream out(path);
  const int count = n < 0 ? static_cast<int>(lines.size()) : n;
  for (int i = 0; i < count; ++i) out << lines[i] << "\n";
  return path;
}

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream out(path);
  out << text;
  return path;
}

void ExpectGpsIono(const KlobucharCoefficients& k, const std::array<double, 4>& alpha,
                   const std::array<double, 4>& beta) {
  ASSERT_TRUE(k.valid);
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(k.alpha[i], alpha[i]) << i;
    EXPECT_DOUBLE_EQ(k.beta[i], beta[i]) << i;
  }
}

TEST(RinexNavTest, HkscGpsRinex302Counts) {
  SKYGRAPH_REQUIRE_DATA(kHkscGps);
  NavData nav;
  RinexNavStats stats;
  const Status status = ReadRinexNav(SharedData(kHkscGps), &nav, &stats);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(stats.records, 203);  // awk: 203 lines starting with G
  EXPECT_EQ(stats.records_skipped, 0);
  EXPECT_EQ(stats.unsupported_records, 0);
  EXPECT_TRUE(stats.messages.empty()) << stats.messages.front();
  EXPECT_EQ(nav.NumKepler(), 203u);
  EXPECT_EQ(nav.NumGlonass(), 0u);
  EXPECT_EQ(nav.leap_seconds, 18);
  // GPSA   9.3132D-09  1.4901D-08 -5.9605D-08 -1.1921D-07
  // GPSB   8.8064D+04  4.9152D+04 -1.3107D+05 -3.2768D+05
  ExpectGpsIono(nav.gps_iono, {9.3132e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07},
                {8.8064e+04, 4.9152e+04, -1.3107e+05, -3.2768e+05});
  EXPECT_FALSE(nav.bds_iono.valid);
}

TEST(RinexNavTest, HkscGpsRecordFields) {
  SKYGRAPH_REQUIRE_DATA(kHkscGps);
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(SharedData(kHkscGps), &nav).ok());
  // Lines 8-15 of hksc1180.19n:
  // G01 2019 04 27 12 00 00-3.328546881676D-06-8.526512829121D-12 0.000000000000D+00
  //      1.100000000000D+02-4.709375000000D+01 4.164458999867D-09 2.214944693794D+00
  //     -2.458691596985D-06 8.707020082511D-03 4.800036549568D-06 5.153657373428D+03
  //      5.616000000000D+05-9.685754776001D-08-2.355786246810D+00-8.568167686462D-08
  //      9.752761803733D-01 2.955312500000D+02 6.931059621197D-01-8.031048714940D-09
  //      1.025042689617D-10 1.000000000000D+00 2.050000000000D+03 0.000000000000D+00
  //      2.000000000000D+00 0.000000000000D+00 5.587935447693D-09 1.100000000000D+02
  //      5.543400000000D+05                    (fit interval blank)
  // 2019-04-27 is the Saturday of GPS week 2050: 12:00 is 6 * 86400 + 43200 = 561600 s.
  const KeplerEphemeris* eph = FindKepler(nav, SatId(GnssSystem::kGps, 1), 2050, 561600.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_EQ(eph->toc.week(), 2050);
  EXPECT_DOUBLE_EQ(eph->toc.tow_s(), 561600.0);
  EXPECT_DOUBLE_EQ(eph->af0_s, -3.328546881676e-06);
  EXPECT_DOUBLE_EQ(eph->af1_sps, -8.526512829121e-12);
  EXPECT_DOUBLE_EQ(eph->af2_sps2, 0.0);
  EXPECT_EQ(eph->iode, 110);
  EXPECT_DOUBLE_EQ(eph->crs_m, -47.09375);
  EXPECT_DOUBLE_EQ(eph->delta_n_radps, 4.164458999867e-09);
  EXPECT_DOUBLE_EQ(eph->m0_rad, 2.214944693794);
  EXPECT_DOUBLE_EQ(eph->cuc_rad, -2.458691596985e-06);
  EXPECT_DOUBLE_EQ(eph->e, 8.707020082511e-03);
  EXPECT_DOUBLE_EQ(eph->cus_rad, 4.800036549568e-06);
  EXPECT_DOUBLE_EQ(eph->sqrt_a_sqrtm, 5153.657373428);
  EXPECT_DOUBLE_EQ(eph->toe_sow_s, 561600.0);
  EXPECT_DOUBLE_EQ(eph->cic_rad, -9.685754776001e-08);
  EXPECT_DOUBLE_EQ(eph->omega0_rad, -2.355786246810);
  EXPECT_DOUBLE_EQ(eph->cis_rad, -8.568167686462e-08);
  EXPECT_DOUBLE_EQ(eph->i0_rad, 9.752761803733e-01);
  EXPECT_DOUBLE_EQ(eph->crc_m, 295.53125);
  EXPECT_DOUBLE_EQ(eph->omega_rad, 6.931059621197e-01);
  EXPECT_DOUBLE_EQ(eph->omega_dot_radps, -8.031048714940e-09);
  EXPECT_DOUBLE_EQ(eph->idot_radps, 1.025042689617e-10);
  EXPECT_EQ(eph->week, 2050);
  EXPECT_DOUBLE_EQ(eph->ura_m, 2.0);
  EXPECT_EQ(eph->health, 0);
  EXPECT_DOUBLE_EQ(eph->tgd_s[0], 5.587935447693e-09);
  EXPECT_DOUBLE_EQ(eph->tgd_s[1], 0.0);
  EXPECT_EQ(eph->iodc, 110);
  EXPECT_EQ(eph->ttr.week(), 2050);
  EXPECT_DOUBLE_EQ(eph->ttr.tow_s(), 554340.0);
  EXPECT_DOUBLE_EQ(eph->fit_interval_h, 4.0);
  EXPECT_EQ(eph->data_source, 0);
}

TEST(RinexNavTest, HkscBeidouRecordFieldsAndBdtToGpst) {
  SKYGRAPH_REQUIRE_DATA(kHkscBds);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(SharedData(kHkscBds), &nav, &stats).ok());
  EXPECT_EQ(stats.records, 356);  // awk: 356 lines starting with C
  EXPECT_EQ(stats.records_skipped, 0);
  EXPECT_EQ(nav.NumKepler(), 354u);  // C05 has two duplicated messages
  // "     4     4   573     6   LEAP SECONDS" of a BeiDou-only file is BDT - UTC.
  EXPECT_EQ(nav.leap_seconds, 18);
  // BDSA   9.3132D-09  8.9407D-08 -1.0133D-06  2.0862D-06
  // BDSB   1.2493D+05 -6.8813D+05  6.8813D+06 -7.4056D+06
  ExpectGpsIono(nav.bds_iono, {9.3132e-09, 8.9407e-08, -1.0133e-06, 2.0862e-06},
                {1.2493e+05, -6.8813e+05, 6.8813e+06, -7.4056e+06});
  EXPECT_FALSE(nav.gps_iono.valid);

  // C01 2019 04 27 23 00 00 5.142397712916D-04 4.822720001130D-11 0.000000000000D+00
  //      1.000000000000D+00 3.683125000000D+02-2.525105236018D-09-2.795258832287D+00
  //      1.201452687383D-05 2.179638249800D-04-4.153698682785D-07 6.493313154221D+03
  //      6.012000000000D+05-9.546056389809D-08 2.896024146824D+00 1.001171767712D-07
  //      1.099186642221D-01 1.714062500000D+01 2.199281951138D+00 3.538718873486D-09
  //     -9.214669305369D-11                    6.940000000000D+02
  //      2.000000000000D+00 0.000000000000D+00 1.420000028673D-08-1.039999997232D-08
  //      6.012004000000D+05 0.000000000000D+00
  // BDT week 694 = GPS week 2050; toe 601200 s BDT = 601214 s GPST.
  const KeplerEphemeris* eph = FindKepler(nav, SatId(GnssSystem::kBeidou, 1), 2050, 601214.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_EQ(eph->toc.week(), 2050);
  EXPECT_DOUBLE_EQ(eph->toc.tow_s(), 6 * 86400.0 + 23 * 3600.0 + 14.0);
  EXPECT_EQ(eph->week, 694);
  EXPECT_DOUBLE_EQ(eph->toe_sow_s, 601200.0);
  EXPECT_DOUBLE_EQ(eph->af0_s, 5.142397712916e-04);
  EXPECT_DOUBLE_EQ(eph->af1_sps, 4.822720001130e-11);
  EXPECT_EQ(eph->iode, 1);  // AODE
  EXPECT_DOUBLE_EQ(eph->crs_m, 368.3125);
  EXPECT_DOUBLE_EQ(eph->m0_rad, -2.795258832287);
  EXPECT_DOUBLE_EQ(eph->sqrt_a_sqrtm, 6493.313154221);
  EXPECT_DOUBLE_EQ(eph->omega0_rad, 2.896024146824);
  EXPECT_DOUBLE_EQ(eph->i0_rad, 1.099186642221e-01);
  EXPECT_DOUBLE_EQ(eph->crc_m, 17.140625);
  EXPECT_DOUBLE_EQ(eph->idot_radps, -9.214669305369e-11);
  EXPECT_DOUBLE_EQ(eph->ura_m, 2.0);
  EXPECT_EQ(eph->health, 0);  // SatH1
  EXPECT_DOUBLE_EQ(eph->tgd_s[0], 1.420000028673e-08);
  EXPECT_DOUBLE_EQ(eph->tgd_s[1], -1.039999997232e-08);
  EXPECT_EQ(eph->iodc, 0);  // AODC
  EXPECT_EQ(eph->ttr.week(), 2050);
  EXPECT_NEAR(eph->ttr.tow_s(), 601214.4, 1e-6);
}

TEST(RinexNavTest, MergeGpsAndBeidouFiles) {
  SKYGRAPH_REQUIRE_DATA(kHkscGps);
  SKYGRAPH_REQUIRE_DATA(kHkscBds);
  RinexNavStats stats;
  Result<NavData> nav = ReadRinexNavFiles({SharedData(kHkscGps), SharedData(kHkscBds)}, &stats);
  ASSERT_TRUE(nav.ok()) << nav.message();
  EXPECT_EQ(stats.records, 203 + 356);  // statistics accumulate over the files
  EXPECT_EQ(nav->NumKepler(), 203u + 354u);
  EXPECT_EQ(CountKepler(nav.value(), GnssSystem::kGps), 203u);
  EXPECT_EQ(CountKepler(nav.value(), GnssSystem::kBeidou), 354u);
  EXPECT_TRUE(nav->gps_iono.valid);
  EXPECT_TRUE(nav->bds_iono.valid);
  EXPECT_DOUBLE_EQ(nav->gps_iono.alpha[0], 9.3132e-09);
  EXPECT_DOUBLE_EQ(nav->bds_iono.beta[3], -7.4056e+06);
  EXPECT_EQ(nav->leap_seconds, 18);

  // A missing file stops the merge with its path.
  Result<NavData> bad = ReadRinexNavFiles({SharedData(kHkscGps), SharedData("gnss/no_such_file.19n")});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("no_such_file.19n"), std::string::npos) << bad.message();
}

TEST(RinexNavTest, EsbcMixedRinex305Counts) {
  SKYGRAPH_REQUIRE_DATA(kEsbc);
  NavData nav;
  RinexNavStats stats;
  const Status status = ReadRinexNav(SharedData(kEsbc), &nav, &stats);
  ASSERT_TRUE(status.ok()) << status.message();
  // awk: C 357, E 1602, G 257, J 15, R 510, S 2130.
  EXPECT_EQ(stats.records, 357 + 1602 + 257 + 15 + 510);
  EXPECT_EQ(stats.unsupported_records, 2130);
  EXPECT_EQ(stats.records_skipped, 0);
  EXPECT_TRUE(stats.messages.empty()) << stats.messages.front();
  // Galileo I/NAV and F/NAV with the same IODnav are distinct messages: no duplicates here.
  EXPECT_EQ(CountKepler(nav, GnssSystem::kGps), 257u);
  EXPECT_EQ(CountKepler(nav, GnssSystem::kGalileo), 1602u);
  EXPECT_EQ(CountKepler(nav, GnssSystem::kBeidou), 357u);
  EXPECT_EQ(CountKepler(nav, GnssSystem::kQzss), 15u);
  EXPECT_EQ(nav.NumGlonass(), 510u);
  EXPECT_EQ(nav.leap_seconds, 18);
  // GPSA 4.6566e-09 1.4901e-08 -5.9605e-08 -1.1921E-07 / GPSB 8.1920e+04 9.8304e+04 -6.5536e+04 -5.2429E+05;
  // the "GAL" NeQuick line is ignored.
  ExpectGpsIono(nav.gps_iono, {4.6566e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07},
                {8.1920e+04, 9.8304e+04, -6.5536e+04, -5.2429e+05});
  EXPECT_FALSE(nav.bds_iono.valid);
}

TEST(RinexNavTest, EsbcGalileoRecordFields) {
  SKYGRAPH_REQUIRE_DATA(kEsbc);
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(SharedData(kEsbc), &nav).ok());
  // The I/NAV message (data sources 517 = I/NAV E1-B + E5b + bit 9) of E01:
  // E01 2020 06 24 23 30 00-8.846933487803e-04-7.972289495228e-12 0.000000000000e+00
  //      6.100000000000e+01 1.865625000000e+01 2.656539226950e-09-1.832282909549e+00
  //      8.568167686462e-07 9.650341235101e-05 1.049041748047e-05 5.440602037430e+03
  //      3.438000000000e+05 1.862645149231e-09 2.123282284601e-01-1.452863216400e-07
  //      9.828296477370e-01 1.298750000000e+02-2.778709093141e+00-5.216288707934e-09
  //     -6.996720012901e-10 5.170000000000e+02 2.111000000000e+03
  //      3.120000000000e+00 0.000000000000e+00-1.862645149231e-09-2.095475792885e-09
  //      3.444650000000e+05
  // 2020-06-24 is the Wednesday of GPS week 2111 (RINEX writes the Galileo
  // week aligned with the GPS week): 23:30 = 3 * 86400 + 84600 = 343800 s.
  const KeplerEphemeris* inav = FindKepler(nav, SatId(GnssSystem::kGalileo, 1), 2111, 343800.0, 517);
  ASSERT_NE(inav, nullptr);
  EXPECT_EQ(inav->toc.week(), 2111);
  EXPECT_DOUBLE_EQ(inav->toc.tow_s(), 343800.0);
  EXPECT_DOUBLE_EQ(inav->af0_s, -8.846933487803e-04);
  EXPECT_DOUBLE_EQ(inav->af1_sps, -7.972289495228e-12);
  EXPECT_EQ(inav->iode, 61);  // IODnav
  EXPECT_DOUBLE_EQ(inav->crs_m, 18.65625);
  EXPECT_DOUBLE_EQ(inav->delta_n_radps, 2.656539226950e-09);
  EXPECT_DOUBLE_EQ(inav->sqrt_a_sqrtm, 5440.602037430);
  EXPECT_DOUBLE_EQ(inav->cis_rad, -1.452863216400e-07);  // run together with Omega0
  EXPECT_DOUBLE_EQ(inav->crc_m, 129.875);
  EXPECT_DOUBLE_EQ(inav->omega_rad, -2.778709093141);  // run together with Crc
  EXPECT_DOUBLE_EQ(inav->omega_dot_radps, -5.216288707934e-09);
  EXPECT_DOUBLE_EQ(inav->idot_radps, -6.996720012901e-10);
  EXPECT_EQ(inav->data_source, 517);
  EXPECT_TRUE(inav->data_source & kGalInavE1B);
  EXPECT_TRUE(inav->data_source & kGalInavE5b);
  EXPECT_FALSE(inav->data_source & kGalFnavE5a);
  EXPECT_EQ(inav->week, 2111);
  EXPECT_DOUBLE_EQ(inav->toe_sow_s, 343800.0);
  EXPECT_DOUBLE_EQ(inav->ura_m, 3.12);  // SISA
  EXPECT_EQ(inav->health, 0);
  EXPECT_DOUBLE_EQ(inav->tgd_s[0], -1.862645149231e-09);  // BGD E5a/E1
  EXPECT_DOUBLE_EQ(inav->tgd_s[1], -2.095475792885e-09);  // BGD E5b/E1
  EXPECT_EQ(inav->ttr.week(), 2111);
  EXPECT_DOUBLE_EQ(inav->ttr.tow_s(), 344465.0);

  // The F/NAV message of the same epoch (258 = F/NAV E5a + bit 8), BGD E5b/E1 0.
  const KeplerEphemeris* fnav = FindKepler(nav, SatId(GnssSystem::kGalileo, 1), 2111, 343800.0, 258);
  ASSERT_NE(fnav, nullptr);
  EXPECT_TRUE(fnav->data_source & kGalFnavE5a);
  EXPECT_DOUBLE_EQ(fnav->af0_s, -8.846927667037e-04);
  EXPECT_DOUBLE_EQ(fnav->tgd_s[1], 0.0);
  EXPECT_DOUBLE_EQ(fnav->ttr.tow_s(), 344540.0);
}

TEST(RinexNavTest, EsbcGlonassRecordFields) {
  SKYGRAPH_REQUIRE_DATA(kEsbc);
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(SharedData(kEsbc), &nav).ok());
  // RINEX 3.05 GLONASS record (5 lines):
  // R01 2020 06 24 23 15 00 6.355904042721e-05 0.000000000000e+00 3.420000000000e+05
  //      1.090894238281e+04 1.407806396484e+00-1.862645149231e-09 0.000000000000e+00
  //     -2.885726074219e+03 2.795855522156e+00-0.000000000000e+00 1.000000000000e+00
  //      2.288353955078e+04-3.169984817505e-01-2.793967723846e-09 0.000000000000e+00
  //                          .999999999999e+09 1.500000000000e+01
  // Epoch in UTC: 23:15:00 UTC + 18 s = 3 * 86400 + 83718 s of GPS week 2111.
  const GlonassEphemeris* eph = FindGlonass(nav, SatId(GnssSystem::kGlonass, 1), 2111, 342918.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_DOUBLE_EQ(eph->tau_n_s, -6.355904042721e-05);  // the file holds -TauN
  EXPECT_DOUBLE_EQ(eph->gamma_n, 0.0);
  // Frame time 342000 s of the UTC week = Wednesday 23:00:00 UTC.
  EXPECT_EQ(eph->tof.week(), 2111);
  EXPECT_DOUBLE_EQ(eph->tof.tow_s(), 342018.0);
  EXPECT_NEAR(eph->pos_m.x(), 10908942.38281, 1e-6);
  EXPECT_NEAR(eph->pos_m.y(), -2885726.074219, 1e-6);
  EXPECT_NEAR(eph->pos_m.z(), 22883539.55078, 1e-6);
  EXPECT_NEAR(eph->vel_mps.x(), 1407.806396484, 1e-9);
  EXPECT_NEAR(eph->vel_mps.y(), 2795.855522156, 1e-9);
  EXPECT_NEAR(eph->vel_mps.z(), -316.9984817505, 1e-9);
  EXPECT_NEAR(eph->acc_mps2.x(), -1.862645149231e-06, 1e-18);
  EXPECT_NEAR(eph->acc_mps2.y(), 0.0, 1e-18);
  EXPECT_NEAR(eph->acc_mps2.z(), -2.793967723846e-06, 1e-18);
  EXPECT_EQ(eph->health, 0);
  EXPECT_EQ(eph->freq_num, 1);
  EXPECT_EQ(eph->age_days, 0);
}

TEST(RinexNavTest, EsbcQzssFitIntervalFlag) {
  SKYGRAPH_REQUIRE_DATA(kEsbc);
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(SharedData(kEsbc), &nav).ok());
  // J01 2020 06 25 11 00 00-2.819551154971e-04 ...; line 7: 2.8 0.0 -5.587935447693e-09 969,
  // line 8: 3.837780000000e+05 0.000000000000e+00 (fit flag 0: 2 hours).
  const KeplerEphemeris* eph = FindKepler(nav, SatId(GnssSystem::kQzss, 1), 2111, 4 * 86400.0 + 39600.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_DOUBLE_EQ(eph->af0_s, -2.819551154971e-04);
  EXPECT_EQ(eph->iode, 201);
  EXPECT_DOUBLE_EQ(eph->ura_m, 2.8);
  EXPECT_DOUBLE_EQ(eph->tgd_s[0], -5.587935447693e-09);
  EXPECT_EQ(eph->iodc, 969);
  EXPECT_DOUBLE_EQ(eph->ttr.tow_s(), 383778.0);
  EXPECT_DOUBLE_EQ(eph->fit_interval_h, 2.0);
}

TEST(RinexNavTest, BrdcRinex2GpsCountsAndRecord) {
  SKYGRAPH_REQUIRE_DATA(kBrdc);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(SharedData(kBrdc), &nav, &stats).ok());
  EXPECT_EQ(stats.records, 421);  // awk: 421 start lines, 3368 = 8 * 421 body lines
  EXPECT_EQ(stats.records_skipped, 0);
  EXPECT_EQ(nav.NumKepler(), 421u);
  EXPECT_EQ(nav.leap_seconds, 15);
  //     0.4657D-08  0.1490D-07 -0.5960D-07 -0.1192D-06          ION ALPHA
  //     0.8192D+05  0.8192D+05 -0.6554D+05 -0.5243D+06          ION BETA
  ExpectGpsIono(nav.gps_iono, {0.4657e-08, 0.1490e-07, -0.5960e-07, -0.1192e-06},
                {0.8192e+05, 0.8192e+05, -0.6554e+05, -0.5243e+06});

  //  1 10  7  1  0  0  0.0-0.136290676892D-03-0.397903932026D-11 0.000000000000D+00
  //     0.630000000000D+02-0.897500000000D+02 0.468055210664D-08-0.307674634178D+01
  //    -0.476092100143D-05 0.483528291807D-02 0.545941293240D-05 0.515480139732D+04
  //     0.345600000000D+06 0.558793544769D-08 0.292603518708D+01-0.931322574615D-07
  //     0.965451250348D+00 0.278437500000D+03 0.884778937154D+00-0.813998192006D-08
  //    -0.171792870148D-09 0.100000000000D+01 0.159000000000D+04 0.000000000000D+00
  //     0.200000000000D+01 0.630000000000D+02-0.190921127796D-07 0.630000000000D+02
  //     0.341670000000D+06 0.000000000000D+00 0.000000000000D+00 0.000000000000D+00
  // 2010-07-01 is the Thursday of GPS week 1590: 00:00 = 345600 s.
  const KeplerEphemeris* eph = FindKepler(nav, SatId(GnssSystem::kGps, 1), 1590, 345600.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_EQ(eph->toc.week(), 1590);
  EXPECT_DOUBLE_EQ(eph->toc.tow_s(), 345600.0);
  EXPECT_DOUBLE_EQ(eph->af0_s, -0.136290676892e-03);
  EXPECT_DOUBLE_EQ(eph->af1_sps, -0.397903932026e-11);
  EXPECT_EQ(eph->iode, 63);
  EXPECT_DOUBLE_EQ(eph->crs_m, -89.75);
  EXPECT_DOUBLE_EQ(eph->m0_rad, -0.307674634178e+01);
  EXPECT_DOUBLE_EQ(eph->cuc_rad, -0.476092100143e-05);
  EXPECT_DOUBLE_EQ(eph->sqrt_a_sqrtm, 0.515480139732e+04);
  EXPECT_DOUBLE_EQ(eph->cis_rad, -0.931322574615e-07);
  EXPECT_DOUBLE_EQ(eph->omega_dot_radps, -0.813998192006e-08);
  EXPECT_DOUBLE_EQ(eph->idot_radps, -0.171792870148e-09);
  EXPECT_EQ(eph->week, 1590);
  EXPECT_DOUBLE_EQ(eph->ura_m, 2.0);
  EXPECT_EQ(eph->health, 63);  // PRN 1 was unhealthy that day
  EXPECT_DOUBLE_EQ(eph->tgd_s[0], -0.190921127796e-07);
  EXPECT_EQ(eph->iodc, 63);
  EXPECT_DOUBLE_EQ(eph->ttr.tow_s(), 341670.0);
  EXPECT_DOUBLE_EQ(eph->fit_interval_h, 4.0);  // 0 = the fit-interval flag for 4 hours
}

TEST(RinexNavTest, Rinex2GlonassRecord) {
  const std::string rel = std::string(kSamples) + "/georinex/p1462100.18g";
  SKYGRAPH_REQUIRE_DATA(rel);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(SharedData(rel), &nav, &stats).ok());
  EXPECT_EQ(stats.records, 154);  // awk: 154 start lines
  EXPECT_EQ(nav.NumGlonass(), 154u);
  // 22 18  7 28 23 45  0.0-5.727540701628D-05-0.000000000000D+00 8.637000000000D+04
  //     2.253991210938D+03 2.744255065918D-01-1.862645149231D-09 0.000000000000D+00
  //    -2.294026708984D+04-1.501589775085D+00 1.862645149231D-09-3.000000000000D+00
  //     1.105810156250D+04-3.158493041992D+00-0.000000000000D+00 0.000000000000D+00
  // 2018-07-28 (Saturday, GPS week 2011) 23:45 UTC + 18 s = 6 * 86400 + 85518 s.
  const GlonassEphemeris* eph = FindGlonass(nav, SatId(GnssSystem::kGlonass, 22), 2011, 603918.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_DOUBLE_EQ(eph->tau_n_s, 5.727540701628e-05);
  EXPECT_DOUBLE_EQ(eph->gamma_n, 0.0);
  // RINEX 2 frame time 86370 s of the UTC day: 23:59:30 UTC.
  EXPECT_EQ(eph->tof.week(), 2011);
  EXPECT_DOUBLE_EQ(eph->tof.tow_s(), 6 * 86400.0 + 86370.0 + 18.0);
  EXPECT_NEAR(eph->pos_m.x(), 2253991.210938, 1e-6);
  EXPECT_NEAR(eph->pos_m.y(), -22940267.08984, 1e-6);
  EXPECT_NEAR(eph->pos_m.z(), 11058101.56250, 1e-6);
  EXPECT_NEAR(eph->vel_mps.x(), 274.4255065918, 1e-9);
  EXPECT_NEAR(eph->vel_mps.y(), -1501.589775085, 1e-9);
  EXPECT_NEAR(eph->vel_mps.z(), -3158.493041992, 1e-9);
  EXPECT_NEAR(eph->acc_mps2.x(), -1.862645149231e-06, 1e-18);
  EXPECT_NEAR(eph->acc_mps2.y(), 1.862645149231e-06, 1e-18);
  EXPECT_EQ(eph->freq_num, -3);
  EXPECT_EQ(eph->health, 0);
}

TEST(RinexNavTest, Rinex4RecordsAndCounts) {
  const std::string rel = std::string(kSamples) + "/georust_nav/BRD400DLR_S_20230710000_01D_MN.rnx.gz";
  SKYGRAPH_REQUIRE_DATA(rel);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(SharedData(rel), &nav, &stats).ok());
  // grep '^>': EPH G LNAV 428, J LNAV 96, E INAV 2943, E FNAV 2897, C D1 893,
  // C D2 168, R FDMA 1240 are read, and ION G LNAV 3, ION C D1D2 15; the
  // other 11715 of 20398 are CNAV, CNV1, CNV2, SBAS, IRNSS, STO, EOP, other ION.
  EXPECT_EQ(stats.records, 428 + 96 + 2943 + 2897 + 893 + 168 + 1240);
  EXPECT_EQ(stats.ion_records, 3 + 15);
  EXPECT_EQ(stats.unsupported_records, 20398 - 8665 - 18);
  EXPECT_EQ(stats.records_skipped, 0);
  // No header coefficients in RINEX 4: the earliest GPS LNAV ION record
  // (G12 and G21 both at 00:08:54; the first in the file, G12, is kept):
  //   > ION G12 LNAV
  //       2023 03 12 00 08 54 3.259629011154e-08 7.450580596924e-09-1.788139343262e-07
  //        0.000000000000e+00 1.351680000000e+05 0.000000000000e+00-2.621440000000e+05
  //        1.310720000000e+05
  EXPECT_EQ(nav.gps_iono_source, IonoSource::kRinex4IonRecord);
  ExpectGpsIono(nav.gps_iono, {3.259629011154e-08, 7.450580596924e-09, -1.788139343262e-07, 0.0},
                {1.351680000000e+05, 0.0, -2.621440000000e+05, 1.310720000000e+05});
  // BeiDou: the earliest D1D2 record, C05 at 00:00:00 BDT.
  EXPECT_EQ(nav.bds_iono_source, IonoSource::kRinex4IonRecord);
  ExpectGpsIono(nav.bds_iono, {4.190951585770e-08, 4.395842552185e-07, -2.861022949219e-06, 3.576278686523e-06},
                {8.396800000000e+04, 9.994240000000e+05, -7.798784000000e+06, 8.323072000000e+06});
  EXPECT_EQ(nav.NumGlonass(), 1240u);
  EXPECT_EQ(nav.leap_seconds, 18);
  // > EPH G01 LNAV
  // G01 2023 03 12 00 00 00 2.037500962615e-04-3.865352482535e-12 0.000000000000e+00
  //      5.900000000000e+01-6.681250000000e+01 3.651580674421e-09 2.337063183399e+00
  //     ...
  //      2.000000000000e+00 0.000000000000e+00 4.656612873077e-09 5.900000000000e+01
  //     -7.182000000000e+03 4.000000000000e+00
  // 2023-03-12 is a Sunday: GPS week 2253, 0 s. The transmission time is
  // negative: 7182 s before the start of the week.
  const KeplerEphemeris* eph = FindKepler(nav, SatId(GnssSystem::kGps, 1), 2253, 0.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_DOUBLE_EQ(eph->af0_s, 2.037500962615e-04);
  EXPECT_EQ(eph->iode, 59);
  EXPECT_EQ(eph->iodc, 59);
  EXPECT_DOUBLE_EQ(eph->tgd_s[0], 4.656612873077e-09);
  EXPECT_DOUBLE_EQ(eph->ttr - eph->toe, -7182.0);
  EXPECT_DOUBLE_EQ(eph->fit_interval_h, 4.0);
}

TEST(RinexNavTest, ParserSamplesParseOrFailWithPath) {
  SKYGRAPH_REQUIRE_DATA(kSamples);
  int files = 0;
  int parsed = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(SharedData(kSamples))) {
    if (!entry.is_regular_file()) continue;
    ++files;
    const std::string path = entry.path().string();
    NavData nav;
    RinexNavStats stats;
    const Status status = ReadRinexNav(path, &nav, &stats);
    if (status.ok()) {
      ++parsed;
    } else {
      EXPECT_TRUE(StartsWith(status.message(), path + ":")) << status.message();
    }
    for (const std::string& m : stats.messages) EXPECT_TRUE(StartsWith(m, path + ":")) << m;
  }
  EXPECT_EQ(files, 133);
  // 51 of the samples are navigation files; all but brdc1370_incomplete.20n
  // (its header has no END OF HEADER) parse. The rest are observation,
  // Hatanaka, SP3, clock and compressed (.Z, .zip, .bz2) files.
  EXPECT_EQ(parsed, 50);
}

struct SampleCounts {
  const char* file;
  int records;
  int skipped;
  int unsupported;
};

TEST(RinexNavTest, ParserSamplesKnownCounts) {
  SKYGRAPH_REQUIRE_DATA(kSamples);
  // Counted with awk / grep as described at the top of this file.
  const SampleCounts kCases[] = {
      {"georinex/ceda2100.18e", 29, 0, 0},                                 // RINEX 2.12 Galileo
      {"georinex/galileo3.15n", 2, 1, 0},                                  // line 29: ". 000000000000D+00"
      {"georinex/VILL00ESP_R_20181700000_01D_MN.rnx.gz", 1860, 0, 1631},   // C 160 E 961 G 263 R 476, S 1631
      {"georust_nav/KMS300DNK_R_20221591000_01H_MN.rnx.gz", 199, 0, 162},  // RINEX 4 (+ ION G LNAV, C D1D2)
      {"georinex/minimal2.10n", 1, 0, 0},                                  // ".839701388031D-03" fields
      {"georinex/spare_filled_nav3.rnx", 7, 0, 0},                         // "G 1" satellite ids
      {"georinex/blank.10n", 0, 0, 0},
      {"georinex/minimal3.10n", 0, 0, 1},  // SBAS only
  };
  for (const SampleCounts& c : kCases) {
    const std::string path = SharedData(std::string(kSamples) + "/" + c.file);
    NavData nav;
    RinexNavStats stats;
    const Status status = ReadRinexNav(path, &nav, &stats);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(stats.records, c.records) << c.file;
    EXPECT_EQ(stats.records_skipped, c.skipped) << c.file;
    EXPECT_EQ(stats.unsupported_records, c.unsupported) << c.file;
  }
  const std::string garbled = SharedData(std::string(kSamples) + "/georinex/galileo3.15n");
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(garbled, &nav, &stats).ok());
  ASSERT_EQ(stats.messages.size(), 1u);
  EXPECT_TRUE(StartsWith(stats.messages[0], garbled + ":29: expected a number in columns 62-80"))
      << stats.messages[0];
}

TEST(RinexNavTest, TruncatedRecordIsSkippedWithLine) {
  SKYGRAPH_REQUIRE_DATA(kHkscGps);
  // Header (lines 1-7), two records (8-23) and the first 3 lines of the third (24-26).
  const std::vector<std::string> lines = ReadLines(SharedData(kHkscGps));
  ASSERT_GT(lines.size(), 40u);
  const std::string path = WriteTemp("truncated.19n", lines, 26);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(path, &nav, &stats).ok());
  EXPECT_EQ(stats.records, 2);
  EXPECT_EQ(stats.records_skipped, 1);
  ASSERT_EQ(stats.messages.size(), 1u);
  EXPECT_EQ(stats.messages[0],
            path + ":24: expected 8 lines in the GPS record starting here, found 3 (truncated record)");
  EXPECT_EQ(nav.NumKepler(), 2u);

  // A blank transmission time (line 8 of the first record) means unknown: ttr = toe.
  std::vector<std::string> blank_ttr(lines.begin(), lines.begin() + 23);
  blank_ttr[14] = "    ";
  blank_ttr[14].resize(23, ' ');
  const std::string path3 = WriteTemp("blank_ttr.19n", blank_ttr);
  NavData nav3;
  RinexNavStats stats3;
  ASSERT_TRUE(ReadRinexNav(path3, &nav3, &stats3).ok());
  EXPECT_EQ(stats3.records, 2);
  const KeplerEphemeris* eph = FindKepler(nav3, SatId(GnssSystem::kGps, 1), 2050, 561600.0);
  ASSERT_NE(eph, nullptr);
  EXPECT_EQ(eph->ttr, eph->toe);

  // Cut in the middle of a line of the last record.
  std::vector<std::string> cut(lines.begin(), lines.begin() + 30);
  cut.back() = cut.back().substr(0, 30);
  const std::string path2 = WriteTemp("truncated_midline.19n", cut);
  RinexNavStats stats2;
  NavData nav2;
  ASSERT_TRUE(ReadRinexNav(path2, &nav2, &stats2).ok());
  EXPECT_EQ(stats2.records, 2);
  EXPECT_EQ(stats2.records_skipped, 1);
}

TEST(RinexNavTest, GarbledRecordsAreSkippedAndReaderResyncs) {
  SKYGRAPH_REQUIRE_DATA(kHkscGps);
  std::vector<std::string> lines = ReadLines(SharedData(kHkscGps));
  ASSERT_GT(lines.size(), 60u);
  lines.resize(7 + 8 * 6);                           // header and six records: lines 8, 16, 24, 32, 40, 48
  lines[17].replace(4, 19, " 4.8000abc6549568D-6");  // line 18: Cuc of record 2 (and a run-on field)
  lines[17].resize(80, ' ');
  lines[23][0] = 'X';                          // line 24: bad satellite id of record 3
  lines[34] = "garbage that is not a record";  // line 35: inside record 4
  lines.insert(lines.begin() + 47, "");        // blank line before record 6
  const std::string path = WriteTemp("garbled.19n", lines);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(path, &nav, &stats).ok());
  // Records 1, 5 and 6 survive. Skipped: record 2 (bad number), record 3 (bad
  // id), record 4 (cut short by the garbage line), the garbage line itself
  // (read as a start line: bad id).
  EXPECT_EQ(stats.records, 3);
  EXPECT_EQ(stats.records_skipped, 4);
  ASSERT_EQ(stats.messages.size(), 4u);
  EXPECT_TRUE(StartsWith(stats.messages[0], path + ":18: expected a number in columns 5-23"))
      << stats.messages[0];
  EXPECT_TRUE(StartsWith(stats.messages[1], path + ":24: expected a satellite id")) << stats.messages[1];
  EXPECT_TRUE(StartsWith(stats.messages[2], path + ":32: expected 8 lines in the GPS record"))
      << stats.messages[2];
  EXPECT_TRUE(StartsWith(stats.messages[3], path + ":35: expected a satellite id")) << stats.messages[3];
  EXPECT_EQ(nav.NumKepler(), 3u);
}

TEST(RinexNavTest, Rinex4SyntheticTruncatedAndUnsupported) {
  const std::string text =
      "     4.00           NAVIGATION DATA     M                   RINEX VERSION / TYPE\n"
      "    18    18  1929     7                                    LEAP SECONDS\n"
      "                                                            END OF HEADER\n"
      "> EPH G01 LNAV\n"
      "G01 2023 03 12 00 00 00 2.037500962615e-04-3.865352482535e-12 0.000000000000e+00\n"
      "     5.900000000000e+01-6.681250000000e+01 3.651580674421e-09 2.337063183399e+00\n"
      "    -3.580003976822e-06 1.249682181515e-02 1.121312379837e-05 5.153656053543e+03\n"
      "     0.000000000000e+00-2.980232238770e-08-2.635778779840e+00-2.421438694000e-07\n"
      "     9.898042779154e-01 1.769375000000e+02 9.395220485102e-01-7.465310960167e-09\n"
      "    -2.000083311498e-11 1.000000000000e+00 2.253000000000e+03 0.000000000000e+00\n"
      "     2.000000000000e+00 0.000000000000e+00 4.656612873077e-09 5.900000000000e+01\n"
      "    -7.182000000000e+03 4.000000000000e+00\n"
      "> STO C21 CNVX\n"
      "    2023 03 12 00 20 00 BDGA\n"
      "     2.286000000000e+03-2.502929419279e-08 2.664535259100e-14 6.776263578034e-21\n"
      "> EPH S22 SBAS\n"
      "S22 2023 03 12 00 00 16 0.000000000000e+00 0.000000000000e+00 2.500000000000e+01\n"
      "> EPH G02 LNAV\n"
      "G02 2023 03 12 00 00 00 2.037500962615e-04-3.865352482535e-12 0.000000000000e+00\n"
      "     5.900000000000e+01-6.681250000000e+01 3.651580674421e-09 2.337063183399e+00\n"
      "stray line\n"
      "> EPH G03 LNAV\n"
      "G04 2023 03 12 00 00 00 2.037500962615e-04-3.865352482535e-12 0.000000000000e+00\n";
  const std::string path = WriteTemp("v4.rnx", text);
  NavData nav;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(path, &nav, &stats).ok());
  EXPECT_EQ(stats.records, 1);
  EXPECT_EQ(stats.unsupported_records, 2);
  EXPECT_EQ(stats.records_skipped, 2);
  ASSERT_EQ(stats.messages.size(), 2u);
  // In RINEX 4 a record runs to the next '>' line; the stray line is part of
  // the G02 record, which is too short anyway.
  EXPECT_TRUE(StartsWith(stats.messages[0], path + ":19: expected 8 lines")) << stats.messages[0];
  EXPECT_TRUE(StartsWith(stats.messages[1], path + ":23: expected the satellite G03")) << stats.messages[1];
  EXPECT_EQ(nav.NumKepler(), 1u);
}

// The ionosphere fallback of ReadRinexNavFiles: the first file's header,
// another file's header, a RINEX 4 ION record, RTKLIB's default; each step
// past the first is a message naming the files.
TEST(RinexNavTest, IonosphereFallbackOrder) {
  const std::string header_v2 =
      "     2.10           N: GPS NAV DATA                         RINEX VERSION / TYPE\n";
  const std::string ion_lines =
      "     .9313E-08   .1490E-07  -.5960E-07  -.1192E-06          ION ALPHA           \n"
      "     .8806E+05   .4915E+05  -.1311E+06  -.3277E+06          ION BETA            \n";
  const std::string end = "                                                            END OF HEADER\n";
  const std::string with = WriteTemp("ion_with.20n", header_v2 + ion_lines + end);
  const std::string without = WriteTemp("ion_without.20n", header_v2 + end);
  const std::string v4 = WriteTemp(
      "ion_v4.rnx",
      "     4.00           NAVIGATION DATA     M                   RINEX VERSION / TYPE\n" + end +
          "> ION G21 LNAV\n"
          "    2023 03 12 23 41 24 2.887099981308e-08 7.450580596924e-09-1.192092895508e-07\n"
          "     0.000000000000e+00 1.331200000000e+05 0.000000000000e+00-2.621440000000e+05\n"
          "     1.310720000000e+05\n"
          "> ION G12 LNAV\n"
          "    2023 03 12 00 08 54 3.259629011154e-08 7.450580596924e-09-1.788139343262e-07\n"
          "     0.000000000000e+00 1.351680000000e+05 0.000000000000e+00-2.621440000000e+05\n"
          "     1.310720000000e+05\n"
          "> ION E02 IFNV\n"
          "    2023 03 12 00 11 25 1.607500000000e+02 3.710937500000e-01 9.063720703125e-03\n"
          "     0.000000000000e+00\n"
          "> ION G13 LNAV\n"
          "    2023 03 12 00 09 00 3.259629011154e-08 7.450580596924e-09\n");
  const std::array<double, 4> alpha = {.9313E-08, .1490E-07, -.5960E-07, -.1192E-06};
  const std::array<double, 4> beta = {.8806E+05, .4915E+05, -.1311E+06, -.3277E+06};

  RinexNavStats stats;
  auto nav = ReadRinexNavFiles({with, without}, &stats);
  ASSERT_TRUE(nav.ok()) << nav.message();
  EXPECT_EQ(nav->gps_iono_source, IonoSource::kHeader);
  EXPECT_EQ(nav->gps_iono_file, with);
  EXPECT_EQ(stats.iono_fallback_steps, 0);
  EXPECT_TRUE(stats.messages.empty());
  ExpectGpsIono(nav->gps_iono, alpha, beta);

  stats = RinexNavStats();
  nav = ReadRinexNavFiles({without, v4, with}, &stats);
  ASSERT_TRUE(nav.ok()) << nav.message();
  EXPECT_EQ(nav->gps_iono_source, IonoSource::kOtherNavFile);  // a header beats an ION record
  EXPECT_EQ(nav->gps_iono_file, with);
  EXPECT_EQ(stats.iono_fallback_steps, 1);
  ASSERT_EQ(stats.messages.size(), 2u);  // the truncated G13 ION record, then the fallback
  EXPECT_TRUE(StartsWith(stats.messages[0], v4 + ":15: expected 3 lines in the ION record")) << stats.messages[0];
  EXPECT_TRUE(StartsWith(stats.messages[1], without + ": no GPS ionosphere coefficients in the header"))
      << stats.messages[1];
  EXPECT_NE(stats.messages[1].find(with), std::string::npos) << stats.messages[1];
  ExpectGpsIono(nav->gps_iono, alpha, beta);

  stats = RinexNavStats();
  nav = ReadRinexNavFiles({without, v4}, &stats);
  ASSERT_TRUE(nav.ok()) << nav.message();
  EXPECT_EQ(nav->gps_iono_source, IonoSource::kRinex4IonRecord);
  EXPECT_EQ(stats.iono_fallback_steps, 2);
  EXPECT_EQ(stats.ion_records, 2);        // G21, G12; E02 (NeQuick) is not Klobuchar
  EXPECT_EQ(stats.unsupported_records, 1);
  EXPECT_EQ(stats.records_skipped, 1);    // G13: truncated
  EXPECT_DOUBLE_EQ(nav->gps_iono.alpha[0], 3.259629011154e-08);  // G12, the earlier of the two
  EXPECT_NE(stats.messages.back().find("ION record of " + v4), std::string::npos) << stats.messages.back();

  stats = RinexNavStats();
  nav = ReadRinexNavFiles({without}, &stats);
  ASSERT_TRUE(nav.ok()) << nav.message();
  EXPECT_EQ(nav->gps_iono_source, IonoSource::kDefaultKlobuchar);
  EXPECT_EQ(stats.iono_fallback_steps, 3);
  ASSERT_EQ(stats.messages.size(), 1u);
  EXPECT_TRUE(StartsWith(stats.messages[0], without + ": no GPS ionosphere coefficients")) << stats.messages[0];
  EXPECT_NE(stats.messages[0].find("RTKLIB's default"), std::string::npos);
  // RTKLIB's ion_default (rtkcmn.c).
  ExpectGpsIono(nav->gps_iono, {0.1118E-07, -0.7451E-08, -0.5961E-07, 0.1192E-06},
                {0.1167E+06, -0.2294E+06, -0.1311E+06, 0.1049E+07});
  EXPECT_STREQ(IonoSourceName(nav->gps_iono_source), "default_klobuchar");
  EXPECT_EQ(nav->bds_iono_source, IonoSource::kNone);
  EXPECT_FALSE(nav->bds_iono.valid);
}

TEST(RinexNavTest, HeaderErrorsNameFileAndLine) {
  const std::string no_end =
      WriteTemp("no_end.rnx",
                "     3.04           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
                "    18                                                      LEAP SECONDS\n");
  const std::string version =
      WriteTemp("version.rnx",
                "     5.00           N: GNSS NAV DATA    M: MIXED            RINEX VERSION / TYPE\n"
                "                                                            END OF HEADER\n");
  const std::string obs =
      WriteTemp("obs.rnx",
                "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
                "                                                            END OF HEADER\n");
  const std::string not_rinex = WriteTemp("not_rinex.txt", "hello\nworld\n");
  const std::string empty = WriteTemp("empty.rnx", "");
  const std::string missing = ::testing::TempDir() + "/does_not_exist.rnx";
  const std::pair<std::string, std::string> kCases[] = {
      {no_end, no_end + ":2: expected 'END OF HEADER'"},
      {version, version + ":1: unsupported RINEX version 5.00"},
      {obs, obs + ":1: expected a navigation file"},
      {not_rinex, not_rinex + ":1: expected 'RINEX VERSION / TYPE'"},
      {empty, empty + ":"},
      {missing, missing + ": cannot open"},
  };
  for (const auto& [path, prefix] : kCases) {
    NavData nav;
    const Status status = ReadRinexNav(path, &nav);
    ASSERT_FALSE(status.ok()) << path;
    EXPECT_TRUE(StartsWith(status.message(), prefix)) << status.message();
    EXPECT_EQ(nav.NumKepler(), 0u);
    EXPECT_EQ(nav.leap_seconds, -1);
  }
}

}  // namespace
}  // namespace skygraph
