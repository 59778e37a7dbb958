#include "perception/scan_io.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <lzf.h>

#include "core/fixed_width.h"

namespace skygraph::perception {
namespace {

struct PcdField {
  std::string name;
  int size = 4;
  char type = 'F';
  int count = 1;
  int offset = 0;  // bytes from the start of a point (binary layout)
};

// Values per field at most (a PCD descriptor field such as FPFH has 33):
// keeps the point size within an int.
constexpr long kMaxFieldCount = 1 << 16;
constexpr size_t kMaxFields = 1024;

struct PcdHeader {
  std::vector<PcdField> fields;
  long width = -1, height = 1, points = -1;
  std::string data;      // ascii, binary, binary_compressed
  long body_offset = 0;  // bytes
  int data_line = 0;     // line of the DATA entry
  int point_bytes = 0;
  int Index(const std::string& name) const {
    for (size_t i = 0; i < fields.size(); ++i) {
      if (fields[i].name == name) return static_cast<int>(i);
    }
    return -1;
  }
};

// A text line of a PCD file is at most this long (a header line, or an
// ascii point of kMaxFields x kMaxFieldCount values would be far longer than
// any real one): a file of zeros or of random bytes is refused without being
// read into memory.
constexpr size_t kMaxPcdLineBytes = size_t{1} << 20;

// std::getline keeping at most kMaxPcdLineBytes: false at the end of the
// stream; *too_long when the line is longer (the rest is left unread).
bool GetLine(std::istream& in, std::string* line, bool* too_long) {
  line->clear();
  *too_long = false;
  std::streambuf* buf = in.rdbuf();
  bool any = false;
  for (int c = buf->sbumpc(); c != std::char_traits<char>::eof(); c = buf->sbumpc()) {
    any = true;
    if (c == '\n') return true;
    if (line->size() >= kMaxPcdLineBytes) {
      *too_long = true;
      return true;
    }
    line->push_back(static_cast<char>(c));
  }
  if (!any) in.setstate(std::ios::eofbit | std::ios::failbit);
  return any;
}

std::string Where(const std::string& path, int line, const std::string& what) {
  return path + ":" + std::to_string(line) + ": " + what;
}

bool ParseLong(const std::string& s, long* v) {
  char* end = nullptr;
  errno = 0;
  *v = std::strtol(s.c_str(), &end, 10);
  return errno == 0 && end != s.c_str() && *end == '\0';
}

Result<PcdHeader> ReadPcdHeader(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result<PcdHeader>::Error(path + ": cannot open: " + std::strerror(errno));
  PcdHeader h;
  std::string line;
  int line_no = 0;
  std::vector<std::string> sizes, types, counts;
  bool too_long = false;
  while (GetLine(in, &line, &too_long)) {
    ++line_no;
    if (too_long) {
      return Result<PcdHeader>::Error(Where(path, line_no, "header line longer than " +
                                                               std::to_string(kMaxPcdLineBytes) + " bytes: not a PCD file"));
    }
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    std::vector<std::string> values;
    for (std::string v; ss >> v;) values.push_back(v);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      for (const std::string& v : values) h.fields.push_back(PcdField{v, 4, 'F', 1, 0});
    } else if (key == "SIZE") {
      sizes = values;
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      counts = values;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      long v = 0;
      if (values.size() != 1 || !ParseLong(values[0], &v) || v < 0) {
        return Result<PcdHeader>::Error(Where(path, line_no, "expected one non-negative integer after " + key));
      }
      (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = v;
    } else if (key == "DATA") {
      if (values.size() != 1 || (values[0] != "ascii" && values[0] != "binary" && values[0] != "binary_compressed")) {
        return Result<PcdHeader>::Error(Where(path, line_no, "expected DATA ascii|binary|binary_compressed"));
      }
      h.data = values[0];
      h.data_line = line_no;
      h.body_offset = static_cast<long>(in.tellg());
      if (h.body_offset < 0) {  // DATA was the last line, without a body
        in.clear();
        in.seekg(0, std::ios::end);
        h.body_offset = static_cast<long>(in.tellg());
      }
      break;
    } else {
      return Result<PcdHeader>::Error(Where(path, line_no, "unknown PCD header entry " + QuoteField(key, 40)));
    }
  }
  if (h.data.empty()) return Result<PcdHeader>::Error(path + ":" + std::to_string(line_no) + ": no DATA line: not a PCD file or truncated header");
  const size_t n = h.fields.size();
  if (n == 0) return Result<PcdHeader>::Error(path + ": header has no FIELDS");
  if (n > kMaxFields) return Result<PcdHeader>::Error(path + ": more than " + std::to_string(kMaxFields) + " FIELDS");
  if ((!sizes.empty() && sizes.size() != n) || (!types.empty() && types.size() != n) ||
      (!counts.empty() && counts.size() != n)) {
    return Result<PcdHeader>::Error(path + ": FIELDS, SIZE, TYPE and COUNT have different lengths");
  }
  int offset = 0;
  for (size_t i = 0; i < n; ++i) {
    PcdField& f = h.fields[i];
    long v = 0;
    if (!sizes.empty()) {
      if (!ParseLong(sizes[i], &v) || (v != 1 && v != 2 && v != 4 && v != 8)) {
        return Result<PcdHeader>::Error(path + ": bad SIZE '" + sizes[i] + "'");
      }
      f.size = static_cast<int>(v);
    }
    if (!types.empty()) {
      if (types[i].size() != 1 || std::strchr("FIU", types[i][0]) == nullptr) {
        return Result<PcdHeader>::Error(path + ": bad TYPE '" + types[i] + "'");
      }
      f.type = types[i][0];
    }
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      return Result<PcdHeader>::Error(path + ": field " + f.name + ": TYPE F needs SIZE 4 or 8, found " +
                                      std::to_string(f.size));
    }
    if (!counts.empty()) {
      if (!ParseLong(counts[i], &v) || v < 1 || v > kMaxFieldCount) {
        return Result<PcdHeader>::Error(path + ": bad COUNT '" + counts[i] + "' (1-" + std::to_string(kMaxFieldCount) + ")");
      }
      f.count = static_cast<int>(v);
    }
    f.offset = offset;
    offset += f.size * f.count;
  }
  h.point_bytes = offset;
  if (h.points < 0) {
    if (h.height > 0 && h.width > std::numeric_limits<long>::max() / h.height) {
      return Result<PcdHeader>::Error(path + ": WIDTH x HEIGHT overflows");
    }
    h.points = h.width * h.height;
  }
  if (h.Index("x") < 0 || h.Index("y") < 0 || h.Index("z") < 0) {
    return Result<PcdHeader>::Error(path + ": fields x, y and z are required");
  }
  for (const char* name : {"x", "y", "z"}) {
    const PcdField& f = h.fields[h.Index(name)];
    if (f.type != 'F' || f.count != 1) return Result<PcdHeader>::Error(path + ": field " + name + " must be float32/float64 with COUNT 1");
  }
  return h;
}

double FieldValue(const uint8_t* p, const PcdField& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 8) {
        double d;
        std::memcpy(&d, p, 8);
        return d;
      } else {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
    case 'U':
      if (f.size == 1) return *p;
      if (f.size == 2) { uint16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 8) { uint64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      { uint32_t v; std::memcpy(&v, p, 4); return v; }
    default:
      if (f.size == 1) return static_cast<int8_t>(*p);
      if (f.size == 2) { int16_t v; std::memcpy(&v, p, 2); return v; }
      if (f.size == 8) { int64_t v; std::memcpy(&v, p, 8); return static_cast<double>(v); }
      { int32_t v; std::memcpy(&v, p, 4); return v; }
  }
}

// Indices of the optional fields in the header (-1: absent).
struct OptionalFields {
  int intensity = -1, ring = -1, time = -1;
  explicit OptionalFields(const PcdHeader& h) : intensity(h.Index("intensity")), ring(h.Index("ring")), time(h.Index("time")) {}
};

// Appends one point. A point with a non-finite coordinate or time is dropped
// and counted, as is one whose float64 coordinate or time overflows the
// float32 of Scan (|v| > 3.4e38); false (an error for the caller) when its
// ring is not a beam number.
bool AddPoint(double x, double y, double z, const OptionalFields& has, double intensity, double ring, double time,
              Scan* scan) {
  if (has.ring >= 0 && !(ring >= 0.0 && ring <= 65535.0 && ring == std::floor(ring))) return false;
  const auto fits = [](double v) { return std::isfinite(v) && std::abs(v) <= std::numeric_limits<float>::max(); };
  if (!fits(x) || !fits(y) || !fits(z) || (has.time >= 0 && !fits(time))) {
    ++scan->nonfinite_dropped;
    return true;
  }
  scan->points.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (has.intensity >= 0) {
    scan->intensity.push_back(fits(intensity) ? static_cast<float>(intensity)
                                              : std::numeric_limits<float>::quiet_NaN());
  }
  if (has.ring >= 0) scan->ring.push_back(static_cast<uint16_t>(ring));
  if (has.time >= 0) scan->time_s.push_back(static_cast<float>(time));
  return true;
}

std::string BadRing(double ring) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "ring %g is not a beam number (0-65535)", ring);
  return buf;
}

