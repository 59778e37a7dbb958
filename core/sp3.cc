#include "core/sp3.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>
#include <system_error>

#include "core/fixed_width.h"
#include "core/line_reader.h"

namespace skygraph {
namespace {

constexpr int kLagrangeSamples = 11;  // order 10
constexpr double kSameTimeS = 1e-6;   // sample times closer than this are equal
constexpr double kUnknownSp3Clock = 999999.0;
constexpr double kTaiMinusGpstS = 19.0;

// Fields that must hold a number (blank is an error).
bool ParseReal(std::string_view text, double* value) { return ParseRealField(text, value) == FieldParse::kOk; }
bool ParseInt(std::string_view text, int* value) { return ParseIntField(text, value) == FieldParse::kOk; }

std::string_view Column(const std::string& line, size_t col, size_t width) {
  if (col >= line.size()) return {};
  return std::string_view(line).substr(col, width);
}

// Splits on blanks into at most out->size() fields; returns the count.
template <size_t N>
size_t SplitFields(const std::string& line, std::array<std::string_view, N>* out) {
  size_t count = 0;
  size_t i = 0;
  while (i < line.size() && count < N) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t begin = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > begin) (*out)[count++] = std::string_view(line).substr(begin, i - begin);
  }
  return count;
}

enum class TimeScale { kGps, kGlonass, kGalileo, kBeidou, kQzss, kIrnss, kUtc, kTai };

bool ParseTimeScale(std::string_view text, TimeScale* scale) {
  text = TrimField(text);
  if (text.empty() || text == "GPS" || text == "ccc") {
    *scale = TimeScale::kGps;
  } else if (text == "GLO") {
    *scale = TimeScale::kGlonass;
  } else if (text == "GAL" || text == "GST") {
    *scale = TimeScale::kGalileo;
  } else if (text == "BDT" || text == "BDS") {
    *scale = TimeScale::kBeidou;
  } else if (text == "QZS") {
    *scale = TimeScale::kQzss;
  } else if (text == "IRN") {
    *scale = TimeScale::kIrnss;
  } else if (text == "UTC") {
    *scale = TimeScale::kUtc;
  } else if (text == "TAI") {
    *scale = TimeScale::kTai;
  } else {
    return false;
  }
  return true;
}

GpsTime ToGpst(const CalendarTime& cal, TimeScale scale) {
  switch (scale) {
    case TimeScale::kGps:
    case TimeScale::kGalileo:
    case TimeScale::kQzss:
    case TimeScale::kIrnss:
      return GpsTime::FromCalendar(cal);
    case TimeScale::kBeidou:
      return GpsTime::FromCalendar(cal) + kBdtSecondsOffset;
    case TimeScale::kUtc:
      return GpsTime::FromUtc(cal);
    case TimeScale::kTai:
      return GpsTime::FromCalendar(cal) - kTaiMinusGpstS;
    case TimeScale::kGlonass:
      return GpsTime::FromGlonass(cal);
  }
  return GpsTime::FromCalendar(cal);
}

bool ValidCalendar(int year, int month, int day, int hour, int minute, double second, CalendarTime* cal) {
  cal->year = year;
  cal->month = month;
  cal->day = day;
  cal->hour = hour;
  cal->minute = minute;
  cal->second = second;
  return IsValidCalendar(*cal);
}

// Satellite of a precise-product record: nullopt with *ignored set for a
// system we do not keep (LEO 'L', unknown letters), nullopt alone when the
// text is malformed.
std::optional<SatId> ParseSat(std::string_view text, bool* ignored) {
  *ignored = false;
  if (text.empty()) return std::nullopt;
  if (!SystemFromLetter(text[0])) {
    *ignored = true;
    return std::nullopt;
  }
  return SatId::Parse(text);
}

