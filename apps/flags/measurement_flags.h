// Flags of the measurement model (core/measurement.h MeasurementOptions):
// constellations, ionosphere, troposphere, group delays.
#pragma once

#include "apps/flags/flag_group.h"
#include "core/measurement.h"

namespace skygraph::flags {

const FlagGroup<MeasurementOptions>& MeasurementFlags();
Result<MeasurementOptions> MeasurementOptionsFromFlags();

}  // namespace skygraph::flags
