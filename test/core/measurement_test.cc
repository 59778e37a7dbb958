// UpdateGeometry: Sagnac-rotated geometry, angles and atmosphere at the
// receiver, and the reuse of the atmosphere over the last iterations.
// BuildMeasurementSet with two codes: the ionosphere-free combination and
// its group delays per system; the smoothing of the dual-frequency delay.
#include "core/measurement.h"

#include <gtest/gtest.h>

#include <random>

#include "core/constants.h"
#include "test/support/synthetic_sky.h"

namespace skygraph {
namespace {

using testing::HongKongEcef;
using testing::MakeSky;
using testing::OpenSky;
using testing::SkySat;

NavData NavWithIono() {
  NavData nav;
  // Broadcast GPS coefficients of a typical day (brdc1820.10n).
  nav.gps_iono.alpha = {0.1397e-07, 0.2235e-07, -0.1192e-06, -0.1192e-06};
  nav.gps_iono.beta = {0.1044e+06, 0.9830e+05, -0.1966e+06, -0.3932e+06};
  nav.gps_iono.valid = true;
  return nav;
}

TEST(UpdateGeometry, RecoversTheSkyOfTheFixture) {
  const Eigen::Vector3d rx = HongKongEcef();
  MeasurementSet set = MakeSky(rx, OpenSky(), {});
  UpdateGeometry(rx, NavWithIono(), MeasurementOptions{}, &set);
  const std::vector<SkySat> sky = OpenSky();
  for (size_t i = 0; i < sky.size(); ++i) {
    const Measurement& m = set.meas[i];
    EXPECT_NEAR(m.azel.elevation_rad * kRadToDeg, sky[i].elevation_deg, 1e-6) << m.sat.ToString();
    EXPECT_NEAR(m.range_m, 2.2e7, 1e-3);
    EXPECT_GT(m.iono_m, 0.5);
    EXPECT_GT(m.tropo_m, 2.0);
  }
}

// --tropo_weather=unb3m: each satellite's delay is Saastamoinen with the
// climatology's weather of the receiver's latitude and the epoch's day.
TEST(UpdateGeometry, TroposphereWeatherFromTheClimatology) {
  const Eigen::Vector3d rx = HongKongEcef();
  const GpsTime t(2051, 46800.0);
  MeasurementSet standard = MakeSky(rx, OpenSky(), {}, t);
  UpdateGeometry(rx, NavWithIono(), MeasurementOptions{}, &standard);
  MeasurementOptions options;
  options.tropo_weather = TropoWeather::kUnb3m;
  MeasurementSet climatology = MakeSky(rx, OpenSky(), {}, t);
  UpdateGeometry(rx, NavWithIono(), options, &climatology);
  const Llh llh = EcefToLlh(rx);
  const CalendarTime cal = t.ToCalendar();
  const TroposphereOptions weather =
      Unb3mSeaLevelWeather(llh.lat_rad, DayOfYear(cal) + (cal.hour + cal.minute / 60.0) / 24.0);
  for (size_t i = 0; i < standard.meas.size(); ++i) {
    const Measurement& m = climatology.meas[i];
    EXPECT_DOUBLE_EQ(m.tropo_m, SaastamoinenDelay(llh, m.azel.elevation_rad, weather)) << m.sat.ToString();
    EXPECT_GT(m.tropo_m, standard.meas[i].tropo_m) << m.sat.ToString();  // Hong Kong: warmer and wetter
  }
}

TEST(UpdateGeometry, AtmosphereIsReusedOnlyOverTheLastCentimetre) {
  const Eigen::Vector3d rx = HongKongEcef();
  const NavData nav = NavWithIono();
  const MeasurementOptions options;
  const Eigen::Vector3d up = EnuToEcef(Eigen::Vector3d(0, 0, 1.0), rx) - rx;  // 1 m up

  MeasurementSet set = MakeSky(rx, OpenSky(), {});
  UpdateGeometry(rx, nav, options, &set);
  const double tropo0 = set.meas[0].tropo_m, iono0 = set.meas[0].iono_m;
  const double el0 = set.meas[0].azel.elevation_rad;

  // 5 mm up: the atmosphere is kept, the angles and ranges are not.
  UpdateGeometry(rx + 0.005 * up, nav, options, &set);
  EXPECT_EQ(set.meas[0].tropo_m, tropo0);
  EXPECT_EQ(set.meas[0].iono_m, iono0);
  EXPECT_NEAR(set.meas[0].range_m, 2.2e7 - 0.005 * std::sin(el0), 1e-6);

  // 100 m up: recomputed; Saastamoinen falls by about 0.3 mm per metre at zenith.
  UpdateGeometry(rx + 100.0 * up, nav, options, &set);
  const double mapping = 1.0 / std::sin(set.meas[0].azel.elevation_rad);
  EXPECT_LT(set.meas[0].tropo_m, tropo0 - 0.02 * mapping);
  EXPECT_GT(set.meas[0].tropo_m, tropo0 - 0.04 * mapping);

  // The error of the reuse bound: 1 cm of height changes the delay by < 30 um.
  MeasurementSet fresh = MakeSky(rx, OpenSky(), {});
  UpdateGeometry(rx + 0.0099 * up, nav, options, &fresh);
  for (size_t i = 0; i < fresh.meas.size(); ++i) {
    MeasurementSet a = MakeSky(rx, OpenSky(), {});
    UpdateGeometry(rx, nav, options, &a);
    EXPECT_LT(std::abs(fresh.meas[i].tropo_m - a.meas[i].tropo_m), 3e-5);
  }

  // From the centre of the Earth (the first iteration) nothing is computed.
  MeasurementSet origin = MakeSky(rx, OpenSky(), {});
  UpdateGeometry(Eigen::Vector3d::Zero(), nav, options, &origin);
  EXPECT_EQ(origin.meas[0].tropo_m, 0.0);
  EXPECT_FALSE(origin.atmosphere_at_ecef_m.allFinite());
  UpdateGeometry(rx, nav, options, &origin);
  EXPECT_NEAR(origin.meas[0].tropo_m, tropo0, 1e-12);
}

// A MEO orbit (G01 of hksc1180.19n) for any satellite, toe = toc = t.
KeplerEphemeris Orbit(SatId sat, GpsTime t) {
  KeplerEphemeris eph;
  eph.sat = sat;
  eph.toc = eph.toe = eph.ttr = t;
  eph.toe_sow_s = t.tow_s();
  eph.week = t.week();
  eph.m0_rad = 2.214944693794;
  eph.e = 8.707020082511e-03;
  eph.sqrt_a_sqrtm = 5.153657373428e+03;
  eph.omega0_rad = -2.355786246810;
  eph.i0_rad = 9.752761803733e-01;
  eph.omega_rad = 6.931059621197e-01;
  eph.omega_dot_radps = -8.031048714940e-09;
  eph.ura_m = 2.0;
  // The mean anomaly that puts the satellite highest above Hong Kong.
  const Llh rx = EcefToLlh(HongKongEcef());
  double best = -1.0;
  for (double m0 = 0.0; m0 < 2.0 * kPi; m0 += 0.05) {
    KeplerEphemeris e = eph;
    e.m0_rad = m0;
    const double el =
        AzElFromEnu(RotationEnuFromEcef(rx) * (ComputeKeplerState(e, t).pos_ecef_m - HongKongEcef())).elevation_rad;
    if (el > best) {
      best = el;
      eph.m0_rad = m0;
    }
  }
  return eph;
}

struct DualCase {
  const char* name;
  SatId sat;
  Band band1, band2;
  std::array<double, 2> tgd_s;
  int data_source;
  GroupDelayModel model;
  // Group delay of the combination in units of the first-band delay terms:
  // expected = IF - c * expected_gd_s(tgd, gamma).
  double (*expected_gd_s)(const std::array<double, 2>& tgd, double gamma);
};

double Gamma(double f1, double f2) { return (f1 / f2) * (f1 / f2); }

// P1, P2 of one satellite through BuildMeasurementSet and UpdateGeometry
// (no troposphere): CorrectedPseudorange - c dts, the corrected code.
double CorrectedCode(const KeplerEphemeris& eph, Band band1, Band band2, double p1, double p2, IonoModel iono,
                     GroupDelayModel model, Measurement* out = nullptr) {
  NavData nav;
  if (eph.sat.system() == GnssSystem::kGlonass) {
    GlonassEphemeris g;
    g.sat = eph.sat;
    g.toe = g.tof = eph.toe;
    g.pos_m = Eigen::Vector3d(1.0e7, 2.0e7, 1.2e7);
    g.vel_mps = Eigen::Vector3d(1000.0, -500.0, 2000.0);
    g.freq_num = -4;
    nav.Add(g);
  } else {
    nav.Add(eph);
  }
  nav.Finalize();
  ObsEpoch epoch;
  epoch.time = eph.toe + 30.0;
  SatObservation o;
  o.sat = eph.sat;
  o.band = band1;
  o.code = "C1C";
  o.pseudorange_m = p1;
  o.band2 = band2;
  o.code2 = "C2W";
  o.pseudorange2_m = p2;
  epoch.sats.push_back(o);
  MeasurementOptions mo;
  mo.iono = iono;
  mo.troposphere = false;
  mo.group_delay = model;
  mo.ephemeris.max_age_glonass_s = 3600.0;
  MeasurementSet set = BuildMeasurementSet(epoch, nav, mo);
  EXPECT_EQ(set.meas.size(), 1u);
  UpdateGeometry(HongKongEcef(), NavWithIono(), mo, &set);
  if (out != nullptr) *out = set.meas[0];
  return set.meas[0].CorrectedPseudorange() - set.meas[0].sat_clock_m;
}

TEST(DualFrequency, IonosphereFreeCodeAndGroupDelaysPerSystem) {
  const GpsTime t(2050, 561600.0);
  const double p1 = 22000000.0, p2 = 22000004.2;
  const DualCase cases[] = {
      // GPS L1/L2: the broadcast clock refers to this combination; TGD cancels (IS-GPS-200).
      {"GPS L1/L2",
       SatId(GnssSystem::kGps, 1),
       Band::kL1,
       Band::kL2,
       {5.6e-9, 0.0},
       0,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>&, double) { return 0.0; }},
      // GPS L1/L5 without ISCs: TGD stays (IS-GPS-705).
      {"GPS L1/L5",
       SatId(GnssSystem::kGps, 1),
       Band::kL1,
       Band::kL5,
       {5.6e-9, 0.0},
       0,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>& tgd, double) { return tgd[0]; }},
      // Galileo I/NAV clock (E1/E5b): E1/E5b is free of BGDs, E1/E5a keeps BGD_b - BGD_a.
      {"Galileo I/NAV E1/E5b",
       SatId(GnssSystem::kGalileo, 11),
       Band::kL1,
       Band::kE5b,
       {2.1e-9, 2.5e-9},
       kGalInavE1B | kGalInavE5b,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>&, double) { return 0.0; }},
      {"Galileo I/NAV E1/E5a",
       SatId(GnssSystem::kGalileo, 11),
       Band::kL1,
       Band::kL5,
       {2.1e-9, 2.5e-9},
       kGalInavE1B | kGalInavE5b,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>& tgd, double) { return tgd[1] - tgd[0]; }},
      // F/NAV clock (E1/E5a): that combination is free of BGDs...
      {"Galileo F/NAV E1/E5a",
       SatId(GnssSystem::kGalileo, 11),
       Band::kL1,
       Band::kL5,
       {2.1e-9, 2.5e-9},
       kGalFnavE5a,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>&, double) { return 0.0; }},
      // ...unless the message is taken as I/NAV, as RTKLIB 2.4.3 does.
      {"Galileo F/NAV E1/E5a rtklib243",
       SatId(GnssSystem::kGalileo, 11),
       Band::kL1,
       Band::kL5,
       {2.1e-9, 2.5e-9},
       kGalFnavE5a,
       GroupDelayModel::kRtklib243,
       [](const std::array<double, 2>& tgd, double) { return tgd[1] - tgd[0]; }},
      // BeiDou: the clock refers to B3I; TGD1 is B1I's delay, TGD2 B2I's.
      {"BeiDou B1I/B3I",
       SatId(GnssSystem::kBeidou, 21),
       Band::kB1I,
       Band::kB3I,
       {1.42e-8, -1.04e-8},
       0,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>& tgd, double g) { return g * tgd[0] / (g - 1.0); }},
      {"BeiDou B1I/B2I",
       SatId(GnssSystem::kBeidou, 21),
       Band::kB1I,
       Band::kB2I,
       {1.42e-8, -1.04e-8},
       0,
       GroupDelayModel::kIcd,
       [](const std::array<double, 2>& tgd, double g) { return (g * tgd[0] - tgd[1]) / (g - 1.0); }},
  };
  for (const DualCase& c : cases) {
    KeplerEphemeris eph = Orbit(c.sat, t);
    eph.tgd_s = c.tgd_s;
    eph.data_source = c.data_source;
    const double g = Gamma(BandFrequencyHz(c.band1), BandFrequencyHz(c.band2));
    const double iono_free = (g * p1 - p2) / (g - 1.0);
    Measurement m;
    const double corrected = CorrectedCode(eph, c.band1, c.band2, p1, p2, IonoModel::kIonoFree, c.model, &m);
    EXPECT_NEAR(corrected, iono_free - kSpeedOfLight_mps * c.expected_gd_s(c.tgd_s, g), 1e-6) << c.name;
    EXPECT_TRUE(m.iono_from_dual) << c.name;
    EXPECT_DOUBLE_EQ(m.iono_m, m.iono_dual_m) << c.name;
    EXPECT_GT(m.iono_m, 1.0) << c.name;  // 4.2 m of code difference is mostly ionosphere
    // Single frequency: the first band's own delay.
    Measurement single;
    CorrectedCode(eph, c.band1, c.band2, p1, p2, IonoModel::kNone, c.model, &single);
    EXPECT_FALSE(single.iono_from_dual);
    EXPECT_EQ(single.iono_m, 0.0);
    EXPECT_NEAR(single.group_delay_m, m.group_delay_m, 1e-12) << c.name;
  }
  // GLONASS G1/G2 of channel -4: f1/f2 = 9/7 for every channel, no group delay.
  KeplerEphemeris glo;
  glo.sat = SatId(GnssSystem::kGlonass, 7);
  glo.toe = t;
  Measurement m;
  const double corrected =
      CorrectedCode(glo, Band::kG1, Band::kG2, p1, p2, IonoModel::kIonoFree, GroupDelayModel::kIcd, &m);
  EXPECT_DOUBLE_EQ(m.frequency_hz, kFreqG1_hz - 4 * kFreqG1Step_hz);
  EXPECT_DOUBLE_EQ(m.frequency2_hz, kFreqG2_hz - 4 * kFreqG2Step_hz);
  const double g = (9.0 / 7.0) * (9.0 / 7.0);
  EXPECT_NEAR(corrected, (g * p1 - p2) / (g - 1.0), 1e-6);
}

