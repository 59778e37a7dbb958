#include "core/rinex_obs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string_view>
#include <utility>

#include "core/fixed_width.h"

namespace skygraph {
namespace {

// ---------------------------------------------------------------------------
// Fixed-width field parsing. RINEX is a column format: every field has a
// fixed position and width, blanks mean "not given" (core/fixed_width.h).

// Columns [pos, pos + len) of line, clipped at its end (RINEX lines may be
// shorter than the format when trailing fields are blank).
inline std::string_view Sub(const std::string& line, size_t pos, size_t len) {
  if (pos >= line.size()) return {};
  return std::string_view(line.data() + pos, std::min(len, line.size() - pos));
}

inline bool IsBlank(std::string_view s) {
  for (const char c : s) {
    if (c != ' ' && c != '\t') return false;
  }
  return true;
}

inline bool IsDigit(char c) { return c >= '0' && c <= '9'; }




// count numbers separated by blanks (header records only, where writers do
// not always keep to the columns); false unless exactly count are found.
bool ParseWords(std::string_view s, int count, double* values) {
  int found = 0;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && s[i] == ' ') ++i;
    if (i == s.size()) break;
    size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    if (found == count || ParseRealField(s.substr(i, j - i), &values[found]) != FieldParse::kOk) return false;
    ++found;
    i = j;
  }
  return found == count;
}

// "G05" style satellite field (A1,I2). A blank letter takes blank_system.
enum class SatParse { kOk, kUnknownSystem, kBad };
SatParse ParseSatellite(std::string_view s, char blank_system, std::optional<SatId>* sat) {
  if (s.size() < 3) return SatParse::kBad;
  char letter = s[0];
  if (letter == ' ') letter = blank_system;
  int prn = 0;
  if (s[1] == ' ' && IsDigit(s[2])) {
    prn = s[2] - '0';
  } else if (IsDigit(s[1]) && IsDigit(s[2])) {
    prn = (s[1] - '0') * 10 + (s[2] - '0');
  } else {
    return SatParse::kBad;
  }
  const std::optional<GnssSystem> system = SystemFromLetter(letter);
  if (!system || letter == ' ') {
    return (letter >= 'A' && letter <= 'Z') ? SatParse::kUnknownSystem : SatParse::kBad;
  }
  if (prn < 1 || prn > 63) return SatParse::kUnknownSystem;
  *sat = SatId(*system, prn);
  return SatParse::kOk;
}

std::string Quote(std::string_view s) {
  constexpr size_t kMaxQuoted = 40;
  std::string out = "'";
  out.append(s.substr(0, kMaxQuoted));
  if (s.size() > kMaxQuoted) out += "...";
  out += "'";
  return out;
}

// The header label in columns 61-80.
std::string_view Label(const std::string& line) { return TrimField(Sub(line, 60, 20)); }

enum class TimeSystem { kGps, kGlonass, kGalileo, kBeidou, kQzss, kIrnss, kUtc };

std::optional<TimeSystem> TimeSystemFromName(std::string_view name) {
  if (name == "GPS") return TimeSystem::kGps;
  if (name == "GLO") return TimeSystem::kGlonass;
  if (name == "GAL") return TimeSystem::kGalileo;
  if (name == "BDT") return TimeSystem::kBeidou;
  if (name == "QZS") return TimeSystem::kQzss;
  if (name == "IRN") return TimeSystem::kIrnss;
  if (name == "UTC") return TimeSystem::kUtc;
  return std::nullopt;
}

// Default time system of a file without one in TIME OF FIRST OBS (RINEX
// 2.11 section 5.7, RINEX 3.04 table A2: the system of a single-system file,
// GPS otherwise).
const char* DefaultTimeSystemName(char file_system) {
  switch (file_system) {
    case 'R': return "GLO";
    case 'E': return "GAL";
    case 'C': return "BDT";
    case 'J': return "QZS";
    case 'I': return "IRN";
    default: return "GPS";
  }
}

GpsTime ToGpst(const CalendarTime& cal, TimeSystem system) {
  switch (system) {
    case TimeSystem::kGlonass:  // RINEX "GLO" time tags are UTC(SU), not UTC + 3 h
    case TimeSystem::kUtc: return GpsTime::FromUtc(cal);
    case TimeSystem::kBeidou: {
      // A BDT calendar date read as if it were GPST gives the BDT week and
      // seconds shifted by the constant week offset of the two epochs.
      const GpsTime as_calendar = GpsTime::FromCalendar(cal);
      return GpsTime::FromBdt(as_calendar.week() - kBdtWeekOffset, as_calendar.tow_s());
    }
    case TimeSystem::kGalileo:  // GST, QZSST and IRNSST are aligned with GPST
    case TimeSystem::kQzss:
    case TimeSystem::kIrnss:
    case TimeSystem::kGps: return GpsTime::FromCalendar(cal);
  }
  return GpsTime::FromCalendar(cal);
}

