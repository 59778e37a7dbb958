#include "core/measurement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include "core/constants.h"

namespace skygraph {

const char* LosStateName(LosState state) {
  switch (state) {
    case LosState::kUnknown: return "unknown";
    case LosState::kLos: return "los";
    case LosState::kNlos: return "nlos";
    case LosState::kNearBoundary: return "near_boundary";
  }
  return "?";
}

bool ParseLosState(const std::string& text, LosState* state) {
  if (text == "unknown") *state = LosState::kUnknown;
  else if (text == "los" || text == "LOS") *state = LosState::kLos;
  else if (text == "nlos" || text == "NLOS") *state = LosState::kNlos;
  else if (text == "near_boundary") *state = LosState::kNearBoundary;
  else return false;
  return true;
}

const char* RejectionName(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "";
    case Rejection::kSystemDisabled: return "system_disabled";
    case Rejection::kNoPseudorange: return "no_pseudorange";
    case Rejection::kNoEphemeris: return "no_ephemeris";
    case Rejection::kUnhealthy: return "unhealthy";
    case Rejection::kEphemerisTooOld: return "ephemeris_too_old";
    case Rejection::kBelowHorizon: return "below_horizon";
    case Rejection::kElevationMask: return "elevation_mask";
    case Rejection::kCn0Mask: return "cn0_mask";
    case Rejection::kNlos: return "nlos";
    case Rejection::kBadValue: return "bad_value";
    case Rejection::kNoSecondFrequency: return "no_second_frequency";
  }
  return "?";
}

int ClockGroup(GnssSystem system) {
  switch (system) {
    case GnssSystem::kGps: case GnssSystem::kQzss: return 0;
    case GnssSystem::kGlonass: return 1;
    case GnssSystem::kGalileo: return 2;
    case GnssSystem::kBeidou: return 3;
    case GnssSystem::kSbas: return 4;
    case GnssSystem::kIrnss: return 5;
  }
  return 0;
}

const char* ClockGroupName(int group) {
  static const char* kNames[kNumClockGroups] = {"G", "R", "E", "C", "S", "I"};
  return group >= 0 && group < kNumClockGroups ? kNames[group] : "?";
}

const char* IonoModelName(IonoModel model) {
  switch (model) {
    case IonoModel::kNone: return "none";
    case IonoModel::kKlobuchar: return "klobuchar";
    case IonoModel::kIonoFree: return "iono_free";
    case IonoModel::kAuto: return "auto";
  }
  return "?";
}

const char* TropoWeatherName(TropoWeather weather) {
  switch (weather) {
    case TropoWeather::kStandard: return "standard";
    case TropoWeather::kUnb3m: return "unb3m";
  }
  return "?";
}

bool ParseIonoModel(const std::string& text, IonoModel* model) {
  if (text == "none") *model = IonoModel::kNone;
  else if (text == "klobuchar") *model = IonoModel::kKlobuchar;
  else if (text == "iono_free") *model = IonoModel::kIonoFree;
  else if (text == "auto") *model = IonoModel::kAuto;
  else return false;
  return true;
}

std::string DualFrequencyIonosphereOptions::Validate() const {
  if (!(window_s >= 0.0)) return "measurement: dual-frequency ionosphere window_s must be >= 0";
  if (!(max_gap_s > 0.0)) return "measurement: dual-frequency ionosphere max_gap_s must be positive";
  if (!(max_jump_m > 0.0)) return "measurement: dual-frequency ionosphere max_jump_m must be positive";
  if (!(min_span_s >= 0.0)) return "measurement: dual-frequency ionosphere min_span_s must be >= 0";
  if (!(sat_bias_sigma_m >= 0.0) || !std::isfinite(sat_bias_sigma_m))
    return "measurement: dual-frequency ionosphere sat_bias_sigma_m must be >= 0";
  if (!(scale_model_sigma >= 0.0) || !std::isfinite(scale_model_sigma))
    return "measurement: dual-frequency ionosphere scale_model_sigma must be >= 0";
  return "";
}

