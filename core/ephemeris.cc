// Broadcast orbits and clocks (ICD algorithms) and ephemeris selection.
//
// References:
//   IS-GPS-200N 20.3.3.4.3 Table 20-IV (user algorithm for ephemeris
//     determination), 20.3.3.3.3.1 (SV clock correction, relativistic term).
//   Galileo OS SIS ICD 2.0, 5.1.1 (same algorithm, Galileo mu), 5.1.4 (clock).
//   BDS-SIS-ICD-B1I 3.0, 5.2.4.12 Table 5-11 (MEO/IGSO and GEO algorithm),
//     5.2.4.10 (clock).
//   GLONASS ICD 5.1 (2008), Appendix A.3.1.2 (numerical integration of the
//     equations of motion), 3.3.3 (clock: tau_n, gamma_n).
#include "core/ephemeris.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <utility>

#include "core/constants.h"

namespace skygraph {
namespace {

// ---------------------------------------------------------------------------
// Keplerian orbits.

// Kepler's equation is solved to this change of E (brief: 1e-14 rad).
inline constexpr double kKeplerTolerance_rad = 1e-14;
inline constexpr int kMaxKeplerIterations = 30;
// BDS-SIS-ICD 5.2.4.12: GEO orbit plane rotation about x by -5 degrees.
inline constexpr double kBdsGeoInclination_rad = -5.0 * kDegToRad;

// Gravitational constant and Earth rotation rate of a system's ICD.
struct KeplerConstants {
  double mu_m3ps2 = kMuGps_m3ps2;
  double omega_e_radps = kOmegaEarthGps_radps;
};

KeplerConstants ConstantsOf(GnssSystem system) {
  switch (system) {
    case GnssSystem::kGalileo:
      return {kMuGal_m3ps2, kOmegaEarthGal_radps};
    case GnssSystem::kBeidou:
      return {kMuBds_m3ps2, kOmegaEarthBds_radps};
    default:  // GPS, and QZSS (IS-QZSS-PNT uses the IS-GPS-200 constants)
      return {kMuGps_m3ps2, kOmegaEarthGps_radps};
  }
}

// Relativistic constant F = -2 sqrt(mu) / c^2, s/sqrt(m) (IS-GPS-200 20.3.3.3.3.1).
double RelativisticF(double mu_m3ps2) {
  return -2.0 * std::sqrt(mu_m3ps2) / (kSpeedOfLight_mps * kSpeedOfLight_mps);
}

// Table 20-IV: Kepler's equation M = E - e sin E, Newton iteration from E = M.
double SolveKeplerEquation(double mean_anomaly_rad, double e) {
  double ecc_anomaly_rad = mean_anomaly_rad;
  for (int iteration = 0; iteration < kMaxKeplerIterations; ++iteration) {
    const double step_rad = (ecc_anomaly_rad - e * std::sin(ecc_anomaly_rad) - mean_anomaly_rad) /
                            (1.0 - e * std::cos(ecc_anomaly_rad));
    ecc_anomaly_rad -= step_rad;
    if (std::abs(step_rad) < kKeplerTolerance_rad) break;
  }
  return ecc_anomaly_rad;
}

// Eccentric anomaly and its rate at tk seconds from toe (Table 20-IV,
// corrected mean motion n = n0 + delta n, Mk = M0 + n tk).
struct EccentricAnomaly {
  double e_rad = 0.0;
  double rate_radps = 0.0;
};

EccentricAnomaly ComputeEccentricAnomaly(const KeplerEphemeris& eph, double tk_s, double mu_m3ps2) {
  const double a_m = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  const double n_radps = std::sqrt(mu_m3ps2 / (a_m * a_m * a_m)) + eph.delta_n_radps;
  EccentricAnomaly anomaly;
  anomaly.e_rad = SolveKeplerEquation(eph.m0_rad + n_radps * tk_s, eph.e);
  anomaly.rate_radps = n_radps / (1.0 - eph.e * std::cos(anomaly.e_rad));
  return anomaly;
}

// Corrected argument of latitude, radius and inclination with their rates
// (Table 20-IV second-harmonic perturbations; rates as in IS-GPS-200N
// Table 20-IV "SV velocity").
struct OrbitPlaneState {
  double u_rad = 0.0, r_m = 0.0, i_rad = 0.0;
  double u_dot_radps = 0.0, r_dot_mps = 0.0, i_dot_radps = 0.0;
};

OrbitPlaneState ComputeOrbitPlaneState(const KeplerEphemeris& eph, double tk_s, const EccentricAnomaly& anomaly) {
  const double e = eph.e;
  const double a_m = eph.sqrt_a_sqrtm * eph.sqrt_a_sqrtm;
  const double sin_e = std::sin(anomaly.e_rad);
  const double cos_e = std::cos(anomaly.e_rad);
  const double sqrt_1_e2 = std::sqrt(1.0 - e * e);
  // True anomaly and argument of latitude.
  const double true_anomaly_rad = std::atan2(sqrt_1_e2 * sin_e, cos_e - e);
  const double true_anomaly_rate_radps = anomaly.rate_radps * sqrt_1_e2 / (1.0 - e * cos_e);
  const double phi_rad = true_anomaly_rad + eph.omega_rad;
  const double sin_2phi = std::sin(2.0 * phi_rad);
  const double cos_2phi = std::cos(2.0 * phi_rad);

  OrbitPlaneState s;
  s.u_rad = phi_rad + eph.cus_rad * sin_2phi + eph.cuc_rad * cos_2phi;
  s.r_m = a_m * (1.0 - e * cos_e) + eph.crs_m * sin_2phi + eph.crc_m * cos_2phi;
  s.i_rad = eph.i0_rad + eph.idot_radps * tk_s + eph.cis_rad * sin_2phi + eph.cic_rad * cos_2phi;
  const double two_phi_dot = 2.0 * true_anomaly_rate_radps;
  s.u_dot_radps = true_anomaly_rate_radps + two_phi_dot * (eph.cus_rad * cos_2phi - eph.cuc_rad * sin_2phi);
  s.r_dot_mps = a_m * e * sin_e * anomaly.rate_radps + two_phi_dot * (eph.crs_m * cos_2phi - eph.crc_m * sin_2phi);
  s.i_dot_radps = eph.idot_radps + two_phi_dot * (eph.cis_rad * cos_2phi - eph.cic_rad * sin_2phi);
  return s;
}

struct PosVel {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();
};

// Table 20-IV: from the orbit plane into the frame whose x axis is at
// longitude Omega of the ascending node (ECEF for GPS-like orbits, the BDS
// GEO intermediate frame otherwise), with Omega's rate omega_dot.
PosVel RotateOrbitPlane(const OrbitPlaneState& s, double omega_rad, double omega_dot_radps) {
  const double x_plane = s.r_m * std::cos(s.u_rad);
  const double y_plane = s.r_m * std::sin(s.u_rad);
  const double x_plane_dot = s.r_dot_mps * std::cos(s.u_rad) - y_plane * s.u_dot_radps;
  const double y_plane_dot = s.r_dot_mps * std::sin(s.u_rad) + x_plane * s.u_dot_radps;
  const double sin_o = std::sin(omega_rad), cos_o = std::cos(omega_rad);
  const double sin_i = std::sin(s.i_rad), cos_i = std::cos(s.i_rad);

  PosVel pv;
  pv.pos_m = {x_plane * cos_o - y_plane * cos_i * sin_o, x_plane * sin_o + y_plane * cos_i * cos_o, y_plane * sin_i};
  pv.vel_mps.x() = x_plane_dot * cos_o - y_plane_dot * cos_i * sin_o + y_plane * sin_i * sin_o * s.i_dot_radps -
                   pv.pos_m.y() * omega_dot_radps;
  pv.vel_mps.y() = x_plane_dot * sin_o + y_plane_dot * cos_i * cos_o - y_plane * sin_i * cos_o * s.i_dot_radps +
                   pv.pos_m.x() * omega_dot_radps;
  pv.vel_mps.z() = y_plane_dot * sin_i + y_plane * cos_i * s.i_dot_radps;
  return pv;
}

// BDS-SIS-ICD 5.2.4.12 (GEO): p = Rz(omega_e tk) Rx(-5 deg) p_GK, with
// Rx(a) = [1 0 0; 0 cos a sin a; 0 -sin a cos a] and
// Rz(a) = [cos a sin a 0; -sin a cos a 0; 0 0 1]. Velocity adds the
// derivative of Rz (analytic).
PosVel RotateBeidouGeo(const PosVel& gk, double tk_s, double omega_e_radps) {
  const double ca = std::cos(kBdsGeoInclination_rad), sa = std::sin(kBdsGeoInclination_rad);
  Eigen::Matrix3d rx;
  rx << 1.0, 0.0, 0.0, 0.0, ca, sa, 0.0, -sa, ca;
  const double angle_rad = omega_e_radps * tk_s;
  const double cz = std::cos(angle_rad), sz = std::sin(angle_rad);
  Eigen::Matrix3d rz;
  rz << cz, sz, 0.0, -sz, cz, 0.0, 0.0, 0.0, 1.0;
  Eigen::Matrix3d rz_dot;
  rz_dot << -sz, cz, 0.0, -cz, -sz, 0.0, 0.0, 0.0, 0.0;
  rz_dot *= omega_e_radps;

  PosVel pv;
  pv.pos_m = rz * rx * gk.pos_m;
  pv.vel_mps = rz * rx * gk.vel_mps + rz_dot * rx * gk.pos_m;
  return pv;
}

// Satellite position and velocity in ECEF (Table 20-IV; BDS GEO per 5.2.4.12).
PosVel KeplerPosVel(const KeplerEphemeris& eph, double tk_s, const KeplerConstants& k,
                    const EccentricAnomaly& anomaly) {
  const OrbitPlaneState plane = ComputeOrbitPlaneState(eph, tk_s, anomaly);
  const double we = k.omega_e_radps;
  if (IsBeidouGeo(eph.sat)) {
    // Node longitude in the inertial-like frame: no Earth rotation over tk.
    const double omega_rad = eph.omega0_rad + eph.omega_dot_radps * tk_s - we * eph.toe_sow_s;
    return RotateBeidouGeo(RotateOrbitPlane(plane, omega_rad, eph.omega_dot_radps), tk_s, we);
  }
  // Corrected longitude of the ascending node, ECEF.
  const double omega_rad = eph.omega0_rad + (eph.omega_dot_radps - we) * tk_s - we * eph.toe_sow_s;
  return RotateOrbitPlane(plane, omega_rad, eph.omega_dot_radps - we);
}

// 20.3.3.3.3.1: af0 + af1 dt + af2 dt^2, dt = t - toc (GpsTime difference,
// so a week crossover needs no special case).
double ClockPolynomial_s(const KeplerEphemeris& eph, double dt_s) {
  return eph.af0_s + (eph.af1_sps + eph.af2_sps2 * dt_s) * dt_s;
}
double ClockPolynomialDrift_sps(const KeplerEphemeris& eph, double dt_s) {
  return eph.af1_sps + 2.0 * eph.af2_sps2 * dt_s;
}

// 20.3.3.3.3.1: delta t_r = F e sqrt(A) sin(E), and its time derivative.
double RelativisticTerm_s(const KeplerEphemeris& eph, const KeplerConstants& k, const EccentricAnomaly& anomaly) {
  return RelativisticF(k.mu_m3ps2) * eph.e * eph.sqrt_a_sqrtm * std::sin(anomaly.e_rad);
}
double RelativisticTermRate_sps(const KeplerEphemeris& eph, const KeplerConstants& k,
                                const EccentricAnomaly& anomaly) {
  return RelativisticF(k.mu_m3ps2) * eph.e * eph.sqrt_a_sqrtm * std::cos(anomaly.e_rad) * anomaly.rate_radps;
}

// ---------------------------------------------------------------------------
// GLONASS orbits (ICD Appendix A.3.1.2).

inline constexpr double kGloMaxStep_s = 60.0;

// State vector [x y z vx vy vz] in PZ-90, m and m/s.
using GloStateVector = Eigen::Matrix<double, 6, 1>;

// A.3.1.2 equations of motion in the rotating PZ-90 frame: central term, J2,
// centrifugal and Coriolis terms, plus the broadcast luni-solar acceleration
// (held constant over the fit interval as the ICD allows).
GloStateVector GlonassDerivative(const GloStateVector& x, const Eigen::Vector3d& acc_lunisolar_mps2) {
  const Eigen::Vector3d p = x.head<3>();
  const Eigen::Vector3d v = x.tail<3>();
  const double r2 = p.squaredNorm();
  const double r = std::sqrt(r2);
  const double mu_r3 = kMuGlo_m3ps2 / (r2 * r);
  const double j2_term = 1.5 * kGloJ2 * kMuGlo_m3ps2 * kGloAe_m * kGloAe_m / (r2 * r2 * r);
  const double z2_r2 = p.z() * p.z() / r2;
  const double we = kOmegaEarthGlo_radps;
  const double we2 = we * we;

  GloStateVector dx;
  dx.head<3>() = v;
  dx(3) = -mu_r3 * p.x() - j2_term * p.x() * (1.0 - 5.0 * z2_r2) + we2 * p.x() + 2.0 * we * v.y() +
          acc_lunisolar_mps2.x();
  dx(4) = -mu_r3 * p.y() - j2_term * p.y() * (1.0 - 5.0 * z2_r2) + we2 * p.y() - 2.0 * we * v.x() +
          acc_lunisolar_mps2.y();
  dx(5) = -mu_r3 * p.z() - j2_term * p.z() * (3.0 - 5.0 * z2_r2) + acc_lunisolar_mps2.z();
  return dx;
}

// One classical 4th-order Runge-Kutta step of length h_s (negative backwards).
GloStateVector RungeKutta4Step(const GloStateVector& x, double h_s, const Eigen::Vector3d& acc_mps2) {
  const GloStateVector k1 = GlonassDerivative(x, acc_mps2);
  const GloStateVector k2 = GlonassDerivative(x + 0.5 * h_s * k1, acc_mps2);
  const GloStateVector k3 = GlonassDerivative(x + 0.5 * h_s * k2, acc_mps2);
  const GloStateVector k4 = GlonassDerivative(x + h_s * k3, acc_mps2);
  return x + h_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Integrates from toe over dt_s seconds in equal steps of at most 60 s.
GloStateVector IntegrateGlonassOrbit(const GlonassEphemeris& eph, double dt_s) {
  GloStateVector x;
  x << eph.pos_m, eph.vel_mps;
  const int num_steps = static_cast<int>(std::ceil(std::abs(dt_s) / kGloMaxStep_s));
  if (num_steps == 0) return x;
  const double h_s = dt_s / num_steps;
  for (int step = 0; step < num_steps; ++step) x = RungeKutta4Step(x, h_s, eph.acc_mps2);
  return x;
}

// GLONASS IOD: index of tb in 15-minute units of the Moscow day (as RTKLIB).
int GlonassIode(const GlonassEphemeris& eph) {
  const CalendarTime moscow = eph.toe.ToGlonass();
  const double tod_s = moscow.hour * 3600.0 + moscow.minute * 60.0 + moscow.second;
  return static_cast<int>(std::lround(tod_s / 900.0)) % 96;
}

// ---------------------------------------------------------------------------
// Selection.

enum class GalileoFamily { kInav, kFnav, kUnknown };

GalileoFamily FamilyOf(const KeplerEphemeris& eph) {
  if (eph.data_source & (kGalInavE1B | kGalInavE5b)) return GalileoFamily::kInav;
  if (eph.data_source & kGalFnavE5a) return GalileoFamily::kFnav;
  return GalileoFamily::kUnknown;
}

// RINEX 3 Galileo SV health bits: 0 E1-B DVS, 1-2 E1-B HS, 3 E5a DVS,
// 4-5 E5a HS, 6 E5b DVS, 7-8 E5b HS (OS SIS ICD 5.1.9.3 / 5.2).
inline constexpr int kGalHealthInavMask = 0x1C7;  // E1-B and E5b
inline constexpr int kGalHealthFnavMask = 0x038;  // E5a

bool IsHealthy(const KeplerEphemeris& eph) {
  if (eph.sat.system() != GnssSystem::kGalileo) return eph.health == 0;  // GPS/QZSS SV health, BDS SatH1
  switch (FamilyOf(eph)) {
    case GalileoFamily::kInav:
      return (eph.health & kGalHealthInavMask) == 0;
    case GalileoFamily::kFnav:
      return (eph.health & kGalHealthFnavMask) == 0;
    case GalileoFamily::kUnknown:
      break;
  }
  return eph.health == 0;
}
bool IsHealthy(const GlonassEphemeris& eph) { return eph.health == 0; }

// Accepted range of t - toe for one system.
struct AgeWindow {
  double min_dt_s = 0.0;  // <= 0: how far before toe
  double max_dt_s = 0.0;  // >= 0: how far after toe
  double Reach_s() const { return std::max(-min_dt_s, max_dt_s); }
  bool Contains(double dt_s) const { return dt_s >= min_dt_s && dt_s <= max_dt_s; }
};

AgeWindow WindowOf(GnssSystem system, const EphemerisSelectionOptions& options) {
  switch (system) {
    case GnssSystem::kGalileo:
      return {-std::min(options.max_before_toe_galileo_s, options.max_age_galileo_s), options.max_age_galileo_s};
    case GnssSystem::kBeidou:
      return {-options.max_age_beidou_s, options.max_age_beidou_s};
    case GnssSystem::kGlonass:
      return {-options.max_age_glonass_s, options.max_age_glonass_s};
    default:
      return {-options.max_age_gps_s, options.max_age_gps_s};
  }
}

// What the nearest-toe search saw, to explain a failure.
struct SearchTrace {
  bool seen = false;          // some message of the wanted kind exists
  double nearest_dt_s = 0.0;  // t - toe of the nearest such message
  bool unhealthy_within_age = false;
};

// Nearest message in |t - toe| that matches `wanted` and is within the
// window; nullptr when that message is unhealthy (and health is checked). The list is sorted by toe: walk outwards
// from t, always taking the nearer side, so the first acceptable one is the
// answer.
template <typename Eph, typename Wanted>
const Eph* FindNearest(const std::vector<Eph>& list, GpsTime t, const AgeWindow& window, bool reject_unhealthy,
                       Wanted wanted, SearchTrace* trace) {
  const auto split = std::lower_bound(list.begin(), list.end(), t,
                                      [](const Eph& eph, GpsTime time) { return eph.toe < time; });
  auto right = split;                    // toe >= t
  auto left = split;                     // one past the next candidate with toe < t
  while (left != list.begin() || right != list.end()) {
    const bool take_left = right == list.end() ||
                           (left != list.begin() && (t - std::prev(left)->toe) < (right->toe - t));
    const Eph& eph = take_left ? *--left : *right++;
    if (!wanted(eph)) continue;
    const double dt_s = t - eph.toe;
    if (!trace->seen) {
      trace->seen = true;
      trace->nearest_dt_s = dt_s;
    }
    if (std::abs(dt_s) > window.Reach_s()) break;  // everything further out is older still
    if (!window.Contains(dt_s)) continue;          // a Galileo message too far before its toe
    // The nearest message speaks for the satellite: when it says unhealthy,
    // an older healthy message does not make the satellite usable again
    // (RTKLIB does the same: select by time, then exclude by health).
    if (reject_unhealthy && !IsHealthy(eph)) {
      trace->unhealthy_within_age = true;
      return nullptr;
    }
    return &eph;
  }
  return nullptr;
}

void Explain(const SearchTrace& trace, std::string* why) {
  if (why == nullptr) return;
  if (!trace.seen) {
    *why = "no ephemeris";
  } else if (trace.unhealthy_within_age) {
    *why = "unhealthy";
  } else {
    char buffer[64];
    std::snprintf(buffer, sizeof(buffer), "ephemeris too old (dt=%.0f s)", trace.nearest_dt_s);
    *why = buffer;
  }
}

bool ValidTableIndex(SatId sat) { return sat.prn() >= 1 && sat.prn() <= 63; }

bool SameKeplerMessage(const KeplerEphemeris& a, const KeplerEphemeris& b) {
  return a.toe == b.toe && a.iode == b.iode && FamilyOf(a) == FamilyOf(b);
}

bool KeplerOrder(const KeplerEphemeris& a, const KeplerEphemeris& b) {
  if (!(a.toe == b.toe)) return a.toe < b.toe;
  if (FamilyOf(a) != FamilyOf(b)) return FamilyOf(a) < FamilyOf(b);
  if (a.iode != b.iode) return a.iode < b.iode;
  return a.ttr < b.ttr;
}

bool PlausibleKepler(const KeplerEphemeris& eph) {
  return eph.sqrt_a_sqrtm > 0.0 && eph.e >= 0.0 && eph.e < 1.0;
}

bool FiniteState(const SatState& s) {
  return s.pos_ecef_m.allFinite() && s.vel_ecef_mps.allFinite() && std::isfinite(s.clock_bias_s) &&
         std::isfinite(s.clock_drift_sps);
}

}  // namespace

// ---------------------------------------------------------------------------
// Public algorithms.

SatState ComputeKeplerState(const KeplerEphemeris& eph, GpsTime t) {
  const KeplerConstants k = ConstantsOf(eph.sat.system());
  const double tk_s = t - eph.toe;  // Table 20-IV tk, week crossover included
  const EccentricAnomaly anomaly = ComputeEccentricAnomaly(eph, tk_s, k.mu_m3ps2);
  const PosVel pv = KeplerPosVel(eph, tk_s, k, anomaly);
  const double dt_clock_s = t - eph.toc;

  SatState state;
  state.pos_ecef_m = pv.pos_m;
  state.vel_ecef_mps = pv.vel_mps;
  state.clock_bias_s = ClockPolynomial_s(eph, dt_clock_s) + RelativisticTerm_s(eph, k, anomaly);
  state.clock_drift_sps = ClockPolynomialDrift_sps(eph, dt_clock_s) + RelativisticTermRate_sps(eph, k, anomaly);
  state.ura_m = eph.ura_m;
  state.iode = eph.iode;
  return state;
}

double KeplerRelativisticCorrection(const KeplerEphemeris& eph, GpsTime t) {
  const KeplerConstants k = ConstantsOf(eph.sat.system());
  return RelativisticTerm_s(eph, k, ComputeEccentricAnomaly(eph, t - eph.toe, k.mu_m3ps2));
}

double KeplerClockBias(const KeplerEphemeris& eph, GpsTime t) {
  return ClockPolynomial_s(eph, t - eph.toc) + KeplerRelativisticCorrection(eph, t);
}

SatState ComputeGlonassState(const GlonassEphemeris& eph, GpsTime t) {
  const double dt_s = t - eph.toe;
  const GloStateVector x = IntegrateGlonassOrbit(eph, dt_s);
  SatState state;
  state.pos_ecef_m = x.head<3>();
  state.vel_ecef_mps = x.tail<3>();
  state.clock_bias_s = GlonassClockBias(eph, t);
  state.clock_drift_sps = eph.gamma_n;
  state.ura_m = -1.0;  // RINEX 2/3 GLONASS records carry no accuracy
  state.iode = GlonassIode(eph);
  return state;
}

// ICD 3.3.3: t_sv - t_GLONASS = -tau_n + gamma_n (t - tb).
double GlonassClockBias(const GlonassEphemeris& eph, GpsTime t) {
  return -eph.tau_n_s + eph.gamma_n * (t - eph.toe);
}

std::string EphemerisSelectionOptions::Validate() const {
  const std::pair<const char*, double> ages[] = {{"max_age_gps_s", max_age_gps_s},
                                                 {"max_age_galileo_s", max_age_galileo_s},
                                                 {"max_age_beidou_s", max_age_beidou_s},
                                                 {"max_age_glonass_s", max_age_glonass_s},
                                                 {"max_before_toe_galileo_s", max_before_toe_galileo_s}};
  for (const auto& [name, value_s] : ages) {
    if (!(value_s >= 0.0)) return std::string(name) + " must be >= 0 s, is " + std::to_string(value_s);
  }
  return "";
}

// ---------------------------------------------------------------------------
// NavData.

bool NavData::Add(const KeplerEphemeris& eph) {
  if (!ValidTableIndex(eph.sat)) return false;
  kepler_[eph.sat.Index()].push_back(eph);
  return true;
}

bool NavData::Add(const GlonassEphemeris& eph) {
  if (!ValidTableIndex(eph.sat)) return false;
  glonass_[eph.sat.Index()].push_back(eph);
  return true;
}

const char* IonoSourceName(IonoSource source) {
  switch (source) {
    case IonoSource::kNone: return "none";
    case IonoSource::kHeader: return "header";
    case IonoSource::kOtherNavFile: return "other_nav_file";
    case IonoSource::kRinex4IonRecord: return "rinex4_ion_record";
    case IonoSource::kDefaultKlobuchar: return "default_klobuchar";
  }
  return "?";
}

KlobucharCoefficients DefaultKlobuchar() {
  KlobucharCoefficients k;
  k.alpha = {0.1118e-07, -0.7451e-08, -0.5961e-07, 0.1192e-06};
  k.beta = {0.1167e+06, -0.2294e+06, -0.1311e+06, 0.1049e+07};
  k.valid = true;
  return k;
}

void NavData::Finalize() {
  for (auto& list : kepler_) {
    std::stable_sort(list.begin(), list.end(), KeplerOrder);
    list.erase(std::unique(list.begin(), list.end(), SameKeplerMessage), list.end());
  }
  for (auto& list : glonass_) {
    std::stable_sort(list.begin(), list.end(), [](const GlonassEphemeris& a, const GlonassEphemeris& b) {
      return a.toe == b.toe ? a.tof < b.tof : a.toe < b.toe;
    });
    // GLONASS has no IODE: the reference time tb identifies the data set.
    list.erase(std::unique(list.begin(), list.end(),
                           [](const GlonassEphemeris& a, const GlonassEphemeris& b) { return a.toe == b.toe; }),
               list.end());
  }
}

void NavData::Merge(const NavData& other) {
  for (int i = 0; i < kMaxSatIndex; ++i) {
    kepler_[i].insert(kepler_[i].end(), other.kepler_[i].begin(), other.kepler_[i].end());
    glonass_[i].insert(glonass_[i].end(), other.glonass_[i].begin(), other.glonass_[i].end());
  }
  if (!gps_iono.valid) {
    gps_iono = other.gps_iono;
    gps_iono_source = other.gps_iono_source;
    gps_iono_file = other.gps_iono_file;
  }
  if (!bds_iono.valid) {
    bds_iono = other.bds_iono;
    bds_iono_source = other.bds_iono_source;
    bds_iono_file = other.bds_iono_file;
  }
  if (leap_seconds < 0) leap_seconds = other.leap_seconds;
  Finalize();
}

const KeplerEphemeris* NavData::SelectKepler(SatId sat, GpsTime t, const EphemerisSelectionOptions& options,
                                             std::string* why) const {
  const std::vector<KeplerEphemeris>& list = kepler(sat);
  const AgeWindow window = WindowOf(sat.system(), options);
  const bool reject = options.reject_unhealthy;
  const auto any = [](const KeplerEphemeris&) { return true; };
  SearchTrace trace;
  if (sat.system() == GnssSystem::kGalileo) {
    // Preferred message family first (I/NAV for E1/E5b users by default).
    const GalileoFamily preferred = options.galileo_prefer_inav ? GalileoFamily::kInav : GalileoFamily::kFnav;
    SearchTrace preferred_trace;
    const KeplerEphemeris* eph = FindNearest(
        list, t, window, reject, [preferred](const KeplerEphemeris& e) { return FamilyOf(e) == preferred; },
        &preferred_trace);
    if (eph != nullptr) return eph;
  }
  const KeplerEphemeris* eph = FindNearest(list, t, window, reject, any, &trace);
  if (eph == nullptr) Explain(trace, why);
  return eph;
}

const GlonassEphemeris* NavData::SelectGlonass(SatId sat, GpsTime t, const EphemerisSelectionOptions& options,
                                               std::string* why) const {
  SearchTrace trace;
  const GlonassEphemeris* eph =
      FindNearest(glonass(sat), t, WindowOf(GnssSystem::kGlonass, options), options.reject_unhealthy,
                  [](const GlonassEphemeris&) { return true; }, &trace);
  if (eph == nullptr) Explain(trace, why);
  return eph;
}

Result<SatState> NavData::ComputeState(SatId sat, GpsTime t, const EphemerisSelectionOptions& options) const {
  const auto error = [&](const std::string& reason) {
    return Result<SatState>::Error(sat.ToString() + " at " + t.ToString() + ": " + reason);
  };
  std::string why;
  SatState state;
  switch (sat.system()) {
    case GnssSystem::kSbas:
    case GnssSystem::kIrnss:
      return error("no orbit model for " + std::string(SystemName(sat.system())));
    case GnssSystem::kGlonass: {
      const GlonassEphemeris* eph = SelectGlonass(sat, t, options, &why);
      if (eph == nullptr) return error(why);
      state = ComputeGlonassState(*eph, t);
      break;
    }
    default: {
      const KeplerEphemeris* eph = SelectKepler(sat, t, options, &why);
      if (eph == nullptr) return error(why);
      if (!PlausibleKepler(*eph)) return error("invalid ephemeris (sqrt(A) <= 0 or e outside [0, 1))");
      state = ComputeKeplerState(*eph, t);
      break;
    }
  }
  if (!FiniteState(state)) return error("invalid ephemeris (non-finite state)");
  return state;
}

std::optional<int> NavData::GlonassFrequencyNumber(SatId sat) const {
  const std::vector<GlonassEphemeris>& list = glonass(sat);
  if (list.empty()) return std::nullopt;
  return list.back().freq_num;  // the latest message
}

const std::vector<KeplerEphemeris>& NavData::kepler(SatId sat) const {
  static const auto* const kEmpty = new std::vector<KeplerEphemeris>();
  return ValidTableIndex(sat) ? kepler_[sat.Index()] : *kEmpty;
}

const std::vector<GlonassEphemeris>& NavData::glonass(SatId sat) const {
  static const auto* const kEmpty = new std::vector<GlonassEphemeris>();
  return ValidTableIndex(sat) ? glonass_[sat.Index()] : *kEmpty;
}

size_t NavData::NumKepler() const {
  size_t n = 0;
  for (const auto& list : kepler_) n += list.size();
  return n;
}

size_t NavData::NumGlonass() const {
  size_t n = 0;
  for (const auto& list : glonass_) n += list.size();
  return n;
}

}  // namespace skygraph