// RINEX 2 names of pseudoranges mapped to RINEX 3.03 codes; "" when the
// type is not a pseudorange this reader knows. Carrier, Doppler and C/N0 in
// RINEX 2 go with the band digit (L1, D1, S1), not with the code.
std::string MapRinex2Code(GnssSystem system, std::string_view type) {
  if (type.size() != 2 || (type[0] != 'C' && type[0] != 'P')) return "";
  const bool p = type[0] == 'P';
  const char band = type[1];
  switch (system) {
    case GnssSystem::kGps:
      if (band == '1') return p ? "C1P" : "C1C";
      if (band == '2') return p ? "C2P" : "C2C";
      if (band == '5' && !p) return "C5X";
      return "";
    case GnssSystem::kGlonass:
      if (band == '1') return p ? "C1P" : "C1C";
      if (band == '2') return p ? "C2P" : "C2C";
      return "";
    case GnssSystem::kGalileo:
      if (p) return "";
      if (band == '1' || band == '5' || band == '6' || band == '7' || band == '8') {
        return std::string("C") + band + "X";
      }
      return "";
    case GnssSystem::kBeidou:  // RINEX 2.12 draft: B1 = band 2
      if (p) return "";
      if (band == '2' || band == '6' || band == '7') return std::string("C") + band + "I";
      return "";
    case GnssSystem::kQzss:
      if (p) return "";
      if (band == '1') return "C1C";
      if (band == '2' || band == '5' || band == '6') return std::string("C") + band + "X";
      return "";
    case GnssSystem::kSbas:
      if (p) return "";
      if (band == '1') return "C1C";
      if (band == '5') return "C5X";
      return "";
    case GnssSystem::kIrnss:
      if (!p && band == '5') return "C5A";
      return "";
  }
  return "";
}

// A RINEX 3/4 code in RINEX 3.03+ spelling. RINEX 3.01/3.02 wrote BeiDou B1I
// as band 1 (C1I); from 3.03 it is band 2 and band 1 is B1C.
std::string NormalizeRinex3Code(GnssSystem system, std::string code, int version_x100) {
  if (system == GnssSystem::kBeidou && version_x100 < 303 && code.size() == 3 && code[1] == '1') {
    code[1] = '2';
  }
  return code;
}

// Columns per observation field (F14.3, LLI, SSI).
constexpr int kFieldWidth = 16;
constexpr int kValueWidth = 14;
constexpr int kRinex2FieldsPerLine = 5;
constexpr int kRinex2SatsPerLine = 12;

}  // namespace

// ---------------------------------------------------------------------------

struct RinexObsReader::Impl {
  // One signal a satellite may be read with, in priority order: the columns
  // (indices into the system's observation type list) of its pseudorange,
  // carrier, Doppler and C/N0; -1 where the file has none.
  struct Signal {
    std::string code;
    Band band = Band::kUnknown;
    int pseudorange = -1;
    int carrier = -1;
    int doppler = -1;
    int cn0 = -1;
    double pseudorange_scale = 1.0;  // divisors from SYS / SCALE FACTOR
    double carrier_scale = 1.0;
    double doppler_scale = 1.0;
    double cn0_scale = 1.0;
  };
  // Header records still being collected (continuation lines).
  struct HeaderState {
    int v2_announced = -1;
    int v2_line = 0;
    int v3_system = -1;
    int v3_announced = 0;
    int v3_line = 0;
    int scale_system = -1;
    int scale_factor = 1;
    int scale_remaining = 0;
  };
  enum class Outcome { kEpoch, kEvent, kSkipped, kEnd };

  std::unique_ptr<LineReader> reader;
  ObsCodePriority priority;
  int version_x100 = 0;
  int major = 0;
  char blank_system = 'G';  // system of a blank RINEX 2 satellite letter
  TimeSystem time_system = TimeSystem::kGps;
  std::array<std::vector<Signal>, kNumSystems> signals;
  // Divisor per observation column from SYS / SCALE FACTOR (empty: all 1).
  std::array<std::vector<double>, kNumSystems> scale;
  int v2_lines_per_sat = 1;
  bool reported_read_error = false;

  std::string line;
  std::vector<std::string> sat_lines;  // RINEX 2: the lines of one satellite
  struct ListedSat {
    std::optional<SatId> sat;
    bool unknown = false;
  };
  std::vector<ListedSat> listed;  // RINEX 2: satellites of the epoch line

  static void AddMessage(RinexObsStats* stats, std::string message) {
    if (stats->messages.size() < RinexObsStats::kMaxMessages) {
      stats->messages.push_back(std::move(message));
    }
  }
  std::string Where(const std::string& what) const { return reader->Where(what); }
  std::string WhereLine(int line_number, const std::string& what) const {
    return reader->path() + ":" + std::to_string(line_number) + ": " + what;
  }

  Status ReadHeader(RinexObsHeader* header, RinexObsStats* stats);
  Status HeaderRecord(const std::string& l, HeaderState* state, RinexObsHeader* header, RinexObsStats* stats,
                      bool* end);
  Status FinishTypeLists(const HeaderState& state, const RinexObsHeader& header) const;
  void BuildSignals(const RinexObsHeader& header);
  void SkipHeaderRecords(int count, RinexObsHeader* header, RinexObsStats* stats);

  Outcome ReadEpoch2(ObsEpoch* epoch, RinexObsHeader* header, RinexObsStats* stats);
  Outcome ReadEpoch3(ObsEpoch* epoch, RinexObsHeader* header, RinexObsStats* stats);
  static bool IsEpochLine2(const std::string& l);
  // Skips lines up to the next epoch record (left unread).
  void Resync();
  Outcome Skip(RinexObsStats* stats, std::string message, bool resync);
  // Reads one field of a satellite record; false on a non-numeric field.
  bool Value(std::string_view field, double scale, double* value) const;
  // Chooses the signal of one satellite record and appends it to the epoch.
  // fields(i) gives the text of observation column i. Returns false and sets
  // *error on a malformed field.
  template <typename Fields>
  bool AddSatellite(SatId sat, const Fields& fields, ObsEpoch* epoch, RinexObsStats* stats,
                    std::string* error, int* bad_column) const;
};

