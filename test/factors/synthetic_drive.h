// Named synthetic fixture of the factor-graph tests and bench: a receiver
// driving a loop at Hong Kong (10 m/s, turns), ~20 satellites fixed in the
// ECEF frame of reception, pseudoranges, Dopplers and carrier phases that
// follow the factor models exactly plus seeded Gaussian noise (no
// atmosphere, no satellite clock; the phase with an integer ambiguity per
// satellite), a GPS and a BeiDou receiver clock with a common drift.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "core/constants.h"
#include "core/geodesy.h"
#include "core/measurement.h"
#include "core/rinex_nav.h"
#include "test/support/synthetic_sky.h"

namespace skygraph::testing {

struct DriveEpoch {
  MeasurementSet set;
  Eigen::Vector3d pos_m, vel_mps;
  double clock_gps_m, clock_bds_m, drift_mps;
};

struct DriveOptions {
  int epochs = 60;
  double dt_s = 1.0;
  double speed_mps = 10.0;
  double pr_sigma_m = 1.0;        // pseudorange noise (times sqrt of the eq. (8) factor's elevation part)
  double doppler_sigma_mps = 0.1;
  double phase_sigma_m = -1.0;    // carrier-phase noise (0.003: a good receiver); < 0: no carrier phase
  int stand_from = -1;            // the receiver stands still from this epoch (-1: never)...
  int stand_epochs = 0;           // ...for this many epochs
  int num_sats = 20;
  unsigned seed = 7;
};

inline std::vector<SkySat> TwentySats() {
  std::vector<SkySat> s = OpenSky();
  const std::vector<SkySat> more = {
      {SatId(GnssSystem::kGps, 3), 45, 20},     {SatId(GnssSystem::kGps, 9), 100, 70},
      {SatId(GnssSystem::kGps, 14), 190, 33},   {SatId(GnssSystem::kBeidou, 24), 260, 22},
      {SatId(GnssSystem::kBeidou, 27), 320, 58}, {SatId(GnssSystem::kBeidou, 30), 130, 45},
      {SatId(GnssSystem::kGps, 31), 5, 40},
  };
  s.insert(s.end(), more.begin(), more.end());
  return s;
}

inline std::vector<DriveEpoch> MakeDrive(const DriveOptions& o) {
  std::mt19937 rng(o.seed);
  std::mt19937 phase_rng(o.seed + 1000);  // its own stream: the code and Doppler noise do not depend on the phase
  std::normal_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d origin = HongKongEcef();
  const Llh llh0 = EcefToLlh(origin);
  const Eigen::Matrix3d r_ecef_enu = RotationEnuFromEcef(llh0).transpose();
  std::vector<SkySat> sky = TwentySats();
  if (static_cast<int>(sky.size()) > o.num_sats) sky.erase(sky.begin() + o.num_sats, sky.end());
  std::vector<Eigen::Vector3d> sat_rx;  // fixed in the frame of reception
  for (const SkySat& s : sky) {
    const double az = s.azimuth_deg * kDegToRad, el = s.elevation_deg * kDegToRad;
    sat_rx.push_back(origin + 2.2e7 * (r_ecef_enu * Eigen::Vector3d(std::cos(el) * std::sin(az),
                                                                     std::cos(el) * std::cos(az), std::sin(el))));
  }
  constexpr double kW = kOmegaEarthGps_radps / kSpeedOfLight_mps;
  std::vector<DriveEpoch> out;
  double arc_m = 0.0;  // distance driven along the circle
  for (int k = 0; k < o.epochs; ++k) {
    const double t = k * o.dt_s;
    const bool standing = k >= o.stand_from && k < o.stand_from + o.stand_epochs;
    if (k > 0 && !(k - 1 >= o.stand_from && k - 1 < o.stand_from + o.stand_epochs)) arc_m += o.speed_mps * o.dt_s;
    // A circle of radius 200 m: velocity tangent, constant speed (0 while standing).
    const double radius = 200.0, a = arc_m / radius;
    const double speed = standing ? 0.0 : o.speed_mps;
    const Eigen::Vector3d p_enu(radius * std::sin(a), radius * (1.0 - std::cos(a)), 0.0);
    const Eigen::Vector3d v_enu(speed * std::cos(a), speed * std::sin(a), 0.0);
    DriveEpoch e;
    e.pos_m = origin + r_ecef_enu * p_enu;
    e.vel_mps = r_ecef_enu * v_enu;
    e.drift_mps = 60.0;
    e.clock_gps_m = 1000.0 + e.drift_mps * t;
    e.clock_bds_m = e.clock_gps_m + 15.0;
    e.set.time = GpsTime(2051, 46800.0 + t);
    for (size_t i = 0; i < sky.size(); ++i) {
      const Eigen::Vector3d& s = sat_rx[i];
      const double range = (s - e.pos_m).norm();
      const double a = kOmegaEarthGps_radps * range / kSpeedOfLight_mps;
      const double ca = std::cos(a), sa = std::sin(a);
      Measurement m;
      m.sat = sky[i].sat;
      const bool bds = m.sat.system() == GnssSystem::kBeidou;
      m.band = bds ? Band::kB1I : Band::kL1;
      m.frequency_hz = bds ? kFreqB1I_hz : kFreqL1_hz;
      m.code = bds ? "C2I" : "C1C";
      m.sat_state.pos_ecef_m = Eigen::Vector3d(ca * s.x() - sa * s.y(), sa * s.x() + ca * s.y(), s.z());
      m.sat_state.ura_m = 2.0;
      m.cn0_dbhz = sky[i].cn0_dbhz;
      const double sin_el = std::sin(sky[i].elevation_deg * kDegToRad);
      m.pseudorange_m = range + (bds ? e.clock_bds_m : e.clock_gps_m) + sky[i].bias_m +
                        o.pr_sigma_m / sin_el * unit(rng);
      const Eigen::Vector3d los = (s - e.pos_m) / range;
      const double rr = -los.dot(e.vel_mps) + e.drift_mps + kW * (s.y() * e.vel_mps.x() - s.x() * e.vel_mps.y()) +
                        o.doppler_sigma_mps * unit(rng);
      m.doppler_hz = -rr * m.frequency_hz / kSpeedOfLight_mps;
      if (o.phase_sigma_m >= 0.0) {
        const double lambda = kSpeedOfLight_mps / m.frequency_hz;
        const double ambiguity_cycles = 1000.0 * (static_cast<double>(i) + 1.0);
        m.carrier_cycles = (range + (bds ? e.clock_bds_m : e.clock_gps_m) + o.phase_sigma_m * unit(phase_rng)) / lambda +
                           ambiguity_cycles;
      }
      e.set.meas.push_back(m);
    }
    out.push_back(std::move(e));
  }
  return out;
}

}  // namespace skygraph::testing