TEST(DualFrequency, IonoFreeRejectsSingleFrequencyAutoUsesKlobuchar) {
  const GpsTime t(2050, 561600.0);
  const KeplerEphemeris eph = Orbit(SatId(GnssSystem::kGps, 1), t);
  Measurement m;
  CorrectedCode(eph, Band::kL1, Band::kUnknown, 22000000.0, kMissing, IonoModel::kIonoFree, GroupDelayModel::kIcd, &m);
  EXPECT_EQ(m.unavailable, Rejection::kNoSecondFrequency);
  EXPECT_STREQ(RejectionName(m.unavailable), "no_second_frequency");
  CorrectedCode(eph, Band::kL1, Band::kUnknown, 22000000.0, kMissing, IonoModel::kAuto, GroupDelayModel::kIcd, &m);
  EXPECT_TRUE(m.Modelled());
  EXPECT_FALSE(m.iono_from_dual);
  Measurement klobuchar;
  CorrectedCode(eph, Band::kL1, Band::kUnknown, 22000000.0, kMissing, IonoModel::kKlobuchar, GroupDelayModel::kIcd,
                &klobuchar);
  EXPECT_GT(klobuchar.iono_m, 0.5);
  EXPECT_DOUBLE_EQ(m.iono_m, klobuchar.iono_m);
  IonoModel model;
  for (const char* name : {"none", "klobuchar", "iono_free", "auto"}) {
    ASSERT_TRUE(ParseIonoModel(name, &model));
    EXPECT_STREQ(IonoModelName(model), name);
  }
  EXPECT_FALSE(ParseIonoModel("dual", &model));
}