Status RinexObsReader::Impl::ReadHeader(RinexObsHeader* header, RinexObsStats* stats) {
  // The first record: RINEX VERSION / TYPE (leading blank lines tolerated).
  bool got = false;
  while ((got = reader->Next(&line))) {
    if (!IsBlank(line)) break;
  }
  if (!got) {
    if (!reader->error().empty()) return Status::Error(reader->error());
    return Status::Error(WhereLine(1, "empty file: expected a RINEX observation header"));
  }
  if (line.find("COMPACT RINEX FORMAT") != std::string::npos || Label(line).substr(0, 6) == "CRINEX") {
    return Status::Error(Where("Hatanaka-compressed: decompress with crx2rnx first"));
  }
  if (Label(line) != "RINEX VERSION / TYPE") {
    return Status::Error(Where("expected the header record 'RINEX VERSION / TYPE' (columns 61-80), found " +
                               Quote(TrimField(line))));
  }
  double version = 0.0;
  if (ParseRealField(Sub(line, 0, 9), &version) != FieldParse::kOk) {
    return Status::Error(Where("expected the RINEX version in columns 1-9, found " + Quote(Sub(line, 0, 9))));
  }
  version_x100 = static_cast<int>(std::lround(version * 100.0));
  major = version_x100 / 100;
  if (major < 2 || major > 4) {
    return Status::Error(Where("unsupported RINEX version " + std::string(TrimField(Sub(line, 0, 9))) +
                               " (expected 2.xx, 3.xx or 4.xx)"));
  }
  const char type = line.size() > 20 ? line[20] : ' ';
  if (type != 'O') {
    return Status::Error(Where(std::string("not an observation file: file type '") + type +
                               "' in column 21, expected 'O' (" + std::string(TrimField(Sub(line, 20, 20))) +
                               ")"));
  }
  header->version = version;
  const char sys = line.size() > 40 ? line[40] : ' ';
  header->file_system = (sys == ' ') ? 'G' : sys;
  blank_system = (header->file_system == 'M') ? 'G' : header->file_system;
  header->time_system.clear();

  HeaderState state;
  bool end = false;
  while (!end) {
    if (!reader->Next(&line)) {
      if (!reader->error().empty()) return Status::Error(reader->error());
      return Status::Error(Where("missing END OF HEADER: file ends inside the header"));
    }
    if (major >= 3 && !line.empty() && line[0] == '>') {
      return Status::Error(Where("missing END OF HEADER: epoch record inside the header"));
    }
    Status s = HeaderRecord(line, &state, header, stats, &end);
    if (!s.ok()) return s;
  }
  Status s = FinishTypeLists(state, *header);
  if (!s.ok()) return s;
  header->header_lines = reader->line_number();

  bool any_types = false;
  for (const auto& types : header->obs_types) any_types = any_types || !types.empty();
  if (!any_types) {
    return Status::Error(Where(major == 2 ? "header has no '# / TYPES OF OBSERV' record"
                                          : "header has no 'SYS / # / OBS TYPES' record"));
  }
  if (header->time_system.empty()) header->time_system = DefaultTimeSystemName(header->file_system);
  const std::optional<TimeSystem> ts = TimeSystemFromName(header->time_system);
  if (!ts) {
    return Status::Error(Where("unknown time system '" + header->time_system +
                               "' in TIME OF FIRST OBS (expected GPS, GLO, GAL, BDT, QZS, IRN or UTC)"));
  }
  time_system = *ts;
  return Status::Ok();
}

Status RinexObsReader::Impl::FinishTypeLists(const HeaderState& state, const RinexObsHeader& header) const {
  if (state.v2_announced >= 0) {
    const int listed_types = static_cast<int>(header.obs_types[0].size());
    if (listed_types != state.v2_announced) {
      return Status::Error(WhereLine(state.v2_line, "# / TYPES OF OBSERV announces " +
                                                        std::to_string(state.v2_announced) +
                                                        " types, lists " + std::to_string(listed_types)));
    }
  }
  if (state.v3_system >= 0) {
    const int listed_types = static_cast<int>(header.obs_types[state.v3_system].size());
    if (listed_types != state.v3_announced) {
      return Status::Error(
          WhereLine(state.v3_line, std::string("SYS / # / OBS TYPES of system ") +
                                       SystemLetter(static_cast<GnssSystem>(state.v3_system)) +
                                       " announces " + std::to_string(state.v3_announced) + " types, lists " +
                                       std::to_string(listed_types)));
    }
  }
  return Status::Ok();
}

