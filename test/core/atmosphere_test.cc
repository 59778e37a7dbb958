#include "core/atmosphere.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/constants.h"

namespace skygraph {
namespace {

KlobucharCoefficients TextbookCoefficients() {
  KlobucharCoefficients k;
  k.alpha = {0.3820e-7, 0.1490e-7, -0.1790e-6, 0.0};
  k.beta = {0.1430e6, 0.0, -0.3280e6, 0.1130e6};
  k.valid = true;
  return k;
}

TEST(Klobuchar, TextbookExample) {
  // The classic worked example (user at 40 N, 100 W, satellite at azimuth
  // 210 deg, elevation 20 deg, GPS time of week 593100 s): 79.335 ns = 23.784 m.
  const Llh rx{40.0 * kDegToRad, -100.0 * kDegToRad, 0.0};
  const AzEl ae{210.0 * kDegToRad, 20.0 * kDegToRad};
  EXPECT_NEAR(KlobucharGpsDelayL1(TextbookCoefficients(), GpsTime(1000, 593100.0), rx, ae), 23.784147, 1e-5);
}

TEST(Klobuchar, NightTermOnlyWithZeroAmplitude) {
  KlobucharCoefficients k;
  k.valid = true;  // all-zero alpha: only the 5 ns night-time term, times the obliquity at zenith
  const Llh rx{22.3 * kDegToRad, 114.2 * kDegToRad, 0.0};
  const double f = 1.0 + 16.0 * std::pow(0.53 - 0.5, 3.0);
  EXPECT_NEAR(KlobucharGpsDelayL1(k, GpsTime(2051, 1000.0), rx, AzEl{0.0, kPi / 2}), kSpeedOfLight_mps * 5e-9 * f,
              1e-9);
}

TEST(Klobuchar, InvalidCoefficientsOrBelowHorizonGiveZero) {
  const Llh rx{22.3 * kDegToRad, 114.2 * kDegToRad, 0.0};
  EXPECT_EQ(KlobucharGpsDelayL1(KlobucharCoefficients{}, GpsTime(2051, 1000.0), rx, AzEl{0.0, 0.5}), 0.0);
  EXPECT_EQ(KlobucharGpsDelayL1(TextbookCoefficients(), GpsTime(2051, 1000.0), rx, AzEl{0.0, -0.1}), 0.0);
  EXPECT_EQ(KlobucharBdsDelayB1I(KlobucharCoefficients{}, GpsTime(2051, 1000.0), rx, AzEl{0.0, 0.5}), 0.0);
}

TEST(Klobuchar, BeidouNightTermAndDaytimePeak) {
  KlobucharCoefficients k;
  k.valid = true;
  const Llh rx{22.3 * kDegToRad, 114.2 * kDegToRad, 0.0};
  // Zenith, zero amplitude: 5 ns exactly (mapping 1 at zenith).
  EXPECT_NEAR(KlobucharBdsDelayB1I(k, GpsTime(2051, 1000.0), rx, AzEl{0.0, kPi / 2}), kSpeedOfLight_mps * 5e-9, 1e-9);
  // With an amplitude, the delay at 14 h local time exceeds the night value.
  k.alpha = {2.0e-8, 0.0, 0.0, 0.0};
  k.beta = {1.0e5, 0.0, 0.0, 0.0};
  // Local time 14 h at lon 114.2 E: BDT sow of day = 14 h - 114.2/15 h.
  const double sod = 14.0 * 3600.0 - 114.2 / 15.0 * 3600.0;
  const GpsTime t = GpsTime::FromBdt(700, sod);
  EXPECT_NEAR(KlobucharBdsDelayB1I(k, t, rx, AzEl{0.0, kPi / 2}), kSpeedOfLight_mps * (5e-9 + 2.0e-8), 0.05);
}

TEST(Saastamoinen, StandardAtmosphereValues) {
  // Sea level, 45 deg latitude: hydrostatic 2.3070 m + wet 0.1205 m (70 % humidity, 15 C).
  const Llh rx{45.0 * kDegToRad, 0.0, 0.0};
  EXPECT_NEAR(SaastamoinenDelay(rx, kPi / 2), 2.427455, 1e-5);
  EXPECT_NEAR(SaastamoinenDelay(rx, 10.0 * kDegToRad), 13.979158, 1e-4);
  EXPECT_LT(SaastamoinenDelay(Llh{45.0 * kDegToRad, 0.0, 2000.0}, kPi / 2), 2.0);  // less air above
  EXPECT_EQ(SaastamoinenDelay(rx, -0.01), 0.0);
  EXPECT_EQ(SaastamoinenDelay(Llh{0, 0, 20000.0}, 1.0), 0.0);
}

// The UNB3m climatology: its table rows, the season's phase (coldest on
// day 28 in the north, 211 in the south), linear between the rows, constant
// beyond 15 and 75 degrees; and the wet delay it gives in a tropical summer
// is larger than the standard atmosphere's.
TEST(Unb3m, TableRowsSeasonsAndInterpolation) {
  const double deg = kDegToRad;
  TroposphereOptions t = Unb3mSeaLevelWeather(45.0 * deg, 28.0);  // mid-latitude winter
  EXPECT_NEAR(t.sea_level_pressure_hpa, 1015.75 + 2.25, 1e-9);
  EXPECT_NEAR(t.sea_level_temperature_c, 283.15 - 11.0 - 273.15, 1e-9);
  EXPECT_NEAR(t.relative_humidity, 0.77, 1e-12);
  t = Unb3mSeaLevelWeather(45.0 * deg, 28.0 + 365.25 / 2.0);  // summer
  EXPECT_NEAR(t.sea_level_temperature_c, 283.15 + 11.0 - 273.15, 1e-9);
  EXPECT_NEAR(t.relative_humidity, 0.75, 1e-12);
  const TroposphereOptions south = Unb3mSeaLevelWeather(-45.0 * deg, 211.0);  // southern winter
  EXPECT_NEAR(south.sea_level_temperature_c, 283.15 - 11.0 - 273.15, 1e-9);
  // Tropics: no season; beyond the table, its last rows.
  for (const double doy : {1.0, 100.0, 200.0}) {
    const TroposphereOptions tropics = Unb3mSeaLevelWeather(5.0 * deg, doy);
    EXPECT_NEAR(tropics.sea_level_pressure_hpa, 1013.25, 1e-9);
    EXPECT_NEAR(tropics.sea_level_temperature_c, 26.5, 1e-9);
    EXPECT_NEAR(tropics.relative_humidity, 0.75, 1e-12);
  }
  EXPECT_NEAR(Unb3mSeaLevelWeather(89.0 * deg, 28.0).sea_level_temperature_c, 263.65 - 14.5 - 273.15, 1e-9);
  // Half way between 15 and 30 degrees at the equinox-like day 28 + 91.3 (cos = 0): the mean of the rows.
  t = Unb3mSeaLevelWeather(22.5 * deg, 28.0 + 365.25 / 4.0);
  EXPECT_NEAR(t.sea_level_pressure_hpa, 0.5 * (1013.25 + 1017.25), 1e-9);
  EXPECT_NEAR(t.sea_level_temperature_c, 0.5 * (299.65 + 294.15) - 273.15, 1e-9);
  EXPECT_NEAR(t.relative_humidity, 0.775, 1e-12);
  // Hong Kong in April: warmer and wetter than the standard atmosphere, so
  // a longer zenith delay (the wet part), and the same hydrostatic part
  // within 1 cm.
  const Llh hk{22.3 * deg, 114.2 * deg, 0.0};
  const double standard = SaastamoinenDelay(hk, kPi / 2);
  const double climatology = SaastamoinenDelay(hk, kPi / 2, Unb3mSeaLevelWeather(hk.lat_rad, 113.0));
  EXPECT_GT(climatology - standard, 0.08);
  EXPECT_LT(climatology - standard, 0.20);
}

}  // namespace
}  // namespace skygraph