Status ReadAsciiBody(const std::string& path, const PcdHeader& h, Scan* scan) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(h.body_offset);
  const int ix = h.Index("x"), iy = h.Index("y"), iz = h.Index("z");
  const OptionalFields has(h);
  // Column of each field's first value.
  std::vector<int> column(h.fields.size());
  int columns = 0;
  for (size_t i = 0; i < h.fields.size(); ++i) {
    column[i] = columns;
    columns += h.fields[i].count;
  }
  std::string line;
  int line_no = h.data_line;
  long read = 0;
  std::vector<double> v(columns);
  bool too_long = false;
  while (read < h.points && GetLine(in, &line, &too_long)) {
    ++line_no;
    if (too_long) {
      return Status::Error(Where(path, line_no, "line longer than " + std::to_string(kMaxPcdLineBytes) + " bytes"));
    }
    const char* s = line.c_str();
    int c = 0;
    for (; c < columns; ++c) {
      while (*s == ' ' || *s == '\t') ++s;
      if (*s == '\0' || *s == '\r') break;
      char* end = nullptr;
      v[c] = std::strtod(s, &end);  // accepts nan and inf: dropped below with a count
      if (end == s || (*end != ' ' && *end != '\t' && *end != '\0' && *end != '\r')) {
        return Status::Error(Where(path, line_no, "expected " + std::to_string(columns) + " numbers, column " +
                                                      std::to_string(c + 1) + " is not a number"));
      }
      s = end;
    }
    if (c < columns) {
      return Status::Error(Where(path, line_no, "expected " + std::to_string(columns) + " numbers, found " + std::to_string(c)));
    }
    const auto value = [&](int field) { return field >= 0 ? v[column[field]] : 0.0; };
    if (!AddPoint(v[column[ix]], v[column[iy]], v[column[iz]], has, value(has.intensity), value(has.ring),
                  value(has.time), scan)) {
      return Status::Error(Where(path, line_no, BadRing(value(has.ring))));
    }
    ++read;
  }
  if (read < h.points) {
    return Status::Error(Where(path, line_no, "truncated: header announces " + std::to_string(h.points) +
                                                  " points, file has " + std::to_string(read)));
  }
  return Status::Ok();
}