Status RinexObsReader::Impl::HeaderRecord(const std::string& l, HeaderState* state, RinexObsHeader* header,
                                          RinexObsStats* stats, bool* end) {
  const std::string_view label = Label(l);
  auto warn = [&](const std::string& what) { AddMessage(stats, Where(what)); };

  if (label == "END OF HEADER") {
    *end = true;
    return Status::Ok();
  }
  if (label == "MARKER NAME") {
    header->marker_name = std::string(TrimField(Sub(l, 0, 60)));
  } else if (label == "APPROX POSITION XYZ" || label == "ANTENNA: DELTA H/E/N") {
    // 3F14.4; some writers use wider fields, so split at blanks instead.
    Eigen::Vector3d v;
    if (!ParseWords(Sub(l, 0, 60), 3, v.data())) {
      warn(std::string(label) + ": expected three numbers (3F14.4), record ignored");
      return Status::Ok();
    }
    (label == "APPROX POSITION XYZ" ? header->approx_position_ecef_m : header->antenna_delta_hen_m) = v;
  } else if (label == "INTERVAL") {
    double interval = 0.0;
    if (ParseRealField(Sub(l, 0, 10), &interval) == FieldParse::kOk) {
      header->interval_s = interval;
    } else {
      warn("INTERVAL: expected a number in columns 1-10, record ignored");
    }
  } else if (label == "TIME OF FIRST OBS") {
    // Time system in columns 49-51 (A3 after 5I6,F13.7,5X); writers shift
    // it by a column or two, so take the first word after the seconds.
    const std::string_view rest = Sub(l, 40, 20);
    size_t i = 0;
    while (i < rest.size() && !(rest[i] >= 'A' && rest[i] <= 'Z')) ++i;
    size_t j = i;
    while (j < rest.size() && rest[j] >= 'A' && rest[j] <= 'Z') ++j;
    header->time_system = std::string(rest.substr(i, j - i));
  } else if (label == "# / TYPES OF OBSERV" && major == 2) {
    int count = 0;
    const FieldParse p = ParseIntField(Sub(l, 0, 6), &count);
    if (p == FieldParse::kOk) {  // a new list (also in header records inside the data)
      if (count < 1 || count > 99) {
        return Status::Error(
            Where("# / TYPES OF OBSERV: expected 1-99 types in columns 1-6, found " + Quote(Sub(l, 0, 6))));
      }
      for (auto& types : header->obs_types) types.clear();
      state->v2_announced = count;
      state->v2_line = reader->line_number();
    } else if (p == FieldParse::kBad || state->v2_announced < 0) {
      return Status::Error(Where("# / TYPES OF OBSERV: expected the number of types in columns 1-6"));
    }
    for (int k = 0; k < 9; ++k) {
      const std::string_view name = TrimField(Sub(l, 6 + 6 * k, 6));
      const int listed_types = static_cast<int>(header->obs_types[0].size());
      if (name.empty()) continue;
      if (listed_types >= state->v2_announced) {
        return Status::Error(Where("# / TYPES OF OBSERV announces " + std::to_string(state->v2_announced) +
                                   " types, lists more (" + Quote(name) + ")"));
      }
      if (name.size() != 2) {
        return Status::Error(Where("# / TYPES OF OBSERV: expected a two-letter type, found " + Quote(name)));
      }
      for (auto& types : header->obs_types) types.emplace_back(name);
    }
  } else if (label == "SYS / # / OBS TYPES" && major >= 3) {
    const char letter = l.empty() ? ' ' : l[0];
    if (letter != ' ') {
      Status s = FinishTypeLists(*state, *header);  // the previous system's list
      if (!s.ok()) return s;
      const std::optional<GnssSystem> system = SystemFromLetter(letter);
      int count = 0;
      if (!system) {
        return Status::Error(Where(std::string("SYS / # / OBS TYPES: unknown system '") + letter + "'"));
      }
      if (ParseIntField(Sub(l, 3, 3), &count) != FieldParse::kOk || count < 1) {
        return Status::Error(Where("SYS / # / OBS TYPES: expected the number of types in columns 4-6"));
      }
      state->v3_system = static_cast<int>(*system);
      state->v3_announced = count;
      state->v3_line = reader->line_number();
      header->obs_types[state->v3_system].clear();
    } else if (state->v3_system < 0) {
      return Status::Error(Where("SYS / # / OBS TYPES: continuation line without a system"));
    }
    auto& types = header->obs_types[state->v3_system];
    for (int k = 0; k < 13; ++k) {
      const std::string_view name = TrimField(Sub(l, 7 + 4 * k, 3));
      if (name.empty()) continue;
      if (static_cast<int>(types.size()) >= state->v3_announced) {
        return Status::Error(Where("SYS / # / OBS TYPES announces " + std::to_string(state->v3_announced) +
                                   " types, lists more (" + Quote(name) + ")"));
      }
      if (name.size() != 3) {
        return Status::Error(
            Where("SYS / # / OBS TYPES: expected a three-character code, found " + Quote(name)));
      }
      types.emplace_back(name);
    }
  } else if (label == "SYS / SCALE FACTOR" && major >= 3) {
    // A1,1X,I4,2X,I2,12(1X,A3); continuation lines blank in columns 1-10.
    const char letter = l.empty() ? ' ' : l[0];
    if (letter != ' ') {
      const std::optional<GnssSystem> system = SystemFromLetter(letter);
      int factor = 0;
      int count = 0;
      const FieldParse pc = ParseIntField(Sub(l, 8, 2), &count);
      if (!system || ParseIntField(Sub(l, 2, 4), &factor) != FieldParse::kOk || factor <= 0 || pc == FieldParse::kBad) {
        warn("SYS / SCALE FACTOR: expected system, factor and count (A1,1X,I4,2X,I2), record ignored");
        state->scale_system = -1;
        return Status::Ok();
      }
      state->scale_system = static_cast<int>(*system);
      state->scale_factor = factor;
      state->scale_remaining = pc == FieldParse::kOk ? count : 0;
      if (state->scale_remaining == 0) {  // no list: all types of the system
        const auto& types = header->obs_types[state->scale_system];
        scale[state->scale_system].assign(types.size(), static_cast<double>(factor));
        return Status::Ok();
      }
    }
    if (state->scale_system < 0) return Status::Ok();
    const auto& types = header->obs_types[state->scale_system];
    auto& s = scale[state->scale_system];
    if (s.size() < types.size()) s.resize(types.size(), 1.0);
    for (int k = 0; k < 12 && state->scale_remaining > 0; ++k) {
      const std::string_view name = TrimField(Sub(l, 11 + 4 * k, 3));
      if (name.empty()) continue;
      --state->scale_remaining;
      for (size_t i = 0; i < types.size(); ++i) {
        if (types[i] == name) s[i] = state->scale_factor;
      }
    }
  } else if (label == "GLONASS SLOT / FRQ #") {
    // Entries "R01  1" from column 5 (A1,I2,1X,I2,1X); tolerate writers that
    // drop the separating blanks.
    size_t i = 4;
    const size_t n = std::min<size_t>(l.size(), 60);
    while (i + 3 <= n) {
      if (l[i] != 'R' || !IsDigit(l[i + 1]) || !IsDigit(l[i + 2])) {
        ++i;
        continue;
      }
      const int slot = (l[i + 1] - '0') * 10 + (l[i + 2] - '0');
      size_t j = i + 3;
      while (j < n && l[j] == ' ') ++j;
      size_t k = j;
      if (k < n && (l[k] == '-' || l[k] == '+')) ++k;
      while (k < n && IsDigit(l[k])) ++k;
      int channel = 0;
      if (k > j && ParseIntField(std::string_view(l.data() + j, k - j), &channel) == FieldParse::kOk &&
          channel >= -7 && channel <= 13 && slot >= 1) {
        header->glonass_channels[slot] = channel;
      } else {
        warn("GLONASS SLOT / FRQ #: expected a frequency number after R" + std::to_string(slot));
      }
      i = k;
    }
  }
  return Status::Ok();
}

