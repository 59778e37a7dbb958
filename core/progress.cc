#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>

namespace skygraph {

const char* ProgressModeName(ProgressMode mode) {
  switch (mode) {
    case ProgressMode::kAuto: return "auto";
    case ProgressMode::kOn: return "on";
    case ProgressMode::kOff: return "off";
  }
  return "auto";
}

bool ParseProgressMode(const std::string& text, ProgressMode* mode) {
  for (ProgressMode m : {ProgressMode::kAuto, ProgressMode::kOn, ProgressMode::kOff}) {
    if (text == ProgressModeName(m)) {
      *mode = m;
      return true;
    }
  }
  return false;
}

std::string ProgressOptions::Validate() const {
  if (!(redraw_interval_s >= 0.0)) return "progress redraw_interval_s must be >= 0";
  if (width < 1 || width > 200) return "progress width must be 1..200 characters";
  return "";
}

ProgressBar::ProgressBar(std::string label, std::string unit, const ProgressOptions& options, std::FILE* out)
    : label_(std::move(label)), unit_(std::move(unit)), options_(options), out_(out) {
  switch (options_.mode) {
    case ProgressMode::kOn: drawing_ = out_ != nullptr; break;
    case ProgressMode::kOff: drawing_ = false; break;
    case ProgressMode::kAuto: drawing_ = out_ != nullptr && ::isatty(::fileno(out_)) == 1; break;
  }
  start_ = last_draw_ = Clock::now();
}

ProgressBar::~ProgressBar() { Finish(); }

void ProgressBar::Update(int64_t done, int64_t total) {
  UpdateFraction(done, total > 0 ? std::min(1.0, static_cast<double>(done) / static_cast<double>(total)) : -1.0);
}

void ProgressBar::UpdateFraction(int64_t done, double fraction) {
  done_ = done;
  fraction_ = std::isfinite(fraction) ? std::min(fraction, 1.0) : -1.0;
  Draw(false);
}

void ProgressBar::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!drawing_) return;
  Draw(true);
  std::fputc('\n', out_);
  std::fflush(out_);
}

void ProgressBar::Clear() {
  if (!drawing_ || finished_ || !drawn_) return;
  std::fprintf(out_, "\r%s\r", std::string(last_length_, ' ').c_str());
  std::fflush(out_);
  drawn_ = false;
}

namespace {
std::string Duration(double s) {
  const long t = std::lround(std::max(0.0, s));
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(buf, sizeof(buf), "%ld:%02ld", t / 60, t % 60);
  return buf;
}
}  // namespace

std::string ProgressBar::Format(const std::string& label, const std::string& unit, int64_t done, double fraction,
                                double elapsed_s, int width) {
  char buf[128];
  std::snprintf(buf, sizeof(buf), "%-9s ", label.c_str());
  std::string line = buf;
  const bool known = fraction >= 0.0;
  if (known) {
    const int filled = static_cast<int>(std::floor(fraction * width + 1e-9));
    line += '[' + std::string(filled, '#') + std::string(width - filled, '.') + ']';
    std::snprintf(buf, sizeof(buf), " %3d%%", static_cast<int>(std::floor(100.0 * fraction + 1e-9)));
    line += buf;
  }
  std::snprintf(buf, sizeof(buf), "  %lld %s", static_cast<long long>(done), unit.c_str());
  line += buf;
  if (elapsed_s > 0.0 && done > 0) {
    const double rate = done / elapsed_s;
    std::snprintf(buf, sizeof(buf), "  %.1f %s/s", rate, unit.c_str());
    line += buf;
    if (known && fraction > 0.0) line += "  " + Duration(elapsed_s * (1.0 - fraction) / fraction) + " left";
  }
  return line;
}

void ProgressBar::Draw(bool force) {
  if (!drawing_) return;
  const auto now = Clock::now();
  const double since_draw = std::chrono::duration<double>(now - last_draw_).count();
  if (!force && drawn_ && since_draw < options_.redraw_interval_s) return;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  std::string line = Format(label_, unit_, done_, fraction_, elapsed, options_.width);
  const size_t length = line.size();
  if (length < last_length_) line += std::string(last_length_ - length, ' ');  // wipe a longer previous line
  std::fputc('\r', out_);
  std::fputs(line.c_str(), out_);
  std::fflush(out_);
  last_length_ = length;
  last_draw_ = now;
  drawn_ = true;
}

}  // namespace skygraph
