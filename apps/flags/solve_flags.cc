#include "apps/flags/solve_flags.h"

#include <algorithm>

#include "apps/flags/graph_flags.h"
#include "apps/flags/lidar_nlos_flags.h"
#include "apps/flags/measurement_flags.h"
#include "apps/flags/snapshot_flags.h"
#include "apps/log_reader.h"
#include "apps/solve_mode.h"

namespace skygraph::flags {
namespace {

std::string ModesHelp() {
  std::string names;
  for (const std::string& n : SolveModeNames()) names += (names.empty() ? "" : ", ") + n;
  return "comma-separated modes: " + names +
         " (snapshot: docs/snapshot_solvers.md; factor graph: docs/factor_graph.md)";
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
          Custom<S, bool>(
              "sat_csv", "also write <mode>_sats.csv (one row per satellite and epoch)",
              [](const S& o) { return std::find(o.formats.begin(), o.formats.end(), "sats") != o.formats.end(); },
              [](const bool& on, S* o) {
                const auto it = std::find(o->formats.begin(), o->formats.end(), "sats");
                if (on && it == o->formats.end()) o->formats.push_back("sats");
                if (!on && it != o->formats.end()) o->formats.erase(it);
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