std::string MeasurementOptions::Validate() const {
  bool any = false;
  for (bool s : systems) any = any || s;
  if (!any) return "measurement: no satellite system enabled";
  return dual_iono.Validate();
}

namespace {

Rejection RejectionFromWhy(const std::string& why) {
  if (why.rfind("unhealthy", 0) == 0) return Rejection::kUnhealthy;
  if (why.rfind("ephemeris too old", 0) == 0) return Rejection::kEphemerisTooOld;
  return Rejection::kNoEphemeris;
}

// Group delay of a signal relative to the reference of the broadcast clock,
// seconds (GroupDelayModel): what a user of that one signal subtracts.
double BandGroupDelayS(const KeplerEphemeris& eph, Band band, GroupDelayModel model) {
  const GnssSystem sys = eph.sat.system();
  if (sys == GnssSystem::kGps || sys == GnssSystem::kQzss) {
    // IS-GPS-200 20.3.3.3.3.2: the clock refers to the L1/L2 P(Y)
    // ionosphere-free code, T_L1 = TGD, T_L2 = gamma TGD; IS-GPS-705
    // 20.3.3.3.1.2.1: T_L5 = TGD - ISC_L5I5, the ISC unknown here (0).
    const double tgd = eph.tgd_s[0];
    if (band == Band::kL1 || band == Band::kL5) return tgd;
    if (band == Band::kL2) return (kFreqL1_hz / kFreqL2_hz) * (kFreqL1_hz / kFreqL2_hz) * tgd;
    return 0.0;
  }
  if (sys == GnssSystem::kGalileo) {
    // OS SIS ICD 5.1.5: BGD(E1,E5x) = (T_E1 - T_E5x) / (1 - (f_E1/f_E5x)^2); the
    // I/NAV clock refers to the E1/E5b combination (T_E1 = BGD(E1,E5b)), the
    // F/NAV clock to E1/E5a (T_E1 = BGD(E1,E5a)).
    const double bgd_a = eph.tgd_s[0], bgd_b = eph.tgd_s[1];
    const double gamma_a = (kFreqL1_hz / kFreqL5_hz) * (kFreqL1_hz / kFreqL5_hz);
    const double gamma_b = (kFreqL1_hz / kFreqE5b_hz) * (kFreqL1_hz / kFreqE5b_hz);
    const bool fnav = model == GroupDelayModel::kIcd && (eph.data_source & kGalFnavE5a) != 0;
    const double t_e1 = fnav ? bgd_a : bgd_b;
    if (band == Band::kL1) return t_e1;
    if (band == Band::kL5) return t_e1 - (1.0 - gamma_a) * bgd_a;
    if (band == Band::kE5b) return t_e1 - (1.0 - gamma_b) * bgd_b;
    return 0.0;
  }
  if (sys == GnssSystem::kBeidou) {
    // BDS-SIS-ICD B1I 5.2.4.10: the clock refers to B3I; TGD1 is the B1I
    // delay, TGD2 the B2I delay.
    if (band == Band::kB1I) return eph.tgd_s[0];
    if (band == Band::kB2I) return eph.tgd_s[1];
    return 0.0;
  }
  return 0.0;
}

// The single-epoch dual-frequency delay on the first band (Measurement::iono_dual_m).
double DualFrequencyDelayM(double p1_m, double p2_m, double t1_s, double t2_s, double f1_hz, double f2_hz) {
  const double gamma = (f1_hz / f2_hz) * (f1_hz / f2_hz);
  return (p2_m - p1_m - kSpeedOfLight_mps * (t2_s - t1_s)) / (gamma - 1.0);
}

}  // namespace

