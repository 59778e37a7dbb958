#include "apps/input_faults.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/constants.h"

namespace skygraph {
namespace {
// Without Doppler the pseudorange step holds the range rate (up to ~900 m/s
// for a medium orbit): epochs further apart than this are not compared.
constexpr double kMaxGapWithoutDopplerS = 10.0;
}  // namespace

void InputFaults::Message(const std::string& message) {
  if (messages.size() < kMaxMessages) messages.push_back(message);
}

bool InputChecks::InOrder(const ObsEpoch& epoch) {
  if (last_time_ && !(epoch.time - *last_time_ > 0.0)) {
    ++faults_.epochs_out_of_order;
    faults_.Message(Where(epoch.line) + "epoch " + epoch.time.ToString() +
                    (epoch.time - *last_time_ == 0.0 ? " repeats" : " is before") + " the previous epoch " +
                    last_time_->ToString() + ": skipped");
    return false;
  }
  last_time_ = epoch.time;
  return true;
}

void InputChecks::Count(const MeasurementSet& set) {
  int modelled = 0;
  for (const Measurement& m : set.meas) {
    switch (m.unavailable) {
      case Rejection::kNone:
        ++modelled;
        if (!HasValue(m.cn0_dbhz)) ++faults_.satellites_without_cn0;
        break;
      case Rejection::kNoEphemeris: ++faults_.satellites_no_ephemeris; break;
      case Rejection::kUnhealthy: ++faults_.satellites_unhealthy; break;
      case Rejection::kEphemerisTooOld: ++faults_.satellites_ephemeris_too_old; break;
      case Rejection::kBadValue: ++faults_.satellites_bad_value; break;
      default: break;
    }
    const bool fault = m.unavailable == Rejection::kNoEphemeris || m.unavailable == Rejection::kUnhealthy ||
                       m.unavailable == Rejection::kEphemerisTooOld || m.unavailable == Rejection::kBadValue;
    if (fault && reported_.insert(m.sat.ToString() + RejectionName(m.unavailable)).second) {
      faults_.Message(Where(set.line) + m.sat.ToString() + ": " + RejectionName(m.unavailable) +
                      (m.unavailable_detail.empty() ? "" : " (" + m.unavailable_detail + ")") +
                      ": not used (first epoch of this satellite and reason)");
    }
  }
  if (modelled < 4) ++faults_.epochs_below_4_satellites;

  // A receiver clock jump moves every pseudorange alike: the median over the
  // satellites of both epochs of the step left after the range rate (from
  // the Doppler shift when both epochs have it).
  const double dt = set.time - last_.time;
  std::vector<double> steps;
  bool all_doppler = true;
  for (const Measurement& m : set.meas) {
    if (!m.Modelled() || last_.meas.empty()) continue;
    for (const Measurement& p : last_.meas) {
      if (p.sat != m.sat || !p.Modelled() || p.band != m.band) continue;
      double step = m.pseudorange_m - p.pseudorange_m;
      if (HasValue(m.doppler_hz) && HasValue(p.doppler_hz) && m.frequency_hz > 0.0) {
        step += 0.5 * (m.doppler_hz + p.doppler_hz) * kSpeedOfLight_mps / m.frequency_hz * dt;
      } else {
        all_doppler = false;
      }
      steps.push_back(step);
    }
  }
  if (steps.size() >= 2 && (all_doppler || dt <= kMaxGapWithoutDopplerS)) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    const double median_m = steps[steps.size() / 2];
    if (std::abs(median_m) >= kSpeedOfLight_mps * InputFaults::kClockJumpS) {
      ++faults_.receiver_clock_jumps;
      char buf[160];
      std::snprintf(buf, sizeof(buf), "receiver clock jump of %+.3f ms (median pseudorange step of %zu satellites)",
                    1e3 * median_m / kSpeedOfLight_mps, steps.size());
      faults_.Message(Where(set.line) + buf);
    }
  }
  last_ = set;
}

}  // namespace skygraph