// binary: point-major records of point_bytes; binary_compressed: two
// uint32 sizes (compressed, uncompressed), then LZF data that decompresses
// to the fields one after another (all x, then all y, ...).
Status ReadBinaryBody(const std::string& path, const PcdHeader& h, Scan* scan) {
  const size_t n = static_cast<size_t>(h.points);
  const size_t bytes = n * static_cast<size_t>(h.point_bytes);
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const size_t file_bytes = static_cast<size_t>(std::max<std::streamoff>(0, in.tellg()));
  const size_t available = file_bytes > static_cast<size_t>(h.body_offset) ? file_bytes - h.body_offset : 0;
  in.seekg(h.body_offset);
  // A header may lie about its point count: check against the file before allocating.
  // LZF expands at most ~100-fold (a 3-byte back reference copies 264 bytes).
  if (bytes / static_cast<size_t>(h.point_bytes) != n ||
      (h.data == "binary" ? bytes > available : bytes > 128 * available + 64)) {
    return Status::Error(path + ": truncated: header announces " + std::to_string(h.points) + " points of " +
                         std::to_string(h.point_bytes) + " bytes, the file has " + std::to_string(available) +
                         " bytes of data");
  }
  std::vector<uint8_t> body(bytes);
  if (h.data == "binary") {
    in.read(reinterpret_cast<char*>(body.data()), static_cast<std::streamsize>(bytes));
    const size_t got = static_cast<size_t>(in.gcount());
    if (got != bytes) {
      return Status::Error(path + ": truncated: header announces " + std::to_string(h.points) + " points of " +
                           std::to_string(h.point_bytes) + " bytes (" + std::to_string(bytes) +
                           " bytes), the file has " + std::to_string(got) + " bytes of data");
    }
  } else {
    uint32_t sizes[2] = {0, 0};
    in.read(reinterpret_cast<char*>(sizes), sizeof(sizes));
    if (in.gcount() != static_cast<std::streamsize>(sizeof(sizes))) {
      return Status::Error(path + ": truncated: binary_compressed body without its size fields");
    }
    if (sizes[1] != bytes) {
      return Status::Error(path + ": binary_compressed body decompresses to " + std::to_string(sizes[1]) +
                           " bytes, the header announces " + std::to_string(h.points) + " points of " +
                           std::to_string(h.point_bytes) + " bytes");
    }
    if (sizes[0] > available) {
      return Status::Error(path + ": truncated: binary_compressed body announces " + std::to_string(sizes[0]) +
                           " compressed bytes, the file has " + std::to_string(available));
    }
    if (sizes[0] == 0 && bytes > 0) {
      // liblzf reads its first control byte before it checks the length.
      return Status::Error(path + ": corrupted binary_compressed body (no LZF data for " + std::to_string(bytes) +
                           " bytes)");
    }
    std::vector<uint8_t> packed(sizes[0]);
    in.read(reinterpret_cast<char*>(packed.data()), static_cast<std::streamsize>(packed.size()));
    if (static_cast<size_t>(in.gcount()) != packed.size()) {
      return Status::Error(path + ": truncated: binary_compressed body announces " + std::to_string(sizes[0]) +
                           " compressed bytes, the file has " + std::to_string(in.gcount()));
    }
    std::vector<uint8_t> by_field(bytes);
    // liblzf (Debian liblzf-dev), the codec PCL itself uses for binary_compressed.
    const unsigned int decoded =
        bytes == 0 ? 0
                   : lzf_decompress(packed.data(), static_cast<unsigned int>(packed.size()), by_field.data(),
                                    static_cast<unsigned int>(by_field.size()));
    if (decoded != bytes) {
      return Status::Error(path + ": corrupted binary_compressed body (LZF data does not decode to " +
                           std::to_string(bytes) + " bytes)");
    }
    size_t src = 0;
    for (const PcdField& f : h.fields) {
      const size_t fb = static_cast<size_t>(f.size) * f.count;
      for (size_t k = 0; k < n; ++k) std::memcpy(&body[k * h.point_bytes + f.offset], &by_field[src + k * fb], fb);
      src += n * fb;
    }
  }
  const PcdField &x = h.fields[h.Index("x")], &y = h.fields[h.Index("y")], &z = h.fields[h.Index("z")];
  const OptionalFields has(h);
  scan->points.reserve(n);
  if (has.intensity >= 0) scan->intensity.reserve(n);
  if (has.ring >= 0) scan->ring.reserve(n);
  if (has.time >= 0) scan->time_s.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    const uint8_t* p = body.data() + k * h.point_bytes;
    const auto value = [&](int field) { return field >= 0 ? FieldValue(p + h.fields[field].offset, h.fields[field]) : 0.0; };
    if (!AddPoint(FieldValue(p + x.offset, x), FieldValue(p + y.offset, y), FieldValue(p + z.offset, z), has,
                  value(has.intensity), value(has.ring), value(has.time), scan)) {
      return Status::Error(path + ": point " + std::to_string(k) + ": " + BadRing(value(has.ring)));
    }
  }
  return Status::Ok();
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Status CheckNotEmpty(const Scan& scan) {
  if (!scan.points.empty()) return Status::Ok();
  if (scan.nonfinite_dropped > 0) {
    return Status::Error(scan.path + ": no finite point (" + std::to_string(scan.nonfinite_dropped) +
                         " points with NaN or infinite coordinates)");
  }
  return Status::Error(scan.path + ": empty scan (0 points)");
}

}  // namespace

