// The log directory of ../shared/docs/log_format.md (format 1): locating its
// files and reading its CSV tables. Every file but the GNSS pair is
// optional; a missing required file is named in the error.
#pragma once

#include <deque>
#include <map>
#include <memory>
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

class LineReader;

// The same marks read as the epochs ask for them: the file is checked whole
// when opened (the errors of LosMarks::ReadCsv), then only the marks within
// the tolerance of the time asked are held, so a day-long blocked.csv or
// nlos.csv costs what an epoch's rows do. Times are asked in order (a time
// before the marks passed over reads the file again from its start).
class LosMarkStream {
 public:
  static Result<std::unique_ptr<LosMarkStream>> Open(const std::string& path);
  ~LosMarkStream();
  // As LosMarks::At; the pointers hold until the next call.
  std::vector<const LosMark*> At(GpsTime t, double tolerance_s = 0.05);
  size_t size() const { return rows_; }
  // A read error after the file was opened ("": none); At() gives no marks from then on.
  const std::string& error() const { return error_; }
  int rereads() const { return rereads_; }  // times the file was read again from its start
  size_t held() const { return held_.size(); }  // marks in memory now

 private:
  LosMarkStream();
  bool Restart();
  std::string path_;
  size_t rows_ = 0;
  std::unique_ptr<LineReader> reader_;
  std::deque<LosMark> held_;  // in time order
  bool dropped_ = false;      // marks before held_ were passed over
  GpsTime last_dropped_;
  bool at_end_ = false;
  std::string error_;
  int rereads_ = 0;
};

// Parses a comma-separated satellite list ("G23,G26,C07"); errors name the bad entry.
Result<std::vector<SatId>> ParseSatList(const std::string& text);

}  // namespace skygraph
