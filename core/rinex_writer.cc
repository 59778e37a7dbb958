#include "core/rinex_writer.h"

#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstring>

#include "core/sat_id.h"

namespace skygraph {
namespace {

// A header line: 60 columns of content, the label in columns 61-80.
std::string HeaderLine(std::string content, const char* label) {
  content.resize(60, ' ');
  return content + label + "\n";
}

std::string Fmt(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Fmt(const char* format, ...) {
  char buffer[256];
  va_list args;
  va_start(args, format);
  std::vsnprintf(buffer, sizeof(buffer), format, args);
  va_end(args);
  return buffer;
}

std::string Pad(const std::string& s, size_t width) {
  std::string out = s.substr(0, width);
  out.resize(width, ' ');
  return out;
}

// Calendar time rounded to 0.1 microsecond, so that 59.99999999 s is
// written as the next minute rather than as "60.0000000".
CalendarTime RoundedCalendar(GpsTime t) {
  const double tow = std::round(t.tow_s() * 1e7) / 1e7;
  return GpsTime(t.week(), tow).ToCalendar();
}

// RINEX signal strength indicator (RINEX 3.04 section 5.7): 1..9 from C/N0.
char SsiOf(double cn0_dbhz) {
  if (!HasValue(cn0_dbhz)) return ' ';
  const int ssi = static_cast<int>(std::floor(cn0_dbhz / 6.0));
  return static_cast<char>('0' + std::min(9, std::max(1, ssi)));
}

std::string ObsField(double value, char lli, char ssi) {
  if (!HasValue(value) || std::fabs(value) >= 1e10) return std::string(16, ' ');
  std::string s = Fmt("%14.3f", value);
  s += lli;
  s += ssi;
  return s;
}

}  // namespace

std::string RinexObsWriterOptions::Validate() const {
  bool any = false;
  for (int s = 0; s < kNumSystems; ++s) {
    if (signal[s].empty()) continue;
    any = true;
    if (signal[s].size() != 2) return "rinex obs writer: signal of system " + std::string(1, SystemLetter(static_cast<GnssSystem>(s))) + " must be two characters (e.g. 1C), is '" + signal[s] + "'";
  }
  if (!any) return "rinex obs writer: no system has a signal";
  for (int s = 0; s < kNumSystems; ++s) {
    const std::string& second = second_signal[s];
    if (second.empty()) continue;
    const std::string letter(1, SystemLetter(static_cast<GnssSystem>(s)));
    if (signal[s].empty()) return "rinex obs writer: system " + letter + " has a second signal but no first";
    if (second.size() != 2 || second[0] == signal[s][0]) {
      return "rinex obs writer: second signal of system " + letter + " must be two characters on another band, is '" +
             second + "'";
    }
  }
  if (!(interval_s >= 0.0)) return "rinex obs writer: interval_s must be >= 0";
  return "";
}

Result<std::unique_ptr<RinexObsWriter>> RinexObsWriter::Open(const std::string& path,
                                                             const RinexObsWriterOptions& options,
                                                             GpsTime first_epoch) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return Result<std::unique_ptr<RinexObsWriter>>::Error(path + ": " + invalid);
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    return Result<std::unique_ptr<RinexObsWriter>>::Error(path + ": cannot write: " + std::strerror(errno));
  }
  std::unique_ptr<RinexObsWriter> w(new RinexObsWriter());
  w->file_ = f;
  w->path_ = path;
  w->options_ = options;
  int num_systems = 0;
  char only = 'M';
  for (int s = 0; s < kNumSystems; ++s) {
    if (!options.signal[s].empty()) {
      ++num_systems;
      only = SystemLetter(static_cast<GnssSystem>(s));
    }
  }
  const char file_system = num_systems == 1 ? only : 'M';
  std::string h;
  h += HeaderLine(Fmt("%9.2f%11s%-20s%c%19s", 3.04, "", "OBSERVATION DATA", file_system, ""),
                  "RINEX VERSION / TYPE");
  h += HeaderLine(Pad(options.program, 20) + Pad(options.run_by, 20) + Pad(options.date, 20), "PGM / RUN BY / DATE");
  for (const std::string& c : options.comments) h += HeaderLine(Pad(c, 60), "COMMENT");
  h += HeaderLine(Pad(options.marker_name, 60), "MARKER NAME");
  h += HeaderLine(Pad("NON_GEODETIC", 20), "MARKER TYPE");
  h += HeaderLine(Pad("skygraph", 20) + Pad("skygraph", 40), "OBSERVER / AGENCY");
  h += HeaderLine(Pad("0", 20) + Pad(options.receiver_type, 20) + Pad("0", 20), "REC # / TYPE / VERS");
  h += HeaderLine(Pad("0", 20) + Pad(options.antenna_type, 20), "ANT # / TYPE");
  const Eigen::Vector3d& p = options.approx_position_ecef_m;
  h += HeaderLine(Fmt("%14.4f%14.4f%14.4f", p.x(), p.y(), p.z()), "APPROX POSITION XYZ");
  const Eigen::Vector3d& d = options.antenna_delta_hen_m;
  h += HeaderLine(Fmt("%14.4f%14.4f%14.4f", d.x(), d.y(), d.z()), "ANTENNA: DELTA H/E/N");
  for (int s = 0; s < kNumSystems; ++s) {
    const std::string& sig = options.signal[s];
    if (sig.empty()) continue;
    const char letter = SystemLetter(static_cast<GnssSystem>(s));
    const std::string& sig2 = options.second_signal[s];
    std::string types =
        Fmt("%c  %3d C%s L%s D%s S%s", letter, sig2.empty() ? 4 : 6, sig.c_str(), sig.c_str(), sig.c_str(), sig.c_str());
    if (!sig2.empty()) types += Fmt(" C%s S%s", sig2.c_str(), sig2.c_str());
    h += HeaderLine(types, "SYS / # / OBS TYPES");
  }
  h += HeaderLine(Pad("DBHZ", 60), "SIGNAL STRENGTH UNIT");
  if (options.interval_s > 0.0) h += HeaderLine(Fmt("%10.3f", options.interval_s), "INTERVAL");
  const CalendarTime c = RoundedCalendar(first_epoch);
  h += HeaderLine(Fmt("%6d%6d%6d%6d%6d%13.7f%5s%3s", c.year, c.month, c.day, c.hour, c.minute, c.second, "", "GPS"),
                  "TIME OF FIRST OBS");
  for (int s = 0; s < kNumSystems; ++s) {
    const std::string& sig = options.signal[s];
    if (sig.empty()) continue;
    h += HeaderLine(Fmt("%c L%s %8.5f", SystemLetter(static_cast<GnssSystem>(s)), sig.c_str(), 0.0),
                    "SYS / PHASE SHIFT");
  }
  h += HeaderLine("", "END OF HEADER");
  std::fputs(h.c_str(), f);
  return w;
}

