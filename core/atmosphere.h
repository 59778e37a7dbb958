// Atmosphere models of single-point positioning: the broadcast Klobuchar
// ionosphere (GPS IS-GPS-200 20.3.3.5.2.5, BeiDou BDS-SIS-ICD 5.2.4.7) and
// the Saastamoinen troposphere with a standard atmosphere.
#pragma once

#include "core/ephemeris.h"
#include "core/geodesy.h"
#include "core/gps_time.h"

namespace skygraph {

// GPS Klobuchar L1 ionospheric delay in metres at the receiver (geodetic)
// for a satellite at azel, at GPST t. Returns 0 for coefficients not valid.
double KlobucharGpsDelayL1(const KlobucharCoefficients& coeffs, GpsTime t, const Llh& receiver,
                           const AzEl& azel);
// BeiDou Klobuchar B1I delay in metres (BDS-SIS-ICD: geographic latitude
// of the ionospheric pierce point at 375 km, local-time peak at 14 h).
double KlobucharBdsDelayB1I(const KlobucharCoefficients& coeffs, GpsTime t, const Llh& receiver,
                            const AzEl& azel);

struct TroposphereOptions {
  double relative_humidity = 0.7;    // standard atmosphere, as RTKLIB
  double sea_level_temperature_c = 15.0;
  double sea_level_pressure_hpa = 1013.25;
};
// Mean-sea-level weather of the UNB3m climatology (Leandro, Santos and
// Langley 2006: the pressure and temperature of RTCA MOPS DO-229, UNB3m's
// relative humidity) for a latitude and a day of year: each value is
// avg(|lat|) - amp(|lat|) cos(2 pi (doy - d_min) / 365.25), d_min 28 in the
// north and 211 in the south, linear in |lat| between the rows at 15, 30,
// 45, 60 and 75 degrees and constant beyond them. As TroposphereOptions,
// for SaastamoinenDelay to bring to the receiver's height.
TroposphereOptions Unb3mSeaLevelWeather(double lat_rad, double day_of_year);
// Saastamoinen slant delay in metres, standard atmosphere at the receiver
// height; 0 below the horizon or for heights outside [-100 m, 10 km].
double SaastamoinenDelay(const Llh& receiver, double elevation_rad, const TroposphereOptions& options = {});

}  // namespace skygraph
