#include "apps/flags/progress_flags.h"

namespace skygraph::flags {

const FlagGroup<ProgressOptions>& ProgressFlags() {
  using P = ProgressOptions;
  static const FlagGroup<P> group(
      "progress", "progress (core/progress.h ProgressOptions)",
      {
          Choice("progress",
                 "progress bar with the rate and the time left on stderr: auto (only when stderr is a terminal), "
                 "on, off",
                 ProgressModeName, {ProgressMode::kAuto, ProgressMode::kOn, ProgressMode::kOff}, &P::mode),
      });
  return group;
}

Result<ProgressOptions> ProgressOptionsFromFlags() { return OptionsFromFlags(ProgressFlags()); }

}  // namespace skygraph::flags
