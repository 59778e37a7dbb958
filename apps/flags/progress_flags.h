// --progress=auto|on|off (core/progress.h ProgressOptions): one registration
// shared by every program; the bar goes to stderr.
#pragma once

#include "apps/flags/flag_group.h"
#include "core/progress.h"

namespace skygraph::flags {

const FlagGroup<ProgressOptions>& ProgressFlags();
Result<ProgressOptions> ProgressOptionsFromFlags();

}  // namespace skygraph::flags