MeasurementSet BuildMeasurementSet(const ObsEpoch& epoch, const NavData& nav, const MeasurementOptions& options) {
  MeasurementSet set;
  set.time = epoch.time;
  set.receiver_clock_offset_s = epoch.receiver_clock_offset_s;
  set.line = epoch.line;
  set.meas.reserve(epoch.sats.size());
  const bool dual = options.iono == IonoModel::kIonoFree || options.iono == IonoModel::kAuto;
  std::string why;
  for (const SatObservation& obs : epoch.sats) {
    Measurement m;
    m.sat = obs.sat;
    m.code = obs.code;
    m.band = obs.band;
    m.pseudorange_m = obs.pseudorange_m;
    m.doppler_hz = obs.doppler_hz;
    m.cn0_dbhz = obs.cn0_dbhz;
    m.carrier_cycles = obs.carrier_cycles;
    m.lli = obs.lli;
    m.code2 = obs.code2;
    m.band2 = obs.band2;
    m.pseudorange2_m = obs.pseudorange2_m;
    m.cn0_2_dbhz = obs.cn0_2_dbhz;
    const GnssSystem sys = obs.sat.system();
    if (!options.systems[static_cast<int>(sys)]) {
      m.unavailable = Rejection::kSystemDisabled;
      set.meas.push_back(std::move(m));
      continue;
    }
    if (!HasValue(obs.pseudorange_m) || obs.pseudorange_m < 1.0e6 || obs.pseudorange_m > 6.0e7) {
      m.unavailable = HasValue(obs.pseudorange_m) ? Rejection::kBadValue : Rejection::kNoPseudorange;
      set.meas.push_back(std::move(m));
      continue;
    }
    GpsTime t_tx = epoch.time - obs.pseudorange_m / kSpeedOfLight_mps;
    why.clear();
    if (sys == GnssSystem::kGlonass) {
      const GlonassEphemeris* eph = nav.SelectGlonass(obs.sat, t_tx, options.ephemeris, &why);
      if (eph == nullptr) {
        m.unavailable = RejectionFromWhy(why);
        m.unavailable_detail = why;
        set.meas.push_back(std::move(m));
        continue;
      }
      t_tx = t_tx - GlonassClockBias(*eph, t_tx);
      m.sat_state = ComputeGlonassState(*eph, t_tx);
      m.frequency_hz = BandFrequencyHz(obs.band, eph->freq_num);
      if (obs.band2 != Band::kUnknown) m.frequency2_hz = BandFrequencyHz(obs.band2, eph->freq_num);
      if (dual && HasValue(m.pseudorange2_m) && m.frequency2_hz > 0.0 && m.frequency_hz > 0.0) {
        m.iono_dual_m = DualFrequencyDelayM(m.pseudorange_m, m.pseudorange2_m, 0.0, 0.0, m.frequency_hz,
                                            m.frequency2_hz);
      }
    } else {
      const KeplerEphemeris* eph = nav.SelectKepler(obs.sat, t_tx, options.ephemeris, &why);
      if (eph == nullptr) {
        m.unavailable = RejectionFromWhy(why);
        m.unavailable_detail = why;
        set.meas.push_back(std::move(m));
        continue;
      }
      t_tx = t_tx - KeplerClockBias(*eph, t_tx);
      m.sat_state = ComputeKeplerState(*eph, t_tx);
      const double t1_s = BandGroupDelayS(*eph, obs.band, options.group_delay);
      m.group_delay_m = kSpeedOfLight_mps * t1_s;
      m.frequency_hz = BandFrequencyHz(obs.band);
      if (obs.band2 != Band::kUnknown) m.frequency2_hz = BandFrequencyHz(obs.band2);
      if (dual && HasValue(m.pseudorange2_m) && m.frequency2_hz > 0.0 && m.frequency_hz > 0.0) {
        m.iono_dual_m = DualFrequencyDelayM(m.pseudorange_m, m.pseudorange2_m, t1_s,
                                            BandGroupDelayS(*eph, obs.band2, options.group_delay), m.frequency_hz,
                                            m.frequency2_hz);
      }
    }
    if (!std::isfinite(m.sat_state.pos_ecef_m.squaredNorm()) || !std::isfinite(m.sat_state.clock_bias_s) ||
        m.frequency_hz <= 0.0) {
      m.unavailable = Rejection::kBadValue;
      m.unavailable_detail = "satellite state not finite or band unknown";
      set.meas.push_back(std::move(m));
      continue;
    }
    if (options.iono == IonoModel::kIonoFree && !std::isfinite(m.iono_dual_m)) {
      m.unavailable = Rejection::kNoSecondFrequency;
      m.unavailable_detail = "no code on a second band (ionosphere-free combination)";
      set.meas.push_back(std::move(m));
      continue;
    }
    m.transmit_time = t_tx;
    m.sat_clock_m = kSpeedOfLight_mps * m.sat_state.clock_bias_s;
    set.meas.push_back(std::move(m));
  }
  return set;
}