void RinexObsReader::Impl::BuildSignals(const RinexObsHeader& header) {
  for (int s = 0; s < kNumSystems; ++s) {
    const GnssSystem system = static_cast<GnssSystem>(s);
    const std::vector<std::string>& raw = header.obs_types[s];
    // Normalised codes: RINEX 3.03 spelling, or for RINEX 2 the mapped
    // pseudorange code ("" for other types).
    std::vector<std::string> norm(raw.size());
    for (size_t i = 0; i < raw.size(); ++i) {
      norm[i] =
          major == 2 ? MapRinex2Code(system, raw[i]) : NormalizeRinex3Code(system, raw[i], version_x100);
    }
    auto find = [&](auto&& pred) -> int {
      for (size_t i = 0; i < raw.size(); ++i) {
        if (pred(i)) return static_cast<int>(i);
      }
      return -1;
    };
    auto divisor = [&](int column) {
      return (column >= 0 && column < static_cast<int>(scale[s].size())) ? scale[s][column] : 1.0;
    };
    signals[s].clear();
    for (const std::string& code : priority.codes[s]) {
      if (code.size() != 3 || code[0] != 'C') continue;
      Signal sig;
      sig.code = code;
      sig.band = BandOfCode(system, code);
      sig.pseudorange = find([&](size_t i) { return norm[i] == code; });
      if (sig.pseudorange < 0) continue;
      if (major == 2) {
        // L1, D1, S1 go with the band digit of the pseudorange type.
        const char band = raw[sig.pseudorange][1];
        auto by_band = [&](char kind) {
          return find([&](size_t i) { return raw[i].size() == 2 && raw[i][0] == kind && raw[i][1] == band; });
        };
        sig.carrier = by_band('L');
        sig.doppler = by_band('D');
        sig.cn0 = by_band('S');
      } else {
        // Same band and attribute as the code, else any of the same band.
        auto same_signal = [&](char kind) {
          int i = find([&](size_t k) {
            return norm[k].size() == 3 && norm[k][0] == kind && norm[k][1] == code[1] &&
                   norm[k][2] == code[2];
          });
          if (i < 0) {
            i = find(
                [&](size_t k) { return norm[k].size() == 3 && norm[k][0] == kind && norm[k][1] == code[1]; });
          }
          return i;
        };
        sig.carrier = same_signal('L');
        sig.doppler = same_signal('D');
        sig.cn0 = same_signal('S');
      }
      sig.pseudorange_scale = divisor(sig.pseudorange);
      sig.carrier_scale = divisor(sig.carrier);
      sig.doppler_scale = divisor(sig.doppler);
      sig.cn0_scale = divisor(sig.cn0);
      signals[s].push_back(std::move(sig));
    }
  }
  const int n = major == 2 ? static_cast<int>(header.obs_types[0].size()) : 0;
  v2_lines_per_sat = std::max(1, (n + kRinex2FieldsPerLine - 1) / kRinex2FieldsPerLine);
}

// Header records inside the data (epoch flags 2-5): read them, and take over
// changed observation types.
void RinexObsReader::Impl::SkipHeaderRecords(int count, RinexObsHeader* header, RinexObsStats* stats) {
  HeaderState state;
  bool types_changed = false;
  for (int i = 0; i < count; ++i) {
    if (!reader->Next(&line)) return;
    const std::string_view label = Label(line);
    if (label != "# / TYPES OF OBSERV" && label != "SYS / # / OBS TYPES" && label != "GLONASS SLOT / FRQ #") {
      continue;
    }
    types_changed = types_changed || label != "GLONASS SLOT / FRQ #";
    bool end = false;
    const RinexObsHeader before = *header;
    Status s = HeaderRecord(line, &state, header, stats, &end);
    if (!s.ok()) {
      *header = before;
      AddMessage(stats, s.message() + " (header record inside the data ignored)");
    }
  }
  if (!types_changed) return;
  Status s = FinishTypeLists(state, *header);
  if (!s.ok()) AddMessage(stats, s.message());
  for (auto& sc : scale) sc.clear();  // scale factors refer to the old lists
  BuildSignals(*header);
}

bool RinexObsReader::Impl::IsEpochLine2(const std::string& l) {
  // " yy mm dd hh mm ss.sssssss  f nnn": the decimal point of the seconds is
  // in column 19, where observation lines (F14.3 fields every 16 columns)
  // have none. Event records (flags 2-5) may leave the time blank.
  if (l.size() < 29 || l[0] != ' ' || !IsDigit(l[28])) return false;
  if (l[3] == ' ' && l[6] == ' ' && l[9] == ' ' && l[12] == ' ' && l[18] == '.') return true;
  return l[28] >= '2' && l[28] <= '5' && IsBlank(Sub(l, 0, 26));
}

