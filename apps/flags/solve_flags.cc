#include "apps/flags/solve_flags.h"

#include <algorithm>

#include "apps/flags/graph_flags.h"
#include "apps/flags/lidar_nlos_flags.h"
#include "apps/flags/measurement_flags.h"
#include "apps/flags/progress_flags.h"
#include "apps/flags/snapshot_flags.h"
#include "apps/log_reader.h"
#include "apps/solution_output.h"
#include "apps/solve_mode.h"

namespace skygraph::flags {
namespace {

std::string ModesHelp() {
  std::string names;
  for (const std::string& n : SolveModeNames()) names += (names.empty() ? "" : ", ") + n;
  return "comma-separated modes: " + names +
         " (snapshot: docs/snapshot_solvers.md; factor graph: docs/factor_graph.md)";
}

std::string FormatsHelp() {
  std::string names;
  for (const OutputFormat& f : OutputFormats()) names += std::string(names.empty() ? "" : "; ") + f.name + " " + f.description;
  return "comma-separated files written per mode: " + names + " (docs/skygraph_solve.md)";
}

}  // namespace

const FlagGroup<SolveConfig>& SolveRunFlags() {
  using S = SolveConfig;
  static const FlagGroup<S> group(
      "solve", "solve run (apps/solve_config.h SolveConfig)",
      {
          Field("modes", ModesHelp(), &S::modes),
          Custom<S, std::string>(
              "exclude_sats", "satellites marked NLOS at every epoch (the *_ne modes drop them), e.g. G23,G26,C07",
              [](const S& o) {
                std::string text;
                for (const SatId& s : o.exclude_sats) text += (text.empty() ? "" : ",") + s.ToString();
                return text;
              },
              [](const std::string& text, S* o) {
                auto sats = ParseSatList(text);
                if (!sats.ok()) return sats.status();
                o->exclude_sats = sats.value();
                return Status::Ok();
              }),
          Field("nlos_file", "per-epoch NLOS marks: CSV gps_week,gps_tow_s,sat[,state,reason] (nlos.csv layout)",
                &S::nlos_file),
          Choice("pos_format", "format of <mode>.pos: xyz (ECEF) or llh",
                 std::vector<std::pair<std::string, PosFormat>>{{"xyz", PosFormat::kXyz}, {"llh", PosFormat::kLlh}},
                 &S::pos_format),
          Field("formats", FormatsHelp(), &S::formats),
          Custom<S, bool>(
              "sat_csv", "also write <mode>_sats.csv (one row per satellite and epoch; adds sats to --formats)",
              [](const S& o) { return std::find(o.formats.begin(), o.formats.end(), "sats") != o.formats.end(); },
              [](const bool& on, S* o) {
                if (on && std::find(o->formats.begin(), o->formats.end(), "sats") == o->formats.end()) {
                  o->formats.push_back("sats");
                }
                return Status::Ok();
              }),
          Custom<S, std::string>(
              "second_frequency",
              "second code of the dual-frequency ionosphere: default (GPS L2 then L5, GLONASS G2, Galileo E5a then "
              "E5b, BeiDou B3I then B2I) or rtklib243 (L2, G2, E5b, B2I: rnx2rtkp's l1+l2)",
              [](const S& o) {
                return std::string(o.obs_codes.second == ObsCodePriority::Rtklib243SecondCodes() ? "rtklib243"
                                                                                                  : "default");
              },
              [](const std::string& text, S* o) {
                if (text == "rtklib243") o->obs_codes.second = ObsCodePriority::Rtklib243SecondCodes();
                else if (text == "default") o->obs_codes.second = ObsCodePriority::DefaultSecondCodes();
                else return Status::Error("expected default or rtklib243");
                return Status::Ok();
              }),
          Field("max_epochs", "stop after this many epochs (0: all)", &S::max_epochs),
      });
  return group;
}

std::vector<const FlagGroupBase*> SolveFlagGroups() {
  return {&SolveRunFlags(), &MeasurementFlags(), &SnapshotFlags(), &GraphFlags()};
}

Result<SolveConfig> SolveConfigFromFlags(bool log_has_lidar) {
  SolveConfig c;
  const Status st = SolveRunFlags().Apply(&c);
  if (!st.ok()) return st;
  auto measurement = MeasurementOptionsFromFlags();
  if (!measurement.ok()) return measurement.status();
  auto snapshot = SnapshotOptionsFromFlags();
  if (!snapshot.ok()) return snapshot.status();
  auto graph = GraphOptionsFromFlags();
  if (!graph.ok()) return graph.status();
  auto lidar = LidarMarkOptionsFromFlags(snapshot->paper.threshold_dbhz);
  if (!lidar.ok()) return lidar.status();
  auto progress = ProgressOptionsFromFlags();
  if (!progress.ok()) return progress.status();
  c.progress = progress.value();
  c.measurement = measurement.value();
  c.snapshot = snapshot.value();
  c.graph = graph.value();
  c.lidar = lidar->marker;
  const std::string& method = lidar->nlos_method;
  if (method == "auto") c.nlos_method = log_has_lidar ? c.lidar.method : "";
  else if (method == "none") c.nlos_method = "";
  else c.nlos_method = method;
  return c;
}

}  // namespace skygraph::flags