// Sorts by time, drops repeated times (first read wins) and returns the
// smallest spacing (0 with fewer than two samples).
template <typename T, typename TimeOf>
double SortUniqueAndInterval(std::vector<T>* v, TimeOf time_of) {
  std::stable_sort(v->begin(), v->end(), [&](const T& a, const T& b) { return time_of(a) < time_of(b); });
  v->erase(
      std::unique(v->begin(), v->end(),
                  [&](const T& a, const T& b) { return std::fabs(time_of(b) - time_of(a)) < kSameTimeS; }),
      v->end());
  double interval = 0.0;
  for (size_t i = 1; i < v->size(); ++i) {
    const double dt = time_of((*v)[i]) - time_of((*v)[i - 1]);
    if (interval == 0.0 || dt < interval) interval = dt;
  }
  return interval;
}

std::string Where(const LineReader& reader, const std::string& what) { return reader.Where(what); }

double IntervalOf(const std::map<SatId, double>& intervals, SatId sat) {
  const auto it = intervals.find(sat);
  return it == intervals.end() ? 0.0 : it->second;
}

}  // namespace

Status PreciseOrbit::ReadSp3(const std::string& path) {
  auto opened = LineReader::Open(path);
  if (!opened.ok()) return opened.status();
  LineReader& reader = *opened.value();

  std::string line;
  do {
    if (!reader.Next(&line)) {
      if (!reader.error().empty()) return Status::Error(reader.error());
      return Status::Error(path + ":1: expected an SP3 header line '#a', '#c' or '#d', found an empty file");
    }
  } while (TrimField(line).empty());
  if (line.size() < 3 || line[0] != '#' ||
      (line[1] != 'a' && line[1] != 'b' && line[1] != 'c' && line[1] != 'd')) {
    return Status::Error(
        Where(reader, "expected an SP3 header line '#a', '#c' or '#d', found " + QuoteField(Column(line, 0, 20))));
  }

  TimeScale scale = TimeScale::kGps;
  bool time_system_seen = false;
  std::map<SatId, std::vector<PreciseRecord>> read;
  bool in_header = true;
  bool saw_eof = false;
  int epochs = 0;
  GpsTime epoch;
  while (reader.Next(&line)) {
    if (TrimField(line).empty()) continue;
    const char c0 = line[0];
    if (in_header) {
      if (c0 == '#' || c0 == '+' || c0 == '/') continue;
      if (c0 == '%') {
        if (line.size() > 1 && line[1] == 'c' && !time_system_seen) {
          time_system_seen = true;
          if (!ParseTimeScale(Column(line, 9, 3), &scale)) {
            return Status::Error(Where(reader,
                                       "expected a time system (GPS, GLO, GAL, BDT, QZS, IRN, UTC, TAI) in "
                                       "columns 10-12, found " +
                                           QuoteField(Column(line, 9, 3))));
          }
        }
        continue;
      }
      if (c0 != '*') {
        return Status::Error(Where(reader, "expected an SP3 header line or the first epoch line '*', found " +
                                               QuoteField(Column(line, 0, 20))));
      }
      in_header = false;
    }
    if (c0 == '*') {
      int year = 0, month = 0, day = 0, hour = 0, minute = 0;
      double second = 0.0;
      CalendarTime cal;
      if (!ParseInt(Column(line, 2, 5), &year) || !ParseInt(Column(line, 7, 3), &month) ||
          !ParseInt(Column(line, 10, 3), &day) || !ParseInt(Column(line, 13, 3), &hour) ||
          !ParseInt(Column(line, 16, 3), &minute) || !ParseReal(Column(line, 19, 12), &second) ||
          !ValidCalendar(year, month, day, hour, minute, second, &cal)) {
        return Status::Error(
            Where(reader, "expected an epoch '*  yyyy mm dd hh mm ss.ssssssss', found " + QuoteField(line)));
      }
      epoch = ToGpst(cal, scale);
      ++epochs;
    } else if (c0 == 'P') {
      bool ignored = false;
      const std::optional<SatId> sat = ParseSat(Column(line, 1, 3), &ignored);
      if (ignored) continue;
      if (!sat) {
        return Status::Error(
            Where(reader, "expected a satellite id in columns 2-4, found " + QuoteField(Column(line, 1, 3))));
      }
      std::array<double, 3> xyz_km{};
      for (size_t i = 0; i < 3; ++i) {
        const size_t col = 4 + 14 * i;
        if (!ParseReal(Column(line, col, 14), &xyz_km[i])) {
          return Status::Error(Where(reader, "expected a coordinate (km) in columns " +
                                                 std::to_string(col + 1) + "-" + std::to_string(col + 14) +
                                                 ", found " + QuoteField(Column(line, col, 14))));
        }
      }
      double clock_us = kUnknownSp3Clock;
      const std::string_view clock_text = TrimField(Column(line, 46, 14));
      if (!clock_text.empty() && !ParseReal(clock_text, &clock_us)) {
        return Status::Error(
            Where(reader, "expected a clock (microseconds) in columns 47-60, found " + QuoteField(clock_text)));
      }
      if (xyz_km[0] == 0.0 && xyz_km[1] == 0.0 && xyz_km[2] == 0.0) continue;  // bad or absent position
      PreciseRecord record;
      record.time = epoch;
      record.pos_ecef_m = Eigen::Vector3d(xyz_km[0], xyz_km[1], xyz_km[2]) * 1e3;
      record.has_clock = std::fabs(clock_us) < kUnknownSp3Clock;
      record.clock_bias_s = record.has_clock ? clock_us * 1e-6 : 0.0;
      read[*sat].push_back(record);
    } else if (c0 == 'V' || (c0 == 'E' && line.size() > 1 && (line[1] == 'P' || line[1] == 'V'))) {
      continue;  // velocities and correlation records are not used
    } else if (TrimField(line) == "EOF") {
      saw_eof = true;
      break;
    } else {
      return Status::Error(Where(reader, "expected an epoch line '*', a 'P' or 'V' record or 'EOF', found " +
                                             QuoteField(Column(line, 0, 20))));
    }
  }
  if (!reader.error().empty()) return Status::Error(reader.error());
  if (!saw_eof) {
    return Status::Error(Where(reader, "expected the final 'EOF' line, found the end of the file after " +
                                           std::to_string(epochs) + " epochs (truncated file)"));
  }

  for (auto& [sat, records] : read) {
    std::vector<PreciseRecord>& all = orbits_[sat];
    all.insert(all.end(), records.begin(), records.end());
    orbit_interval_s_[sat] = SortUniqueAndInterval(&all, [](const PreciseRecord& r) { return r.time; });
  }
  num_sp3_epochs_ += epochs;
  return Status::Ok();
}

