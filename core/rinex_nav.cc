#include "core/rinex_nav.h"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "core/fixed_width.h"
#include "core/line_reader.h"

namespace skygraph {
namespace {

// Field layout of a record line (RINEX 2: 3X,4D19.12 with the epoch in
// columns 1-22; RINEX 3/4: 4X,4D19.12 with the epoch in columns 1-23).
constexpr size_t kFieldWidth = 19;
constexpr size_t kV2FirstField = 22;
constexpr size_t kV3FirstField = 23;
constexpr size_t kV2Indent = 3;
constexpr size_t kV3Indent = 4;

// Values per record: 3 on the epoch line, 4 on each further line.
constexpr int kKeplerLines = 8;
constexpr int kGlonassLines = 4;
constexpr int kMaxValues = 3 + 4 * (kKeplerLines - 1);

// RINEX writes 0.999999999999E+09 for an unknown time (transmission time,
// GLONASS frame time); anything this large is treated as unknown.
constexpr double kUnknownTimeThreshold = 1.0e8;
constexpr int kMaxWeek = 10000;
constexpr double kHalfDay = 43200.0;

// A field that must hold an integer.
bool ParseInt(std::string_view text, int* value) { return ParseIntField(text, value) == FieldParse::kOk; }

bool IsBlank(std::string_view s) { return TrimField(s).empty(); }

// Columns [col, col + width) of a line, clipped to its length.
std::string_view Column(const std::string& line, size_t col, size_t width) {
  if (col >= line.size()) return {};
  return std::string_view(line).substr(col, width);
}


// "columns 24-42" (1-based, as in the RINEX documents).
std::string Columns(size_t col, size_t width) {
  return "columns " + std::to_string(col + 1) + "-" + std::to_string(col + width);
}




// Integer-valued float fields (IODE, health, week...): rounded, clamped.
int ToInt(double v) {
  if (!(std::fabs(v) < 2.0e9)) return 0;
  return static_cast<int>(std::lround(v));
}

// Shifts t by whole weeks so that it is nearest to ref (week numbers that
// disagree with the epoch, e.g. written modulo 1024, or toe in the next week).
GpsTime NearestWeek(GpsTime t, GpsTime ref) {
  const double weeks = std::round((ref - t) / kSecondsPerWeek);
  return t + weeks * kSecondsPerWeek;
}

// Epoch of a record start line. RINEX 2: I2,5I3,F5.1 (2-digit year); RINEX
// 3/4: A3,1X,I4,5(1X,I2.2).
bool ParseEpoch(const std::string& line, bool v2, CalendarTime* cal) {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0;
  double second = 0.0;
  bool ok;
  if (v2) {
    ok = ParseInt(Column(line, 2, 3), &year) && ParseInt(Column(line, 5, 3), &month) &&
         ParseInt(Column(line, 8, 3), &day) && ParseInt(Column(line, 11, 3), &hour) &&
         ParseInt(Column(line, 14, 3), &minute) &&
         ParseRealField(Column(line, 17, 5), &second) == FieldParse::kOk;
    if (ok && year >= 0 && year < 100) year += year < 80 ? 2000 : 1900;
  } else {
    int isecond = 0;
    ok = ParseInt(Column(line, 3, 5), &year) && ParseInt(Column(line, 8, 3), &month) &&
         ParseInt(Column(line, 11, 3), &day) && ParseInt(Column(line, 14, 3), &hour) &&
         ParseInt(Column(line, 17, 3), &minute) && ParseInt(Column(line, 20, 3), &isecond);
    second = isecond;
  }
  if (!ok || year < 1980 || year > 2200 || month < 1 || month > 12 || day < 1 || day > 31 || hour < 0 ||
      hour > 23 || minute < 0 || minute > 59 || second < 0.0 || second >= 61.0) {
    return false;
  }
  cal->year = year;
  cal->month = month;
  cal->day = day;
  cal->hour = hour;
  cal->minute = minute;
  cal->second = second;
  return true;
}

const char* RecordName(char system) {
  switch (system) {
    case 'G':
      return "GPS";
    case 'R':
      return "GLONASS";
    case 'E':
      return "Galileo";
    case 'C':
      return "BeiDou";
    case 'J':
      return "QZSS";
    case 'S':
      return "SBAS";
    case 'I':
      return "IRNSS";
    default:
      return "unknown";
  }
}

// The lines of one record and their line numbers.
struct RecordLines {
  std::vector<std::string> text;
  std::vector<int> number;
  void Clear() {
    text.clear();
    number.clear();
  }
  void Add(const std::string& line, int line_number) {
    text.push_back(line);
    number.push_back(line_number);
  }
  int size() const { return static_cast<int>(text.size()); }
};

class NavFileParser {
 public:
  NavFileParser(LineReader* reader, NavData* nav, RinexNavStats* stats)
      : reader_(reader), nav_(nav), stats_(stats) {}

