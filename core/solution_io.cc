#include "core/solution_io.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>

#include "core/constants.h"
#include "core/text_format.h"
#include "core/geodesy.h"
#include "core/line_reader.h"

namespace skygraph {
namespace {

double SignedSqrt(double v) { return v < 0.0 ? -std::sqrt(-v) : std::sqrt(v); }

// Splits on commas (trimming blanks) or, when commas is false, on blanks.
std::vector<std::string> Tokens(const std::string& line, bool commas) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&](bool keep_empty) {
    const size_t b = cur.find_first_not_of(" \t");
    const size_t e = cur.find_last_not_of(" \t");
    std::string t = b == std::string::npos ? std::string() : cur.substr(b, e - b + 1);
    if (!t.empty() || keep_empty) out.push_back(t);
    cur.clear();
  };
  for (char c : line) {
    if (commas ? c == ',' : (c == ' ' || c == '\t')) {
      flush(commas);
    } else {
      cur.push_back(c);
    }
  }
  flush(false);
  return out;
}

bool ToDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(s.c_str(), &end);
  return end != s.c_str() && *end == '\0' && errno == 0 && std::isfinite(*v);
}

}  // namespace

Result<std::unique_ptr<PosWriter>> PosWriter::Open(const std::string& path, PosFormat format,
                                                   const std::vector<std::string>& header_comments) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    return Result<std::unique_ptr<PosWriter>>::Error(path + ": cannot write: " + std::strerror(errno));
  }
  std::unique_ptr<PosWriter> w(new PosWriter());
  w->file_ = f;
  w->path_ = path;
  w->format_ = format;
  for (const std::string& c : header_comments) std::fprintf(f, "%% %s\n", c.c_str());
  std::fprintf(f, "%%\n");
  if (format == PosFormat::kXyz) {
    std::fprintf(f, "%% (x/y/z-ecef=WGS84,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of satellites)\n");
    std::fprintf(f, "%%  GPST              x-ecef(m)      y-ecef(m)      z-ecef(m)   Q  ns   sdx(m)   sdy(m)   "
                    "sdz(m)  sdxy(m)  sdyz(m)  sdzx(m) age(s)  ratio\n");
  } else {
    std::fprintf(f, "%% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of "
                    "satellites)\n");
    std::fprintf(f, "%%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)  "
                    "sdne(m)  sdeu(m)  sdun(m) age(s)  ratio\n");
  }
  return w;
}

PosWriter::~PosWriter() {
  if (file_ != nullptr) std::fclose(file_);
}

void PosWriter::Write(const PosRecord& r) {
  // "%4d %10.3f %14.4f %14.4f %14.4f %3d %3d %8.4f x 6 %6.2f %6.1f" (xyz) or
  // "%4d %10.3f %14.9f %14.9f %10.4f ..." (llh), as RTKLIB writes them.
  const Eigen::Matrix3d& c = r.cov_ecef_m2;
  std::string& l = line_;
  l.clear();
  AppendInt(&l, r.time.week(), 4);
  l += ' ';
  AppendFixed(&l, r.time.tow_s(), 10, 3);
  // RTKLIB's order: sdx sdy sdz sdxy sdyz sdzx, or sdn sde sdu sdne sdeu sdun.
  double sd[6] = {c(0, 0), c(1, 1), c(2, 2), c(0, 1), c(1, 2), c(2, 0)};
  if (format_ == PosFormat::kXyz) {
    for (int i = 0; i < 3; ++i) {
      l += ' ';
      AppendFixed(&l, r.pos_ecef_m[i], 14, 4);
    }
  } else {
    const Llh llh = EcefToLlh(r.pos_ecef_m);
    const Eigen::Matrix3d rot = RotationEnuFromEcef(llh);
    const Eigen::Matrix3d enu = rot * c * rot.transpose();  // e n u
    const double sd_enu[6] = {enu(1, 1), enu(0, 0), enu(2, 2), enu(1, 0), enu(0, 2), enu(2, 1)};
    std::copy(sd_enu, sd_enu + 6, sd);
    l += ' ';
    AppendFixed(&l, llh.lat_rad * kRadToDeg, 14, 9);
    l += ' ';
    AppendFixed(&l, llh.lon_rad * kRadToDeg, 14, 9);
    l += ' ';
    AppendFixed(&l, llh.height_m, 10, 4);
  }
  l += ' ';
  AppendInt(&l, r.quality, 3);
  l += ' ';
  AppendInt(&l, r.num_sats, 3);
  for (const double v : sd) {
    l += ' ';
    AppendFixed(&l, SignedSqrt(v), 8, 4);
  }
  l += "   0.00    0.0\n";
  std::fputs(l.c_str(), file_);
}

Status PosWriter::Close() {
  if (file_ == nullptr) return Status::Ok();
  const bool bad = std::ferror(file_) != 0;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (bad || rc != 0) return Status::Error(path_ + ": write error");
  return Status::Ok();
}