// A slant delay growing by 1 cm/s: reproduced exactly by the line fit;
// 1.3 m of white noise (GPS L1/L2 code noise of 0.6 m) on it: once the
// window is full the smoothed delay is about 1/5 as noisy; a 20 m jump
// restarts the fit.
TEST(DualFrequencyIonosphere, KeepsTheTrendRemovesTheNoiseAndRestartsOnJumps) {
  DualFrequencyIonosphereOptions o;
  o.window_s = 120.0;
  for (const double sigma : {0.0, 1.3}) {
    DualFrequencyIonosphere smoother(o);
    std::mt19937 rng(3);
    std::normal_distribution<double> noise(0.0, 1.0);
    double sum_sq = 0.0, raw_sq = 0.0;
    int n = 0;
    double last_noise = 1.0;
    for (int k = 0; k < 400; ++k) {
      MeasurementSet set;
      set.time = GpsTime(2050, 100000.0 + k);
      Measurement m;
      m.sat = SatId(GnssSystem::kGps, 5);
      m.code2 = "C2W";
      const double truth = 5.0 + 0.01 * k + (k >= 300 ? 20.0 : 0.0);
      const double e = sigma * noise(rng);
      m.iono_dual_m = truth + e;
      set.meas.push_back(m);
      Measurement other;  // a single-frequency satellite is left alone
      other.sat = SatId(GnssSystem::kGps, 6);
      set.meas.push_back(other);
      smoother.Apply(&set);
      EXPECT_FALSE(std::isfinite(set.meas[1].iono_dual_m));
      if (k >= 150 && k < 300) {
        const double err = set.meas[0].iono_dual_m - truth;
        if (sigma == 0.0) {
          EXPECT_NEAR(err, 0.0, 1e-9) << k;
        }
        sum_sq += err * err;
        raw_sq += e * e;
        ++n;
        last_noise = set.meas[0].iono_dual_noise;
      }
      if (k == 300) {
        EXPECT_NEAR(set.meas[0].iono_dual_m, truth + e, 1e-9);  // restarted: the raw delay
      }
    }
    EXPECT_EQ(smoother.restarts(), 1);
    if (sigma > 0.0) {
      EXPECT_LT(std::sqrt(sum_sq / n), 0.3 * std::sqrt(raw_sq / n));
    }
    // Leverage of the end point of a 121-sample line: (4n - 2) / (n (n + 1)) = 0.0327.
    EXPECT_NEAR(last_noise, (4.0 * 121 - 2.0) / (121.0 * 122.0), 1e-9);
  }
}

