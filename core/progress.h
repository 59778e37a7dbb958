// A progress bar on a terminal for loops that take more than a couple of
// seconds (the simulator's scans, the solve's epochs, perception over a
// log, the factor graph's iterations, sweeps): done / total, the rate and
// the time left, redrawn in place on one line:
//
//   solve     [##########..........]  50%  180/360 epochs  42.3 epochs/s  0:04 left
//   solve     180 epochs  42.3 epochs/s                                    (total unknown)
//
// kAuto draws only when the stream is a terminal (isatty), so CI logs and
// pipes get nothing; kOn draws into anything (tests), kOff never.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace skygraph {

enum class ProgressMode { kAuto, kOn, kOff };
const char* ProgressModeName(ProgressMode mode);
bool ParseProgressMode(const std::string& text, ProgressMode* mode);

struct ProgressOptions {
  ProgressMode mode = ProgressMode::kAuto;  // auto: only on a terminal
  double redraw_interval_s = 0.2;           // at most one redraw per this many seconds (the last is always drawn)
  int width = 20;                           // characters of the bar
  std::string Validate() const;             // "" when valid
};

class ProgressBar {
 public:
  // label: what runs ("solve"); unit: what is counted ("epochs").
  ProgressBar(std::string label, std::string unit, const ProgressOptions& options, std::FILE* out = stderr);
  ~ProgressBar();  // Finish()
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // done items of total (total <= 0: unknown, no bar and no time left).
  void Update(int64_t done, int64_t total);
  // done items, fraction of the work done in [0, 1] (e.g. of a file read)
  // when the item count is unknown; a negative fraction is unknown.
  void UpdateFraction(int64_t done, double fraction);
  // Draws the last state and ends the line (once; nothing when not drawing).
  void Finish();
  // Wipes the bar's line (before another line is printed to the terminal);
  // the next Update draws it again.
  void Clear();
  bool drawing() const { return drawing_; }

  // One line of the bar (no '\r'), for the tests: elapsed_s since the start.
  static std::string Format(const std::string& label, const std::string& unit, int64_t done, double fraction,
                            double elapsed_s, int width);

 private:
  using Clock = std::chrono::steady_clock;
  void Draw(bool force);

  std::string label_, unit_;
  ProgressOptions options_;
  std::FILE* out_;
  bool drawing_ = false;
  bool finished_ = false;
  bool drawn_ = false;
  Clock::time_point start_, last_draw_;
  int64_t done_ = 0;
  double fraction_ = -1.0;
  size_t last_length_ = 0;
};

}  // namespace skygraph
