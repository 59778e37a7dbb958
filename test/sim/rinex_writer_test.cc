// RINEX 3.04 writers: what they write reads back with core/rinex_obs.h and
// core/rinex_nav.h with every field equal (to the precision of the format).
#include "core/rinex_writer.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <gtest/gtest.h>

#include "apps/sim/constellation.h"
#include "core/rinex_nav.h"
#include "core/rinex_obs.h"
#include "test/support/test_data.h"

namespace skygraph {
namespace {

std::string Temp(const std::string& name) { return ::testing::TempDir() + "/" + name; }

// Relative precision of D19.12: 13 significant digits.
void ExpectNear13(double a, double b, const std::string& what) {
  EXPECT_LE(std::abs(a - b), 1e-12 * std::max(std::abs(a), std::abs(b)) + 1e-300) << what << ": " << a << " vs " << b;
}

TEST(RinexNavWriter, SyntheticConstellationReadsBackEqual) {
  sim::ConstellationOptions c;
  c.begin = GpsTime(2002, 111600.0);
  c.duration_s = 600.0;
  const NavData nav = sim::BuildSyntheticConstellation(c);
  ASSERT_GT(nav.NumKepler(), 100u);
  const std::string path = Temp("writer_nav.rnx");
  ASSERT_TRUE(WriteRinexNav(path, nav).ok());
  NavData back;
  RinexNavStats stats;
  const Status st = ReadRinexNav(path, &back, &stats);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(stats.records_skipped, 0) << (stats.messages.empty() ? "" : stats.messages.front());
  EXPECT_EQ(back.NumKepler(), nav.NumKepler());
  EXPECT_TRUE(back.gps_iono.valid);
  EXPECT_EQ(back.leap_seconds, 18);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(back.gps_iono.alpha[i], nav.gps_iono.alpha[i], 1e-4 * std::abs(nav.gps_iono.alpha[i]));
    EXPECT_NEAR(back.gps_iono.beta[i], nav.gps_iono.beta[i], 1e-4 * std::abs(nav.gps_iono.beta[i]));
  }
  int compared = 0;
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kBeidou, GnssSystem::kGalileo}) {
    for (int prn = 1; prn <= 63; ++prn) {
      const auto& a = nav.kepler(SatId(sys, prn));
      const auto& b = back.kepler(SatId(sys, prn));
      ASSERT_EQ(a.size(), b.size()) << SatId(sys, prn).ToString();
      for (size_t k = 0; k < a.size(); ++k) {
        const KeplerEphemeris &x = a[k], &y = b[k];
        const std::string s = x.sat.ToString() + " #" + std::to_string(k);
        EXPECT_EQ(x.toc, y.toc) << s;
        EXPECT_EQ(x.toe, y.toe) << s;
        EXPECT_EQ(x.ttr, y.ttr) << s;
        EXPECT_EQ(x.week, y.week) << s;
        EXPECT_EQ(x.toe_sow_s, y.toe_sow_s) << s;
        EXPECT_EQ(x.iode, y.iode) << s;
        EXPECT_EQ(x.health, y.health) << s;
        EXPECT_EQ(x.data_source, y.data_source) << s;
        if (sys != GnssSystem::kGalileo) {
          EXPECT_EQ(x.iodc, y.iodc) << s;
        }
        ExpectNear13(x.af0_s, y.af0_s, s + " af0");
        ExpectNear13(x.af1_sps, y.af1_sps, s + " af1");
        ExpectNear13(x.sqrt_a_sqrtm, y.sqrt_a_sqrtm, s + " sqrtA");
        ExpectNear13(x.e, y.e, s + " e");
        ExpectNear13(x.i0_rad, y.i0_rad, s + " i0");
        ExpectNear13(x.omega0_rad, y.omega0_rad, s + " Omega0");
        ExpectNear13(x.omega_rad, y.omega_rad, s + " omega");
        ExpectNear13(x.m0_rad, y.m0_rad, s + " M0");
        ExpectNear13(x.delta_n_radps, y.delta_n_radps, s + " dn");
        ExpectNear13(x.omega_dot_radps, y.omega_dot_radps, s + " OmegaDot");
        ExpectNear13(x.idot_radps, y.idot_radps, s + " IDOT");
        ExpectNear13(x.cuc_rad, y.cuc_rad, s + " Cuc");
        ExpectNear13(x.cus_rad, y.cus_rad, s + " Cus");
        ExpectNear13(x.crc_m, y.crc_m, s + " Crc");
        ExpectNear13(x.crs_m, y.crs_m, s + " Crs");
        ExpectNear13(x.cic_rad, y.cic_rad, s + " Cic");
        ExpectNear13(x.cis_rad, y.cis_rad, s + " Cis");
        ExpectNear13(x.tgd_s[0], y.tgd_s[0], s + " TGD");
        if (sys != GnssSystem::kGps) ExpectNear13(x.tgd_s[1], y.tgd_s[1], s + " TGD2");
        EXPECT_NEAR(x.ura_m, y.ura_m, 1e-12) << s;
        // Orbits agree to far below a millimetre (13 significant digits).
        const GpsTime t = x.toe + 300.0;
        EXPECT_LT((ComputeKeplerState(x, t).pos_ecef_m - ComputeKeplerState(y, t).pos_ecef_m).norm(), 1e-4) << s;
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 100);
}

// A real mixed file (GPS, Galileo I/NAV and F/NAV, BeiDou MEO/IGSO/GEO;
// GLONASS is not written): every Keplerian message comes back with the same
// orbit and clock.
TEST(RinexNavWriter, RealMixedFileReadsBackEqual) {
  const std::string rel = "gnss/esbc_mgex_20200625/ESBC00DNK_R_20201770000_01D_MN.rnx";
  SKYGRAPH_REQUIRE_DATA(rel);
  NavData nav;
  ASSERT_TRUE(ReadRinexNav(testing::SharedData(rel), &nav).ok());
  const std::string path = Temp("writer_real_nav.rnx");
  ASSERT_TRUE(WriteRinexNav(path, nav).ok());
  NavData back;
  RinexNavStats stats;
  ASSERT_TRUE(ReadRinexNav(path, &back, &stats).ok());
  EXPECT_EQ(stats.records_skipped, 0);
  EXPECT_EQ(back.NumKepler(), nav.NumKepler() - [&] {
    size_t qzss = 0;  // QZSS is not written either
    for (int prn = 1; prn <= 63; ++prn) qzss += nav.kepler(SatId(GnssSystem::kQzss, prn)).size();
    return qzss;
  }());
  EXPECT_EQ(back.NumGlonass(), 0u);
  int compared = 0;
  for (GnssSystem sys : {GnssSystem::kGps, GnssSystem::kBeidou, GnssSystem::kGalileo}) {
    for (int prn = 1; prn <= 63; ++prn) {
      const auto& a = nav.kepler(SatId(sys, prn));
      const auto& b = back.kepler(SatId(sys, prn));
      ASSERT_EQ(a.size(), b.size()) << SatId(sys, prn).ToString();
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].toe, b[k].toe);
        EXPECT_EQ(a[k].toc, b[k].toc);
        EXPECT_EQ(a[k].data_source, b[k].data_source);
        const GpsTime t = a[k].toe + 600.0;
        const SatState x = ComputeKeplerState(a[k], t), y = ComputeKeplerState(b[k], t);
        EXPECT_LT((x.pos_ecef_m - y.pos_ecef_m).norm(), 1e-3) << a[k].sat.ToString();
        EXPECT_LT(std::abs(x.clock_bias_s - y.clock_bias_s), 1e-15) << a[k].sat.ToString();
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 500);
}

