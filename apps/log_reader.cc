#include "apps/log_reader.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "core/line_reader.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

std::string Optional(const std::string& path) { return IsFile(path) ? path : std::string(); }

bool ToDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(s.c_str(), &end);
  return *end == '\0' && std::isfinite(*v);
}

}  // namespace

bool IsRinexNavFile(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return false;
  std::string line;
  if (!reader.value()->Next(&line)) return false;
  if (line.size() < 60) return false;
  const std::string label = line.substr(60);
  if (label.find("RINEX VERSION / TYPE") == std::string::npos) return false;
  const char type = line.size() > 20 ? line[20] : ' ';
  return type == 'N' || type == 'G' || type == 'H' ||
         line.find("NAVIGATION") != std::string::npos || line.find("NAV DATA") != std::string::npos;
}

Result<LogPaths> LocateLog(const std::string& dir) {
  if (!IsDir(dir)) return Result<LogPaths>::Error(dir + ": not a log directory (see docs/log_format.md)");
  LogPaths p;
  p.dir = dir;
  p.obs = dir + "/gnss/obs.rnx";
  if (!IsFile(p.obs)) return Result<LogPaths>::Error(p.obs + ": missing (a log needs gnss/obs.rnx)");
  if (IsFile(dir + "/gnss/nav.rnx")) {
    p.nav.push_back(dir + "/gnss/nav.rnx");
  } else if (DIR* d = ::opendir((dir + "/gnss").c_str())) {
    while (dirent* e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name == "." || name == ".." || name == "obs.rnx") continue;
      const std::string path = dir + "/gnss/" + name;
      if (IsFile(path) && IsRinexNavFile(path)) p.nav.push_back(path);
    }
    ::closedir(d);
    std::sort(p.nav.begin(), p.nav.end());
  }
  if (p.nav.empty()) {
    return Result<LogPaths>::Error(dir + "/gnss/nav.rnx: missing (a log needs a navigation file in gnss/)");
  }
  p.lidar_index = Optional(dir + "/lidar/index.csv");
  p.rig_flags = Optional(dir + "/rig.flags");
  p.pose = Optional(dir + "/pose.csv");
  p.truth = Optional(dir + "/truth.csv");
  p.blocked = Optional(dir + "/blocked.csv");
  return p;
}

Result<std::vector<SatId>> ParseSatList(const std::string& text) {
  std::vector<SatId> out;
  if (text.empty()) return out;
  for (const std::string& item : SplitFields(text, ',')) {
    if (item.empty()) continue;
    const auto sat = SatId::Parse(item);
    if (!sat) return Result<std::vector<SatId>>::Error("bad satellite '" + item + "' (expected e.g. G05, C23)");
    out.push_back(*sat);
  }
  return out;
}

std::string LosMarkCsvRow(const LosMark& m) {
  char head[64];
  std::snprintf(head, sizeof(head), "%d,%.3f,", m.time.week(), m.time.tow_s());
  std::string reason = m.reason;
  std::replace(reason.begin(), reason.end(), ',', ';');
  return head + m.sat.ToString() + "," + LosStateName(m.state) + "," + reason + "\n";
}

Result<LosMarks> LosMarks::ReadCsv(const std::string& path) {
  auto reader = LineReader::Open(path);
  if (!reader.ok()) return reader.status();
  LineReader& in = *reader.value();
  LosMarks marks;
  std::string line;
  while (in.Next(&line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = SplitFields(line, ',');
    double week = 0, tow = 0;
    if (f.size() < 3 || !ToDouble(f[0], &week) || !ToDouble(f[1], &tow)) {
      if (in.line_number() == 1) continue;  // header
      return Result<LosMarks>::Error(in.Where("expected gps_week,gps_tow_s,sat[,state,reason]"));
    }
    const auto sat = SatId::Parse(f[2]);
    if (!sat) return Result<LosMarks>::Error(in.Where("bad satellite '" + f[2] + "'"));
    LosMark m;
    if (!GpsTimeFromWeekTow(week, tow, &m.time)) {
      return Result<LosMarks>::Error(in.Where("expected a whole GPS week 0-" + std::to_string(kMaxGpsWeek) +
                                              " and seconds of week 0-604800"));
    }
    m.sat = *sat;
    if (f.size() >= 4 && !f[3].empty() && !ParseLosState(f[3], &m.state)) {
      return Result<LosMarks>::Error(in.Where("bad state '" + f[3] + "' (unknown, los, nlos, near_boundary)"));
    }
    m.reason = f.size() >= 5 && !f[4].empty() ? f[4] : path + ":" + std::to_string(in.line_number());
    if (!marks.marks_.empty() && m.time < marks.marks_.back().time) {
      return Result<LosMarks>::Error(in.Where("rows are not in time order"));
    }
    marks.marks_.push_back(m);
  }
  if (!in.error().empty()) return Result<LosMarks>::Error(in.error());
  return marks;
}

void LosMarks::Add(const LosMark& mark) {
  const auto it = std::upper_bound(marks_.begin(), marks_.end(), mark.time,
                                   [](GpsTime t, const LosMark& m) { return t < m.time; });
  marks_.insert(it, mark);
}

std::vector<const LosMark*> LosMarks::At(GpsTime t, double tolerance_s) const {
  std::vector<const LosMark*> out;
  auto it = std::lower_bound(marks_.begin(), marks_.end(), t - tolerance_s,
                             [](const LosMark& m, GpsTime x) { return m.time < x; });
  // The nearest epoch of marks within the tolerance.
  double best = tolerance_s + 1e-9;
  GpsTime best_time;
  for (auto j = it; j != marks_.end() && j->time - t <= tolerance_s; ++j) {
    const double d = std::abs(j->time - t);
    if (d < best) {
      best = d;
      best_time = j->time;
    }
  }
  if (best > tolerance_s) return out;
  for (auto j = it; j != marks_.end() && j->time - t <= tolerance_s; ++j) {
    if (std::abs(j->time - best_time) < 1e-9) out.push_back(&*j);
  }
  return out;
}

}  // namespace skygraph