void RinexObsReader::Impl::Resync() {
  while (reader->Next(&line)) {
    const bool epoch_line = major == 2 ? IsEpochLine2(line) : (!line.empty() && line[0] == '>');
    if (epoch_line) {
      reader->Unread();
      return;
    }
  }
}

RinexObsReader::Impl::Outcome RinexObsReader::Impl::Skip(RinexObsStats* stats, std::string message,
                                                         bool resync) {
  ++stats->epochs_skipped;
  AddMessage(stats, std::move(message));
  if (resync) Resync();
  return Outcome::kSkipped;
}

inline bool RinexObsReader::Impl::Value(std::string_view field, double scale_divisor, double* value) const {
  double v = 0.0;
  switch (ParseRealField(field, &v)) {
    case FieldParse::kOk:
      // RINEX writes a missing observation as blank or 0.0.
      *value = v == 0.0 ? kMissing : (scale_divisor == 1.0 ? v : v / scale_divisor);
      return true;
    case FieldParse::kBlank: *value = kMissing; return true;
    case FieldParse::kBad: break;
  }
  return false;
}

template <typename Fields>
bool RinexObsReader::Impl::AddSatellite(SatId sat, const Fields& fields, ObsEpoch* epoch,
                                        RinexObsStats* stats, std::string* error, int* bad_column) const {
  const std::vector<Signal>& candidates = signals[static_cast<int>(sat.system())];
  auto field_error = [&](int column, std::string_view text) {
    *bad_column = column;
    *error = "satellite " + sat.ToString() + ": observation " + std::to_string(column + 1) +
             " is not a number: " + Quote(text);
    return false;
  };
  for (const Signal& sig : candidates) {
    std::string_view text = fields(sig.pseudorange).substr(0, kValueWidth);
    double pseudorange_m = kMissing;
    if (!Value(text, sig.pseudorange_scale, &pseudorange_m)) return field_error(sig.pseudorange, text);
    if (!HasValue(pseudorange_m)) continue;

    SatObservation obs;
    obs.sat = sat;
    obs.code = sig.code;
    obs.band = sig.band;
    obs.pseudorange_m = pseudorange_m;
    if (sig.carrier >= 0) {
      const std::string_view f = fields(sig.carrier);
      text = f.substr(0, kValueWidth);
      if (!Value(text, sig.carrier_scale, &obs.carrier_cycles)) return field_error(sig.carrier, text);
      if (f.size() > kValueWidth && IsDigit(f[kValueWidth])) obs.lli = f[kValueWidth] - '0';
    }
    if (sig.doppler >= 0) {
      text = fields(sig.doppler).substr(0, kValueWidth);
      if (!Value(text, sig.doppler_scale, &obs.doppler_hz)) return field_error(sig.doppler, text);
    }
    if (sig.cn0 >= 0) {
      text = fields(sig.cn0).substr(0, kValueWidth);
      if (!Value(text, sig.cn0_scale, &obs.cn0_dbhz)) return field_error(sig.cn0, text);
    }
    epoch->sats.push_back(std::move(obs));
    return true;
  }
  ++stats->satellites_without_code;
  return true;
}

RinexObsReader::Impl::Outcome RinexObsReader::Impl::ReadEpoch3(ObsEpoch* epoch, RinexObsHeader* header,
                                                               RinexObsStats* stats) {
  // > yyyy mm dd hh mm ss.sssssss  f nnn      rrrrrrrrrrrrrrr
  // A1,1X,I4,4(1X,I2),F11.7,2X,I1,I3,6X,F15.12
  const int epoch_line = reader->line_number();
  if (line.empty() || line[0] != '>') {
    return Skip(
        stats, Where("expected an epoch record '> yyyy mm dd hh mm ss.sssssss  f nnn', found " + Quote(line)),
        true);
  }
  int flag = 0;
  int num_sats = 0;
  const FieldParse pf = ParseIntField(Sub(line, 31, 1), &flag);
  if (pf == FieldParse::kBad || flag < 0 || flag > 6) {
    return Skip(stats, Where("expected an epoch flag 0-6 in column 32, found " + Quote(Sub(line, 31, 1))),
                true);
  }
  const bool event = flag >= 2 && flag <= 5;  // the time may be blank
  CalendarTime cal;
  const bool time_ok = ParseIntField(Sub(line, 2, 4), &cal.year) == FieldParse::kOk && Sub(line, 1, 1) == " " &&
                       ParseIntField(Sub(line, 7, 2), &cal.month) == FieldParse::kOk &&
                       ParseIntField(Sub(line, 10, 2), &cal.day) == FieldParse::kOk &&
                       ParseIntField(Sub(line, 13, 2), &cal.hour) == FieldParse::kOk &&
                       ParseIntField(Sub(line, 16, 2), &cal.minute) == FieldParse::kOk &&
                       ParseRealField(Sub(line, 18, 11), &cal.second) == FieldParse::kOk && IsValidCalendar(cal);
  if (!time_ok && !event) {
    return Skip(stats,
                Where("bad epoch time " + Quote(Sub(line, 2, 27)) +
                      " (expected yyyy mm dd hh mm ss.sssssss in columns 3-29)"),
                true);
  }
  if (ParseIntField(Sub(line, 32, 3), &num_sats) != FieldParse::kOk || num_sats < 0) {
    return Skip(stats,
                Where("expected the number of satellites in columns 33-35, found " + Quote(Sub(line, 32, 3))),
                true);
  }
  if (event) {
    ++stats->event_records;
    SkipHeaderRecords(num_sats, header, stats);
    return Outcome::kEvent;
  }
  if (flag == 6) {  // cycle slip records: same layout as observations
    ++stats->event_records;
    for (int i = 0; i < num_sats && reader->Next(&line); ++i) {
    }
    return Outcome::kEvent;
  }
  double clock_s = 0.0;
  if (ParseRealField(Sub(line, 41, 15), &clock_s) == FieldParse::kBad) {
    return Skip(stats,
                Where("expected the receiver clock offset (F15.12) in columns 42-56, found " +
                      Quote(Sub(line, 41, 15))),
                true);
  }
  epoch->time = ToGpst(cal, time_system);
  epoch->flag = flag;
  epoch->receiver_clock_offset_s = clock_s;
  epoch->line = epoch_line;
  epoch->sats.clear();

  const std::string announce = "epoch announces " + std::to_string(num_sats) + " satellites, found ";
  int unknown = 0;
  for (int k = 0; k < num_sats; ++k) {
    if (!reader->Next(&line)) {
      ++stats->epochs_skipped;
      AddMessage(stats, WhereLine(epoch_line, announce + std::to_string(k) + " before the end of the file"));
      return Outcome::kEnd;
    }
    if (!line.empty() && line[0] == '>') {
      reader->Unread();
      return Skip(stats, WhereLine(epoch_line, announce + std::to_string(k)), false);
    }
    std::optional<SatId> sat;
    switch (ParseSatellite(Sub(line, 0, 3), blank_system, &sat)) {
      case SatParse::kOk: break;
      case SatParse::kUnknownSystem: ++unknown; continue;
      case SatParse::kBad:
        return Skip(
            stats, Where("expected a satellite record 'Xnn' in columns 1-3, found " + Quote(Sub(line, 0, 3))),
            true);
    }
    std::string error;
    const std::string& l = line;
    auto fields = [&l](int column) { return Sub(l, 3 + kFieldWidth * column, kFieldWidth); };
    int bad_column = 0;
    if (!AddSatellite(*sat, fields, epoch, stats, &error, &bad_column))
      return Skip(stats, Where(error), true);
  }
  // The next record must be an epoch (or the end); more satellite records mean
  // the count is wrong.
  if (reader->Next(&line)) {
    reader->Unread();
    if (!IsBlank(line) && line[0] != '>') {
      reader->Next(&line);
      return Skip(stats, WhereLine(epoch_line, announce + "more satellite records"), true);
    }
  }
  stats->unknown_system_lines += unknown;
  return Outcome::kEpoch;
}