  Status Parse() {
    Status status = ReadHeader();
    if (!status.ok()) return status;
    if (major_ >= 4) {
      ReadBodyV4();
    } else {
      ReadBodyV2V3();
    }
    if (!reader_->error().empty()) Message(reader_->error());
    // The header's coefficients, else the file's first RINEX 4 ION record,
    // unless an earlier file gave better ones (IonoSource order).
    SetIono(header_gps_, record_gps_, &nav_->gps_iono, &nav_->gps_iono_source, &nav_->gps_iono_file);
    SetIono(header_bds_, record_bds_, &nav_->bds_iono, &nav_->bds_iono_source, &nav_->bds_iono_file);
    return Status::Ok();
  }

 private:
  bool v2() const { return major_ == 2; }
  size_t FieldColumn(int line_index, int field) const {
    if (line_index == 0) return (v2() ? kV2FirstField : kV3FirstField) + kFieldWidth * (field - 1);
    return (v2() ? kV2Indent : kV3Indent) + kFieldWidth * field;
  }
  bool IsContinuation(const std::string& line) const {
    const size_t indent = v2() ? kV2Indent : kV3Indent;
    if (line.size() <= indent) return false;  // blank or too short to hold a field
    for (size_t i = 0; i < indent; ++i) {
      if (line[i] != ' ') return false;
    }
    return true;
  }

  Status HeaderError(const std::string& what) const { return Status::Error(reader_->Where(what)); }
  void Message(const std::string& text) {
    if (stats_->messages.size() < RinexNavStats::kMaxMessages) stats_->messages.push_back(text);
  }
  std::string Where(int line_number, const std::string& what) const {
    return reader_->path() + ":" + std::to_string(line_number) + ": " + what;
  }
  void SkipRecord(int line_number, const std::string& what) {
    ++stats_->records_skipped;
    Message(Where(line_number, what));
  }

  // A RINEX 4 ION record: GPS LNAV and BeiDou D1/D2 Klobuchar coefficients
  // (the first of each in time is kept), other messages counted as unsupported.
  struct IonRecord {
    KlobucharCoefficients coeffs;
    GpsTime time;  // transmission time of the message
  };
  void ParseIonRecord(char system, const std::string& message_type, int record_line);
  void SetIono(const KlobucharCoefficients& header, const IonRecord& record, KlobucharCoefficients* coeffs,
               IonoSource* source, std::string* file) const;

  Status ReadHeader();
  void ParseIonoLine(const std::string& line, size_t first_col, KlobucharCoefficients* coeffs, bool alpha,
                     bool* seen);
  void ReadBodyV2V3();
  void ReadBodyV4();
  // Parses the record in lines_ (start line first). expected_sat is the
  // satellite of a RINEX 4 "> EPH" line, empty otherwise.
  void ParseRecord(std::string_view expected_sat);
  // Reads the numeric fields of lines_ [0, num_lines) into values_ (blank
  // fields are 0); false after reporting the first bad or missing field.
  bool ReadValues(int num_lines, const std::vector<int>& required, const char* record_name);
  void StoreKepler(SatId sat, const CalendarTime& epoch);
  void StoreGlonass(SatId sat, const CalendarTime& epoch);