// Calibration of the broadcast model: dual-frequency delays that are 2.5
// times Klobuchar plus a receiver inter-frequency bias of 3 m (and 0.5 m of
// code noise): the filter's scale goes to 2.5, its bias to 3 m, and a
// single-frequency satellite of the same clock group gets 2.5 K (the bias
// is between the two codes, not in the tracked code's delay). With delays
// that are Klobuchar (plus the same bias) the scale used stays exactly 1.
// Both with the per-satellite bias states (the default) and without.
TEST(DualFrequencyIonosphere, CalibratesTheBroadcastModelScaleAndReceiverBias) {
  constexpr int kEpochs = 1800;
  const NavData nav = NavWithIono();
  const MeasurementOptions mo;
  for (const double sat_bias_sigma : {0.0, DualFrequencyIonosphereOptions{}.sat_bias_sigma_m}) {
    for (const double truth_scale : {2.5, 1.0}) {
      SCOPED_TRACE("sat_bias_sigma_m " + std::to_string(sat_bias_sigma) + ", truth " + std::to_string(truth_scale));
      DualFrequencyIonosphereOptions options;
      options.sat_bias_sigma_m = sat_bias_sigma;
      DualFrequencyIonosphere iono(options);
      std::mt19937 rng(11);
      std::normal_distribution<double> noise(0.0, 0.5);
      MeasurementSet set;
      for (int k = 0; k < kEpochs; ++k) {
        set = MakeSky(HongKongEcef(), OpenSky(), {}, GpsTime(2051, 46800.0 + k));
        UpdateGeometry(HongKongEcef(), nav, MeasurementOptions{}, &set);  // Klobuchar at the receiver
        for (size_t i = 0; i < set.meas.size(); ++i) {
          Measurement& m = set.meas[i];
          if (m.sat.system() != GnssSystem::kGps || i == 0) continue;  // G02 and BeiDou: single frequency
          m.code2 = "C2W";
          m.iono_dual_m = truth_scale * m.iono_klobuchar_m + 3.0 + noise(rng);
        }
        iono.Apply(&set, nav, mo, HongKongEcef());
      }
      const DualFrequencyIonosphere::Calibration& gps = iono.calibration(0);
      ASSERT_TRUE(gps.active);
      EXPECT_FALSE(iono.calibration(3).active);  // no BeiDou satellite has two codes
      MeasurementOptions automatic;
      automatic.iono = IonoModel::kAuto;
      const Measurement g02_before = set.meas[0];
      set.atmosphere_at_ecef_m.setConstant(std::numeric_limits<double>::quiet_NaN());  // not the reuse of the last call
      UpdateGeometry(HongKongEcef(), nav, automatic, &set);
      const Measurement& g02 = set.meas[0];
      EXPECT_FALSE(std::isfinite(g02_before.iono_dual_m));
      if (truth_scale > 1.0) {
        EXPECT_NEAR(gps.scale, 2.5, 0.1);
        EXPECT_NEAR(gps.bias_m, 3.0, 0.5);
        EXPECT_DOUBLE_EQ(g02.iono_scale, gps.scale);  // far beyond the significance: used in full
        EXPECT_NEAR(g02.iono_m, 2.5 * g02.iono_klobuchar_m, 0.1 * g02.iono_klobuchar_m);
        EXPECT_NEAR(g02.iono_bias_m, 3.0, 0.5);
        EXPECT_GT(g02.iono_var_m2, 0.0);
      } else {
        EXPECT_DOUBLE_EQ(g02.iono_scale, 1.0);  // not significant: the model's own scale
        EXPECT_DOUBLE_EQ(g02.iono_m, g02.iono_klobuchar_m);
        EXPECT_NEAR(g02.iono_bias_m, 3.0, 0.3);
      }
      // BeiDou (no calibration): Klobuchar as it is.
      const Measurement& c07 = set.meas[8];
      EXPECT_EQ(c07.sat.system(), GnssSystem::kBeidou);
      EXPECT_DOUBLE_EQ(c07.iono_m, c07.iono_klobuchar_m);
      // The batch's second look: an early epoch (scale 1 then) gets the
      // scale used at the end; BeiDou, never calibrated, keeps its own.
      MeasurementSet early = set;
      for (Measurement& m : early.meas) m.iono_scale = 1.0;
      EXPECT_EQ(iono.ApplyFinalScale(&early), truth_scale > 1.0);
      EXPECT_DOUBLE_EQ(early.meas[0].iono_scale, iono.UsedScale(0));
      EXPECT_DOUBLE_EQ(early.meas[8].iono_scale, 1.0);
      EXPECT_DOUBLE_EQ(iono.UsedScale(3), 1.0);
      if (truth_scale > 1.0) {
        EXPECT_TRUE(std::isnan(early.atmosphere_at_ecef_m.x()));  // recomputed at the next UpdateGeometry
        UpdateGeometry(HongKongEcef(), nav, automatic, &early);
        EXPECT_NEAR(early.meas[0].iono_m, gps.scale * early.meas[0].iono_klobuchar_m, 1e-9);
      }
    }
  }
}