bool IsScanFile(const std::string& path) { return EndsWith(path, ".pcd") || EndsWith(path, ".bin"); }

Result<Scan> ReadPcd(const std::string& path) {
  auto header = ReadPcdHeader(path);
  if (!header.ok()) return header.status();
  const PcdHeader& h = header.value();
  Scan scan;
  scan.path = path;
  if (h.points > 0) {
    const Status s = h.data == "ascii" ? ReadAsciiBody(path, h, &scan) : ReadBinaryBody(path, h, &scan);
    if (!s.ok()) return s;
  }
  const Status s = CheckNotEmpty(scan);
  if (!s.ok()) return s;
  return scan;
}

Result<Scan> ReadKittiBin(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (f == nullptr) return Result<Scan>::Error(path + ": cannot open: " + std::strerror(errno));
  std::vector<float> buf;
  float chunk[4096];
  size_t got = 0;
  while ((got = std::fread(chunk, sizeof(float), 4096, f)) > 0) buf.insert(buf.end(), chunk, chunk + got);
  const bool partial_float = std::ftell(f) % 4 != 0;
  const long bytes = std::ftell(f);
  std::fclose(f);
  if (partial_float || buf.size() % 4 != 0) {
    return Result<Scan>::Error(path + ": truncated: " + std::to_string(bytes) +
                               " bytes is not a multiple of 16 (float32 x, y, z, intensity per point)");
  }
  Scan scan;
  scan.path = path;
  scan.points.reserve(buf.size() / 4);
  scan.intensity.reserve(buf.size() / 4);
  OptionalFields has{PcdHeader{}};
  has.intensity = 3;
  for (size_t k = 0; k + 3 < buf.size(); k += 4) AddPoint(buf[k], buf[k + 1], buf[k + 2], has, buf[k + 3], 0.0, 0.0, &scan);
  const Status s = CheckNotEmpty(scan);
  if (!s.ok()) return s;
  return scan;
}

