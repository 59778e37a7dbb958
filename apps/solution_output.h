// One interface for an output of a mode: a file that receives every final
// estimate of the mode. Formats now: RTKLIB .pos (pos_output.cc), the epoch
// CSV (epoch_csv_output.cc), the per-satellite CSV (sat_csv_output.cc). A
// new format is one new file and one line in OutputFormats()
// (solution_output.cc); SolveConfig::formats picks them by name.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/solve_mode.h"
#include "core/solution_io.h"
#include "core/status.h"

namespace skygraph {

// The solution's error against the truth, ENU at the truth point, metres.
struct TruthError {
  double e3d_m = 0.0;
  double horizontal_m = 0.0;
  double up_m = 0.0;
};

// Where and for what mode an output is opened.
struct OutputTarget {
  std::string dir;
  std::string mode;            // file names <mode>.pos, <mode>.csv, ...
  bool has_dynamics = false;   // graph modes (SolveMode::has_dynamics)
  PosFormat pos_format = PosFormat::kXyz;
  std::vector<std::string> header;  // comment lines, for formats that have a header
};

class SolutionOutput {
 public:
  virtual ~SolutionOutput() = default;
  // error: present when the solution is usable and the truth covers it.
  virtual void Write(const ModeEpoch& epoch, const std::optional<TruthError>& error) = 0;
  virtual Status Close() = 0;  // reports any write error with the path
};

struct OutputFormat {
  const char* name;         // SolveConfig::formats
  const char* description;  // docs/skygraph_solve.md, "outputs"
  Result<std::unique_ptr<SolutionOutput>> (*open)(const OutputTarget& target);
};
const std::vector<OutputFormat>& OutputFormats();
const OutputFormat* FindOutputFormat(const std::string& name);  // nullptr when unknown

// The formats (one file each).
Result<std::unique_ptr<SolutionOutput>> OpenPosOutput(const OutputTarget& target);
Result<std::unique_ptr<SolutionOutput>> OpenEpochCsvOutput(const OutputTarget& target);
Result<std::unique_ptr<SolutionOutput>> OpenSatCsvOutput(const OutputTarget& target);

}  // namespace skygraph
