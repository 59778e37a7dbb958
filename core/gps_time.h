// Absolute time as a type: GPS week and seconds of week (GPST). A double
// seconds-of-week keeps ~1e-10 s resolution, so nothing is lost over a day or
// a week; differences are taken week and seconds apart.
//
// Time systems (docs/conventions.md):
//   GPST  continuous, epoch 1980-01-06 00:00:00 UTC.
//   UTC   GPST - leap seconds (18 s since 2017-01-01).
//   BDT   GPST - 14 s; BDT week = GPS week - 1356 (epoch 2006-01-01 00:00:00 UTC).
//   GST   aligned with GPST; GST week = GPS week - 1024 (epoch 1999-08-22).
//   GLONASST  UTC + 3 h (Moscow), follows UTC leap seconds.
#pragma once

#include <cstdint>
#include <string>

namespace skygraph {

inline constexpr double kSecondsPerWeek = 604800.0;
inline constexpr double kSecondsPerDay = 86400.0;
inline constexpr int kBdtWeekOffset = 1356;
inline constexpr double kBdtSecondsOffset = 14.0;
inline constexpr int kGstWeekOffset = 1024;

struct CalendarTime {
  int year = 1980;
  int month = 1;
  int day = 6;
  int hour = 0;
  int minute = 0;
  double second = 0.0;
};

class GpsTime {
 public:
  GpsTime() = default;  // week 0, 0 s: the GPS epoch
  GpsTime(int week, double tow_s);

  // Calendar date and time read in the GPS time scale (as RINEX files with
  // TIME SYSTEM GPS write them).
  static GpsTime FromCalendar(const CalendarTime& cal);
  CalendarTime ToCalendar() const;

  // Calendar date and time in UTC <-> GPST (leap seconds applied).
  static GpsTime FromUtc(const CalendarTime& utc);
  CalendarTime ToUtc() const;
  // UTC as seconds and nanoseconds since 1970-01-01 00:00:00 UTC without
  // leap seconds (POSIX/ROS time stamps) -> GPST, with the given
  // GPST - UTC offset in seconds (from a navigation header or
  // LeapSecondsAtUnixUtc). Exact to the resolution of tow.
  static GpsTime FromUnixUtc(int64_t unix_s, int64_t nsec, int gpst_minus_utc_s);
  // BeiDou time (week, seconds of week) <-> GPST.
  static GpsTime FromBdt(int bdt_week, double bdt_sow_s);
  void ToBdt(int* bdt_week, double* bdt_sow_s) const;
  // Galileo system time (week, seconds of week) <-> GPST.
  static GpsTime FromGst(int gst_week, double gst_sow_s);
  void ToGst(int* gst_week, double* gst_sow_s) const;
  // GLONASS time (calendar, UTC + 3 h) <-> GPST.
  static GpsTime FromGlonass(const CalendarTime& glot);
  CalendarTime ToGlonass() const;

  int week() const { return week_; }
  double tow_s() const { return tow_s_; }
  // Seconds since the GPS epoch (loses sub-microsecond precision; for display).
  double SecondsSinceEpoch() const { return week_ * kSecondsPerWeek + tow_s_; }

  GpsTime operator+(double dt_s) const { return GpsTime(week_, tow_s_ + dt_s); }
  GpsTime operator-(double dt_s) const { return GpsTime(week_, tow_s_ - dt_s); }
  GpsTime& operator+=(double dt_s) { return *this = *this + dt_s; }
  // Difference in seconds, exact to the resolution of tow.
  double operator-(const GpsTime& other) const {
    return (week_ - other.week_) * kSecondsPerWeek + (tow_s_ - other.tow_s_);
  }
  bool operator<(const GpsTime& o) const { return (*this - o) < 0.0; }
  bool operator>(const GpsTime& o) const { return (*this - o) > 0.0; }
  bool operator<=(const GpsTime& o) const { return (*this - o) <= 0.0; }
  bool operator>=(const GpsTime& o) const { return (*this - o) >= 0.0; }
  bool operator==(const GpsTime& o) const { return week_ == o.week_ && tow_s_ == o.tow_s_; }

  // "2019-04-28 12:44:33.997 GPST"
  std::string ToString(int decimals = 3) const;

 private:
  int week_ = 0;
  double tow_s_ = 0.0;  // in [0, 604800)
};

// Time fields as a file gives them. Readers check them with these before
// converting (GpsTime's arithmetic assumes sane values) and refuse others
// with a "file:line" message.
// A calendar time readers accept: year 1980-2200, a real date, hour 0-23,
// minute 0-59, 0 <= second < 61 (a leap second).
bool IsValidCalendar(const CalendarTime& cal);
// GPS week and seconds of week of a text table (CSV, RTKLIB .pos): *t and
// true when week is a whole number in [0, kMaxGpsWeek] (up to 2200-12-31)
// and 0 <= tow_s <= 604800; false for anything else (non-finite, fractional,
// negative, out of range).
inline constexpr int kMaxGpsWeek = 11530;
bool GpsTimeFromWeekTow(double week, double tow_s, GpsTime* t);

// GPST - UTC in seconds at a given UTC calendar time (table of IERS leap
// seconds, 1981 to 2017; constant afterwards).
int LeapSecondsAtUtc(const CalendarTime& utc);
// The same for a POSIX time (seconds since 1970-01-01 UTC).
int LeapSecondsAtUnixUtc(int64_t unix_s);
// POSIX seconds of the GPS epoch 1980-01-06 00:00:00 UTC.
inline constexpr int64_t kUnixSecondsAtGpsEpoch = 315964800;
// Days since 1970-01-01 of a proleptic Gregorian date.
int64_t DaysFromCivil(int year, int month, int day);
// Day of year (1..366) of a calendar date.
int DayOfYear(const CalendarTime& cal);

}  // namespace skygraph
