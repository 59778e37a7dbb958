// <mode>.nmea: NMEA 0183 sentences per usable epoch (docs/skygraph_solve.md):
//   GGA  time (UTC), position, fix quality 1, satellites used, HDOP,
//        altitude = the ellipsoidal height with a geoid separation of 0
//        (no geoid model: altitude + separation is the WGS84 height);
//   RMC  time, status A, position, speed over ground and course (graph
//        modes, from their velocity; empty for the snapshot modes), date;
//   GSA  per constellation used: PRNs (12 a sentence), PDOP, HDOP, VDOP.
// Talker GP when only GPS is used, else GN (GSA: the system's own talker).
// The time is the clock-corrected solution time of the .pos, in UTC.
#include <cmath>
#include <map>

#include "apps/solution_output.h"
#include "apps/track_text.h"
#include "core/constants.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

constexpr double kKnotsPerMps = 3600.0 / 1852.0;

// "*hh": XOR of the characters between '$' and '*'.
std::string WithChecksum(const std::string& body) {
  unsigned char x = 0;
  for (const char c : body) x ^= static_cast<unsigned char>(c);
  char buf[8];
  std::snprintf(buf, sizeof(buf), "*%02X\r\n", x);
  return "$" + body + buf;
}

// ddmm.mmmmmmm,N / dddmm.mmmmmmm,E (7 decimals of a minute: 0.2 mm).
std::string Angle(double deg, bool latitude) {
  const char hemi = latitude ? (deg >= 0 ? 'N' : 'S') : (deg >= 0 ? 'E' : 'W');
  double a = std::fabs(deg);
  int d = static_cast<int>(a);
  double m = std::round((a - d) * 60.0 * 1e7) / 1e7;
  if (m >= 60.0) {
    m -= 60.0;
    ++d;
  }
  char buf[40];
  std::snprintf(buf, sizeof(buf), latitude ? "%02d%010.7f,%c" : "%03d%010.7f,%c", d, m, hemi);
  return buf;
}

// NMEA satellite numbers: GPS 1-32, GLONASS 65-96, Galileo 1-36, BeiDou
// 1-63, QZSS 193-202 (NMEA 4.11 for the last three), SBAS 33-64.
struct SystemTalker {
  const char* talker;
  int prn_offset;
};
SystemTalker TalkerOf(GnssSystem s) {
  switch (s) {
    case GnssSystem::kGps: return {"GP", 0};
    case GnssSystem::kGlonass: return {"GL", 64};
    case GnssSystem::kGalileo: return {"GA", 0};
    case GnssSystem::kBeidou: return {"GB", 0};
    case GnssSystem::kQzss: return {"GQ", 192};
    case GnssSystem::kSbas: return {"GP", 13};  // S20 (PRN 120) -> 33
    case GnssSystem::kIrnss: return {"GI", 0};
  }
  return {"GN", 0};
}

class NmeaOutput : public SolutionOutput {
 public:
  explicit NmeaOutput(std::unique_ptr<OutputFile> file) : file_(std::move(file)) {}
  void Write(const ModeEpoch& epoch, const std::optional<TruthError>&) override {
    const EpochSolution& s = epoch.solution;
    if (!s.usable) return;
    const LatLonDeg p = ToLatLonDeg(s.pos_ecef_m);
    const CalendarTime u = UtcRounded(s.solution_time, 2);
    char time[16], date[16];
    std::snprintf(time, sizeof(time), "%02d%02d%05.2f", u.hour, u.minute, u.second);
    std::snprintf(date, sizeof(date), "%02d%02d%02d", u.day, u.month, u.year % 100);
    std::map<GnssSystem, std::vector<int>> used;
    for (const SatReport& r : s.sats) {
      if (r.used) used[r.sat.system()].push_back(r.sat.prn() + TalkerOf(r.sat.system()).prn_offset);
    }
    const std::string talker = used.size() == 1 && used.count(GnssSystem::kGps) ? "GP" : "GN";
    const std::string lat = Angle(p.lat_deg, true), lon = Angle(p.lon_deg, false);
    char buf[256];
    std::snprintf(buf, sizeof(buf), "%sGGA,%s,%s,%s,1,%02d,%.2f,%.4f,M,0.0,M,,", talker.c_str(), time, lat.c_str(),
                  lon.c_str(), s.num_used, s.hdop, p.height_m);
    std::string out = WithChecksum(buf);
    std::string speed, course;
    if (epoch.dynamics) {
      const Eigen::Vector3d v_enu = RotationEnuFromEcef(EcefToLlh(s.pos_ecef_m)) * epoch.dynamics->vel_ecef_mps;
      const double ground_mps = v_enu.head<2>().norm();
      double course_deg = std::atan2(v_enu.x(), v_enu.y()) * kRadToDeg;
      if (course_deg < 0.0) course_deg += 360.0;
      std::snprintf(buf, sizeof(buf), "%.3f", ground_mps * kKnotsPerMps);
      speed = buf;
      std::snprintf(buf, sizeof(buf), "%.2f", course_deg);
      course = buf;
    }
    std::snprintf(buf, sizeof(buf), "%sRMC,%s,A,%s,%s,%s,%s,%s,,,A", talker.c_str(), time, lat.c_str(), lon.c_str(),
                  speed.c_str(), course.c_str(), date);
    out += WithChecksum(buf);
    for (const auto& [system, prns] : used) {
      for (size_t first = 0; first < prns.size(); first += 12) {
        std::string body = std::string(TalkerOf(system).talker) + "GSA,A,3";
        for (size_t i = first; i < first + 12; ++i) {
          body += ',';
          if (i < prns.size()) body += std::to_string(prns[i]);
        }
        std::snprintf(buf, sizeof(buf), ",%.2f,%.2f,%.2f", s.pdop, s.hdop, s.vdop);
        out += WithChecksum(body + buf);
      }
    }
    std::fputs(out.c_str(), file_->get());
  }
  Status Close() override { return file_->Close(); }

 private:
  std::unique_ptr<OutputFile> file_;
};

}  // namespace

Result<std::unique_ptr<SolutionOutput>> OpenNmeaOutput(const OutputTarget& target) {
  auto file = OutputFile::Open(target.dir + "/" + target.mode + ".nmea");
  if (!file.ok()) return file.status();
  return std::unique_ptr<SolutionOutput>(std::make_unique<NmeaOutput>(std::move(file.value())));
}

}  // namespace skygraph
