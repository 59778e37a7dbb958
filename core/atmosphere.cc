#include "core/atmosphere.h"

#include <algorithm>
#include <cmath>

#include "core/constants.h"

namespace skygraph {
namespace {

// Polynomial in the latitude of the pierce point (semicircles), clamped as the ICD requires.
double Poly(const std::array<double, 4>& c, double phi_sc) {
  return c[0] + phi_sc * (c[1] + phi_sc * (c[2] + phi_sc * c[3]));
}

}  // namespace

double KlobucharGpsDelayL1(const KlobucharCoefficients& k, GpsTime t, const Llh& rx, const AzEl& azel) {
  if (!k.valid || rx.height_m < -1000.0 || azel.elevation_rad <= 0.0) return 0.0;
  // IS-GPS-200 20.3.3.5.2.5, angles in semicircles.
  const double el_sc = azel.elevation_rad / kPi;
  const double psi = 0.0137 / (el_sc + 0.11) - 0.022;  // Earth-centred angle
  double phi_i = rx.lat_rad / kPi + psi * std::cos(azel.azimuth_rad);
  phi_i = std::clamp(phi_i, -0.416, 0.416);
  const double lambda_i = rx.lon_rad / kPi + psi * std::sin(azel.azimuth_rad) / std::cos(phi_i * kPi);
  const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kPi);  // geomagnetic latitude
  double local_time = 43200.0 * lambda_i + t.tow_s();
  local_time -= std::floor(local_time / 86400.0) * 86400.0;
  const double slant = 1.0 + 16.0 * std::pow(0.53 - el_sc, 3.0);
  const double amp = std::max(0.0, Poly(k.alpha, phi_m));
  const double per = std::max(72000.0, Poly(k.beta, phi_m));
  const double x = 2.0 * kPi * (local_time - 50400.0) / per;
  const double delay_s = std::abs(x) < 1.57 ? slant * (5e-9 + amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0))
                                             : slant * 5e-9;
  return kSpeedOfLight_mps * delay_s;
}

double KlobucharBdsDelayB1I(const KlobucharCoefficients& k, GpsTime t, const Llh& rx, const AzEl& azel) {
  if (!k.valid || rx.height_m < -1000.0 || azel.elevation_rad <= 0.0) return 0.0;
  // BDS-SIS-ICD 2.1, 5.2.4.7: pierce point at 375 km, geographic latitude, radians.
  constexpr double kRe = 6378000.0, kHion = 375000.0;
  const double psi = kPi / 2.0 - azel.elevation_rad -
                     std::asin(kRe / (kRe + kHion) * std::cos(azel.elevation_rad));
  const double phi_m = std::asin(std::sin(rx.lat_rad) * std::cos(psi) +
                                 std::cos(rx.lat_rad) * std::sin(psi) * std::cos(azel.azimuth_rad));
  const double lambda_m = rx.lon_rad + std::asin(std::sin(psi) * std::sin(azel.azimuth_rad) / std::cos(phi_m));
  int bdt_week = 0;
  double bdt_sow = 0.0;
  t.ToBdt(&bdt_week, &bdt_sow);
  double local_time = bdt_sow + lambda_m * 43200.0 / kPi;
  local_time -= std::floor(local_time / 86400.0) * 86400.0;
  const double phi_sc = std::abs(phi_m / kPi);  // the ICD uses |phi_M| in semicircles
  const double amp = std::max(0.0, Poly(k.alpha, phi_sc));
  double per = Poly(k.beta, phi_sc);
  per = std::clamp(per, 72000.0, 172800.0);
  const double dt = local_time - 50400.0;
  const double vertical_s = std::abs(dt) < per / 4.0 ? 5e-9 + amp * std::cos(2.0 * kPi * dt / per) : 5e-9;
  const double mapping = 1.0 / std::sqrt(1.0 - std::pow(kRe / (kRe + kHion) * std::cos(azel.elevation_rad), 2.0));
  return kSpeedOfLight_mps * vertical_s * mapping;
}

TroposphereOptions Unb3mSeaLevelWeather(double lat_rad, double day_of_year) {
  // Rows at |lat| = 15, 30, 45, 60, 75 deg: average and seasonal amplitude.
  static constexpr double kLat[5] = {15.0, 30.0, 45.0, 60.0, 75.0};
  static constexpr double kPressureAvg[5] = {1013.25, 1017.25, 1015.75, 1011.75, 1013.00};  // hPa
  static constexpr double kPressureAmp[5] = {0.0, -3.75, -2.25, -1.75, -0.50};
  static constexpr double kTemperatureAvg[5] = {299.65, 294.15, 283.15, 272.15, 263.65};  // K
  static constexpr double kTemperatureAmp[5] = {0.0, 7.0, 11.0, 15.0, 14.5};
  static constexpr double kHumidityAvg[5] = {75.0, 80.0, 76.0, 77.5, 82.5};  // %
  static constexpr double kHumidityAmp[5] = {0.0, 0.0, -1.0, -2.5, 2.5};
  const double lat_deg = std::clamp(std::abs(lat_rad) / kDegToRad, kLat[0], kLat[4]);
  int row = 0;
  while (row < 3 && lat_deg > kLat[row + 1]) ++row;
  const double f = (lat_deg - kLat[row]) / (kLat[row + 1] - kLat[row]);
  const auto at = [&](const double* table) { return table[row] + f * (table[row + 1] - table[row]); };
  const double d_min = lat_rad >= 0.0 ? 28.0 : 211.0;
  const double season = std::cos(2.0 * kPi * (day_of_year - d_min) / 365.25);
  TroposphereOptions o;
  o.sea_level_pressure_hpa = at(kPressureAvg) - at(kPressureAmp) * season;
  o.sea_level_temperature_c = at(kTemperatureAvg) - at(kTemperatureAmp) * season - 273.15;
  o.relative_humidity = (at(kHumidityAvg) - at(kHumidityAmp) * season) / 100.0;
  return o;
}

double SaastamoinenDelay(const Llh& rx, double elevation_rad, const TroposphereOptions& o) {
  if (rx.height_m < -100.0 || rx.height_m > 1e4 || elevation_rad <= 0.0) return 0.0;
  // Standard atmosphere at the receiver height.
  const double h = std::max(0.0, rx.height_m);
  const double pressure_hpa = o.sea_level_pressure_hpa * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  const double temp_k = o.sea_level_temperature_c - 6.5e-3 * h + 273.16;
  const double vapour_hpa = 6.108 * o.relative_humidity * std::exp((17.15 * temp_k - 4684.0) / (temp_k - 38.45));
  // Saastamoinen (1972) zenith delays mapped by 1/cos(z).
  const double cos_z = std::cos(kPi / 2.0 - elevation_rad);
  const double hydro = 0.0022768 * pressure_hpa /
                       (1.0 - 0.00266 * std::cos(2.0 * rx.lat_rad) - 0.00028 * h / 1e3) / cos_z;
  const double wet = 0.002277 * (1255.0 / temp_k + 0.05) * vapour_hpa / cos_z;
  return hydro + wet;
}

}  // namespace skygraph
