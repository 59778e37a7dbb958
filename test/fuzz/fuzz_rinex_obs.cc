// RINEX observation reader (2.10/2.11, 3.02-3.05, 4.00): header and every epoch.
#include <cmath>

#include "core/rinex_obs.h"
#include "test/fuzz/fuzz_target.h"

SKYGRAPH_FUZZ_TARGET(rinex_obs) {
  using namespace skygraph;
  const std::string path = fuzz::WriteTempFile(data, size, ".obs");
  auto reader = RinexObsReader::Open(path);
  if (!reader.ok()) {
    fuzz::CheckNamesFile(reader.message(), path);
    return 0;
  }
  RinexObsReader& obs = *reader.value();
  ObsEpoch epoch;
  int epochs = 0;
  while (obs.Next(&epoch)) {
    ++epochs;
    FUZZ_CHECK(std::isfinite(epoch.time.tow_s()), epoch.time.ToString());
    FUZZ_CHECK(epoch.flag == 0 || epoch.flag == 1, std::to_string(epoch.flag));
    for (const SatObservation& s : epoch.sats) {
      FUZZ_CHECK(HasValue(s.pseudorange_m), s.sat.ToString() + " returned without a pseudorange");
      FUZZ_CHECK(!s.code.empty(), s.sat.ToString() + " without a code");
    }
  }
  const RinexObsStats& stats = obs.stats();
  FUZZ_CHECK(stats.epochs_read == epochs, std::to_string(stats.epochs_read) + " != " + std::to_string(epochs));
  FUZZ_CHECK(stats.messages.size() <= RinexObsStats::kMaxMessages, std::to_string(stats.messages.size()));
  for (const std::string& m : stats.messages) fuzz::CheckNamesFileLine(m, path);
  return 0;
}