void UpdateGeometry(const Eigen::Vector3d& rx, const NavData& nav, const MeasurementOptions& options,
                    MeasurementSet* set) {
  const Llh llh = EcefToLlh(rx);
  const bool near_surface = std::abs(llh.height_m) < 1.0e5;
  const Eigen::Matrix3d r_enu_ecef = RotationEnuFromEcef(llh);
  const bool bds_iono = options.beidou_klobuchar && nav.bds_iono.valid;
  TroposphereOptions weather = options.tropo;
  if (options.tropo_weather == TropoWeather::kUnb3m) {
    const CalendarTime cal = set->time.ToCalendar();
    weather = Unb3mSeaLevelWeather(llh.lat_rad, DayOfYear(cal) + (cal.hour + cal.minute / 60.0) / 24.0);
  }
  // (a NaN distance, the first call, compares false)
  const bool reuse_atmosphere =
      near_surface && (rx - set->atmosphere_at_ecef_m).norm() < kAtmosphereReuseDistance_m;
  if (!near_surface) {
    set->atmosphere_at_ecef_m.setConstant(std::numeric_limits<double>::quiet_NaN());
  } else if (!reuse_atmosphere) {
    set->atmosphere_at_ecef_m = rx;
  }
  for (Measurement& m : set->meas) {
    if (!m.Modelled()) continue;
    // Earth rotation during the flight (Sagnac): rotate the satellite into
    // the ECEF frame of the reception instant; two passes converge to < 1 mm.
    const Eigen::Vector3d& p = m.sat_state.pos_ecef_m;
    double tau = (p - rx).norm() / kSpeedOfLight_mps;
    Eigen::Vector3d p_rot;
    for (int pass = 0; pass < 2; ++pass) {
      const double a = kOmegaEarthGps_radps * tau;
      const double ca = std::cos(a), sa = std::sin(a);
      p_rot = Eigen::Vector3d(ca * p.x() + sa * p.y(), -sa * p.x() + ca * p.y(), p.z());
      tau = (p_rot - rx).norm() / kSpeedOfLight_mps;
    }
    const double a = kOmegaEarthGps_radps * tau;
    const double ca = std::cos(a), sa = std::sin(a);
    const Eigen::Vector3d& v = m.sat_state.vel_ecef_mps;
    m.sat_pos_rx_frame_m = p_rot;
    m.sat_vel_rx_frame_mps = Eigen::Vector3d(ca * v.x() + sa * v.y(), -sa * v.x() + ca * v.y(), v.z());
    m.range_m = (p_rot - rx).norm();
    // The dual-frequency delay does not depend on the receiver position.
    m.iono_from_dual = std::isfinite(m.iono_dual_m) &&
                       (options.iono == IonoModel::kIonoFree ||
                        (options.iono == IonoModel::kAuto && !options.dual_iono.calibrate));
    if (!near_surface) {
      m.azel = AzEl{0.0, kPi / 2.0};
      m.iono_klobuchar_m = 0.0;
      m.iono_m = std::isfinite(m.iono_dual_m) && options.iono != IonoModel::kKlobuchar &&
                         options.iono != IonoModel::kNone
                     ? m.iono_dual_m
                     : 0.0;
      m.tropo_m = 0.0;
      continue;
    }
    m.azel = AzElFromEnu(r_enu_ecef * (p_rot - rx));
    if (reuse_atmosphere) continue;
    m.iono_klobuchar_m = 0.0;
    if (options.iono == IonoModel::kKlobuchar || options.iono == IonoModel::kAuto) {
      if (m.sat.system() == GnssSystem::kBeidou && bds_iono) {
        const double scale = (kFreqB1I_hz / m.frequency_hz) * (kFreqB1I_hz / m.frequency_hz);
        m.iono_klobuchar_m = scale * KlobucharBdsDelayB1I(nav.bds_iono, set->time, llh, m.azel);
      } else {
        const double scale = (kFreqL1_hz / m.frequency_hz) * (kFreqL1_hz / m.frequency_hz);
        m.iono_klobuchar_m = scale * KlobucharGpsDelayL1(nav.gps_iono, set->time, llh, m.azel);
      }
    }
    if (m.iono_from_dual) {
      m.iono_m = m.iono_dual_m;
    } else if (options.iono == IonoModel::kAuto && options.dual_iono.calibrate) {
      // The calibrated broadcast model (identity when not calibrated).
      m.iono_m = m.iono_scale * m.iono_klobuchar_m;
    } else {
      m.iono_m = m.iono_klobuchar_m;
    }
    m.tropo_m = options.troposphere ? SaastamoinenDelay(llh, m.azel.elevation_rad, weather) : 0.0;
  }
}

