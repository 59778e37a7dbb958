// Pseudorange weighting models. Each returns a variance in m^2; the weight
// of a measurement is its inverse (docs/weighting.md).
//
// paper: eq. (8) of Wen, Zhang, Hsu (PLANS 2018), after Realini & Reguzzoni
//   (2013). It is a variance factor:
//     W(el, S) = 1 / sin^2(el) * (10^(-(S-T)/a) * ((A / 10^(-(F-T)/a) - 1) * (S-T)/(F-T) + 1))   S < T
//     W(el, S) = 1                                                                               S >= T
//   with T = 45 dB-Hz, a = 30, A = 32, F = 10 dB-Hz (Table I). At S = F it
//   is A / sin^2(el), just below T it is 1 / sin^2(el). variance = sigma0^2 W.
// rtklib: RTKLIB 2.4.3 single-point variance (pntpos.c varerr and rescode):
//   var = f^2 eratio^2 (a^2 + b^2 / sin(el)) + var_ura + var_cbias + var_iono + var_tropo
// equal: variance = sigma0^2.
#pragma once

#include <string>

#include "core/sat_id.h"

namespace skygraph {

enum class WeightingModel { kPaper, kRtklib, kEqual };
const char* WeightingModelName(WeightingModel model);
bool ParseWeightingModel(const std::string& text, WeightingModel* model);

struct PaperWeightingOptions {
  double threshold_dbhz = 45.0;  // T: C/N0 at and above which the factor is 1
  double a = 30.0;               // a: curvature of the C/N0 term
  double A = 32.0;               // A: factor at C/N0 = F (and zenith)
  double floor_dbhz = 10.0;      // F: lowest C/N0 of the model; lower values are clamped to F
  double sigma0_m = 1.0;         // standard deviation of a factor-1 measurement, metres
  bool broadcast_errors = false; // add BroadcastModelVariance() (orbit/clock, iono, tropo residuals)
  std::string Validate() const;  // "" when valid
};

// Eq. (8): the variance factor (dimensionless). Elevation is clamped to
// >= 1 deg; a missing C/N0 (NaN) is treated as F.
double PaperVarianceFactor(double elevation_rad, double cn0_dbhz, const PaperWeightingOptions& options);

struct RtklibWeightingOptions {
  double eratio = 100.0;           // stats-eratio1: code/phase error ratio
  double err_phase_m = 0.003;      // stats-errphase
  double err_phase_el_m = 0.003;   // stats-errphaseel
  double err_code_bias_m = 0.3;    // ERR_CBIAS
  double err_iono_ratio = 0.5;     // ERR_BRDCI: fraction of the Klobuchar delay
  double err_tropo_m = 0.3;        // ERR_SAAS
  double err_glonass_eph_m = 5.0;  // ERR_EPH_GLO (no URA in GLONASS messages)
};

// Variance (m^2) of the code corrected by a dual-frequency ionosphere
// estimate, P1 - I with I = w-smoothed (P2 - P1) / (gamma - 1), from the
// variances v1, v2 of the two codes, gamma = (f1 / f2)^2 and the fraction w
// of the single-epoch noise variance left in I (1: no smoothing):
//   var = v1 + w ((v1 + v2) / (gamma - 1)^2 + 2 v1 / (gamma - 1))
// w = 1 is the ionosphere-free combination, (gamma^2 v1 + v2) / (gamma - 1)^2
// (GPS L1/L2 with v1 = v2: 8.87 v1).
double DualFrequencyCodeVariance(double v1_m2, double v2_m2, double gamma, double w);

// The URA value RTKLIB uses for a URA/SISA given in metres: the next entry
// of the URA index table (2.4, 3.4, 4.85, ... m), 6144 m when unknown.
double RtklibUraValue(double ura_m);
// The variance of the broadcast models' errors (m^2): satellite orbit and
// clock (URA / SISA; GLONASS a fixed value), code bias, the Klobuchar
// residual (a fraction of the correction) and the Saastamoinen residual.
// RTKLIB adds it to its measurement variance; the paper weighting adds it
// to sigma0^2 W when PaperWeightingOptions::broadcast_errors is set. With a
// dual-frequency ionosphere (dual_frequency) the code-bias and Klobuchar
// terms are left out, as RTKLIB 2.4.3 b34 does for its dual-freq option
// (pntpos.c prange and ionocorr). iono_var_m2 >= 0 replaces the Klobuchar
// term by a known variance of the ionosphere correction (--iono=auto).
double BroadcastModelVariance(GnssSystem system, double elevation_rad, double ura_m, double iono_m,
                              const RtklibWeightingOptions& options, bool dual_frequency = false,
                              double iono_var_m2 = -1.0);
// RTKLIB's variance of a pseudorange (m^2). With a dual-frequency
// ionosphere its measurement-noise term is multiplied by 1 + 8 w, w the
// fraction of the single-epoch ionosphere noise left (dual_noise): RTKLIB's
// 3^2 of varerr for the ionosphere-free combination (w = 1).
double RtklibVariance(GnssSystem system, double elevation_rad, double ura_m, double iono_m,
                      const RtklibWeightingOptions& options, bool dual_frequency = false, double dual_noise = 1.0,
                      double iono_var_m2 = -1.0);

}  // namespace skygraph
