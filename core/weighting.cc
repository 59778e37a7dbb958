#include "core/weighting.h"

#include <algorithm>
#include <cmath>

#include "core/constants.h"

namespace skygraph {

const char* WeightingModelName(WeightingModel model) {
  switch (model) {
    case WeightingModel::kPaper: return "paper";
    case WeightingModel::kRtklib: return "rtklib";
    case WeightingModel::kEqual: return "equal";
  }
  return "?";
}

bool ParseWeightingModel(const std::string& text, WeightingModel* model) {
  if (text == "paper") *model = WeightingModel::kPaper;
  else if (text == "rtklib") *model = WeightingModel::kRtklib;
  else if (text == "equal") *model = WeightingModel::kEqual;
  else return false;
  return true;
}

std::string PaperWeightingOptions::Validate() const {
  if (!(floor_dbhz < threshold_dbhz)) return "weighting: F (floor) must be below T (threshold)";
  if (!(a > 0.0)) return "weighting: a must be positive";
  if (!(A > 0.0)) return "weighting: A must be positive";
  if (!(sigma0_m > 0.0)) return "weighting: sigma0 must be positive";
  return "";
}

double PaperVarianceFactor(double elevation_rad, double cn0_dbhz, const PaperWeightingOptions& o) {
  const double s = std::isfinite(cn0_dbhz) ? std::max(cn0_dbhz, o.floor_dbhz) : o.floor_dbhz;
  if (s >= o.threshold_dbhz) return 1.0;
  const double sin_el = std::sin(std::max(elevation_rad, 1.0 * kDegToRad));
  const double t = o.threshold_dbhz, f = o.floor_dbhz;
  const double cn0_term =
      std::pow(10.0, -(s - t) / o.a) * ((o.A / std::pow(10.0, -(f - t) / o.a) - 1.0) * (s - t) / (f - t) + 1.0);
  return cn0_term / (sin_el * sin_el);
}

double RtklibUraValue(double ura_m) {
  static constexpr double kUraValues[] = {2.4, 3.4, 4.85, 6.85, 9.65, 13.65, 24.0, 48.0,
                                          96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  if (!(ura_m >= 0.0)) return 6144.0;
  for (double v : kUraValues) {
    if (v >= ura_m) return v;
  }
  return 6144.0;
}

double DualFrequencyCodeVariance(double v1, double v2, double gamma, double w) {
  const double k = 1.0 / (gamma - 1.0);
  return v1 + w * ((v1 + v2) * k * k + 2.0 * v1 * k);
}

double BroadcastModelVariance(GnssSystem system, double elevation_rad, double ura_m, double iono_m,
                              const RtklibWeightingOptions& o, bool dual_frequency, double iono_var_m2) {
  const double sin_el = std::sin(std::max(elevation_rad, 1e-3));
  const double ura = system == GnssSystem::kGlonass ? o.err_glonass_eph_m : RtklibUraValue(ura_m);
  const double var_iono = dual_frequency      ? 0.0
                          : iono_var_m2 >= 0.0 ? iono_var_m2
                                               : (o.err_iono_ratio * iono_m) * (o.err_iono_ratio * iono_m);
  const double var_cbias = dual_frequency ? 0.0 : o.err_code_bias_m * o.err_code_bias_m;
  const double var_tropo = std::pow(o.err_tropo_m / (sin_el + 0.1), 2.0);
  return ura * ura + var_cbias + var_iono + var_tropo;
}

double RtklibVariance(GnssSystem system, double elevation_rad, double ura_m, double iono_m,
                      const RtklibWeightingOptions& o, bool dual_frequency, double dual_noise,
                      double iono_var_m2) {
  const double fact = system == GnssSystem::kGlonass ? 1.5 : (system == GnssSystem::kSbas ? 3.0 : 1.0);
  const double sin_el = std::sin(std::max(elevation_rad, 1e-3));
  const double var_meas = fact * fact * o.eratio * o.eratio *
                          (o.err_phase_m * o.err_phase_m + o.err_phase_el_m * o.err_phase_el_m / sin_el);
  const double noise_factor = dual_frequency ? 1.0 + 8.0 * dual_noise : 1.0;
  return noise_factor * var_meas +
         BroadcastModelVariance(system, elevation_rad, ura_m, iono_m, o, dual_frequency, iono_var_m2);
}

}  // namespace skygraph
