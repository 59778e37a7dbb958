// Flags of the snapshot solvers and the pseudorange weighting
// (core/snapshot_solver.h SnapshotOptions, core/weighting.h): the ESF masks
// and eq. (8). The graph modes take the same masks and weighting.
#pragma once

#include "apps/flags/flag_group.h"
#include "core/snapshot_solver.h"

namespace skygraph::flags {

const FlagGroup<SnapshotOptions>& SnapshotFlags();
// The mode field stays wls_esf (each mode sets its own).
Result<SnapshotOptions> SnapshotOptionsFromFlags();

}  // namespace skygraph::flags