// A quiet ionosphere (the delays are Klobuchar, plus the receiver's 3 m)
// seen through per-satellite code biases that no group delay removes
// (+-0.4 m, constant over the pass, as GPS P1-C1 where C1 stands for P1):
// without the per-satellite states the filter counts each satellite's bias
// again every epoch and finds a scale "significant" that is not there; with
// them (the default) the scale used stays 1. The same biases under a 2.5
// times Klobuchar ionosphere: the scale is still found. 30 minutes, 1 Hz.
TEST(DualFrequencyIonosphere, PerSatelliteBiasesDoNotMakeAScale) {
  constexpr int kEpochs = 1800;
  const NavData nav = NavWithIono();
  const MeasurementOptions mo;
  const std::vector<double> sat_bias = {0.0, 0.4, -0.4, 0.3, -0.3, 0.4, -0.4, 0.3, -0.3, 0.2, -0.2, 0.4};
  struct Case {
    bool states;  // the defaults (per-satellite states); else the filter of scale and bias alone
    double truth_scale;
    bool scale_used;
  };
  DualFrequencyIonosphereOptions without;
  without.sat_bias_sigma_m = 0.0;
  without.scale_model_sigma = 0.0;
  for (const Case& c : {Case{false, 1.0, true}, Case{true, 1.0, false}, Case{true, 2.5, true}}) {
    SCOPED_TRACE(std::string(c.states ? "states" : "no states") + ", truth " + std::to_string(c.truth_scale));
    DualFrequencyIonosphere iono(c.states ? DualFrequencyIonosphereOptions{} : without);
    std::mt19937 rng(12);
    std::normal_distribution<double> noise(0.0, 0.3);
    MeasurementSet set;
    for (int k = 0; k < kEpochs; ++k) {
      set = MakeSky(HongKongEcef(), OpenSky(), {}, GpsTime(2051, 46800.0 + k));
      UpdateGeometry(HongKongEcef(), nav, MeasurementOptions{}, &set);
      for (size_t i = 0; i < set.meas.size(); ++i) {
        Measurement& m = set.meas[i];
        if (m.sat.system() != GnssSystem::kGps || i == 0) continue;
        m.code2 = "C2W";
        m.iono_dual_m = c.truth_scale * m.iono_klobuchar_m + 3.0 + sat_bias[i % sat_bias.size()] + noise(rng);
      }
      iono.Apply(&set, nav, mo, HongKongEcef());
    }
    MeasurementOptions automatic;
    automatic.iono = IonoModel::kAuto;
    set.atmosphere_at_ecef_m.setConstant(std::numeric_limits<double>::quiet_NaN());
    UpdateGeometry(HongKongEcef(), nav, automatic, &set);
    const Measurement& g02 = set.meas[0];
    if (c.scale_used) {
      EXPECT_GT(std::abs(g02.iono_scale - 1.0), 0.05);
      if (c.truth_scale > 1.0) {
        // Found and used in full, though the satellites' states take a part
        // of it (1.86 here: these biases happen to follow the model's delay;
        // the filter without the states ends at 2.07 and at 0.57 on the
        // quiet day).
        EXPECT_GT(g02.iono_scale, 1.5);
        EXPECT_LT(g02.iono_scale, 2.7);
      }
    } else {
      EXPECT_DOUBLE_EQ(g02.iono_scale, 1.0);
      EXPECT_DOUBLE_EQ(g02.iono_m, g02.iono_klobuchar_m);
    }
  }
}

}  // namespace
}  // namespace skygraph