TEST(RinexNavWriter, ConsecutiveMessagesDescribeTheSameOrbit) {
  sim::ConstellationOptions c;
  c.begin = GpsTime(2002, 111600.0);
  const NavData nav = sim::BuildSyntheticConstellation(c);
  for (const SatId sat : {SatId(GnssSystem::kGps, 5), SatId(GnssSystem::kBeidou, 8), SatId(GnssSystem::kBeidou, 25),
                          SatId(GnssSystem::kGalileo, 11)}) {
    const auto& list = nav.kepler(sat);
    ASSERT_GE(list.size(), 2u) << sat.ToString();
    const GpsTime mid = list[0].toe + 0.5 * (list[1].toe - list[0].toe);
    const SatState a = ComputeKeplerState(list[0], mid), b = ComputeKeplerState(list[1], mid);
    // Only the ICD quantisation of the elements differs: centimetres in the
    // orbit, at most one af0 step (2^-31 s = 14 cm) in the clock.
    EXPECT_LT((a.pos_ecef_m - b.pos_ecef_m).norm(), 0.5) << sat.ToString();
    EXPECT_LT(std::abs(a.clock_bias_s - b.clock_bias_s) * 299792458.0, 0.15) << sat.ToString();
    // Orbit radius of the system (GPS 26560 km, BDS MEO 27906 km, IGSO 42164 km, Galileo 29600 km).
    const double r_km = a.pos_ecef_m.norm() / 1e3;
    EXPECT_GT(r_km, 25000.0);
    EXPECT_LT(r_km, 43000.0);
  }
}

