#include "core/observation.h"

#include "core/constants.h"

namespace skygraph {

const char* BandName(Band band) {
  switch (band) {
    case Band::kUnknown: return "unknown";
    case Band::kL1: return "L1";
    case Band::kL2: return "L2";
    case Band::kL5: return "L5";
    case Band::kE5b: return "E5b";
    case Band::kB1I: return "B1I";
    case Band::kB1C: return "B1C";
    case Band::kB2I: return "B2I";
    case Band::kB3I: return "B3I";
    case Band::kG1: return "G1";
    case Band::kG2: return "G2";
  }
  return "unknown";
}

std::array<std::vector<std::string>, kNumSystems> ObsCodePriority::DefaultCodes() {
  std::array<std::vector<std::string>, kNumSystems> codes;
  codes[static_cast<int>(GnssSystem::kGps)] = {"C1C", "C1P", "C1W", "C1Y", "C1M", "C1N", "C1S", "C1L", "C1X"};
  codes[static_cast<int>(GnssSystem::kGlonass)] = {"C1C", "C1P"};
  codes[static_cast<int>(GnssSystem::kGalileo)] = {"C1C", "C1A", "C1B", "C1X", "C1Z"};
  codes[static_cast<int>(GnssSystem::kBeidou)] = {"C2I", "C2Q", "C2X"};
  codes[static_cast<int>(GnssSystem::kQzss)] = {"C1C", "C1S", "C1L", "C1X", "C1Z"};
  codes[static_cast<int>(GnssSystem::kSbas)] = {"C1C"};
  // IRNSS has no L1-band signal: no default, its satellites are left out.
  return codes;
}

namespace {
const std::vector<std::string> kGpsL2 = {"C2P", "C2Y", "C2W", "C2C", "C2M", "C2N", "C2D", "C2L", "C2S", "C2X"};
const std::vector<std::string> kL5 = {"C5I", "C5Q", "C5X"};
const std::vector<std::string> kE5b = {"C7I", "C7Q", "C7X"};
const std::vector<std::string> kB3I = {"C6I", "C6Q", "C6X"};
const std::vector<std::string> kQzssL2 = {"C2S", "C2L", "C2X"};

std::vector<std::string> Concat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

std::array<std::vector<std::string>, kNumSystems> ObsCodePriority::DefaultSecondCodes() {
  std::array<std::vector<std::string>, kNumSystems> codes;
  codes[static_cast<int>(GnssSystem::kGps)] = Concat(kGpsL2, kL5);
  codes[static_cast<int>(GnssSystem::kGlonass)] = {"C2P", "C2C"};
  codes[static_cast<int>(GnssSystem::kGalileo)] = Concat(kL5, kE5b);
  codes[static_cast<int>(GnssSystem::kBeidou)] = Concat(kB3I, kE5b);
  codes[static_cast<int>(GnssSystem::kQzss)] = Concat(kQzssL2, kL5);
  codes[static_cast<int>(GnssSystem::kSbas)] = kL5;
  return codes;
}

std::array<std::vector<std::string>, kNumSystems> ObsCodePriority::Rtklib243SecondCodes() {
  std::array<std::vector<std::string>, kNumSystems> codes;
  codes[static_cast<int>(GnssSystem::kGps)] = kGpsL2;
  codes[static_cast<int>(GnssSystem::kGlonass)] = {"C2P", "C2C"};
  codes[static_cast<int>(GnssSystem::kGalileo)] = kE5b;
  codes[static_cast<int>(GnssSystem::kBeidou)] = kE5b;
  codes[static_cast<int>(GnssSystem::kQzss)] = kQzssL2;
  return codes;
}

Band BandOfCode(GnssSystem system, const std::string& code) {
  if (code.size() < 2) return Band::kUnknown;
  const char band = code[1];
  switch (system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
      if (band == '1') return Band::kL1;
      if (band == '2') return Band::kL2;
      if (band == '5') return Band::kL5;
      return Band::kUnknown;
    case GnssSystem::kSbas:
      if (band == '1') return Band::kL1;
      if (band == '5') return Band::kL5;
      return Band::kUnknown;
    case GnssSystem::kGalileo:
      if (band == '1') return Band::kL1;
      if (band == '5') return Band::kL5;
      if (band == '7') return Band::kE5b;
      return Band::kUnknown;
    case GnssSystem::kBeidou:
      // RINEX 3.03+ spelling: 2 = B1I, 1 = B1C, 7 = B2I/B2b, 5 = B2a, 6 = B3I.
      if (band == '2') return Band::kB1I;
      if (band == '1') return Band::kB1C;
      if (band == '7') return Band::kB2I;
      if (band == '5') return Band::kL5;  // B2a shares 1176.45 MHz with L5
      if (band == '6') return Band::kB3I;
      return Band::kUnknown;
    case GnssSystem::kGlonass:
      if (band == '1') return Band::kG1;
      if (band == '2') return Band::kG2;
      return Band::kUnknown;
    case GnssSystem::kIrnss:
      if (band == '5') return Band::kL5;
      return Band::kUnknown;
  }
  return Band::kUnknown;
}

double BandFrequencyHz(Band band, int glonass_channel) {
  switch (band) {
    case Band::kUnknown: return 0.0;
    case Band::kL1: return kFreqL1_hz;
    case Band::kL2: return kFreqL2_hz;
    case Band::kL5: return kFreqL5_hz;
    case Band::kE5b: return kFreqE5b_hz;
    case Band::kB1I: return kFreqB1I_hz;
    case Band::kB1C: return kFreqL1_hz;
    case Band::kB2I: return kFreqE5b_hz;
    case Band::kB3I: return kFreqB3I_hz;
    case Band::kG1: return kFreqG1_hz + glonass_channel * kFreqG1Step_hz;
    case Band::kG2: return kFreqG2_hz + glonass_channel * kFreqG2Step_hz;
  }
  return 0.0;
}

}  // namespace skygraph
