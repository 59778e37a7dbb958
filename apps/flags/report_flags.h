// The report's options (apps/report/report.h ReportOptions): shared by
// skygraph_report and by skygraph_solve / skygraph_experiment --report.
#pragma once

#include "apps/flags/flag_group.h"
#include "apps/report/report.h"

namespace skygraph::flags {

const FlagGroup<report::ReportOptions>& ReportFlags();
Result<report::ReportOptions> ReportOptionsFromFlags();

}  // namespace skygraph::flags
