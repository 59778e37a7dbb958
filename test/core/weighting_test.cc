#include "core/weighting.h"

#include <cmath>

#include <gtest/gtest.h>

#include "core/constants.h"

namespace skygraph {
namespace {

TEST(PaperWeighting, EndPointsOfEquation8) {
  const PaperWeightingOptions o;  // Table I: T 45, a 30, A 32, F 10
  // At and above T the factor is 1, whatever the elevation.
  EXPECT_DOUBLE_EQ(PaperVarianceFactor(10.0 * kDegToRad, 45.0, o), 1.0);
  EXPECT_DOUBLE_EQ(PaperVarianceFactor(80.0 * kDegToRad, 50.0, o), 1.0);
  // At S = F the C/N0 term equals A: A / sin^2(el).
  EXPECT_NEAR(PaperVarianceFactor(kPi / 2, 10.0, o), 32.0, 1e-12);
  EXPECT_NEAR(PaperVarianceFactor(30.0 * kDegToRad, 10.0, o), 32.0 / 0.25, 1e-9);
  // Just below T the C/N0 term tends to 1: 1 / sin^2(el).
  EXPECT_NEAR(PaperVarianceFactor(30.0 * kDegToRad, 45.0 - 1e-9, o), 4.0, 1e-6);
  // Below F it is clamped at F; a missing C/N0 is treated as F.
  EXPECT_DOUBLE_EQ(PaperVarianceFactor(kPi / 2, 5.0, o), PaperVarianceFactor(kPi / 2, 10.0, o));
  EXPECT_DOUBLE_EQ(PaperVarianceFactor(kPi / 2, std::nan(""), o), 32.0);
}

TEST(PaperWeighting, HandValueAndMonotonic) {
  const PaperWeightingOptions o;
  // S = 30, el = 30: 10^(15/30) ((32 / 10^(35/30) - 1) (-15)/(-35) + 1) / 0.25.
  const double c = std::pow(10.0, 0.5) * ((32.0 / std::pow(10.0, 35.0 / 30.0) - 1.0) * (15.0 / 35.0) + 1.0);
  EXPECT_NEAR(PaperVarianceFactor(30.0 * kDegToRad, 30.0, o), c / 0.25, 1e-9);
  EXPECT_NEAR(c, 4.7614, 1e-3);
  double last = 1e9;
  for (double s = 10.0; s < 45.0; s += 0.5) {
    const double f = PaperVarianceFactor(40.0 * kDegToRad, s, o);
    EXPECT_LT(f, last) << s;
    last = f;
  }
  EXPECT_LT(PaperVarianceFactor(60.0 * kDegToRad, 30.0, o), PaperVarianceFactor(20.0 * kDegToRad, 30.0, o));
}

TEST(PaperWeighting, Validate) {
  PaperWeightingOptions o;
  EXPECT_EQ(o.Validate(), "");
  o.floor_dbhz = 50.0;
  EXPECT_NE(o.Validate(), "");
}

TEST(RtklibWeighting, HandValue) {
  const RtklibWeightingOptions o;
  // Zenith, URA 2.0 m -> table value 2.4 m; no ionosphere:
  // 100^2 (0.003^2 + 0.003^2) + 2.4^2 + 0.3^2 + 0 + (0.3 / 1.1)^2.
  const double expected = 0.18 + 5.76 + 0.09 + std::pow(0.3 / 1.1, 2.0);
  EXPECT_NEAR(RtklibVariance(GnssSystem::kGps, kPi / 2, 2.0, 0.0, o), expected, 1e-12);
  // GLONASS: factor 1.5 on the measurement term and 5 m ephemeris error.
  const double glo = 2.25 * 0.18 + 25.0 + 0.09 + std::pow(0.3 / 1.1, 2.0);
  EXPECT_NEAR(RtklibVariance(GnssSystem::kGlonass, kPi / 2, -1.0, 0.0, o), glo, 1e-12);
  EXPECT_DOUBLE_EQ(RtklibUraValue(3.12), 3.4);
  EXPECT_DOUBLE_EQ(RtklibUraValue(-1.0), 6144.0);
  EXPECT_GT(RtklibVariance(GnssSystem::kGps, 0.2, 2.0, 5.0, o), RtklibVariance(GnssSystem::kGps, 1.2, 2.0, 5.0, o));
}

TEST(BroadcastModelVariance, HandValueAndPartOfRtklib) {
  const RtklibWeightingOptions o;
  // Zenith, URA 2.0 m -> 2.4 m, Klobuchar 4 m -> (0.5 * 4)^2, code bias 0.3^2, tropo (0.3 / 1.1)^2.
  const double expected = 5.76 + 4.0 + 0.09 + std::pow(0.3 / 1.1, 2.0);
  EXPECT_NEAR(BroadcastModelVariance(GnssSystem::kGps, kPi / 2, 2.0, 4.0, o), expected, 1e-12);
  // RTKLIB's variance is its measurement term plus exactly this.
  EXPECT_NEAR(RtklibVariance(GnssSystem::kGps, kPi / 2, 2.0, 4.0, o) - expected, 0.18, 1e-12);
}

TEST(DualFrequencyWeighting, NoiseAmplificationOfTheIonosphereFreeCode) {
  // GPS L1/L2: gamma = (154/120)^2; unsmoothed (w = 1) the variance is that
  // of (gamma P1 - P2) / (gamma - 1): (gamma^2 v1 + v2) / (gamma - 1)^2.
  const double g = (154.0 / 120.0) * (154.0 / 120.0);
  EXPECT_NEAR(DualFrequencyCodeVariance(1.0, 1.0, g, 1.0), (g * g + 1.0) / ((g - 1.0) * (g - 1.0)), 1e-12);
  EXPECT_NEAR(DualFrequencyCodeVariance(1.0, 1.0, g, 1.0), 8.87, 0.01);
  EXPECT_NEAR(DualFrequencyCodeVariance(2.0, 5.0, g, 1.0), (g * g * 2.0 + 5.0) / ((g - 1.0) * (g - 1.0)), 1e-12);
  // Fully smoothed ionosphere (w = 0): the first code alone.
  EXPECT_DOUBLE_EQ(DualFrequencyCodeVariance(2.0, 5.0, g, 0.0), 2.0);
  EXPECT_GT(DualFrequencyCodeVariance(2.0, 5.0, g, 0.5), DualFrequencyCodeVariance(2.0, 5.0, g, 0.1));
}

TEST(DualFrequencyWeighting, RtklibIonosphereFree) {
  // RTKLIB 2.4.3 dual-freq: the measurement term times 3^2, no code-bias and
  // no Klobuchar term (zenith, URA 2.0 -> 2.4 m).
  const RtklibWeightingOptions o;
  const double expected = 9.0 * 0.18 + 5.76 + std::pow(0.3 / 1.1, 2.0);
  EXPECT_NEAR(RtklibVariance(GnssSystem::kGps, kPi / 2, 2.0, 4.0, o, true, 1.0), expected, 1e-12);
  EXPECT_NEAR(BroadcastModelVariance(GnssSystem::kGps, kPi / 2, 2.0, 4.0, o, true), 5.76 + std::pow(0.3 / 1.1, 2.0),
              1e-12);
  // Smoothed to w = 0.25: 1 + 8 w = 3 on the measurement term.
  EXPECT_NEAR(RtklibVariance(GnssSystem::kGps, kPi / 2, 2.0, 4.0, o, true, 0.25), 3.0 * 0.18 + 5.76 +
              std::pow(0.3 / 1.1, 2.0), 1e-12);
}

TEST(WeightingModel, Names) {
  WeightingModel m;
  EXPECT_TRUE(ParseWeightingModel("rtklib", &m));
  EXPECT_EQ(m, WeightingModel::kRtklib);
  EXPECT_STREQ(WeightingModelName(WeightingModel::kPaper), "paper");
  EXPECT_FALSE(ParseWeightingModel("elevation", &m));
}

}  // namespace
}  // namespace skygraph
