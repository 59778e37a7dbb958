// Broadcast navigation data: Keplerian ephemerides (GPS, QZSS, Galileo,
// BeiDou), GLONASS state-vector ephemerides, ionosphere coefficients, and the
// satellite position / velocity / clock computed from them (ICD algorithms).
//
// All times are GPST (GpsTime); the messages' own week numbers and seconds of
// week (GST, BDT) are converted by the reader. Positions are ECEF (WGS84 /
// ITRF; CGCS2000, GTRF and PZ-90.11 are treated as identical at metre level).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/gps_time.h"
#include "core/sat_id.h"
#include "core/status.h"

namespace skygraph {

// Galileo data-source bits (RINEX 3 "data sources" field).
inline constexpr int kGalInavE1B = 1 << 0;
inline constexpr int kGalFnavE5a = 1 << 1;
inline constexpr int kGalInavE5b = 1 << 2;

struct KeplerEphemeris {
  SatId sat{GnssSystem::kGps, 1};
  GpsTime toc;  // clock reference time (GPST)
  GpsTime toe;  // ephemeris reference time (GPST)
  GpsTime ttr;  // transmission time of the message (GPST), toe when unknown
  double af0_s = 0.0;
  double af1_sps = 0.0;
  double af2_sps2 = 0.0;
  double sqrt_a_sqrtm = 0.0;
  double e = 0.0;
  double i0_rad = 0.0;
  double omega0_rad = 0.0;  // longitude of ascending node at weekly epoch
  double omega_rad = 0.0;   // argument of perigee
  double m0_rad = 0.0;
  double delta_n_radps = 0.0;
  double idot_radps = 0.0;
  double omega_dot_radps = 0.0;
  double cuc_rad = 0.0, cus_rad = 0.0;
  double crc_m = 0.0, crs_m = 0.0;
  double cic_rad = 0.0, cis_rad = 0.0;
  double toe_sow_s = 0.0;  // toe as seconds of week in the satellite's own time system
  int week = 0;            // week of toe in the satellite's own time system
  int iode = 0;            // GPS IODE, Galileo IODnav, BeiDou AODE
  int iodc = 0;            // GPS IODC, BeiDou AODC
  int health = 0;          // GPS/QZSS SV health, Galileo health bits, BeiDou SatH1
  double ura_m = -1.0;     // URA (GPS), SISA (Galileo), URA (BeiDou); -1 unknown
  // Group delays, seconds: GPS/QZSS {TGD, 0}; Galileo {BGD E5a/E1, BGD E5b/E1};
  // BeiDou {TGD1 (B1I), TGD2 (B2I)}.
  std::array<double, 2> tgd_s{0.0, 0.0};
  int data_source = 0;         // Galileo data-source bits (kGal*), else 0
  double fit_interval_h = 4.0; // GPS fit interval, hours
};

struct GlonassEphemeris {
  SatId sat{GnssSystem::kGlonass, 1};
  GpsTime toe;  // reference time tb (GPST)
  GpsTime tof;  // message frame time (GPST)
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();     // PZ-90, at toe
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();   // PZ-90, at toe
  Eigen::Vector3d acc_mps2 = Eigen::Vector3d::Zero();  // luni-solar acceleration
  double tau_n_s = 0.0;  // SV clock bias: sat clock = -tau_n + gamma_n (t - toe)
  double gamma_n = 0.0;  // relative frequency bias
  int freq_num = 0;      // frequency channel, -7..+6
  int health = 0;
  int age_days = 0;
};

struct KlobucharCoefficients {
  std::array<double, 4> alpha{0.0, 0.0, 0.0, 0.0};  // s, s/sc, s/sc^2, s/sc^3
  std::array<double, 4> beta{0.0, 0.0, 0.0, 0.0};   // s, ...
  bool valid = false;
};

// Where a set of Klobuchar coefficients came from, in the order the readers
// try them (docs/conventions.md, "Ionosphere coefficients"): the header of
// the first navigation file, the header of another file given with it, a
// RINEX 4 ION record, RTKLIB's default coefficients.
enum class IonoSource : uint8_t { kNone, kHeader, kOtherNavFile, kRinex4IonRecord, kDefaultKlobuchar };
const char* IonoSourceName(IonoSource source);  // "none", "header", "other_nav_file", ...
// RTKLIB's ion_default (rtkcmn.c ionmodel, "2004/1/1"), which rnx2rtkp
// uses when no file gives GPS coefficients.
KlobucharCoefficients DefaultKlobuchar();

// Position, velocity and clock of one satellite at one time.
struct SatState {
  Eigen::Vector3d pos_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d vel_ecef_mps = Eigen::Vector3d::Zero();
  double clock_bias_s = 0.0;     // includes the relativistic term, excludes TGD/BGD
  double clock_drift_sps = 0.0;
  double ura_m = -1.0;           // signal-in-space accuracy from the message, -1 unknown
  int iode = 0;
};

// ICD algorithms. t is the GPST time of signal transmission; the state is
// ECEF at t (no Earth-rotation correction for the signal travel time).
// Keplerian: GPS/QZSS (IS-GPS-200), Galileo (OS SIS ICD), BeiDou MEO/IGSO
// and GEO (BDS-SIS-ICD, GEO rotation by -5 deg and Earth rotation), each with
// its own mu and Earth rotation rate. Velocity and clock drift are analytic
// derivatives. Invalid user data (sqrt(A) <= 0, e >= 1) gives non-finite
// numbers; NavData::ComputeState reports those as an error.
SatState ComputeKeplerState(const KeplerEphemeris& eph, GpsTime t);
// GLONASS ICD: 4th-order Runge-Kutta integration of the PZ-90 equations of
// motion (J2, luni-solar acceleration), step <= 60 s.
SatState ComputeGlonassState(const GlonassEphemeris& eph, GpsTime t);
// Satellite clock bias only (for the transmission-time iteration); the same
// value as SatState::clock_bias_s, relativistic term included (it costs one
// Kepler solve, no orbit rotation).
double KeplerClockBias(const KeplerEphemeris& eph, GpsTime t);
double GlonassClockBias(const GlonassEphemeris& eph, GpsTime t);
// The relativistic clock correction F e sqrt(A) sin(E) (IS-GPS-200
// 20.3.3.3.3.1, F = -2 sqrt(mu) / c^2 with the system's mu), seconds.
double KeplerRelativisticCorrection(const KeplerEphemeris& eph, GpsTime t);

// Options of ephemeris selection.
struct EphemerisSelectionOptions {
  double max_age_gps_s = 7200.0;      // |t - toe| limit, GPS and QZSS
  double max_age_galileo_s = 10800.0; // Galileo
  double max_age_beidou_s = 21600.0;  // BeiDou
  double max_age_glonass_s = 1800.0;  // GLONASS
  // Galileo messages are fitted forward from toe (transmitted after toe):
  // used before their toe the error grows to tens of metres within 3 h
  // (measured in test/core/orbit_vs_sp3_test.cc), so a message is used at
  // most this long before its toe. Other systems use the symmetric window
  // |t - toe| <= max_age (GPS: toe is mid fit interval, IS-GPS-200 20.3.4.4).
  double max_before_toe_galileo_s = 600.0;
  bool reject_unhealthy = true;       // drop messages with non-zero health
  // Galileo: which message family is preferred for E1 users
  // (I/NAV carries BGD E5b/E1 for E1/E5b users). true: I/NAV first, F/NAV as
  // fallback; false: F/NAV first (E1/E5a users), I/NAV as fallback.
  // Health is checked on the signals of the message family: I/NAV E1-B and
  // E5b bits, F/NAV E5a bits (RINEX 3 Galileo health field).
  bool galileo_prefer_inav = true;

