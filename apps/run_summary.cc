#include "apps/run_summary.h"

#include <cstdio>

#include "core/file_util.h"

namespace skygraph {
namespace {

nlohmann::ordered_json Stats(const ErrorStats& e) {
  return {{"mean", e.mean}, {"std", e.std}, {"rms", e.rms}, {"p50", e.p50}, {"p95", e.p95}, {"max", e.max}};
}

nlohmann::ordered_json ModeJson(const ModeSummary& m, bool has_truth) {
  nlohmann::ordered_json j = {{"epochs", m.epochs}, {"solved", m.solved}, {"availability", m.availability}};
  if (has_truth) {
    j["truth_epochs"] = m.truth_epochs;
    j["truth_solved"] = m.truth_solved;
    j["truth_availability"] = m.truth_epochs > 0 ? static_cast<double>(m.truth_solved) / m.truth_epochs : 0.0;
    j["error_3d_m"] = Stats(m.error_3d_m);
    j["error_h_m"] = Stats(m.error_h_m);
    j["pct_3d_below_15m"] = m.pct_3d_below_15m;
    j["pct_3d_below_30m"] = m.pct_3d_below_30m;
    j["pct_3d_above_40m"] = m.pct_3d_above_40m;
  }
  if (m.prior_resets) j["prior_resets"] = *m.prior_resets;
  if (m.tdcp) {
    const TdcpStats& t = *m.tdcp;
    nlohmann::ordered_json slips = nlohmann::ordered_json::object();
    for (const auto& [sat, n] : t.slips) slips[sat.ToString()] = n;
    j["tdcp"] = {{"candidates", t.candidates},     {"used", t.used},
                 {"slips_lli", t.slips_lli},       {"slips_half_cycle", t.slips_half_cycle},
                 {"slips_doppler", t.slips_doppler}, {"slips", slips}};
  }
  j["solver_time_s"] = m.time_s;
  return j;
}

}  // namespace

nlohmann::ordered_json SummaryJson(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["status"] = s.error.empty() ? "ok" : "failed";
  if (!s.error.empty()) j["error"] = s.error;
  nlohmann::ordered_json& modes = j["modes"] = nlohmann::ordered_json::object();
  for (const ModeSummary& m : s.modes) modes[m.name] = ModeJson(m, s.has_truth);
  j["input"] = {{"epochs", s.epochs},
                {"epochs_skipped", s.obs_stats.epochs_skipped},
                {"event_records", s.obs_stats.event_records},
                {"satellites_without_code", s.obs_stats.satellites_without_code},
                {"nav_records", s.nav_stats.records},
                {"nav_records_skipped", s.nav_stats.records_skipped},
                {"nlos_marks_applied", s.nlos_marks_applied},
                {"nlos_marks_possible_bus", s.nlos_marks_possible_bus},
                {"nlos_marks_near_boundary", s.nlos_marks_near_boundary},
                {"nlos_possible_kept_by_pseudorange", s.nlos_possible_kept_by_pseudorange},
                {"nlos_possible_untested", s.nlos_possible_untested},
                {"nlos_possible_strong_late", s.nlos_possible_strong_late},
                {"nlos_marks_unmatched", s.nlos_marks_unmatched},
                {"iono_source", IonoSourceName(s.iono_source)},
                {"iono_file", s.iono_file},
                {"iono_fallback_steps", s.nav_stats.iono_fallback_steps},
                {"bds_iono_source", IonoSourceName(s.bds_iono_source)},
                {"nav_ion_records", s.nav_stats.ion_records},
                {"dual_iono_restarts", s.dual_iono_restarts}};
  const InputFaults& f = s.faults;
  j["faults"] = {{"epochs_out_of_order", f.epochs_out_of_order},
                 {"receiver_clock_jumps", f.receiver_clock_jumps},
                 {"satellites_no_ephemeris", f.satellites_no_ephemeris},
                 {"satellites_unhealthy", f.satellites_unhealthy},
                 {"satellites_ephemeris_too_old", f.satellites_ephemeris_too_old},
                 {"satellites_bad_value", f.satellites_bad_value},
                 {"satellites_without_cn0", f.satellites_without_cn0},
                 {"epochs_below_4_satellites", f.epochs_below_4_satellites},
                 {"obs_long_lines", s.obs_stats.long_lines},
                 {"lidar_scans_unreadable", f.lidar_scans_unreadable},
                 {"lidar_epochs_without_attitude", f.lidar_epochs_without_attitude},
                 {"lidar_scans_unused", f.lidar_scans_unused},
                 {"lidar_points_dropped", f.lidar_points_dropped},
                 {"epochs_without_truth", f.epochs_without_truth}};
  if (s.has_nlos_score) {
    j["nlos"] = {{"precision", s.nlos.precision()}, {"recall", s.nlos.recall()},
                 {"marked", s.nlos.marked},         {"blocked", s.nlos.blocked},
                 {"true_positive", s.nlos.true_positive}, {"epochs", s.nlos.epochs},
                 {"lidar_epochs", s.lidar_epochs}};
  }
  j["time_s"] = {{"read_nav", s.read_time_s}, {"total", s.total_time_s}};
  return j;
}

Status WriteSummaryJson(const std::string& path, const RunSummary& summary, const nlohmann::ordered_json& settings) {
  nlohmann::ordered_json j = SummaryJson(summary);
  if (!settings.is_null()) j["settings"] = settings;
  return WriteJsonFile(path, j);
}

Status WriteJsonFile(const std::string& path, const nlohmann::ordered_json& json) {
  auto file = OutputFile::Open(path);
  if (!file.ok()) return file.status();
  std::fputs((json.dump(2) + "\n").c_str(), file.value()->get());
  return file.value()->Close();
}

std::string FormatSummaryTable(const RunSummary& s) {
  std::string out;
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%-12s %7s %7s %7s", "mode", "epochs", "solved", "avail%");
  out += buf;
  if (s.has_truth) {
    std::snprintf(buf, sizeof(buf), " %8s %8s %8s %8s %8s %7s %7s %7s", "mean3D", "std3D", "rms3D", "p95_3D",
                  "rmsH", "<15m%", "<30m%", ">40m%");
    out += buf;
  }
  out += "\n";
  for (const ModeSummary& m : s.modes) {
    std::snprintf(buf, sizeof(buf), "%-12s %7d %7d %7.2f", m.name.c_str(), m.epochs, m.solved, 100.0 * m.availability);
    out += buf;
    if (s.has_truth) {
      std::snprintf(buf, sizeof(buf), " %8.2f %8.2f %8.2f %8.2f %8.2f %7.2f %7.2f %7.2f", m.error_3d_m.mean,
                    m.error_3d_m.std, m.error_3d_m.rms, m.error_3d_m.p95, m.error_h_m.rms, m.pct_3d_below_15m,
                    m.pct_3d_below_30m, m.pct_3d_above_40m);
      out += buf;
    }
    out += "\n";
  }
  std::snprintf(buf, sizeof(buf), "epochs read %d, skipped %d; errors over %s\n", s.epochs, s.obs_stats.epochs_skipped,
                s.has_truth ? "solved epochs with truth (metres)" : "- (no truth given)");
  out += buf;
  if (s.has_nlos_score) {
    std::snprintf(buf, sizeof(buf),
                  "NLOS marks vs blocked.csv: precision %.3f, recall %.3f (marked %d, blocked %d, LiDAR epochs %d)\n",
                  s.nlos.precision(), s.nlos.recall(), s.nlos.marked, s.nlos.blocked, s.lidar_epochs);
    out += buf;
  }
  return out;
}

}  // namespace skygraph