Status PreciseOrbit::ReadClock(const std::string& path) {
  auto opened = LineReader::Open(path);
  if (!opened.ok()) return opened.status();
  LineReader& reader = *opened.value();

  std::string line;
  do {
    if (!reader.Next(&line)) {
      if (!reader.error().empty()) return Status::Error(reader.error());
      return Status::Error(path + ":1: expected a 'RINEX VERSION / TYPE' line, found an empty file");
    }
  } while (TrimField(line).empty());
  if (TrimField(Column(line, 60, 20)) != "RINEX VERSION / TYPE") {
    return Status::Error(
        Where(reader, "expected 'RINEX VERSION / TYPE' in columns 61-80 (not a RINEX file?), found " +
                          QuoteField(Column(line, 60, 20))));
  }
  double version = 0.0;
  if (!ParseReal(Column(line, 0, 9), &version) || version < 2.0 || version >= 4.0) {
    return Status::Error(Where(reader, "expected a RINEX clock version 2.x or 3.x in columns 1-9, found " +
                                           QuoteField(Column(line, 0, 9))));
  }
  if (line.size() <= 20 || line[20] != 'C') {
    return Status::Error(
        Where(reader, "expected a clock file (type C in column 21), found " + QuoteField(Column(line, 20, 20))));
  }
  TimeScale scale = TimeScale::kGps;
  bool end_of_header = false;
  while (reader.Next(&line)) {
    const std::string_view label = TrimField(Column(line, 60, 20));
    if (label == "END OF HEADER" || (label.empty() && TrimField(line) == "END OF HEADER")) {
      end_of_header = true;
      break;
    }
    if (label == "TIME SYSTEM ID" && !ParseTimeScale(Column(line, 0, 60), &scale)) {
      return Status::Error(
          Where(reader, "expected a time system (GPS, GLO, GAL, BDT, QZS, IRN, UTC, TAI), found " +
                            QuoteField(TrimField(Column(line, 0, 60)))));
    }
  }
  if (!reader.error().empty()) return Status::Error(reader.error());
  if (!end_of_header)
    return Status::Error(Where(reader, "expected 'END OF HEADER', found the end of the file"));

  std::map<SatId, std::vector<std::pair<GpsTime, double>>> read;
  int epochs = 0;
  GpsTime last_epoch;
  bool any = false;
  std::array<std::string_view, 12> fields;
  while (reader.Next(&line)) {
    if (TrimField(line).empty()) continue;
    const std::string_view type = Column(line, 0, 3);
    if (type == "AR " || type == "CR " || type == "DR " || type == "MS ") continue;
    if (type != "AS ") {
      return Status::Error(Where(
          reader, "expected a clock record (AS, AR, CR, DR or MS), found " + QuoteField(Column(line, 0, 20))));
    }
    // AS name yyyy mm dd hh mi ss.ssssss n bias [sigma ...]
    const size_t n = SplitFields(line, &fields);
    bool ignored = false;
    const std::optional<SatId> sat = n > 1 ? ParseSat(fields[1], &ignored) : std::nullopt;
    if (ignored) continue;
    if (!sat) return Status::Error(Where(reader, "expected a satellite id after 'AS', found " + QuoteField(line)));
    int year = 0, month = 0, day = 0, hour = 0, minute = 0, count = 0;
    double second = 0.0, bias = 0.0;
    CalendarTime cal;
    if (n < 10 || !ParseInt(fields[2], &year) || !ParseInt(fields[3], &month) || !ParseInt(fields[4], &day) ||
        !ParseInt(fields[5], &hour) || !ParseInt(fields[6], &minute) || !ParseReal(fields[7], &second) ||
        !ValidCalendar(year, month, day, hour, minute, second, &cal)) {
      return Status::Error(
          Where(reader, "expected 'AS name yyyy mm dd hh mm ss.ssssss n bias', found " + QuoteField(line)));
    }
    if (!ParseInt(fields[8], &count) || count < 1 || !ParseReal(fields[9], &bias)) {
      return Status::Error(
          Where(reader, "expected the number of values and the clock bias (s), found " + QuoteField(line)));
    }
    const GpsTime t = ToGpst(cal, scale);
    if (!any || std::fabs(t - last_epoch) >= kSameTimeS) ++epochs;
    any = true;
    last_epoch = t;
    read[*sat].emplace_back(t, bias);
  }
  if (!reader.error().empty()) return Status::Error(reader.error());

  for (auto& [sat, samples] : read) {
    auto& all = clocks_[sat];
    all.insert(all.end(), samples.begin(), samples.end());
    clock_interval_s_[sat] =
        SortUniqueAndInterval(&all, [](const std::pair<GpsTime, double>& s) { return s.first; });
  }
  num_clock_epochs_ += epochs;
  return Status::Ok();
}