  LineReader* reader_;
  NavData* nav_;
  RinexNavStats* stats_;
  int major_ = 0;
  char file_system_ = 'G';  // RINEX 2: from the file type; RINEX 3/4: column 41 (M mixed)
  RecordLines lines_;
  std::array<double, kMaxValues> values_{};
  std::array<bool, kMaxValues> present_{};  // false: blank field
  KlobucharCoefficients header_gps_, header_bds_;
  IonRecord record_gps_, record_bds_;
};

int IonoRank(IonoSource source) {
  switch (source) {
    case IonoSource::kHeader:
    case IonoSource::kOtherNavFile: return 3;
    case IonoSource::kRinex4IonRecord: return 2;
    case IonoSource::kDefaultKlobuchar: return 1;
    case IonoSource::kNone: break;
  }
  return 0;
}

void NavFileParser::SetIono(const KlobucharCoefficients& header, const IonRecord& record,
                            KlobucharCoefficients* coeffs, IonoSource* source, std::string* file) const {
  const IonoSource mine = header.valid          ? IonoSource::kHeader
                          : record.coeffs.valid ? IonoSource::kRinex4IonRecord
                                                : IonoSource::kNone;
  if (IonoRank(mine) <= IonoRank(*source)) return;
  *coeffs = header.valid ? header : record.coeffs;
  *source = mine;
  *file = reader_->path();
}

void NavFileParser::ParseIonRecord(char system, const std::string& message_type, int record_line) {
  const bool gps = system == 'G' && message_type == "LNAV";
  const bool bds = system == 'C' && message_type == "D1D2";
  if (!gps && !bds) {  // Galileo NeQuick, QZSS, IRNSS, CNAV/CNVX, BDGIM
    ++stats_->unsupported_records;
    return;
  }
  if (lines_.size() == 0) {
    SkipRecord(record_line, "expected the lines of the ION record, found none (truncated record)");
    return;
  }
  // 4X, epoch (yyyy mm dd hh mm ss), alpha0-2 (3D19.12); alpha3, beta0-2; beta3.
  CalendarTime epoch;
  if (!ParseEpoch(lines_.text[0], false, &epoch)) {
    SkipRecord(lines_.number[0], "expected an epoch 'yyyy mm dd hh mm ss' in columns 5-23, found " +
                                     QuoteField(Column(lines_.text[0], 4, 19)));
    return;
  }
  if (!ReadValues(3, {0, 1, 2, 3, 4, 5, 6, 7}, "ION")) return;
  IonRecord r;
  for (int k = 0; k < 4; ++k) {
    r.coeffs.alpha[k] = values_[k];
    r.coeffs.beta[k] = values_[4 + k];
  }
  r.coeffs.valid = true;
  // BeiDou messages are tagged in BDT.
  r.time = GpsTime::FromCalendar(epoch) + (bds ? kBdtSecondsOffset : 0.0);
  ++stats_->ion_records;
  IonRecord& kept = gps ? record_gps_ : record_bds_;
  if (!kept.coeffs.valid || r.time < kept.time) kept = r;
}

Status NavFileParser::ReadHeader() {
  std::string line;
  do {
    if (!reader_->Next(&line)) {
      if (!reader_->error().empty()) return Status::Error(reader_->error());
      return Status::Error(reader_->path() +
                           ":1: expected a 'RINEX VERSION / TYPE' line, found an empty file");
    }
  } while (IsBlank(line));
  if (TrimField(Column(line, 60, 20)) != "RINEX VERSION / TYPE") {
    return HeaderError("expected 'RINEX VERSION / TYPE' in columns 61-80 (not a RINEX file?), found " +
                       QuoteField(Column(line, 60, 20)));
  }
  double version = 0.0;
  if (ParseRealField(Column(line, 0, 9), &version) != FieldParse::kOk) {
    return HeaderError("expected a format version in columns 1-9, found " + QuoteField(Column(line, 0, 9)));
  }
  major_ = static_cast<int>(std::floor(version + 1e-9));
  if (major_ < 2 || major_ > 4) {
    return HeaderError("unsupported RINEX version " + std::string(TrimField(Column(line, 0, 9))) +
                       " (expected 2.x, 3.x or 4.x)");
  }
  const char type = line.size() > 20 ? line[20] : ' ';
  if (v2()) {
    // RINEX 2: N GPS, G GLONASS, H SBAS (GEO), E Galileo (2.12).
    switch (type) {
      case 'N':
        file_system_ = 'G';
        break;
      case 'G':
        file_system_ = 'R';
        break;
      case 'H':
        file_system_ = 'S';
        break;
      case 'E':
        file_system_ = 'E';
        break;
      default:
        return HeaderError("expected a navigation file (type N, G, H or E in column 21), found type " +
                           QuoteField(std::string_view(&type, 1)));
    }
  } else {
    if (type != 'N') {
      return HeaderError("expected a navigation file (type N in column 21), found type " +
                         QuoteField(std::string_view(&type, 1)));
    }
    file_system_ = line.size() > 40 && line[40] != ' ' ? line[40] : 'M';
  }

  KlobucharCoefficients gps, bds;
  std::array<bool, 2> gps_seen{false, false}, bds_seen{false, false};
  int leap_seconds = -1;
  while (reader_->Next(&line)) {
    const std::string_view label = TrimField(Column(line, 60, 20));
    if (label == "END OF HEADER" || (label.empty() && TrimField(line) == "END OF HEADER")) {
      if (gps_seen[0] && gps_seen[1]) {
        gps.valid = true;
        header_gps_ = gps;
      }
      if (bds_seen[0] && bds_seen[1]) {
        bds.valid = true;
        header_bds_ = bds;
      }
      if (leap_seconds >= 0) nav_->leap_seconds = leap_seconds;
      return Status::Ok();
    }
    if (label == "ION ALPHA" || label == "ION BETA") {
      // RINEX 2 GPS: 2X,4D12.4. (RINEX 2.12 Galileo files put NeQuick here: ignored.)
      if (v2() && file_system_ == 'G') {
        const bool alpha = label == "ION ALPHA";
        ParseIonoLine(line, 2, &gps, alpha, &gps_seen[alpha ? 0 : 1]);
      }
    } else if (label == "IONOSPHERIC CORR") {
      // RINEX 3: A4,1X,4D12.4 (GAL NeQuick, QZSS and IRNSS ignored). The
      // first set of each kind wins.
      const std::string_view kind = Column(line, 0, 4);
      if (kind == "GPSA" && !gps_seen[0]) ParseIonoLine(line, 5, &gps, true, &gps_seen[0]);
      if (kind == "GPSB" && !gps_seen[1]) ParseIonoLine(line, 5, &gps, false, &gps_seen[1]);
      if (kind == "BDSA" && !bds_seen[0]) ParseIonoLine(line, 5, &bds, true, &bds_seen[0]);
      if (kind == "BDSB" && !bds_seen[1]) ParseIonoLine(line, 5, &bds, false, &bds_seen[1]);
    } else if (label == "LEAP SECONDS") {
      int leap = 0;
      if (!ParseInt(Column(line, 0, 6), &leap) || leap < 0 || leap > 100) {
        Message(reader_->Where("expected the number of leap seconds in columns 1-6, found " +
                               QuoteField(Column(line, 0, 6))));
      } else {
        // RINEX 3.02+: a BDS identifier in columns 25-27 (the default for a
        // BeiDou-only file) means BDT - UTC; GPST - UTC = BDT - UTC + 14 s.
        const std::string_view system_id = TrimField(Column(line, 24, 3));
        const bool bdt = system_id == "BDS" || (system_id.empty() && !v2() && file_system_ == 'C');
        leap_seconds = bdt ? leap + static_cast<int>(kBdtSecondsOffset) : leap;
      }
    }
  }
  if (!reader_->error().empty()) return Status::Error(reader_->error());
  return HeaderError("expected 'END OF HEADER', found the end of the file");
}

void NavFileParser::ParseIonoLine(const std::string& line, size_t first_col, KlobucharCoefficients* coeffs,
                                  bool alpha, bool* seen) {
  std::array<double, 4> v{};
  for (size_t i = 0; i < 4; ++i) {
    const size_t col = first_col + 12 * i;
    if (ParseRealField(Column(line, col, 12), &v[i]) != FieldParse::kOk) {
      Message(reader_->Where("expected an ionosphere coefficient in " + Columns(col, 12) + ", found " +
                             QuoteField(Column(line, col, 12))));
      return;
    }
  }
  (alpha ? coeffs->alpha : coeffs->beta) = v;
  *seen = true;
}

void NavFileParser::ReadBodyV2V3() {
  std::string line;
  bool in_orphan_lines = false;
  while (reader_->Next(&line)) {
    if (IsBlank(line)) continue;
    if (IsContinuation(line)) {
      // Lines of a record whose start line is missing or was garbled: one
      // skipped record per run of such lines.
      if (!in_orphan_lines) {
        SkipRecord(reader_->line_number(),
                   "expected a record start line (satellite and epoch), found a continuation line");
      }
      in_orphan_lines = true;
      continue;
    }
    in_orphan_lines = false;
    lines_.Clear();
    lines_.Add(line, reader_->line_number());
    const char system = v2() ? file_system_ : line[0];
    int max_lines = kKeplerLines;
    // GLONASS: 4 lines, 5 from RINEX 3.05 on; SBAS: 4 lines.
    if (system == 'R') max_lines = v2() ? kGlonassLines : kGlonassLines + 1;
    if (system == 'S') max_lines = 4;
    while (lines_.size() < max_lines && reader_->Next(&line)) {
      if (!IsContinuation(line)) {
        reader_->Unread();
        break;
      }
      lines_.Add(line, reader_->line_number());
    }
    ParseRecord({});
  }
}

void NavFileParser::ReadBodyV4() {
  std::string line;
  bool in_orphan_lines = false;
  while (reader_->Next(&line)) {
    if (IsBlank(line)) continue;
    if (line[0] != '>') {
      if (!in_orphan_lines) {
        SkipRecord(reader_->line_number(), "expected a record line starting with '>', found " + QuoteField(line));
      }
      in_orphan_lines = true;
      continue;
    }
    in_orphan_lines = false;
    const int record_line = reader_->line_number();
    const std::string record_type(TrimField(Column(line, 2, 3)));
    const std::string sat_text(TrimField(Column(line, 6, 3)));
    const std::string message_type(TrimField(Column(line, 10, 4)));
    lines_.Clear();
    while (reader_->Next(&line)) {
      if (!line.empty() && line[0] == '>') {
        reader_->Unread();
        break;
      }
      if (!IsBlank(line)) lines_.Add(line, reader_->line_number());
    }
    if (record_type == "ION") {
      ParseIonRecord(sat_text.empty() ? ' ' : sat_text[0], message_type, record_line);
      continue;
    }
    if (record_type == "STO" || record_type == "EOP") {
      ++stats_->unsupported_records;
      continue;
    }
    if (record_type != "EPH") {
      SkipRecord(record_line,
                 "expected a record type EPH, STO, EOP or ION in columns 3-5, found " + QuoteField(record_type));
      continue;
    }
    const char system = sat_text.empty() ? ' ' : sat_text[0];
    const bool supported = ((system == 'G' || system == 'J') && message_type == "LNAV") ||
                           (system == 'E' && (message_type == "INAV" || message_type == "FNAV")) ||
                           (system == 'C' && (message_type == "D1" || message_type == "D2")) ||
                           (system == 'R' && message_type == "FDMA");
    const bool known_system = system == 'G' || system == 'J' || system == 'E' || system == 'C' ||
                              system == 'R' || system == 'S' || system == 'I';
    if (!known_system || !SatId::Parse(sat_text)) {
      SkipRecord(record_line, "expected a satellite id (e.g. G05) in columns 7-9, found " + QuoteField(sat_text));
      continue;
    }
    if (!supported) {  // CNAV, CNV1/2/3, SBAS, IRNSS, L1OC, ...
      ++stats_->unsupported_records;
      continue;
    }
    if (lines_.size() == 0) {
      SkipRecord(record_line, "expected the lines of the " + sat_text + " " + message_type +
                                  " record, found none (truncated record)");
      continue;
    }
    ParseRecord(sat_text);
  }
}

bool NavFileParser::ReadValues(int num_lines, const std::vector<int>& required, const char* record_name) {
  if (lines_.size() < num_lines) {
    SkipRecord(lines_.number[0], std::string("expected ") + std::to_string(num_lines) + " lines in the " +
                                     record_name + " record starting here, found " +
                                     std::to_string(lines_.size()) + " (truncated record)");
    return false;
  }
  std::array<bool, kMaxValues>& present = present_;
  present.fill(false);
  for (int k = 0; k < num_lines; ++k) {
    const std::string& line = lines_.text[k];
    for (int j = k == 0 ? 1 : 0; j < 4; ++j) {
      const int index = k == 0 ? j - 1 : 3 + 4 * (k - 1) + j;
      if (index >= kMaxValues) break;
      const size_t col = FieldColumn(k, j);
      const std::string_view text = Column(line, col, kFieldWidth);
      double value = 0.0;
      const FieldParse status = ParseRealField(text, &value);
      if (status == FieldParse::kBad) {
        SkipRecord(lines_.number[k],
                   "expected a number in " + Columns(col, kFieldWidth) + ", found " + QuoteField(text));
        return false;
      }
      values_[index] = status == FieldParse::kOk ? value : 0.0;
      present[index] = status == FieldParse::kOk;
    }
  }
  for (const int index : required) {
    if (!present[index]) {
      const int k = index < 3 ? 0 : 1 + (index - 3) / 4;
      const int j = index < 3 ? index + 1 : (index - 3) % 4;
      const size_t col = FieldColumn(k, j);
      SkipRecord(lines_.number[k],
                 "expected a number in " + Columns(col, kFieldWidth) + ", found a blank field");
      return false;
    }
  }
  return true;
}

void NavFileParser::ParseRecord(std::string_view expected_sat) {
  const std::string& start = lines_.text[0];
  char system;
  std::optional<SatId> sat;
  if (v2()) {
    system = file_system_;
    if (system == 'S') {
      ++stats_->unsupported_records;
      return;
    }
    int prn = 0;
    if (!ParseInt(Column(start, 0, 2), &prn) || prn < 1 || prn > 63) {
      SkipRecord(lines_.number[0],
                 "expected a satellite number in columns 1-2, found " + QuoteField(Column(start, 0, 2)));
      return;
    }
    sat = SatId(*SystemFromLetter(system), prn);
  } else {
    system = start[0];
    if (system == 'S' || system == 'I') {
      ++stats_->unsupported_records;
      return;
    }
    const std::string_view text = Column(start, 0, 3);
    if (system == 'G' || system == 'R' || system == 'E' || system == 'C' || system == 'J')
      sat = SatId::Parse(text);
    if (!sat) {
      SkipRecord(lines_.number[0],
                 "expected a satellite id (G, R, E, C, J, S or I and a number) in columns 1-3, found " +
                     QuoteField(text));
      return;
    }
    if (!expected_sat.empty() && SatId::Parse(expected_sat) != sat) {
      SkipRecord(lines_.number[0], "expected the satellite " + std::string(expected_sat) +
                                       " of the '>' line in columns 1-3, found " + QuoteField(text));
      return;
    }
  }
  CalendarTime epoch;
  if (!ParseEpoch(start, v2(), &epoch)) {
    SkipRecord(lines_.number[0], v2() ? "expected an epoch 'yy mm dd hh mm ss.s' in columns 3-22, found " +
                                            QuoteField(Column(start, 2, 20))
                                      : "expected an epoch 'yyyy mm dd hh mm ss' in columns 5-23, found " +
                                            QuoteField(Column(start, 4, 19)));
    return;
  }
  if (system == 'R') {
    StoreGlonass(*sat, epoch);
  } else {
    StoreKepler(*sat, epoch);
  }
}

void NavFileParser::StoreKepler(SatId sat, const CalendarTime& epoch) {
  // Orbit and clock parameters (lines 0-4), IDOT and week are required;
  // flags, accuracy, group delays, transmission time may be blank.
  static const std::vector<int> kRequired = [] {
    std::vector<int> r;
    for (int i = 0; i <= 19; ++i) r.push_back(i);
    r.push_back(21);
    return r;
  }();
  const GnssSystem system = sat.system();
  if (!ReadValues(kKeplerLines, kRequired, RecordName(SystemLetter(system)))) return;
  const std::array<double, kMaxValues>& d = values_;

  KeplerEphemeris eph;
  eph.sat = sat;
  eph.af0_s = d[0];
  eph.af1_sps = d[1];
  eph.af2_sps2 = d[2];
  eph.iode = ToInt(d[3]);
  eph.crs_m = d[4];
  eph.delta_n_radps = d[5];
  eph.m0_rad = d[6];
  eph.cuc_rad = d[7];
  eph.e = d[8];
  eph.cus_rad = d[9];
  eph.sqrt_a_sqrtm = d[10];
  eph.toe_sow_s = d[11];
  eph.cic_rad = d[12];
  eph.omega0_rad = d[13];
  eph.cis_rad = d[14];
  eph.i0_rad = d[15];
  eph.crc_m = d[16];
  eph.omega_rad = d[17];
  eph.omega_dot_radps = d[18];
  eph.idot_radps = d[19];
  eph.week = ToInt(d[21]);
  eph.ura_m = d[23];
  eph.health = ToInt(d[24]);

  if (eph.week < 0 || eph.week > kMaxWeek) {
    SkipRecord(lines_.number[5], "expected a week number in " + Columns(FieldColumn(5, 2), kFieldWidth) +
                                     ", found " +
                                     QuoteField(Column(lines_.text[5], FieldColumn(5, 2), kFieldWidth)));
    return;
  }
  if (!(eph.toe_sow_s >= 0.0 && eph.toe_sow_s < kSecondsPerWeek + 1.0)) {
    SkipRecord(lines_.number[3], "expected toe in 0..604800 s in " + Columns(FieldColumn(3, 0), kFieldWidth) +
                                     ", found " +
                                     QuoteField(Column(lines_.text[3], FieldColumn(3, 0), kFieldWidth)));
    return;
  }
  if (!(eph.sqrt_a_sqrtm > 0.0)) {
    SkipRecord(lines_.number[2], "expected sqrt(A) > 0 in " + Columns(FieldColumn(2, 3), kFieldWidth) +
                                     ", found " +
                                     QuoteField(Column(lines_.text[2], FieldColumn(2, 3), kFieldWidth)));
    return;
  }

  const double ttr_sow = d[27];
  const bool ttr_known = present_[27] && std::fabs(ttr_sow) < kUnknownTimeThreshold;
  switch (system) {
    case GnssSystem::kBeidou: {
      // toc in BDT; week and toe/ttr seconds of week in BDT.
      eph.toc = GpsTime::FromCalendar(epoch) + kBdtSecondsOffset;
      eph.toe = NearestWeek(GpsTime::FromBdt(eph.week, eph.toe_sow_s), eph.toc);
      eph.ttr = ttr_known ? NearestWeek(GpsTime::FromBdt(eph.week, ttr_sow), eph.toe) : eph.toe;
      eph.tgd_s = {d[25], d[26]};  // TGD1 B1/B3, TGD2 B2/B3
      eph.iodc = ToInt(d[28]);     // AODC
      break;
    }
    case GnssSystem::kGalileo: {
      // toc in GST (the GPST scale); the Galileo week of RINEX is aligned
      // with the continuous GPS week (RINEX 3.04, table A8).
      eph.toc = GpsTime::FromCalendar(epoch);
      eph.toe = NearestWeek(GpsTime(eph.week, eph.toe_sow_s), eph.toc);
      eph.ttr = ttr_known ? NearestWeek(GpsTime(eph.week, ttr_sow), eph.toe) : eph.toe;
      eph.data_source = ToInt(d[20]);
      eph.tgd_s = {d[25], d[26]};  // BGD E5a/E1, BGD E5b/E1
      break;
    }
    default: {  // GPS, QZSS: GPST
      eph.toc = GpsTime::FromCalendar(epoch);
      eph.toe = NearestWeek(GpsTime(eph.week, eph.toe_sow_s), eph.toc);
      eph.ttr = ttr_known ? NearestWeek(GpsTime(eph.week, ttr_sow), eph.toe) : eph.toe;
      eph.tgd_s = {d[25], 0.0};
      eph.iodc = ToInt(d[26]);
      const double fit = d[28];
      if (system == GnssSystem::kQzss) {
        // QZSS: a flag (0: 2 hours, 1: more than 2 hours); some writers give hours.
        eph.fit_interval_h = fit == 0.0 ? 2.0 : (fit == 1.0 ? 4.0 : fit);
      } else {
        // GPS: hours; 0 (the fit-interval flag) means the nominal 4 hours.
        eph.fit_interval_h = fit > 0.0 ? fit : 4.0;
      }
      break;
    }
  }
  if (nav_->Add(eph)) {
    ++stats_->records;
  } else {
    SkipRecord(lines_.number[0],
               "expected a satellite number the navigation table can hold, found " + sat.ToString());
  }
}

void NavFileParser::StoreGlonass(SatId sat, const CalendarTime& epoch) {
  static const std::vector<int> kRequired = {0, 1, 2, 3, 4, 5, 7, 8, 9, 11, 12, 13};
  if (!ReadValues(kGlonassLines, kRequired, "GLONASS")) return;
  const std::array<double, kMaxValues>& d = values_;

  GlonassEphemeris eph;
  eph.sat = sat;
  // Epoch in UTC; RINEX gives -TauN, and sat clock = -TauN + GammaN (t - tb).
  const int leap = LeapSecondsAtUtc(epoch);
  const GpsTime toe_utc = GpsTime::FromCalendar(epoch);  // UTC read on the GPST scale
  eph.toe = toe_utc + static_cast<double>(leap);
  eph.tau_n_s = -d[0];
  eph.gamma_n = d[1];
  // Message frame time: seconds of the UTC day (RINEX 2) or of the UTC week
  // (RINEX 3/4); placed on the day of the epoch, within 12 hours of it.
  const double tk = d[2];
  if (std::fabs(tk) < kUnknownTimeThreshold) {
    const double tod = v2() ? tk : std::fmod(tk, kSecondsPerDay);
    GpsTime tof_utc(toe_utc.week(), std::floor(toe_utc.tow_s() / kSecondsPerDay) * kSecondsPerDay + tod);
    if (tof_utc - toe_utc > kHalfDay) tof_utc = tof_utc - kSecondsPerDay;
    if (tof_utc - toe_utc < -kHalfDay) tof_utc = tof_utc + kSecondsPerDay;
    eph.tof = tof_utc + static_cast<double>(leap);
  } else {
    eph.tof = eph.toe;
  }
  eph.pos_m = Eigen::Vector3d(d[3], d[7], d[11]) * 1e3;
  eph.vel_mps = Eigen::Vector3d(d[4], d[8], d[12]) * 1e3;
  eph.acc_mps2 = Eigen::Vector3d(d[5], d[9], d[13]) * 1e3;
  eph.health = ToInt(d[6]);
  eph.freq_num = ToInt(d[10]);
  eph.age_days = ToInt(d[14]);
  if (eph.freq_num < -7 || eph.freq_num > 13) {
    SkipRecord(lines_.number[2], "expected a frequency number -7..13 in " +
                                     Columns(FieldColumn(2, 3), kFieldWidth) + ", found " +
                                     QuoteField(Column(lines_.text[2], FieldColumn(2, 3), kFieldWidth)));
    return;
  }
  if (nav_->Add(eph)) {
    ++stats_->records;
  } else {
    SkipRecord(lines_.number[0],
               "expected a satellite number the navigation table can hold, found " + sat.ToString());
  }
}

}  // namespace

Status ReadRinexNav(const std::string& path, NavData* nav, RinexNavStats* stats) {
  CHECK(nav != nullptr);
  RinexNavStats local_stats;
  RinexNavStats* s = stats != nullptr ? stats : &local_stats;
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  NavFileParser parser(reader.value().get(), nav, s);
  const Status status = parser.Parse();
  nav->Finalize();
  return status;
}

Result<NavData> ReadRinexNavFiles(const std::vector<std::string>& paths, RinexNavStats* stats) {
  RinexNavStats local_stats;
  RinexNavStats* s = stats != nullptr ? stats : &local_stats;
  NavData nav;
  for (const std::string& path : paths) {
    const Status status = ReadRinexNav(path, &nav, s);
    if (!status.ok()) return status;
  }
  if (paths.empty()) return nav;
  const auto message = [s](const std::string& text) {
    if (s->messages.size() < RinexNavStats::kMaxMessages) s->messages.push_back(text);
  };
  // The GPS coefficients serve every system but BeiDou (when BDSA/BDSB are
  // given): the fallback order of IonoSource, each step logged.
  const std::string& first = paths.front();
  const std::string none_in_header =
      first + ": no GPS ionosphere coefficients in the header (ION ALPHA/ION BETA or IONOSPHERIC CORR GPSA/GPSB)";
  if (nav.gps_iono_source == IonoSource::kHeader && nav.gps_iono_file != first) {
    nav.gps_iono_source = IonoSource::kOtherNavFile;
    s->iono_fallback_steps = 1;
    message(none_in_header + "; using those of the header of " + nav.gps_iono_file);
  } else if (nav.gps_iono_source == IonoSource::kRinex4IonRecord) {
    s->iono_fallback_steps = 2;
    message(none_in_header + (paths.size() > 1 ? " nor in the other navigation files" : "") +
            "; using the first GPS LNAV ION record of " + nav.gps_iono_file);
  } else if (!nav.gps_iono.valid) {
    s->iono_fallback_steps = 3;
    std::string files = first;
    for (size_t i = 1; i < paths.size(); ++i) files += ", " + paths[i];
    message(files + ": no GPS ionosphere coefficients (no header ION ALPHA/ION BETA or IONOSPHERIC CORR "
                    "GPSA/GPSB, no RINEX 4 ION record); using RTKLIB's default Klobuchar coefficients "
                    "(ion_default of 2004/1/1), the ionosphere correction may be poor");
    nav.gps_iono = DefaultKlobuchar();
    nav.gps_iono_source = IonoSource::kDefaultKlobuchar;
    nav.gps_iono_file.clear();
  }
  if (nav.bds_iono_source == IonoSource::kHeader && nav.bds_iono_file != first) {
    nav.bds_iono_source = IonoSource::kOtherNavFile;
  }
  return nav;
}

}  // namespace skygraph