DualFrequencyIonosphere::DualFrequencyIonosphere(const DualFrequencyIonosphereOptions& options)
    : options_(options) {}

namespace {

// Least-squares line through (t, i) samples, t relative to the epoch (<= 0),
// evaluated at t = 0; fewer than 3 samples: their mean. leverage: the
// variance of the value over that of one sample; scatter_m2: the variance
// of the samples about the line (NaN with fewer than 5).
void FitLine(const std::vector<std::pair<double, double>>& samples, double* value, double* leverage,
             double* scatter_m2 = nullptr) {
  const int n = static_cast<int>(samples.size());
  double tm = 0.0, im = 0.0;
  for (const auto& [t, i] : samples) {
    tm += t;
    im += i;
  }
  tm /= n;
  im /= n;
  double stt = 0.0, sti = 0.0;
  for (const auto& [t, i] : samples) {
    stt += (t - tm) * (t - tm);
    sti += (t - tm) * (i - im);
  }
  if (scatter_m2 != nullptr) *scatter_m2 = kMissing;
  if (n < 3 || !(stt > 0.0)) {
    *value = im;
    *leverage = 1.0 / n;
    return;
  }
  const double slope = sti / stt;
  *value = im - slope * tm;
  *leverage = 1.0 / n + tm * tm / stt;
  if (scatter_m2 != nullptr && n >= 5) {
    double sum_sq = 0.0;
    for (const auto& [t, i] : samples) {
      const double r = i - (im + slope * (t - tm));
      sum_sq += r * r;
    }
    *scatter_m2 = sum_sq / (n - 2);
  }
}

}  // namespace

void DualFrequencyIonosphere::Apply(MeasurementSet* set, const NavData& nav, const MeasurementOptions& options,
                                    const Eigen::Vector3d& approx_ecef) {
  std::vector<std::pair<double, double>> fit;
  for (Measurement& m : set->meas) {
    if (!std::isfinite(m.iono_dual_m)) continue;
    Track& track = tracks_[m.sat.Index()];
    std::vector<Sample>& v = track.samples;
    const bool seen = track.generation > 0;
    const double gap = seen ? set->time - track.last_time : 0.0;
    if (!seen || track.code2 != m.code2 || gap > options_.max_gap_s || gap < 0.0) {
      v.clear();
      track.code2 = m.code2;
      ++track.generation;
    }
    track.last_time = set->time;
    while (!v.empty() && set->time - v.front().time > options_.window_s) v.erase(v.begin());
    fit.clear();
    for (const Sample& sample : v) fit.emplace_back(sample.time - set->time, sample.iono_m);
    if (fit.size() >= 3) {
      double predicted = 0.0, leverage = 0.0;
      FitLine(fit, &predicted, &leverage);
      if (std::abs(m.iono_dual_m - predicted) > options_.max_jump_m) {
        v.clear();
        fit.clear();
        ++restarts_;
      }
    }
    if (options_.window_s > 0.0) v.push_back(Sample{set->time, m.iono_dual_m});
    fit.emplace_back(0.0, m.iono_dual_m);
    double scatter_m2 = kMissing;
    FitLine(fit, &m.iono_dual_m, &m.iono_dual_noise, &scatter_m2);
    const bool long_enough = fit.size() >= 5 && -fit.front().first >= options_.min_span_s;
    m.iono_dual_var_m2 = long_enough ? m.iono_dual_noise * scatter_m2 : kMissing;
    m.iono_dual_noise = long_enough ? m.iono_dual_noise : 1.0;
    m.iono_dual_samples = static_cast<int>(fit.size());
  }
  if (options_.calibrate) Calibrate(set, nav, options, approx_ecef);
}