bool PreciseOrbit::Position(SatId sat, GpsTime t, Eigen::Vector3d* pos_ecef_m) const {
  const auto it = orbits_.find(sat);
  if (it == orbits_.end() || it->second.empty()) return false;
  const std::vector<PreciseRecord>& v = it->second;
  const int n = static_cast<int>(v.size());
  // First sample after t.
  const int hi = static_cast<int>(
      std::upper_bound(v.begin(), v.end(), t, [](GpsTime a, const PreciseRecord& r) { return a < r.time; }) -
      v.begin());
  for (int i : {hi - 1, hi}) {
    if (i >= 0 && i < n && std::fabs(v[i].time - t) < kSameTimeS) {
      *pos_ecef_m = v[i].pos_ecef_m;
      return true;
    }
  }
  if (n < kLagrangeSamples) return false;
  const double interval = IntervalOf(orbit_interval_s_, sat);
  if (!(interval > 0.0)) return false;
  const double tolerance = 1e-3 * interval;
  int nearest;
  if (hi == 0) {
    if (v.front().time - t > interval + tolerance) return false;
    nearest = 0;
  } else if (hi == n) {
    if (t - v.back().time > interval + tolerance) return false;
    nearest = n - 1;
  } else {
    if (v[hi].time - v[hi - 1].time > 2.0 * interval + tolerance) return false;
    nearest = (t - v[hi - 1].time) <= (v[hi].time - t) ? hi - 1 : hi;
  }
  const int first = std::clamp(nearest - kLagrangeSamples / 2, 0, n - kLagrangeSamples);
  const int last = first + kLagrangeSamples - 1;
  if (v[last].time - v[first].time > 12.0 * interval + tolerance) return false;

  std::array<double, kLagrangeSamples> dt;
  for (int j = 0; j < kLagrangeSamples; ++j) dt[j] = v[first + j].time - t;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int j = 0; j < kLagrangeSamples; ++j) {
    double w = 1.0;
    for (int k = 0; k < kLagrangeSamples; ++k) {
      if (k != j) w *= -dt[k] / (dt[j] - dt[k]);
    }
    p += w * v[first + j].pos_ecef_m;
  }
  *pos_ecef_m = p;
  return true;
}