RinexObsReader::Impl::Outcome RinexObsReader::Impl::ReadEpoch2(ObsEpoch* epoch, RinexObsHeader* header,
                                                               RinexObsStats* stats) {
  // " yy mm dd hh mm ss.sssssss  f nnnXnnXnn...      rrrrrrrrrrrr"
  // 1X,I2.2,4(1X,I2),F11.7,2X,I1,I3,12(A1,I2),F12.9; continuation 32X,12(A1,I2)
  const int epoch_line = reader->line_number();
  if (!IsEpochLine2(line)) {
    return Skip(stats,
                Where("expected an epoch record ' yy mm dd hh mm ss.sssssss  f nnn', found " + Quote(line)),
                true);
  }
  int flag = 0;
  int num_sats = 0;
  if (ParseIntField(Sub(line, 28, 1), &flag) != FieldParse::kOk || flag > 6) {
    return Skip(stats, Where("expected an epoch flag 0-6 in column 29, found " + Quote(Sub(line, 28, 1))),
                true);
  }
  const FieldParse pn = ParseIntField(Sub(line, 29, 3), &num_sats);
  if (pn == FieldParse::kBad || num_sats < 0) {
    return Skip(stats,
                Where("expected the number of satellites in columns 30-32, found " + Quote(Sub(line, 29, 3))),
                true);
  }
  if (flag >= 2 && flag <= 5) {
    ++stats->event_records;
    SkipHeaderRecords(num_sats, header, stats);
    return Outcome::kEvent;
  }
  CalendarTime cal;
  int yy = 0;
  const bool time_ok = ParseIntField(Sub(line, 1, 2), &yy) == FieldParse::kOk && yy >= 0 &&
                       ParseIntField(Sub(line, 4, 2), &cal.month) == FieldParse::kOk &&
                       ParseIntField(Sub(line, 7, 2), &cal.day) == FieldParse::kOk &&
                       ParseIntField(Sub(line, 10, 2), &cal.hour) == FieldParse::kOk &&
                       ParseIntField(Sub(line, 13, 2), &cal.minute) == FieldParse::kOk &&
                       ParseRealField(Sub(line, 15, 11), &cal.second) == FieldParse::kOk;
  cal.year = yy >= 80 ? 1900 + yy : 2000 + yy;
  if (!time_ok || !IsValidCalendar(cal)) {
    return Skip(stats,
                Where("bad epoch time " + Quote(Sub(line, 1, 25)) +
                      " (expected yy mm dd hh mm ss.sssssss in columns 2-26)"),
                true);
  }
  double clock_s = 0.0;
  if (ParseRealField(Sub(line, 68, 12), &clock_s) == FieldParse::kBad) {
    return Skip(stats,
                Where("expected the receiver clock offset (F12.9) in columns 69-80, found " +
                      Quote(Sub(line, 68, 12))),
                true);
  }
  const std::string announce = "epoch announces " + std::to_string(num_sats) + " satellites, ";
  // The satellite list, 12 per line.
  listed.clear();
  for (int k = 0; k < num_sats; ++k) {
    const int column = k % kRinex2SatsPerLine;
    if (k > 0 && column == 0) {
      if (!reader->Next(&line)) {
        ++stats->epochs_skipped;
        AddMessage(stats, WhereLine(epoch_line,
                                    announce + "lists " + std::to_string(k) + " before the end of the file"));
        return Outcome::kEnd;
      }
      if (IsEpochLine2(line)) {
        reader->Unread();
        return Skip(stats, WhereLine(epoch_line, announce + "lists " + std::to_string(k)), false);
      }
      if (!IsBlank(Sub(line, 0, 32))) {
        return Skip(stats,
                    Where("expected a continuation of the satellite list (32 blanks, then 12(A1,I2)), "
                          "found " +
                          Quote(line)),
                    true);
      }
    }
    const std::string_view text = Sub(line, 32 + 3 * column, 3);
    if (IsBlank(text)) {
      return Skip(stats, WhereLine(epoch_line, announce + "lists " + std::to_string(k)), true);
    }
    ListedSat entry;
    switch (ParseSatellite(text, blank_system, &entry.sat)) {
      case SatParse::kOk: break;
      case SatParse::kUnknownSystem: entry.unknown = true; break;
      case SatParse::kBad:
        return Skip(stats, Where("expected a satellite 'Xnn' in the epoch record, found " + Quote(text)),
                    true);
    }
    listed.push_back(entry);
  }

  if (flag == 6) {  // cycle slip records: same layout as observations
    ++stats->event_records;
    for (int i = 0; i < num_sats * v2_lines_per_sat && reader->Next(&line); ++i) {
    }
    return Outcome::kEvent;
  }

  epoch->time = ToGpst(cal, time_system);
  epoch->flag = flag;
  epoch->receiver_clock_offset_s = clock_s;
  epoch->line = epoch_line;
  epoch->sats.clear();
  if (static_cast<int>(sat_lines.size()) < v2_lines_per_sat) sat_lines.resize(v2_lines_per_sat);

  int unknown = 0;
  for (int k = 0; k < num_sats; ++k) {
    for (int j = 0; j < v2_lines_per_sat; ++j) {
      if (!reader->Next(&sat_lines[j])) {
        ++stats->epochs_skipped;
        AddMessage(stats, WhereLine(epoch_line,
                                    announce + "found " + std::to_string(k) + " before the end of the file"));
        return Outcome::kEnd;
      }
      if (IsEpochLine2(sat_lines[j])) {
        reader->Unread();
        return Skip(stats, WhereLine(epoch_line, announce + "found " + std::to_string(k)), false);
      }
    }
    if (listed[k].unknown) {
      ++unknown;
      continue;
    }
    std::string error;
    const std::vector<std::string>& lines = sat_lines;
    auto fields = [&lines](int column) {
      return Sub(lines[column / kRinex2FieldsPerLine], kFieldWidth * (column % kRinex2FieldsPerLine),
                 kFieldWidth);
    };
    int bad_column = 0;
    if (!AddSatellite(*listed[k].sat, fields, epoch, stats, &error, &bad_column)) {
      // The line of the bad field among the lines of the satellite.
      const int bad_line = reader->line_number() - (v2_lines_per_sat - 1) + bad_column / kRinex2FieldsPerLine;
      return Skip(stats, WhereLine(bad_line, error), true);
    }
  }
  // The next record must be an epoch (or the end).
  if (reader->Next(&line)) {
    reader->Unread();
    if (!IsBlank(line) && !IsEpochLine2(line)) {
      reader->Next(&line);
      return Skip(stats, WhereLine(epoch_line, announce + "but more observation lines follow"), true);
    }
  }
  stats->unknown_system_lines += unknown;
  return Outcome::kEpoch;
}