TEST(RinexObsWriter, EpochsReadBackEqual) {
  RinexObsWriterOptions o;
  o.signal[static_cast<int>(GnssSystem::kGalileo)] = "1C";
  // Second codes for GPS (L2C) and BeiDou (B3I), none for Galileo.
  o.second_signal[static_cast<int>(GnssSystem::kGps)] = "2L";
  o.second_signal[static_cast<int>(GnssSystem::kBeidou)] = "6I";
  o.approx_position_ecef_m = Eigen::Vector3d(-2417493.4780, 5386255.5832, 2405347.2505);
  const std::string path = Temp("writer_obs.rnx");
  const GpsTime t0(2002, 111600.0);
  auto w = RinexObsWriter::Open(path, o, t0);
  ASSERT_TRUE(w.ok()) << w.message();
  std::vector<ObsEpoch> written;
  for (int k = 0; k < 3; ++k) {
    ObsEpoch e;
    e.time = t0 + k * 0.5;
    e.receiver_clock_offset_s = k == 2 ? 1.25e-4 : 0.0;
    const struct {
      SatId sat;
      const char* code;
    } sats[] = {{SatId(GnssSystem::kGps, 3), "C1C"}, {SatId(GnssSystem::kGalileo, 12), "C1C"},
                {SatId(GnssSystem::kBeidou, 7), "C2I"}, {SatId(GnssSystem::kBeidou, 42), "C2I"}};
    int i = 0;
    for (const auto& s : sats) {
      SatObservation obs;
      obs.sat = s.sat;
      obs.code = s.code;
      obs.pseudorange_m = 21000000.123 + 1000.0 * i + k;
      obs.carrier_cycles = -110000000.456 + 37.0 * i;
      obs.doppler_hz = -1234.567 + i;
      obs.cn0_dbhz = 30.25 + 5 * i;
      if (i == 3) obs.doppler_hz = kMissing;  // a blank field stays blank
      if (s.sat.system() != GnssSystem::kGalileo && i != 3) {  // C42 tracks no second code
        obs.pseudorange2_m = obs.pseudorange_m + 4.321;
        obs.cn0_2_dbhz = obs.cn0_dbhz - 2.0;
      }
      e.sats.push_back(obs);
      ++i;
    }
    w.value()->Write(e);
    written.push_back(e);
  }
  ASSERT_TRUE(w.value()->Close().ok());

  auto r = RinexObsReader::Open(path);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_DOUBLE_EQ(r.value()->header().version, 3.04);
  EXPECT_EQ(r.value()->header().file_system, 'M');
  EXPECT_NEAR((r.value()->header().approx_position_ecef_m - o.approx_position_ecef_m).norm(), 0.0, 1e-4);
  EXPECT_DOUBLE_EQ(r.value()->header().interval_s, 1.0);
  ObsEpoch e;
  size_t k = 0;
  while (r.value()->Next(&e)) {
    ASSERT_LT(k, written.size());
    EXPECT_EQ(e.time, written[k].time);
    EXPECT_NEAR(e.receiver_clock_offset_s, written[k].receiver_clock_offset_s, 1e-12);
    ASSERT_EQ(e.sats.size(), written[k].sats.size());
    for (size_t i = 0; i < e.sats.size(); ++i) {
      const SatObservation &a = written[k].sats[i], &b = e.sats[i];
      EXPECT_EQ(a.sat, b.sat);
      EXPECT_EQ(a.code, b.code);
      EXPECT_NEAR(a.pseudorange_m, b.pseudorange_m, 5e-4);
      EXPECT_NEAR(a.carrier_cycles, b.carrier_cycles, 5e-4);
      EXPECT_NEAR(a.cn0_dbhz, b.cn0_dbhz, 5e-4);
      if (HasValue(a.doppler_hz)) {
        EXPECT_NEAR(a.doppler_hz, b.doppler_hz, 5e-4);
      } else {
        EXPECT_FALSE(HasValue(b.doppler_hz));
      }
      if (HasValue(a.pseudorange2_m)) {
        EXPECT_EQ(b.code2, a.sat.system() == GnssSystem::kGps ? "C2L" : "C6I");
        EXPECT_NEAR(a.pseudorange2_m, b.pseudorange2_m, 5e-4);
        EXPECT_NEAR(a.cn0_2_dbhz, b.cn0_2_dbhz, 5e-4);
      } else {
        EXPECT_TRUE(b.code2.empty()) << b.sat.ToString();
      }
    }
    ++k;
  }
  EXPECT_EQ(k, written.size());
  EXPECT_EQ(r.value()->stats().epochs_skipped, 0);
}

TEST(RinexObsWriter, RejectsInvalidOptions) {
  {
    RinexObsWriterOptions o;
    o.second_signal[static_cast<int>(GnssSystem::kGps)] = "1W";  // same band as the first signal
    EXPECT_NE(o.Validate().find("another band"), std::string::npos) << o.Validate();
    o.second_signal[static_cast<int>(GnssSystem::kGps)] = "";
    o.second_signal[static_cast<int>(GnssSystem::kGlonass)] = "2C";  // no first signal
    EXPECT_NE(o.Validate().find("no first"), std::string::npos) << o.Validate();
  }
  RinexObsWriterOptions o;
  o.signal.fill("");
  EXPECT_FALSE(o.Validate().empty());
  o.signal[0] = "1";
  EXPECT_NE(o.Validate().find("two characters"), std::string::npos);
  EXPECT_FALSE(RinexObsWriter::Open(Temp("bad.rnx"), o, GpsTime(2002, 0.0)).ok());
}

TEST(FormatNavReal, FixedWidth) {
  EXPECT_EQ(FormatNavReal(0.0), " 0.000000000000E+00");
  EXPECT_EQ(FormatNavReal(-3.450773656368e-04), "-3.450773656368E-04");
  EXPECT_EQ(FormatNavReal(5153.975330353), " 5.153975330353E+03");
  EXPECT_EQ(FormatNavReal(1e-200).size(), 19u);
}

}  // namespace
}  // namespace skygraph