RinexObsWriter::~RinexObsWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void RinexObsWriter::Write(const ObsEpoch& epoch) {
  std::vector<const SatObservation*> sats;
  for (const SatObservation& s : epoch.sats) {
    if (!options_.signal[static_cast<int>(s.sat.system())].empty()) sats.push_back(&s);
  }
  const CalendarTime c = RoundedCalendar(epoch.time);
  std::string line = Fmt("> %4d %02d %02d %02d %02d%11.7f  %d%3d", c.year, c.month, c.day, c.hour, c.minute,
                         c.second, 0, static_cast<int>(sats.size()));
  if (epoch.receiver_clock_offset_s != 0.0) line += Fmt("%6s%15.12f", "", epoch.receiver_clock_offset_s);
  line += "\n";
  for (const SatObservation* s : sats) {
    line += s->sat.ToString();
    const char ssi = SsiOf(s->cn0_dbhz);
    line += ObsField(s->pseudorange_m, ' ', ssi);
    line += ObsField(s->carrier_cycles, s->lli > 0 ? static_cast<char>('0' + (s->lli % 10)) : ' ', ssi);
    line += ObsField(s->doppler_hz, ' ', ' ');
    line += ObsField(s->cn0_dbhz, ' ', ' ');
    if (!options_.second_signal[static_cast<int>(s->sat.system())].empty()) {
      line += ObsField(s->pseudorange2_m, ' ', SsiOf(s->cn0_2_dbhz));
      line += ObsField(s->cn0_2_dbhz, ' ', ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    line += "\n";
  }
  std::fputs(line.c_str(), file_);
}

Status RinexObsWriter::Close() {
  const bool bad = std::ferror(file_) != 0;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  return bad || rc != 0 ? Status::Error(path_ + ": write error") : Status::Ok();
}

std::string FormatNavReal(double value) {
  if (value == 0.0 || !std::isfinite(value)) return " 0.000000000000E+00";
  std::string s = Fmt("%19.12E", value);
  if (s.size() > 19) {  // three-digit exponent: |value| < 1e-99, written as zero
    return " 0.000000000000E+00";
  }
  return s;
}

std::string RinexNavWriterOptions::Validate() const {
  if (leap_seconds > 99) return "rinex nav writer: leap_seconds must be < 100 (I6 field, GPST - UTC), is " + std::to_string(leap_seconds);
  return "";
}

Status WriteRinexNav(const std::string& path, const NavData& nav, const RinexNavWriterOptions& options) {
  const std::string invalid = options.Validate();
  if (!invalid.empty()) return Status::Error(path + ": " + invalid);
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  std::string h;
  h += HeaderLine(Fmt("%9.2f%11s%-20s%-20s", 3.04, "", "N: GNSS NAV DATA", "M: MIXED"), "RINEX VERSION / TYPE");
  h += HeaderLine(Pad(options.program, 20) + Pad(options.run_by, 20) + Pad(options.date, 20), "PGM / RUN BY / DATE");
  for (const std::string& c : options.comments) h += HeaderLine(Pad(c, 60), "COMMENT");
  const auto iono = [&](const char* kind, const std::array<double, 4>& v) {
    h += HeaderLine(Fmt("%-4s %12.4E%12.4E%12.4E%12.4E", kind, v[0], v[1], v[2], v[3]), "IONOSPHERIC CORR");
  };
  if (nav.gps_iono.valid) {
    iono("GPSA", nav.gps_iono.alpha);
    iono("GPSB", nav.gps_iono.beta);
  }
  if (nav.bds_iono.valid) {
    iono("BDSA", nav.bds_iono.alpha);
    iono("BDSB", nav.bds_iono.beta);
  }
  if (options.leap_seconds >= 0) h += HeaderLine(Fmt("%6d", options.leap_seconds), "LEAP SECONDS");
  h += HeaderLine("", "END OF HEADER");
  std::fputs(h.c_str(), f);

  const GnssSystem systems[] = {GnssSystem::kGps, GnssSystem::kGalileo, GnssSystem::kBeidou};
  std::string r;
  for (GnssSystem sys : systems) {
    for (int prn = 1; prn <= 63; ++prn) {
      for (const KeplerEphemeris& e : nav.kepler(SatId(sys, prn))) {
        // Times on the system's own scale.
        GpsTime toc_scale = e.toc;  // calendar of toc, read on the GPST scale
        int week = e.toe.week();
        double toe_sow = e.toe.tow_s();
        double ttr_sow = e.ttr.tow_s();
        if (sys == GnssSystem::kBeidou) {
          toc_scale = e.toc - kBdtSecondsOffset;
          e.toe.ToBdt(&week, &toe_sow);
          int ttr_week = 0;
          e.ttr.ToBdt(&ttr_week, &ttr_sow);
          ttr_sow += (ttr_week - week) * kSecondsPerWeek;
        } else {
          ttr_sow += (e.ttr.week() - week) * kSecondsPerWeek;
        }
        const CalendarTime c = GpsTime(toc_scale.week(), std::round(toc_scale.tow_s())).ToCalendar();
        const auto line = [&](std::initializer_list<double> values) {
          r += "    ";
          for (double v : values) r += FormatNavReal(v);
          r += "\n";
        };
        r += SatId(sys, prn).ToString() + Fmt(" %4d %02d %02d %02d %02d %02d", c.year, c.month, c.day, c.hour,
                                              c.minute, static_cast<int>(std::lround(c.second)));
        r += FormatNavReal(e.af0_s) + FormatNavReal(e.af1_sps) + FormatNavReal(e.af2_sps2) + "\n";
        line({static_cast<double>(e.iode), e.crs_m, e.delta_n_radps, e.m0_rad});
        line({e.cuc_rad, e.e, e.cus_rad, e.sqrt_a_sqrtm});
        line({toe_sow, e.cic_rad, e.omega0_rad, e.cis_rad});
        line({e.i0_rad, e.crc_m, e.omega_rad, e.omega_dot_radps});
        const double ura = e.ura_m >= 0.0 ? e.ura_m : 0.0;
        switch (sys) {
          case GnssSystem::kGalileo:
            line({e.idot_radps, static_cast<double>(e.data_source), static_cast<double>(week), 0.0});
            line({ura, static_cast<double>(e.health), e.tgd_s[0], e.tgd_s[1]});
            line({ttr_sow});
            break;
          case GnssSystem::kBeidou:
            line({e.idot_radps, 0.0, static_cast<double>(week), 0.0});
            line({ura, static_cast<double>(e.health), e.tgd_s[0], e.tgd_s[1]});
            line({ttr_sow, static_cast<double>(e.iodc)});
            break;
          default:
            line({e.idot_radps, 0.0, static_cast<double>(week), 0.0});
            line({ura, static_cast<double>(e.health), e.tgd_s[0], static_cast<double>(e.iodc)});
            line({ttr_sow, e.fit_interval_h});
            break;
        }
      }
    }
  }
  std::fputs(r.c_str(), f);
  const bool bad = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || bad) return Status::Error(path + ": write error");
  return Status::Ok();
}

}  // namespace skygraph
