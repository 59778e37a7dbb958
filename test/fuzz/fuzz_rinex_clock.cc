// RINEX clock reader (2.x / 3.x "AS" records), then clock interpolation.
#include <cmath>

#include "core/sp3.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(rinex_clock) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, ".clk");
  PreciseOrbit orbit;
  const Status st = orbit.ReadClock(path);
  if (!st.ok()) {
    fuzz::CheckNamesFile(st.message(), path);
    FUZZ_CHECK(orbit.Satellites().empty(), "a failed read kept satellites");
    return 0;
  }
  for (const SatId sat : orbit.Satellites()) {
    const auto& samples = orbit.ClockSamples(sat);
    for (size_t i = 0; i < samples.size() && i < 4; ++i) {
      FUZZ_CHECK(std::isfinite(samples[i].second), sat.ToString() + " clock sample not finite");
      for (const double offset_s : {0.0, 0.5, 15.0}) {
        double clock_s = 0.0;
        if (orbit.ClockBias(sat, samples[i].first + offset_s, &clock_s)) {
          FUZZ_CHECK(std::isfinite(clock_s), sat.ToString() + " interpolated clock not finite");
        }
      }
    }
  }
  return 0;
}