bool DualFrequencyIonosphere::UpdateWithSatelliteBiases(const MeasurementSet& set, const std::vector<double>& k,
                                                        const std::vector<bool>& usable, int group,
                                                        Calibration* c) const {
  // The state: scale, bias, then one bias per satellite. Its first two
  // come from c->scale, c->bias_m and c->cov, which hold the scale and bias
  // random walks already (started from the 2-state prior).
  if (c->x.size() < 2) {
    c->x = Eigen::VectorXd::Zero(2);
    c->p = Eigen::MatrixXd::Zero(2, 2);
    c->sats.clear();
    c->generations.clear();
  }
  c->x.head<2>() << c->scale, c->bias_m;
  c->p.topLeftCorner<2, 2>() = c->cov;
  // Satellites whose fit restarted (a gap, a change of code) or that are no
  // longer tracked lose their state (marginalised: their rows dropped).
  std::vector<int> keep = {0, 1};
  std::vector<int> sats, generations;
  for (size_t j = 0; j < c->sats.size(); ++j) {
    const Track& track = tracks_[c->sats[j]];
    if (track.generation != c->generations[j] || set.time - track.last_time > options_.max_gap_s) continue;
    keep.push_back(static_cast<int>(j) + 2);
    sats.push_back(c->sats[j]);
    generations.push_back(c->generations[j]);
  }
  // New satellites of the group enter with 0 +- sat_bias_sigma_m.
  std::vector<int> slot(set.meas.size(), -1);
  std::vector<int> added;
  for (size_t i = 0; i < set.meas.size(); ++i) {
    if (!usable[i] || ClockGroup(set.meas[i].sat.system()) != group) continue;
    const int index = set.meas[i].sat.Index();
    const auto it = std::find(sats.begin(), sats.end(), index);
    if (it != sats.end()) {
      slot[i] = 2 + static_cast<int>(it - sats.begin());
      continue;
    }
    slot[i] = 2 + static_cast<int>(sats.size());
    sats.push_back(index);
    generations.push_back(tracks_[index].generation);
    added.push_back(slot[i]);
  }
  const int n = 2 + static_cast<int>(sats.size());
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(n, n);
  for (size_t a = 0; a < keep.size(); ++a) {
    x[a] = c->x[keep[a]];
    for (size_t b = 0; b < keep.size(); ++b) p(a, b) = c->p(keep[a], keep[b]);
  }
  const double prior = options_.sat_bias_sigma_m * options_.sat_bias_sigma_m;
  for (const int j : added) p(j, j) = prior;
  // Sequential updates, each smoothed delay with its variance times the
  // epochs of its fit (consecutive fits share their data).
  for (size_t i = 0; i < set.meas.size(); ++i) {
    if (slot[i] < 0) continue;
    const Measurement& m = set.meas[i];
    const double r_var = m.iono_dual_var_m2 * std::max(1, m.iono_dual_samples);
    Eigen::VectorXd h = Eigen::VectorXd::Zero(n);
    h[0] = k[i];
    h[1] = 1.0;
    h[slot[i]] = 1.0;
    const Eigen::VectorXd ph = p * h;
    const double innovation_var = h.dot(ph) + r_var;
    if (!(innovation_var > 0.0)) continue;
    const Eigen::VectorXd gain = ph / innovation_var;
    x += gain * (m.iono_dual_m - h.dot(x));
    p -= gain * ph.transpose();
    p = 0.5 * (p + p.transpose()).eval();
  }
  if (!x.allFinite() || !p.allFinite()) return false;
  x[0] = std::clamp(x[0], 0.0, 10.0);
  c->x = x;
  c->p = p;
  c->sats = std::move(sats);
  c->generations = std::move(generations);
  c->cov = p.topLeftCorner<2, 2>();
  c->scale = x[0];
  c->bias_m = x[1];
  return true;
}

