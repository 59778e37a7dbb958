// Flags of the factor-graph modes fgo, fgo_ne, window, window_ne
// (factors/graph_options.h GraphOptions; docs/factor_graph.md chose the defaults).
#pragma once

#include "apps/flags/flag_group.h"
#include "factors/graph_options.h"

namespace skygraph::flags {

const FlagGroup<GraphOptions>& GraphFlags();
// Masks and weighting (GraphOptions::snapshot) stay default: the solve run
// copies its snapshot options into them.
Result<GraphOptions> GraphOptionsFromFlags();

}  // namespace skygraph::flags
