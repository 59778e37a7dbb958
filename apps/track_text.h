// Shared pieces of the track formats (nmea_output.cc, kml_output.cc,
// gpx_output.cc): UTC from GPST with the leap seconds (core/gps_time.h),
// rounded to the format's resolution so that a second never reads 60.
#pragma once

#include <string>

#include <Eigen/Core>

#include "core/geodesy.h"
#include "core/gps_time.h"

namespace skygraph {

// UTC calendar time of t rounded to `decimals` decimals of the second.
CalendarTime UtcRounded(const GpsTime& t, int decimals);
// "2021-05-17T02:30:04.000Z" (ISO 8601, UTC, milliseconds).
std::string IsoUtc(const GpsTime& t);
// Latitude, longitude in degrees and ellipsoidal height of an ECEF point.
struct LatLonDeg {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_m = 0.0;
};
LatLonDeg ToLatLonDeg(const Eigen::Vector3d& p_ecef_m);
// XML text with & < > " escaped.
std::string XmlEscape(const std::string& text);

}  // namespace skygraph