namespace {

// Linear interpolation between the neighbours of t in a time-sorted series.
template <typename Sample, typename TimeOf, typename ValueOf>
bool InterpolateClock(const std::vector<Sample>& v, GpsTime t, double interval, TimeOf time_of,
                      ValueOf value_of, double* out) {
  if (v.empty()) return false;
  const auto upper =
      std::upper_bound(v.begin(), v.end(), t, [&](GpsTime a, const Sample& s) { return a < time_of(s); });
  const int hi = static_cast<int>(upper - v.begin());
  const int n = static_cast<int>(v.size());
  double value = 0.0;
  for (int i : {hi - 1, hi}) {
    if (i >= 0 && i < n && std::fabs(time_of(v[i]) - t) < kSameTimeS) {
      if (!value_of(v[i], &value)) return false;
      *out = value;
      return true;
    }
  }
  if (hi == 0 || hi == n) return false;
  const Sample& a = v[hi - 1];
  const Sample& b = v[hi];
  const double gap = time_of(b) - time_of(a);
  if (gap > 2.0 * interval * (1.0 + 1e-6)) return false;
  double va = 0.0, vb = 0.0;
  if (!value_of(a, &va) || !value_of(b, &vb)) return false;
  *out = va + (vb - va) * ((t - time_of(a)) / gap);
  return true;
}

}  // namespace

bool PreciseOrbit::ClockBias(SatId sat, GpsTime t, double* clock_bias_s) const {
  const auto clk = clocks_.find(sat);
  if (clk != clocks_.end() && !clk->second.empty()) {
    return InterpolateClock(
        clk->second, t, IntervalOf(clock_interval_s_, sat),
        [](const std::pair<GpsTime, double>& s) { return s.first; },
        [](const std::pair<GpsTime, double>& s, double* value) {
          *value = s.second;
          return true;
        },
        clock_bias_s);
  }
  const auto orb = orbits_.find(sat);
  if (orb == orbits_.end()) return false;
  return InterpolateClock(
      orb->second, t, IntervalOf(orbit_interval_s_, sat), [](const PreciseRecord& r) { return r.time; },
      [](const PreciseRecord& r, double* value) {
        *value = r.clock_bias_s;
        return r.has_clock;
      },
      clock_bias_s);
}

std::vector<SatId> PreciseOrbit::Satellites() const {
  std::vector<SatId> sats;
  for (const auto& [sat, records] : orbits_) {
    if (!records.empty()) sats.push_back(sat);
  }
  for (const auto& [sat, samples] : clocks_) {
    if (!samples.empty() && orbits_.count(sat) == 0) sats.push_back(sat);
  }
  std::sort(sats.begin(), sats.end());
  return sats;
}

const std::vector<PreciseRecord>& PreciseOrbit::OrbitSamples(SatId sat) const {
  static const std::vector<PreciseRecord> kEmpty;
  const auto it = orbits_.find(sat);
  return it == orbits_.end() ? kEmpty : it->second;
}

const std::vector<std::pair<GpsTime, double>>& PreciseOrbit::ClockSamples(SatId sat) const {
  static const std::vector<std::pair<GpsTime, double>> kEmpty;
  const auto it = clocks_.find(sat);
  return it == clocks_.end() ? kEmpty : it->second;
}

}  // namespace skygraph
