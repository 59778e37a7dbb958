#include "core/gps_time.h"

#include <cmath>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace skygraph {
namespace {

TEST(GpsTime, EpochIsWeekZero) {
  const GpsTime t = GpsTime::FromCalendar({1980, 1, 6, 0, 0, 0.0});
  EXPECT_EQ(t.week(), 0);
  EXPECT_DOUBLE_EQ(t.tow_s(), 0.0);
}

TEST(GpsTime, KnownDateMatchesRtklibHeader) {
  // RTKLIB's header of the UrbanNav log: "2019/04/28 12:44:34.0 GPST (week2051 45874.0s)".
  const GpsTime t = GpsTime::FromCalendar({2019, 4, 28, 12, 44, 34.0});
  EXPECT_EQ(t.week(), 2051);
  EXPECT_DOUBLE_EQ(t.tow_s(), 45874.0);
  const CalendarTime c = t.ToCalendar();
  EXPECT_EQ(c.year, 2019);
  EXPECT_EQ(c.month, 4);
  EXPECT_EQ(c.day, 28);
  EXPECT_EQ(c.hour, 12);
  EXPECT_EQ(c.minute, 44);
  EXPECT_NEAR(c.second, 34.0, 1e-9);
}

TEST(GpsTime, WeekRolloverAndPrecision) {
  const GpsTime t(2051, 604799.999999);
  const GpsTime u = t + 2e-6;
  EXPECT_EQ(u.week(), 2052);
  EXPECT_NEAR(u.tow_s(), 1e-6, 1e-9);
  EXPECT_NEAR(u - t, 2e-6, 1e-9);
  // One day of 1 Hz steps accumulates no drift.
  GpsTime s(2051, 0.0);
  for (int i = 0; i < 86400; ++i) s += 1.0;
  EXPECT_DOUBLE_EQ(s.tow_s(), 86400.0);
  EXPECT_LT(GpsTime(2051, 10.0), GpsTime(2051, 10.5));
  EXPECT_LT(GpsTime(2050, 604799.0), GpsTime(2051, 0.0));
}

TEST(GpsTime, LeapSeconds) {
  EXPECT_EQ(LeapSecondsAtUtc({2016, 12, 31, 23, 59, 59.0}), 17);
  EXPECT_EQ(LeapSecondsAtUtc({2017, 1, 1, 0, 0, 0.0}), 18);
  EXPECT_EQ(LeapSecondsAtUtc({2005, 4, 2, 0, 0, 0.0}), 13);
  EXPECT_EQ(LeapSecondsAtUtc({1980, 1, 6, 0, 0, 0.0}), 0);
  // UTC 12:44:16 on 2019-04-28 is GPST 12:44:34.
  const GpsTime t = GpsTime::FromUtc({2019, 4, 28, 12, 44, 16.0});
  EXPECT_EQ(t.week(), 2051);
  EXPECT_DOUBLE_EQ(t.tow_s(), 45874.0);
  const CalendarTime utc = t.ToUtc();
  EXPECT_EQ(utc.hour, 12);
  EXPECT_EQ(utc.minute, 44);
  EXPECT_NEAR(utc.second, 16.0, 1e-9);
}

TEST(GpsTime, LeapSecondsAtUnixUtcAgainstIersDates) {
  // Each IERS step at its POSIX second (UTC midnight), and the second before.
  struct Step {
    int64_t unix_s;
    int before, after;
  };
  const Step steps[] = {
      {362793600, 0, 1},     // 1981-07-01
      {915148800, 12, 13},   // 1999-01-01
      {1136073600, 13, 14},  // 2006-01-01
      {1230768000, 14, 15},  // 2009-01-01
      {1341100800, 15, 16},  // 2012-07-01
      {1435708800, 16, 17},  // 2015-07-01
      {1483228800, 17, 18},  // 2017-01-01
  };
  for (const Step& s : steps) {
    EXPECT_EQ(LeapSecondsAtUnixUtc(s.unix_s - 1), s.before) << s.unix_s;
    EXPECT_EQ(LeapSecondsAtUnixUtc(s.unix_s), s.after) << s.unix_s;
  }
  EXPECT_EQ(LeapSecondsAtUnixUtc(kUnixSecondsAtGpsEpoch), 0);
  EXPECT_EQ(LeapSecondsAtUnixUtc(1556455456), 18);  // 2019-04-28
  // Its agreement with the calendar form over a span of days.
  for (int64_t t = 1420070400; t < 1500000000; t += 86400 * 7 + 3601) {
    const int64_t days = t / 86400;
    const GpsTime as_gpst = GpsTime::FromUnixUtc(days * 86400, 0, 0);
    EXPECT_EQ(LeapSecondsAtUnixUtc(t), LeapSecondsAtUtc(as_gpst.ToCalendar())) << t;
  }
}

TEST(GpsTime, FromUnixUtc) {
  // 2019-04-28 12:44:16 UTC = 12:44:34 GPST = week 2051, 45874 s (RTKLIB's header of the UrbanNav log).
  const GpsTime t = GpsTime::FromUnixUtc(1556455456, 0, 18);
  EXPECT_EQ(t.week(), 2051);
  EXPECT_DOUBLE_EQ(t.tow_s(), 45874.0);
  EXPECT_TRUE(t == GpsTime::FromUtc({2019, 4, 28, 12, 44, 16.0}));
  // Nanoseconds survive in tow; an offset of 17 moves the time by a second.
  const GpsTime f = GpsTime::FromUnixUtc(1556455455, 997000001, 18);
  EXPECT_EQ(f.week(), 2051);
  EXPECT_NEAR(f.tow_s(), 45873.997000001, 2e-10);
  EXPECT_NEAR(GpsTime::FromUnixUtc(1556455456, 0, 17) - t, -1.0, 1e-12);
  // nsec outside [0, 1e9) is carried into the seconds.
  EXPECT_NEAR(GpsTime::FromUnixUtc(1556455457, -250000000, 18) - t, 0.75, 1e-9);
  EXPECT_NEAR(GpsTime::FromUnixUtc(1556455455, 1250000000, 18) - t, 0.25, 1e-9);
  // The GPS epoch, and a week boundary: Saturday 23:59:42 UTC + 18 s = week start.
  const GpsTime e = GpsTime::FromUnixUtc(kUnixSecondsAtGpsEpoch, 0, 0);
  EXPECT_EQ(e.week(), 0);
  EXPECT_DOUBLE_EQ(e.tow_s(), 0.0);
  const GpsTime w = GpsTime::FromUnixUtc(kUnixSecondsAtGpsEpoch + 2051LL * 604800 - 18, 0, 18);
  EXPECT_EQ(w.week(), 2051);
  EXPECT_DOUBLE_EQ(w.tow_s(), 0.0);
}

TEST(GpsTime, BeidouTime) {
  // BDT epoch: 2006-01-01 00:00:00 UTC = GPS week 1356, 14 s.
  const GpsTime t = GpsTime::FromBdt(0, 0.0);
  EXPECT_EQ(t.week(), 1356);
  EXPECT_DOUBLE_EQ(t.tow_s(), 14.0);
  EXPECT_EQ(GpsTime::FromUtc({2006, 1, 1, 0, 0, 0.0}).week(), 1356);
  EXPECT_DOUBLE_EQ(GpsTime::FromUtc({2006, 1, 1, 0, 0, 0.0}).tow_s(), 14.0);
  int week = 0;
  double sow = 0.0;
  GpsTime(2051, 10.0).ToBdt(&week, &sow);  // crosses back into the previous BDT week
  EXPECT_EQ(week, 2051 - 1356 - 1);
  EXPECT_DOUBLE_EQ(sow, 604796.0);
}

TEST(GpsTime, GalileoAndGlonassTime) {
  const GpsTime gst0 = GpsTime::FromGst(0, 0.0);
  const CalendarTime c = gst0.ToCalendar();
  EXPECT_EQ(c.year, 1999);
  EXPECT_EQ(c.month, 8);
  EXPECT_EQ(c.day, 22);
  EXPECT_EQ(gst0.week(), 1024);
  // GLONASS time is UTC + 3 h.
  const GpsTime t = GpsTime::FromGlonass({2019, 4, 28, 15, 44, 16.0});
  EXPECT_EQ(t.week(), 2051);
  EXPECT_NEAR(t.tow_s(), 45874.0, 1e-9);
  const CalendarTime g = t.ToGlonass();
  EXPECT_EQ(g.hour, 15);
  EXPECT_EQ(g.minute, 44);
  EXPECT_NEAR(g.second, 16.0, 1e-9);
}

TEST(GpsTime, DayOfYearAndString) {
  EXPECT_EQ(DayOfYear({2020, 6, 25, 0, 0, 0.0}), 177);  // ESBC00DNK_R_20201770000
  EXPECT_EQ(DayOfYear({2019, 4, 28, 0, 0, 0.0}), 118);  // hksc1180.19n
  EXPECT_EQ(GpsTime(2051, 45874.0).ToString(1), "2019-04-28 12:44:34.0 GPST");
  EXPECT_EQ(GpsTime(2051, 45873.99999).ToString(3), "2019-04-28 12:44:34.000 GPST");
}


// The checks readers make on time fields before converting (issue 13: a fuzzed
// tow of 1e18 overflowed the int week inside GpsTime).
TEST(GpsTime, FromWeekTowAcceptsOnlyWholeWeeksAndSecondsOfWeek) {
  GpsTime t;
  ASSERT_TRUE(GpsTimeFromWeekTow(2051, 46701.5, &t));
  EXPECT_EQ(t.week(), 2051);
  EXPECT_DOUBLE_EQ(t.tow_s(), 46701.5);
  ASSERT_TRUE(GpsTimeFromWeekTow(2051, 604800.0, &t));  // the end of the week is the next week's start
  EXPECT_EQ(t.week(), 2052);
  EXPECT_DOUBLE_EQ(t.tow_s(), 0.0);
  EXPECT_TRUE(GpsTimeFromWeekTow(0, 0.0, &t));
  EXPECT_TRUE(GpsTimeFromWeekTow(kMaxGpsWeek, 0.0, &t));
  t = GpsTime(7, 7.0);
  for (const auto& [week, tow] : std::vector<std::pair<double, double>>{
           {2051.5, 0.0}, {-1.0, 0.0}, {kMaxGpsWeek + 1.0, 0.0}, {1e18, 0.0}, {2051, -0.001}, {2051, 604800.001},
           {2051, 1e18}, {std::nan(""), 0.0}, {2051, std::nan("")}, {2051, HUGE_VAL}}) {
    EXPECT_FALSE(GpsTimeFromWeekTow(week, tow, &t)) << week << " " << tow;
  }
  EXPECT_EQ(t.week(), 7);  // untouched on refusal
}

TEST(GpsTime, ValidCalendar) {
  CalendarTime c;
  c.year = 2020;
  c.month = 2;
  c.day = 29;
  c.hour = 23;
  c.minute = 59;
  c.second = 60.5;  // a leap second
  EXPECT_TRUE(IsValidCalendar(c));
  c.year = 2019;
  EXPECT_FALSE(IsValidCalendar(c));  // not a leap year
  c.day = 28;
  EXPECT_TRUE(IsValidCalendar(c));
  for (auto broken : {+[](CalendarTime* x) { x->year = 1979; }, +[](CalendarTime* x) { x->year = 2201; },
                      +[](CalendarTime* x) { x->month = 13; }, +[](CalendarTime* x) { x->day = 0; },
                      +[](CalendarTime* x) { x->hour = 24; }, +[](CalendarTime* x) { x->minute = -1; },
                      +[](CalendarTime* x) { x->second = 61.0; }, +[](CalendarTime* x) { x->second = std::nan(""); },
                      +[](CalendarTime* x) { x->month = 1000000000; }}) {
    CalendarTime b = c;
    broken(&b);
    EXPECT_FALSE(IsValidCalendar(b));
  }
}

}  // namespace
}  // namespace skygraph
