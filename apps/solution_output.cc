#include "apps/solution_output.h"

namespace skygraph {

const std::vector<OutputFormat>& OutputFormats() {
  static const std::vector<OutputFormat> kFormats = {
      {"pos", "<mode>.pos: RTKLIB solution format, one line per usable epoch", OpenPosOutput},
      {"csv", "<mode>.csv: one row per epoch, usable or not", OpenEpochCsvOutput},
      {"sats", "<mode>_sats.csv: one row per satellite and epoch", OpenSatCsvOutput},
  };
  return kFormats;
}

const OutputFormat* FindOutputFormat(const std::string& name) {
  for (const OutputFormat& f : OutputFormats()) {
    if (name == f.name) return &f;
  }
  return nullptr;
}

}  // namespace skygraph
