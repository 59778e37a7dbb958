// Solution files: RTKLIB .pos (written in RTKLIB's own solution format so
// rtkplot / pos2kml read it, and read back for comparisons), ground-truth
// CSV files, and error statistics.
#pragma once

#include <cstdio>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/gps_time.h"
#include "core/status.h"

namespace skygraph {

// One position with its time; the sigma fields are those of RTKLIB .pos.
struct PosRecord {
  GpsTime time;
  Eigen::Vector3d pos_ecef_m = Eigen::Vector3d::Zero();
  int quality = 5;  // RTKLIB Q: 5 = single
  int num_sats = 0;
  Eigen::Matrix3d cov_ecef_m2 = Eigen::Matrix3d::Zero();
};

enum class PosFormat { kXyz, kLlh };

// Writes RTKLIB solution files (GPST, week + time of week).
class PosWriter {
 public:
  static Result<std::unique_ptr<PosWriter>> Open(const std::string& path, PosFormat format,
                                                 const std::vector<std::string>& header_comments);
  ~PosWriter();
  PosWriter(const PosWriter&) = delete;
  PosWriter& operator=(const PosWriter&) = delete;
  void Write(const PosRecord& record);
  Status Close();

 private:
  PosWriter() = default;
  std::FILE* file_ = nullptr;
  std::string path_;
  std::string line_;  // reused formatting buffer
  PosFormat format_ = PosFormat::kXyz;
};

// Reads an RTKLIB .pos file (xyz or llh, week/tow or calendar time).
Result<std::vector<PosRecord>> ReadRtklibPos(const std::string& path);

class LineReader;

// Ground truth of the antenna.
class Truth {
 public:
  // Reads a CSV "gps_week,gps_tow_s,lat_deg,lon_deg,height_m" (the log
  // layout's truth.csv; a header line is optional, so GraphGNSSLib's
  // groundTruth files read as they are).
  static Result<Truth> ReadCsv(const std::string& path);
  // The same file, checked whole when opened (the errors of ReadCsv), then
  // read as it is asked for: only the samples from kStreamKeep_s before the
  // latest time asked on are held, so a day at 1 Hz costs what a few minutes
  // do. A time earlier than that reads the file again from its start (a
  // batch mode's estimates, reported at the end). At() gives what ReadCsv's
  // Truth gives.
  static Result<Truth> StreamCsv(const std::string& path);
  static constexpr double kStreamKeep_s = 600.0;
  // A static reference point.
  static Truth Static(const Eigen::Vector3d& pos_ecef_m);
  Truth();
  Truth(Truth&&) noexcept;
  Truth& operator=(Truth&&) noexcept;
  ~Truth();
  // Truth at t: the static point, or linear interpolation between the two
  // neighbouring samples when both are within max_gap_s of t.
  bool At(GpsTime t, Eigen::Vector3d* pos_ecef_m, double max_gap_s = 1.5) const;
  bool is_static() const { return is_static_; }
  size_t size() const { return count_; }
  GpsTime begin_time() const { return begin_; }
  GpsTime end_time() const { return end_; }
  // A streamed file that could not be read again after it was opened ("":
  // none); At() finds no truth from then on.
  const std::string& error() const { return error_; }
  // Times the streamed file was read again from its start, and the samples held now.
  int rereads() const { return rereads_; }
  size_t held() const { return times_.size(); }

 private:
  // Reads samples until one is later than t (or the file ends).
  void ReadPast(GpsTime t) const;
  bool Restart() const;

  bool is_static_ = false;
  Eigen::Vector3d static_pos_ = Eigen::Vector3d::Zero();
  size_t count_ = 0;
  GpsTime begin_, end_;
  // The samples held: all of them (ReadCsv), or a window of the file (StreamCsv).
  mutable std::deque<GpsTime> times_;
  mutable std::deque<Eigen::Vector3d> points_;
  // Streaming.
  std::string path_;
  mutable std::unique_ptr<LineReader> reader_;
  mutable bool from_start_ = true;  // times_ begins at the file's first sample
  mutable bool at_end_ = false;     // every sample after times_ has been read
  mutable std::string error_;
  mutable int rereads_ = 0;
};

struct ErrorStats {
  int count = 0;
  double mean = 0.0, std = 0.0, rms = 0.0, p50 = 0.0, p95 = 0.0, max = 0.0;
};
// Statistics of non-negative errors (p50/p95 by linear interpolation of the sorted values).
ErrorStats ComputeErrorStats(std::vector<double> errors);

// The same statistics accumulated one error at a time: count, mean, std, rms
// and max in double precision as they come; p50/p95 (linear interpolation of
// the order statistics) from the errors kept in single precision (4 bytes
// each, relative rounding 6e-8: 0.35 MB for a day at 1 Hz).
class ErrorAccumulator {
 public:
  void Add(double error);
  int count() const { return count_; }
  // Reorders the kept errors (their order carries nothing).
  ErrorStats Stats() const;

 private:
  int count_ = 0;
  double sum_ = 0.0, sum_sq_ = 0.0, max_ = 0.0;
  mutable std::deque<float> kept_;
};
// Percentile q in [0, 1] of sorted values (linear interpolation).
double PercentileSorted(const std::vector<double>& sorted, double q);

}  // namespace skygraph
