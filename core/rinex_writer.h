// RINEX 3.04 writers: an observation file (one signal per satellite: code,
// carrier phase, Doppler and C/N0, optionally a second code and its C/N0)
// and a mixed navigation file (GPS LNAV,
// BeiDou D1/D2, Galileo I/NAV or F/NAV). Fixed-width formats as the RINEX
// 3.04 document (IGS/RTCM, 2018) specifies, so that core/rinex_obs.h,
// core/rinex_nav.h and RTKLIB read them back.
#pragma once

#include <array>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/ephemeris.h"
#include "core/observation.h"
#include "core/status.h"

namespace skygraph {

struct RinexObsWriterOptions {
  std::string program = "skygraph";       // PGM / RUN BY / DATE
  std::string run_by = "skygraph";
  std::string date = "20000101 000000 UTC";  // fixed by default so that output is deterministic
  std::string marker_name = "SKYGRAPH";
  std::string receiver_type = "SIMULATED";
  std::string antenna_type = "SIMULATED";
  Eigen::Vector3d approx_position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();  // height, east, north, metres
  double interval_s = 1.0;                 // INTERVAL, seconds
  // Signal per system (RINEX 3.04 attribute codes): the writer emits
  // C<code> L<code> D<code> S<code> for each enabled system, e.g. "1C" for
  // GPS/Galileo L1/E1 C/A, "2I" for BeiDou B1I. Empty: system not written.
  std::array<std::string, kNumSystems> signal{"1C", "", "1C", "2I", "", "", ""};
  // Second code per system (dual-frequency ionosphere), e.g. "2L", "5Q",
  // "6I": C<code> S<code> after the first signal's four types, from
  // SatObservation::pseudorange2_m and cn0_2_dbhz. Empty: none.
  std::array<std::string, kNumSystems> second_signal{};
  std::vector<std::string> comments;
  std::string Validate() const;
};

// Streaming writer. Epoch times are GPST (TIME SYSTEM GPS); each satellite
// line carries its four fields F14.3 + LLI + SSI (blank when missing).
class RinexObsWriter {
 public:
  static Result<std::unique_ptr<RinexObsWriter>> Open(const std::string& path, const RinexObsWriterOptions& options,
                                                      GpsTime first_epoch);
  ~RinexObsWriter();
  RinexObsWriter(const RinexObsWriter&) = delete;
  RinexObsWriter& operator=(const RinexObsWriter&) = delete;
  // Writes one epoch (flag 0). Satellites of systems without a signal are left out.
  void Write(const ObsEpoch& epoch);
  Status Close();

 private:
  RinexObsWriter() = default;
  std::FILE* file_ = nullptr;
  std::string path_;
  RinexObsWriterOptions options_;
};

struct RinexNavWriterOptions {
  std::string program = "skygraph";
  std::string run_by = "skygraph";
  std::string date = "20000101 000000 UTC";
  int leap_seconds = 18;  // GPST - UTC, s; < 0 not written
  std::vector<std::string> comments;
  std::string Validate() const;  // "" when valid
};

// Writes a RINEX 3.04 mixed navigation file with the Klobuchar coefficients
// of nav (GPSA/GPSB, BDSA/BDSB when valid) and every Keplerian ephemeris of
// GPS, Galileo and BeiDou (other systems are not written). Times are
// converted back from GPST to each system's own scale (BDT for BeiDou).
Status WriteRinexNav(const std::string& path, const NavData& nav, const RinexNavWriterOptions& options = {});

// One number in the RINEX navigation format D19.12 (written with 'E').
std::string FormatNavReal(double value);

}  // namespace skygraph