namespace {
// How much of the filter's departure of the scale from 1 is used: 0 within
// kScaleSignificance - 1 standard deviations (the filter's plus
// scale_model_sigma), 1 beyond kScaleSignificance + 1, linear between.
double ScaleWeight(const DualFrequencyIonosphere::Calibration& c, const DualFrequencyIonosphereOptions& o) {
  if (!c.active || !(c.cov(0, 0) >= 0.0)) return 0.0;
  const double var = c.cov(0, 0) + o.scale_model_sigma * o.scale_model_sigma;
  if (!(var > 0.0)) return c.scale == 1.0 ? 0.0 : 1.0;
  const double z = std::abs(c.scale - 1.0) / std::sqrt(var);
  return std::clamp(0.5 * (z - (kScaleSignificance - 1.0)), 0.0, 1.0);
}
}  // namespace

double DualFrequencyIonosphere::UsedScale(int clock_group) const {
  if (clock_group < 0 || clock_group >= kNumClockGroups) return 1.0;
  const Calibration& c = calibration_[clock_group];
  return 1.0 + ScaleWeight(c, options_) * (c.scale - 1.0);
}

bool DualFrequencyIonosphere::ApplyFinalScale(MeasurementSet* set) const {
  bool changed = false;
  for (Measurement& m : set->meas) {
    if (!std::isfinite(m.iono_var_m2)) continue;
    const double scale = UsedScale(ClockGroup(m.sat.system()));
    changed = changed || scale != m.iono_scale;
    m.iono_scale = scale;
  }
  if (changed) set->atmosphere_at_ecef_m.setConstant(std::numeric_limits<double>::quiet_NaN());
  return changed;
}

