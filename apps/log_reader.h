// The log directory of ../shared/docs/log_format.md (format 1): locating its
// files and reading its CSV tables. Every file but the GNSS pair is
// optional; a missing required file is named in the error.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/gps_time.h"
#include "core/measurement.h"
#include "core/sat_id.h"
#include "core/status.h"

namespace skygraph {

struct LogPaths {
  std::string dir;
  std::string obs;                // gnss/obs.rnx
  std::vector<std::string> nav;   // gnss/nav.rnx, or every navigation file in gnss/
  std::string lidar_index;        // lidar/index.csv ("" when absent)
  std::string rig_flags;          // rig.flags ("" when absent)
  std::string pose;               // pose.csv ("" when absent)
  std::string truth;              // truth.csv ("" when absent)
  std::string blocked;            // blocked.csv ("" when absent)
};

// Finds the files of a log. Errors name the missing file.
Result<LogPaths> LocateLog(const std::string& dir);

// True when the file's first line says it is a RINEX navigation file.
bool IsRinexNavFile(const std::string& path);

// A line-of-sight mark of one satellite at one epoch: the rows of nlos.csv
// (gps_week,gps_tow_s,sat,state,reason) or of blocked.csv
// (gps_week,gps_tow_s,sat: every row is NLOS).
struct LosMark {
  GpsTime time;
  SatId sat{GnssSystem::kGps, 1};
  LosState state = LosState::kNlos;
  std::string reason;
};

// nlos.csv, the writer's side of LosMarks::ReadCsv: the header line and one
// row, newline included (a comma in the reason becomes ';', so that every row
// has five fields).
inline constexpr const char* kLosMarkCsvHeader = "gps_week,gps_tow_s,sat,state,reason\n";
std::string LosMarkCsvRow(const LosMark& mark);

// Per-epoch marks, looked up by time.
class LosMarks {
 public:
  static Result<LosMarks> ReadCsv(const std::string& path);
  void Add(const LosMark& mark);
  // The marks within tolerance_s of t (the nearest epoch of marks only).
  std::vector<const LosMark*> At(GpsTime t, double tolerance_s = 0.05) const;
  size_t size() const { return marks_.size(); }
  const std::vector<LosMark>& marks() const { return marks_; }

 private:
  std::vector<LosMark> marks_;  // in time order
};

// Parses a comma-separated satellite list ("G23,G26,C07"); errors name the bad entry.
Result<std::vector<SatId>> ParseSatList(const std::string& text);

}  // namespace skygraph
