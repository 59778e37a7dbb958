// <mode>.gpx: GPX 1.1 (docs/skygraph_solve.md): one track (trk) named after
// the mode, one segment, one trkpt per usable epoch with lat/lon (WGS84
// degrees), ele (the ellipsoidal height: no geoid model), time (UTC, the
// clock-corrected solution time), fix 3d, sat, hdop, vdop, pdop.
#include <cstdio>

#include "apps/solution_output.h"
#include "apps/track_text.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

class GpxOutput : public SolutionOutput {
 public:
  explicit GpxOutput(std::unique_ptr<OutputFile> file) : file_(std::move(file)) {}
  void Write(const ModeEpoch& epoch, const std::optional<TruthError>&) override {
    const EpochSolution& s = epoch.solution;
    if (!s.usable) return;
    const LatLonDeg p = ToLatLonDeg(s.pos_ecef_m);
    std::fprintf(file_->get(),
                 "<trkpt lat=\"%.9f\" lon=\"%.9f\"><ele>%.4f</ele><time>%s</time><fix>3d</fix><sat>%d</sat>"
                 "<hdop>%.2f</hdop><vdop>%.2f</vdop><pdop>%.2f</pdop></trkpt>\n",
                 p.lat_deg, p.lon_deg, p.height_m, IsoUtc(s.solution_time).c_str(), s.num_used, s.hdop, s.vdop,
                 s.pdop);
  }
  Status Close() override {
    std::fputs("</trkseg>\n</trk>\n</gpx>\n", file_->get());
    return file_->Close();
  }

 private:
  std::unique_ptr<OutputFile> file_;
};

}  // namespace

Result<std::unique_ptr<SolutionOutput>> OpenGpxOutput(const OutputTarget& target) {
  auto file = OutputFile::Open(target.dir + "/" + target.mode + ".gpx");
  if (!file.ok()) return file.status();
  const std::string name = XmlEscape(target.mode);
  std::fprintf(file.value()->get(),
               "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
               "<gpx version=\"1.1\" creator=\"skygraph_solve\" xmlns=\"http://www.topografix.com/GPX/1/1\" "
               "xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" xsi:schemaLocation=\"http://www.topografix.com/"
               "GPX/1/1 http://www.topografix.com/GPX/1/1/gpx.xsd\">\n"
               "<metadata><name>skygraph %s</name></metadata>\n<trk>\n<name>%s</name>\n<trkseg>\n",
               name.c_str(), name.c_str());
  return std::unique_ptr<SolutionOutput>(std::make_unique<GpxOutput>(std::move(file.value())));
}

}  // namespace skygraph
