// Streaming RINEX observation reader: versions 2.10, 2.11, 3.02-3.05 and
// 4.00, plain or gzip. Memory stays bounded (one epoch at a time). A bad epoch
// is skipped and counted, with a "file:line: what was expected" message.
//
// Epoch times are converted to GPST from the time system of TIME OF FIRST OBS
// (blank: the system of a single-system file, GPS otherwise). "GLO" time tags
// are UTC(SU) as the RINEX standard says, so GLO and UTC convert alike.
// Fields are parsed by column; the columns of the chosen codes are worked out
// once from the header (and again when header records inside the data change
// the observation types).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/line_reader.h"
#include "core/observation.h"
#include "core/status.h"

namespace skygraph {

struct RinexObsHeader {
  double version = 0.0;
  char file_system = 'G';          // 'G', 'R', 'E', 'C', 'J', 'S', 'M' (mixed)
  std::string time_system = "GPS"; // TIME OF FIRST OBS system (see above for the default)
  std::string marker_name;
  Eigen::Vector3d approx_position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();  // height, east, north
  double interval_s = 0.0;         // 0 when absent
  // Observation types per system, as written in the file (RINEX 2: the same
  // two-letter list for every system; RINEX 3/4: three-letter codes).
  std::array<std::vector<std::string>, kNumSystems> obs_types;
  std::map<int, int> glonass_channels;  // slot (PRN) -> frequency channel
  int header_lines = 0;
};

struct RinexObsStats {
  int epochs_read = 0;          // epochs returned by Next()
  int epochs_skipped = 0;       // malformed epochs skipped
  int event_records = 0;        // epoch flags 2-5 (header records, events) and 6 (cycle slips) passed over
  int power_failure_epochs = 0; // epoch flag 1 (returned, flagged)
  int satellites_read = 0;
  int satellites_without_code = 0;  // satellite lines with none of the priority codes
  int unknown_system_lines = 0;
  int long_lines = 0;           // lines longer than LineReader::kMaxLineBytes, cut (then read as any line)
  std::vector<std::string> messages;  // first kMaxMessages problems, "file:line: ..."
  static constexpr size_t kMaxMessages = 50;
};

class RinexObsReader {
 public:
  // Opens the file and parses the header. An unreadable file or a header
  // without "END OF HEADER" / with an unknown version is an error.
  static Result<std::unique_ptr<RinexObsReader>> Open(const std::string& path,
                                                      const ObsCodePriority& priority = {});
  const RinexObsHeader& header() const { return header_; }
  // Reads the next epoch of observations (flag 0 or 1). Returns false at the
  // end of the file. Satellites of each epoch come with the signal chosen by
  // the priority; those with no pseudorange of any priority code are left out
  // (counted).
  bool Next(ObsEpoch* epoch);
  const RinexObsStats& stats() const { return stats_; }
  const std::string& path() const;
  // Fraction of the file read so far (LineReader::FractionRead): progress bars.
  double FractionRead() const;

 private:
  RinexObsReader() = default;
  struct Impl;
  std::shared_ptr<Impl> impl_;
  RinexObsHeader header_;
  RinexObsStats stats_;
};

}  // namespace skygraph
