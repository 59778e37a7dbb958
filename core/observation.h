// Observations as read from a RINEX observation file: one epoch holds, for
// each satellite, the measurements of the one signal chosen by the code
// priority (docs/conventions.md, "Observation codes").
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/gps_time.h"
#include "core/sat_id.h"

namespace skygraph {

inline constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
inline bool HasValue(double x) { return std::isfinite(x); }

// The frequency band of the chosen signal (for TGD and ionosphere scaling).
enum class Band : uint8_t {
  kUnknown = 0,
  kL1,   // GPS L1, QZSS L1, SBAS L1, Galileo E1 (1575.42 MHz)
  kL2,   // GPS L2
  kL5,   // GPS L5, Galileo E5a
  kE5b,  // Galileo E5b
  kB1I,  // BeiDou B1I (1561.098 MHz)
  kB1C,  // BeiDou B1C (1575.42 MHz)
  kB2I,  // BeiDou B2I
  kB3I,  // BeiDou B3I
  kG1,   // GLONASS G1 FDMA
  kG2,   // GLONASS G2 FDMA
};
const char* BandName(Band band);

struct SatObservation {
  SatId sat{GnssSystem::kGps, 1};
  std::string code;        // RINEX 3 code of the pseudorange, e.g. "C1C", "C2I"
  Band band = Band::kUnknown;
  double pseudorange_m = kMissing;
  double carrier_cycles = kMissing;
  double doppler_hz = kMissing;
  double cn0_dbhz = kMissing;
  int lli = 0;             // loss-of-lock indicator of the carrier
  // Second frequency (dual-frequency ionosphere): the first code of
  // ObsCodePriority::second on another band, and its C/N0; empty / kMissing
  // when the satellite has none.
  std::string code2;
  Band band2 = Band::kUnknown;
  double pseudorange2_m = kMissing;
  double cn0_2_dbhz = kMissing;
};

struct ObsEpoch {
  GpsTime time;             // receiver time tag (GPST)
  int flag = 0;             // RINEX epoch flag (0 OK, 1 power failure)
  double receiver_clock_offset_s = 0.0;  // from the epoch line, if given
  std::vector<SatObservation> sats;
  int line = 0;             // line number of the epoch header in the file
};

// Per-system priority of pseudorange codes (first present wins). Defaults are
// single-frequency L1-band signals, the order RTKLIB uses:
//   GPS  C1C C1P C1W C1Y C1M C1N C1S C1L C1X   (RINEX 2: C1, P1)
//   GLO  C1C C1P                                (RINEX 2: C1, P1)
//   GAL  C1C C1A C1B C1X C1Z                    (E1)
//   BDS  C2I C2Q C2X (B1I, RINEX 3.03+); in RINEX 3.02 B1I is C1I C1Q C1X
//   QZSS C1C C1S C1L C1X C1Z
//   SBAS C1C
// Codes are given in RINEX 3.03+ spelling; the reader maps RINEX 2 and 3.02
// names onto them.
//
// second: the code kept on a second band for the ionosphere-free
// combination and the dual-frequency ionosphere (first present wins, on a
// band other than the chosen code's). Defaults (docs/conventions.md):
//   GPS  L2 (C2P C2Y C2W C2C C2M C2N C2D C2L C2S C2X, RTKLIB's L2 order), then L5 (C5I C5Q C5X)
//   GLO  G2 (C2P C2C)
//   GAL  E5a (C5I C5Q C5X), then E5b (C7I C7Q C7X)
//   BDS  B3I (C6I C6Q C6X), then B2I (C7I C7Q C7X)
//   QZSS L2 (C2S C2L C2X), then L5;  SBAS L5
// Rtklib243SecondCodes(): the second frequency of RTKLIB 2.4.3 b34 with
// pos1-frequency=l1+l2 (its frequency index 1): GPS/QZSS L2, GLONASS G2,
// Galileo E5b, BeiDou B2I.
struct ObsCodePriority {
  std::array<std::vector<std::string>, kNumSystems> codes = DefaultCodes();
  std::array<std::vector<std::string>, kNumSystems> second = DefaultSecondCodes();
  static std::array<std::vector<std::string>, kNumSystems> DefaultCodes();
  static std::array<std::vector<std::string>, kNumSystems> DefaultSecondCodes();
  static std::array<std::vector<std::string>, kNumSystems> Rtklib243SecondCodes();
};

// Band of a RINEX 3.03+ code for a system ("C1C" on GPS = L1).
Band BandOfCode(GnssSystem system, const std::string& code);
// Carrier frequency of a band; GLONASS FDMA needs its channel number.
double BandFrequencyHz(Band band, int glonass_channel = 0);

}  // namespace skygraph