// ---------------------------------------------------------------------------

Result<std::unique_ptr<RinexObsReader>> RinexObsReader::Open(const std::string& path,
                                                             const ObsCodePriority& priority) {
  Result<std::unique_ptr<LineReader>> line_reader = LineReader::Open(path);
  if (!line_reader.ok()) return line_reader.status();
  std::unique_ptr<RinexObsReader> reader(new RinexObsReader());
  reader->impl_ = std::make_shared<Impl>();
  Impl& impl = *reader->impl_;
  impl.reader = std::move(line_reader).value();
  impl.priority = priority;
  Status status = impl.ReadHeader(&reader->header_, &reader->stats_);
  if (!status.ok()) return status;
  impl.BuildSignals(reader->header_);
  return Result<std::unique_ptr<RinexObsReader>>(std::move(reader));
}

bool RinexObsReader::Next(ObsEpoch* epoch) {
  Impl& impl = *impl_;
  while (true) {
    if (!impl.reader->Next(&impl.line)) {
      if (!impl.reader->error().empty() && !impl.reported_read_error) {
        impl.reported_read_error = true;
        Impl::AddMessage(&stats_, impl.reader->error());
      }
      return false;
    }
    if (IsBlank(impl.line)) continue;
    const Impl::Outcome outcome = impl.major == 2 ? impl.ReadEpoch2(epoch, &header_, &stats_)
                                                  : impl.ReadEpoch3(epoch, &header_, &stats_);
    switch (outcome) {
      case Impl::Outcome::kEpoch:
        ++stats_.epochs_read;
        stats_.satellites_read += static_cast<int>(epoch->sats.size());
        if (epoch->flag == 1) ++stats_.power_failure_epochs;
        return true;
      case Impl::Outcome::kEvent:
      case Impl::Outcome::kSkipped: break;
      case Impl::Outcome::kEnd:
        if (!impl.reader->error().empty() && !impl.reported_read_error) {
          impl.reported_read_error = true;
          Impl::AddMessage(&stats_, impl.reader->error());
        }
        return false;
    }
  }
}

const std::string& RinexObsReader::path() const { return impl_->reader->path(); }

}  // namespace skygraph