Result<Scan> ReadScan(const std::string& path) {
  if (EndsWith(path, ".pcd")) return ReadPcd(path);
  if (EndsWith(path, ".bin")) return ReadKittiBin(path);
  return Result<Scan>::Error(path + ": unknown scan format (expected .pcd or KITTI .bin)");
}

Status WritePcdAscii(const std::string& path, const Points& points, const std::vector<float>& intensity) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  std::fprintf(f,
               "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\n"
               "TYPE F F F F\nCOUNT 1 1 1 1\nWIDTH %zu\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %zu\nDATA ascii\n",
               points.size(), points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    std::fprintf(f, "%.4f %.4f %.4f %.1f\n", points[k].x(), points[k].y(), points[k].z(),
                 k < intensity.size() ? intensity[k] : 0.0f);
  }
  const bool bad = std::ferror(f) != 0;
  return std::fclose(f) != 0 || bad ? Status::Error(path + ": write error") : Status::Ok();
}

Status WritePcdBinary(const std::string& path, const Scan& scan) {
  const size_t n = scan.points.size();
  const bool has_i = !scan.intensity.empty(), has_r = !scan.ring.empty(), has_t = !scan.time_s.empty();
  if ((has_i && scan.intensity.size() != n) || (has_r && scan.ring.size() != n) || (has_t && scan.time_s.size() != n)) {
    return Status::Error(path + ": cannot write: the per-point fields do not have one value per point");
  }
  std::string fields = "x y z", sizes = "4 4 4", types = "F F F", counts = "1 1 1";
  size_t record = 12;
  const auto add = [&](const char* name, const char* size, const char* type, size_t bytes) {
    fields += std::string(" ") + name;
    sizes += std::string(" ") + size;
    types += std::string(" ") + type;
    counts += " 1";
    record += bytes;
  };
  if (has_i) add("intensity", "4", "F", 4);
  if (has_r) add("ring", "2", "U", 2);
  if (has_t) add("time", "4", "F", 4);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return Status::Error(path + ": cannot write: " + std::strerror(errno));
  std::fprintf(f,
               "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS %s\nSIZE %s\nTYPE %s\nCOUNT %s\n"
               "WIDTH %zu\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS %zu\nDATA binary\n",
               fields.c_str(), sizes.c_str(), types.c_str(), counts.c_str(), n, n);
  std::vector<uint8_t> body(n * record);
  for (size_t k = 0; k < n; ++k) {
    uint8_t* p = body.data() + k * record;
    std::memcpy(p, scan.points[k].data(), 12);
    p += 12;
    if (has_i) {
      std::memcpy(p, &scan.intensity[k], 4);
      p += 4;
    }
    if (has_r) {
      std::memcpy(p, &scan.ring[k], 2);
      p += 2;
    }
    if (has_t) std::memcpy(p, &scan.time_s[k], 4);
  }
  if (!body.empty()) std::fwrite(body.data(), 1, body.size(), f);
  const bool bad = std::ferror(f) != 0;
  return std::fclose(f) != 0 || bad ? Status::Error(path + ": write error") : Status::Ok();
}

}  // namespace skygraph::perception
