#include "apps/track_text.h"

#include <cmath>
#include <cstdio>

#include "core/constants.h"

namespace skygraph {

CalendarTime UtcRounded(const GpsTime& t, int decimals) {
  const double scale = std::pow(10.0, decimals);
  const GpsTime rounded(t.week(), std::round(t.tow_s() * scale) / scale);
  CalendarTime utc = rounded.ToUtc();
  utc.second = std::round(utc.second * scale) / scale;  // the exact multiple again
  return utc;
}

std::string IsoUtc(const GpsTime& t) {
  const CalendarTime u = UtcRounded(t, 3);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%04d-%02d-%02dT%02d:%02d:%06.3fZ", u.year, u.month, u.day, u.hour, u.minute,
                u.second);
  return buf;
}

LatLonDeg ToLatLonDeg(const Eigen::Vector3d& p_ecef_m) {
  const Llh llh = EcefToLlh(p_ecef_m);
  return {llh.lat_rad * kRadToDeg, llh.lon_rad * kRadToDeg, llh.height_m};
}

std::string XmlEscape(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace skygraph