Result<std::vector<PosRecord>> ReadRtklibPos(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  LineReader& in = *reader.value();
  std::vector<PosRecord> out;
  bool llh = false;
  std::string line;
  while (in.Next(&line)) {
    if (line.empty()) continue;
    if (line[0] == '%') {
      if (line.find("latitude(deg)") != std::string::npos) llh = true;
      if (line.find("x-ecef(m)") != std::string::npos) llh = false;
      continue;
    }
    const std::vector<std::string> tok = Tokens(line, false);
    PosRecord r;
    size_t k = 0;
    if (tok.size() >= 2 && tok[0].find('/') != std::string::npos) {
      CalendarTime cal;
      if (std::sscanf(tok[0].c_str(), "%d/%d/%d", &cal.year, &cal.month, &cal.day) != 3 ||
          std::sscanf(tok[1].c_str(), "%d:%d:%lf", &cal.hour, &cal.minute, &cal.second) != 3 ||
          !IsValidCalendar(cal)) {
        return Result<std::vector<PosRecord>>::Error(in.Where("expected a date 'yyyy/mm/dd hh:mm:ss'"));
      }
      r.time = GpsTime::FromCalendar(cal);
      k = 2;
    } else {
      double week = 0, tow = 0;
      if (tok.size() < 2 || !ToDouble(tok[0], &week) || !ToDouble(tok[1], &tow) ||
          !GpsTimeFromWeekTow(week, tow, &r.time)) {
        return Result<std::vector<PosRecord>>::Error(in.Where("expected 'week tow' or a date at the start of the line"));
      }
      k = 2;
    }
    double a = 0, b = 0, c = 0, q = 0, ns = 0;
    if (tok.size() < k + 5 || !ToDouble(tok[k], &a) || !ToDouble(tok[k + 1], &b) || !ToDouble(tok[k + 2], &c) ||
        !ToDouble(tok[k + 3], &q) || !ToDouble(tok[k + 4], &ns)) {
      return Result<std::vector<PosRecord>>::Error(in.Where("expected three coordinates, Q and ns"));
    }
    r.pos_ecef_m = llh ? LlhToEcef(Llh{a * kDegToRad, b * kDegToRad, c}) : Eigen::Vector3d(a, b, c);
    if (!(q >= 0 && q <= 9 && ns >= 0 && ns <= 999)) {
      return Result<std::vector<PosRecord>>::Error(in.Where("expected Q in 0-9 and ns in 0-999"));
    }
    r.quality = static_cast<int>(q);
    r.num_sats = static_cast<int>(ns);
    out.push_back(r);
  }
  if (!in.error().empty()) return Result<std::vector<PosRecord>>::Error(in.error());
  return out;
}

Result<Truth> Truth::ReadCsv(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  LineReader& in = *reader.value();
  Truth truth;
  std::string line;
  while (in.Next(&line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> tok = Tokens(line, true);
    double week = 0, tow = 0, lat = 0, lon = 0, h = 0;
    if (tok.size() < 5 || !ToDouble(tok[0], &week) || !ToDouble(tok[1], &tow) || !ToDouble(tok[2], &lat) ||
        !ToDouble(tok[3], &lon) || !ToDouble(tok[4], &h)) {
      if (in.line_number() == 1) continue;  // header line
      return Result<Truth>::Error(in.Where("expected gps_week,gps_tow_s,lat_deg,lon_deg,height_m"));
    }
    if (std::abs(lat) > 90.0 || std::abs(lon) > 360.0) {
      return Result<Truth>::Error(in.Where("latitude or longitude out of range"));
    }
    GpsTime t;
    if (!GpsTimeFromWeekTow(week, tow, &t)) {
      return Result<Truth>::Error(in.Where("expected a whole GPS week 0-" + std::to_string(kMaxGpsWeek) +
                                           " and seconds of week 0-604800"));
    }
    if (!truth.times_.empty() && !(t > truth.times_.back())) {
      return Result<Truth>::Error(in.Where("rows are not in increasing time order"));
    }
    truth.times_.push_back(t);
    truth.points_.push_back(LlhToEcef(Llh{lat * kDegToRad, lon * kDegToRad, h}));
  }
  if (!in.error().empty()) return Result<Truth>::Error(in.error());
  if (truth.times_.empty()) return Result<Truth>::Error(path + ": no truth rows");
  return truth;
}

Truth Truth::Static(const Eigen::Vector3d& pos_ecef_m) {
  Truth t;
  t.is_static_ = true;
  t.static_pos_ = pos_ecef_m;
  return t;
}

bool Truth::At(GpsTime t, Eigen::Vector3d* p, double max_gap_s) const {
  if (is_static_) {
    *p = static_pos_;
    return true;
  }
  if (times_.empty()) return false;
  const auto it = std::lower_bound(times_.begin(), times_.end(), t);
  if (it == times_.end()) {
    if (t - times_.back() > 0.05) return false;
    *p = points_.back();
    return true;
  }
  const size_t j = static_cast<size_t>(it - times_.begin());
  if (std::abs(times_[j] - t) < 1e-6 || j == 0) {
    if (std::abs(times_[j] - t) > 0.05) return false;
    *p = points_[j];
    return true;
  }
  const double dt0 = t - times_[j - 1], dt1 = times_[j] - t;
  if (dt0 > max_gap_s || dt1 > max_gap_s) return false;
  const double f = dt0 / (dt0 + dt1);
  *p = points_[j - 1] + f * (points_[j] - points_[j - 1]);
  return true;
}

double PercentileSorted(const std::vector<double>& s, double q) {
  if (s.empty()) return 0.0;
  const double pos = q * static_cast<double>(s.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, s.size() - 1);
  return s[i] + (pos - static_cast<double>(i)) * (s[j] - s[i]);
}

ErrorStats ComputeErrorStats(std::vector<double> e) {
  ErrorStats st;
  st.count = static_cast<int>(e.size());
  if (e.empty()) return st;
  std::sort(e.begin(), e.end());
  double sum = 0.0, sum_sq = 0.0;
  for (double v : e) {
    sum += v;
    sum_sq += v * v;
  }
  const double n = static_cast<double>(e.size());
  st.mean = sum / n;
  st.rms = std::sqrt(sum_sq / n);
  st.std = std::sqrt(std::max(0.0, sum_sq / n - st.mean * st.mean));
  st.p50 = PercentileSorted(e, 0.5);
  st.p95 = PercentileSorted(e, 0.95);
  st.max = e.back();
  return st;
}

}  // namespace skygraph
