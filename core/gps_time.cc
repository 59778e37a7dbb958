#include "core/gps_time.h"

#include <cmath>
#include <cstdio>

namespace skygraph {
namespace {

// 1980-01-06 is day 3657 after 1970-01-01.
constexpr int64_t kGpsEpochDays = 3657;

struct LeapEntry {
  int year, month, day;
  int gpst_minus_utc_s;
};
// Dates at which GPST - UTC became the given value (UTC midnight).
constexpr LeapEntry kLeapTable[] = {
    {2017, 1, 1, 18}, {2015, 7, 1, 17}, {2012, 7, 1, 16}, {2009, 1, 1, 15},
    {2006, 1, 1, 14}, {1999, 1, 1, 13}, {1997, 7, 1, 12}, {1996, 1, 1, 11},
    {1994, 7, 1, 10}, {1993, 7, 1, 9},  {1992, 7, 1, 8},  {1991, 1, 1, 7},
    {1990, 1, 1, 6},  {1988, 1, 1, 5},  {1985, 7, 1, 4},  {1983, 7, 1, 3},
    {1982, 7, 1, 2},  {1981, 7, 1, 1},
};

void CivilFromDays(int64_t z, int* year, int* month, int* day) {
  // H. Hinnant's civil_from_days.
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const int64_t doe = z - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t y = yoe + era * 400;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  const int64_t d = doy - (153 * mp + 2) / 5 + 1;
  const int64_t m = mp + (mp < 10 ? 3 : -9);
  *year = static_cast<int>(y + (m <= 2));
  *month = static_cast<int>(m);
  *day = static_cast<int>(d);
}

}  // namespace

int64_t DaysFromCivil(int year, int month, int day) {
  year -= month <= 2;
  const int64_t era = (year >= 0 ? year : year - 399) / 400;
  const int64_t yoe = year - era * 400;
  const int64_t doy = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

int DayOfYear(const CalendarTime& cal) {
  return static_cast<int>(DaysFromCivil(cal.year, cal.month, cal.day) -
                          DaysFromCivil(cal.year, 1, 1)) + 1;
}

bool IsValidCalendar(const CalendarTime& c) {
  if (c.year < 1980 || c.year > 2200 || c.month < 1 || c.month > 12 || c.day < 1) return false;
  static constexpr int kDaysInMonth[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (c.year % 4 == 0 && c.year % 100 != 0) || c.year % 400 == 0;
  const int days = (c.month == 2 && !leap) ? 28 : kDaysInMonth[c.month - 1];
  return c.day <= days && c.hour >= 0 && c.hour <= 23 && c.minute >= 0 && c.minute <= 59 && c.second >= 0.0 &&
         c.second < 61.0;
}

bool GpsTimeFromWeekTow(double week, double tow_s, GpsTime* t) {
  if (!(week >= 0.0 && week <= kMaxGpsWeek && week == std::floor(week))) return false;
  if (!(tow_s >= 0.0 && tow_s <= kSecondsPerWeek)) return false;
  *t = GpsTime(static_cast<int>(week), tow_s);
  return true;
}

GpsTime::GpsTime(int week, double tow_s) : week_(week), tow_s_(tow_s) {
  if (tow_s_ >= kSecondsPerWeek || tow_s_ < 0.0) {
    const double weeks = std::floor(tow_s_ / kSecondsPerWeek);
    week_ += static_cast<int>(weeks);
    tow_s_ -= weeks * kSecondsPerWeek;
    if (tow_s_ >= kSecondsPerWeek) {  // rounding at the boundary
      tow_s_ -= kSecondsPerWeek;
      ++week_;
    }
  }
}

GpsTime GpsTime::FromCalendar(const CalendarTime& cal) {
  const int64_t days = DaysFromCivil(cal.year, cal.month, cal.day) - kGpsEpochDays;
  const int64_t week = days >= 0 ? days / 7 : (days - 6) / 7;
  const int64_t dow = days - week * 7;
  const double tow = dow * kSecondsPerDay + cal.hour * 3600.0 + cal.minute * 60.0 + cal.second;
  return GpsTime(static_cast<int>(week), tow);
}

CalendarTime GpsTime::ToCalendar() const {
  const double day_floor = std::floor(tow_s_ / kSecondsPerDay);
  const int64_t days = kGpsEpochDays + static_cast<int64_t>(week_) * 7 + static_cast<int64_t>(day_floor);
  CalendarTime cal;
  CivilFromDays(days, &cal.year, &cal.month, &cal.day);
  double sod = tow_s_ - day_floor * kSecondsPerDay;
  cal.hour = static_cast<int>(sod / 3600.0);
  sod -= cal.hour * 3600.0;
  cal.minute = static_cast<int>(sod / 60.0);
  cal.second = sod - cal.minute * 60.0;
  return cal;
}

int LeapSecondsAtUtc(const CalendarTime& utc) {
  const int64_t d = DaysFromCivil(utc.year, utc.month, utc.day);
  for (const LeapEntry& e : kLeapTable) {
    if (d >= DaysFromCivil(e.year, e.month, e.day)) return e.gpst_minus_utc_s;
  }
  return 0;
}

int LeapSecondsAtUnixUtc(int64_t unix_s) {
  const int64_t days = unix_s >= 0 ? unix_s / 86400 : (unix_s - 86399) / 86400;
  CalendarTime utc;
  CivilFromDays(days, &utc.year, &utc.month, &utc.day);
  return LeapSecondsAtUtc(utc);
}

GpsTime GpsTime::FromUnixUtc(int64_t unix_s, int64_t nsec, int gpst_minus_utc_s) {
  // Whole seconds are split into weeks in integers, so that the fraction keeps
  // its nanoseconds in tow.
  int64_t gps_s = unix_s - kUnixSecondsAtGpsEpoch + gpst_minus_utc_s + nsec / 1000000000;
  int64_t ns = nsec % 1000000000;
  if (ns < 0) {
    ns += 1000000000;
    --gps_s;
  }
  const int64_t week = gps_s >= 0 ? gps_s / 604800 : (gps_s - 604799) / 604800;
  const int64_t sow = gps_s - week * 604800;
  return GpsTime(static_cast<int>(week), static_cast<double>(sow) + static_cast<double>(ns) * 1e-9);
}

GpsTime GpsTime::FromUtc(const CalendarTime& utc) {
  return FromCalendar(utc) + static_cast<double>(LeapSecondsAtUtc(utc));
}

CalendarTime GpsTime::ToUtc() const {
  // The leap count is looked up at the approximate UTC date, then refined.
  CalendarTime approx = (*this - 18.0).ToCalendar();
  int leap = LeapSecondsAtUtc(approx);
  CalendarTime utc = (*this - static_cast<double>(leap)).ToCalendar();
  const int leap2 = LeapSecondsAtUtc(utc);
  if (leap2 != leap) utc = (*this - static_cast<double>(leap2)).ToCalendar();
  return utc;
}

GpsTime GpsTime::FromBdt(int bdt_week, double bdt_sow_s) {
  return GpsTime(bdt_week + kBdtWeekOffset, bdt_sow_s + kBdtSecondsOffset);
}

void GpsTime::ToBdt(int* bdt_week, double* bdt_sow_s) const {
  const GpsTime t = *this - kBdtSecondsOffset;
  *bdt_week = t.week_ - kBdtWeekOffset;
  *bdt_sow_s = t.tow_s_;
}

GpsTime GpsTime::FromGst(int gst_week, double gst_sow_s) {
  return GpsTime(gst_week + kGstWeekOffset, gst_sow_s);
}

void GpsTime::ToGst(int* gst_week, double* gst_sow_s) const {
  *gst_week = week_ - kGstWeekOffset;
  *gst_sow_s = tow_s_;
}

GpsTime GpsTime::FromGlonass(const CalendarTime& glot) {
  CalendarTime utc_day = glot;
  // GLONASS time = UTC + 3 h: shift back first, then apply the leap seconds.
  const GpsTime as_utc_scale = FromCalendar(glot) - 3.0 * 3600.0;
  utc_day = as_utc_scale.ToCalendar();
  return as_utc_scale + static_cast<double>(LeapSecondsAtUtc(utc_day));
}

CalendarTime GpsTime::ToGlonass() const {
  const CalendarTime utc = ToUtc();
  return (FromCalendar(utc) + 3.0 * 3600.0).ToCalendar();
}

std::string GpsTime::ToString(int decimals) const {
  CalendarTime c = ToCalendar();
  // Round the seconds for display without printing 60.000.
  const double scale = std::pow(10.0, decimals);
  const double rounded = std::round(c.second * scale) / scale;
  if (rounded >= 60.0) {
    c = (*this + (60.0 - c.second)).ToCalendar();
    c.second = 0.0;
  } else {
    c.second = rounded;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02d %02d:%02d:%0*.*f GPST", c.year, c.month, c.day,
                c.hour, c.minute, decimals > 0 ? decimals + 3 : 2, decimals, c.second);
  return buf;
}

}  // namespace skygraph
