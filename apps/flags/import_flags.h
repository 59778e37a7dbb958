// Flags of skygraph_import (apps/import/importer.h ImportOptions): the
// recording, the topics, the time offset and the rig.
#pragma once

#include "apps/flags/flag_group.h"
#include "apps/import/importer.h"

namespace skygraph::flags {

const FlagGroup<import::ImportOptions>& ImportFlags();

}  // namespace skygraph::flags
