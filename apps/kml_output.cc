// <mode>.kml: KML 2.2 (docs/skygraph_solve.md): one Placemark with the
// mode's LineString (every usable epoch, lon,lat,height with the
// ellipsoidal height), then, where the truth gives a 3D error, a Folder
// "3D error" of Point placemarks coloured by the error in the bins of
// Table II (< 5 m, 5-15 m, 15-30 m, 30-40 m, > 40 m), each with its time
// (UTC) and error. No icon is fetched: the viewer's default icon, tinted.
#include <cstdio>
#include <vector>

#include "apps/solution_output.h"
#include "apps/track_text.h"
#include "core/file_util.h"

namespace skygraph {
namespace {

struct ErrorBin {
  double below_m;
  const char* id;
  const char* color;  // KML aabbggrr
  const char* label;
};
constexpr ErrorBin kBins[] = {
    {5.0, "e5", "ff00c000", "3D error < 5 m"},       {15.0, "e15", "ff00ffff", "3D error 5-15 m"},
    {30.0, "e30", "ff0080ff", "3D error 15-30 m"},   {40.0, "e40", "ff0000ff", "3D error 30-40 m"},
    {1e300, "e40plus", "ffff00a0", "3D error > 40 m"},
};

class KmlOutput : public SolutionOutput {
 public:
  KmlOutput(std::unique_ptr<OutputFile> file, std::string mode) : file_(std::move(file)), mode_(std::move(mode)) {}
  void Write(const ModeEpoch& epoch, const std::optional<TruthError>& error) override {
    const EpochSolution& s = epoch.solution;
    if (!s.usable) return;
    const LatLonDeg p = ToLatLonDeg(s.pos_ecef_m);
    char buf[128];
    std::snprintf(buf, sizeof(buf), "%.9f,%.9f,%.4f\n", p.lon_deg, p.lat_deg, p.height_m);
    track_ += buf;
    if (error) points_.push_back({s.solution_time, buf, error->e3d_m});
  }
  Status Close() override;

 private:
  struct Point {
    GpsTime time;
    std::string coordinates;
    double error_m;
  };
  std::unique_ptr<OutputFile> file_;
  std::string mode_;
  std::string track_;
  std::vector<Point> points_;
};

Status KmlOutput::Close() {
  std::FILE* f = file_->get();
  const std::string name = XmlEscape(mode_);
  std::fprintf(f,
               "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n"
               "<Document>\n<name>skygraph %s</name>\n",
               name.c_str());
  std::fputs("<Style id=\"track\"><LineStyle><color>ffff6020</color><width>3</width></LineStyle></Style>\n", f);
  for (const ErrorBin& b : kBins) {
    std::fprintf(f, "<Style id=\"%s\"><IconStyle><color>%s</color><scale>0.6</scale></IconStyle></Style>\n", b.id,
                 b.color);
  }
  std::fprintf(f,
               "<Placemark>\n<name>%s</name>\n<styleUrl>#track</styleUrl>\n<LineString>\n<tessellate>1</tessellate>\n"
               "<coordinates>\n%s</coordinates>\n</LineString>\n</Placemark>\n",
               name.c_str(), track_.c_str());
  if (!points_.empty()) {
    std::fputs("<Folder>\n<name>3D error</name>\n", f);
    for (const Point& p : points_) {
      const ErrorBin* bin = &kBins[0];
      while (p.error_m >= bin->below_m) ++bin;
      std::string coordinates = p.coordinates;
      coordinates.pop_back();  // the newline
      std::fprintf(f,
                   "<Placemark><name>%.2f m</name><description>%s, %s</description><TimeStamp><when>%s</when>"
                   "</TimeStamp><styleUrl>#%s</styleUrl><Point><coordinates>%s</coordinates></Point></Placemark>\n",
                   p.error_m, name.c_str(), XmlEscape(bin->label).c_str(), IsoUtc(p.time).c_str(), bin->id, coordinates.c_str());
    }
    std::fputs("</Folder>\n", f);
  }
  std::fputs("</Document>\n</kml>\n", f);
  return file_->Close();
}

}  // namespace

Result<std::unique_ptr<SolutionOutput>> OpenKmlOutput(const OutputTarget& target) {
  auto file = OutputFile::Open(target.dir + "/" + target.mode + ".kml");
  if (!file.ok()) return file.status();
  return std::unique_ptr<SolutionOutput>(std::make_unique<KmlOutput>(std::move(file.value()), target.mode));
}

}  // namespace skygraph