  std::string Validate() const;  // "" when valid
};

// Merged broadcast navigation data of one or several files.
class NavData {
 public:
  // Stores one message. Returns false (and stores nothing) when the
  // satellite number is outside the table (PRN 1..63).
  bool Add(const KeplerEphemeris& eph);
  bool Add(const GlonassEphemeris& eph);
  // Sorts by toe and removes duplicates (same satellite, toe and IODE; a
  // Galileo I/NAV and an F/NAV message with the same IODnav are both kept);
  // call after all files are read. Idempotent.
  void Finalize();
  // Appends another file's data (then Finalize()).
  void Merge(const NavData& other);

  // Nearest valid ephemeris in |t - toe| within the system's window
  // (-max_before_toe <= t - toe <= max_age; symmetric except Galileo), or
  // nullptr with the reason written to *why when given: "no ephemeris",
  // "unhealthy" when only unhealthy messages are within the window,
  // "ephemeris too old (dt=... s)" with dt = t - toe of the nearest message.
  // Needs Finalize().
  const KeplerEphemeris* SelectKepler(SatId sat, GpsTime t, const EphemerisSelectionOptions& options,
                                      std::string* why = nullptr) const;
  const GlonassEphemeris* SelectGlonass(SatId sat, GpsTime t, const EphemerisSelectionOptions& options,
                                        std::string* why = nullptr) const;
  // Position, velocity and clock at transmission time t, or an error naming the reason.
  Result<SatState> ComputeState(SatId sat, GpsTime t, const EphemerisSelectionOptions& options) const;
  // GLONASS frequency channel of a satellite from its ephemerides (nullopt if none).
  std::optional<int> GlonassFrequencyNumber(SatId sat) const;

  // Messages of one satellite sorted by toe (empty for an unknown satellite).
  const std::vector<KeplerEphemeris>& kepler(SatId sat) const;
  const std::vector<GlonassEphemeris>& glonass(SatId sat) const;
  size_t NumKepler() const;
  size_t NumGlonass() const;

  KlobucharCoefficients gps_iono;  // GPSA/GPSB (or RINEX 2 ION ALPHA/BETA, RINEX 4 ION G.. LNAV)
  KlobucharCoefficients bds_iono;  // BDSA/BDSB (or RINEX 4 ION C.. D1D2)
  IonoSource gps_iono_source = IonoSource::kNone;
  IonoSource bds_iono_source = IonoSource::kNone;
  std::string gps_iono_file;       // the file that gave gps_iono ("" for none or the default)
  std::string bds_iono_file;
  int leap_seconds = -1;           // from the header, -1 unknown

 private:
  std::array<std::vector<KeplerEphemeris>, kMaxSatIndex> kepler_;
  std::array<std::vector<GlonassEphemeris>, kMaxSatIndex> glonass_;
};

}  // namespace skygraph