void DualFrequencyIonosphere::Calibrate(MeasurementSet* set, const NavData& nav, const MeasurementOptions& options,
                                        const Eigen::Vector3d& approx_ecef) {
  if (!approx_ecef.allFinite()) return;
  const Llh llh = EcefToLlh(approx_ecef);
  if (std::abs(llh.height_m) > 1.0e5) return;
  const Eigen::Matrix3d r_enu_ecef = RotationEnuFromEcef(llh);
  const bool bds_iono = options.beidou_klobuchar && nav.bds_iono.valid;
  // Broadcast delays at the approximate position.
  std::vector<double> k(set->meas.size(), 0.0);
  std::vector<bool> usable(set->meas.size(), false);
  for (size_t i = 0; i < set->meas.size(); ++i) {
    const Measurement& m = set->meas[i];
    if (!m.Modelled()) continue;
    const AzEl azel = AzElFromEnu(r_enu_ecef * (m.sat_state.pos_ecef_m - approx_ecef));
    if (m.sat.system() == GnssSystem::kBeidou && bds_iono) {
      k[i] = (kFreqB1I_hz / m.frequency_hz) * (kFreqB1I_hz / m.frequency_hz) *
             KlobucharBdsDelayB1I(nav.bds_iono, set->time, llh, azel);
    } else {
      k[i] = (kFreqL1_hz / m.frequency_hz) * (kFreqL1_hz / m.frequency_hz) *
             KlobucharGpsDelayL1(nav.gps_iono, set->time, llh, azel);
    }
    usable[i] = k[i] > 0.0 && std::isfinite(m.iono_dual_m) && std::isfinite(m.iono_dual_var_m2) &&
                m.iono_dual_var_m2 > 0.0 && azel.elevation_rad >= options_.min_elevation_deg * kDegToRad;
  }
  for (int group = 0; group < kNumClockGroups; ++group) {
    Calibration& c = calibration_[group];
    int n = 0;
    for (size_t i = 0; i < set->meas.size(); ++i) n += usable[i] && ClockGroup(set->meas[i].sat.system()) == group;
    if (!c.active && n < 2) continue;
    if (!c.active) {
      // Start: scale 1 +- scale_sigma, the bias unknown (100 m).
      c.active = true;
      c.scale = 1.0;
      c.bias_m = 0.0;
      c.cov << options_.scale_sigma * options_.scale_sigma, 0.0, 0.0, 1e4;
    } else {
      const double dt = std::max(0.0, set->time - c.time);
      c.cov(0, 0) += options_.scale_psd_per_s * dt;
      c.cov(1, 1) += options_.bias_psd_m2ps * dt;
    }
    c.time = set->time;
    if (options_.sat_bias_sigma_m > 0.0) {
      if (!UpdateWithSatelliteBiases(*set, k, usable, group, &c)) continue;
    } else {
      // Update in information form: each smoothed delay with its variance
      // times the epochs of its fit (consecutive fits share their data).
      Eigen::Matrix2d info = c.cov.inverse();
      Eigen::Vector2d rhs = info * Eigen::Vector2d(c.scale, c.bias_m);
      for (size_t i = 0; i < set->meas.size(); ++i) {
        if (!usable[i] || ClockGroup(set->meas[i].sat.system()) != group) continue;
        const Measurement& m = set->meas[i];
        const double r_var = m.iono_dual_var_m2 * std::max(1, m.iono_dual_samples);
        const Eigen::Vector2d h(k[i], 1.0);
        info += h * h.transpose() / r_var;
        rhs += h * m.iono_dual_m / r_var;
      }
      const Eigen::Matrix2d cov = info.inverse();
      const Eigen::Vector2d x = cov * rhs;
      if (!x.allFinite() || !cov.allFinite()) continue;
      c.cov = cov;
      c.scale = std::clamp(x[0], 0.0, 10.0);
      c.bias_m = x[1];
    }
    // The model's scale is used in full when the filter rejects 1 by more
    // than kScaleSignificance + 1 standard deviations (the scale's variance
    // plus scale_model_sigma^2), not at all below kScaleSignificance - 1,
    // and in between in proportion: the correction changes smoothly as the
    // filter converges, not in one step that a window's clock cannot follow.
    // The bias is the one given the scale used (the conditional mean); it
    // is the receiver's bias between the two codes, not in the tracked
    // code's delay, so it only reports (the group's clock takes any common
    // part).
    const double weight = ScaleWeight(c, options_);
    const double scale = 1.0 + weight * (c.scale - 1.0);
    const double bias = c.bias_m + c.cov(1, 0) / c.cov(0, 0) * (scale - c.scale);
    Eigen::Matrix2d used_cov;
    const double conditional_bias_var = c.cov(1, 1) - c.cov(1, 0) * c.cov(1, 0) / c.cov(0, 0);
    used_cov << weight * weight * c.cov(0, 0), weight * c.cov(1, 0), weight * c.cov(1, 0),
        weight * weight * c.cov(1, 1) + (1.0 - weight * weight) * conditional_bias_var;
    for (size_t i = 0; i < set->meas.size(); ++i) {
      Measurement& m = set->meas[i];
      if (!m.Modelled() || ClockGroup(m.sat.system()) != group) continue;
      const Eigen::Vector2d h(k[i], 1.0);
      m.iono_scale = scale;
      m.iono_bias_m = bias;
      m.iono_var_m2 = h.dot(used_cov * h);
    }
  }
}

}  // namespace skygraph
