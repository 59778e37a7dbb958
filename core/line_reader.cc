#include "core/line_reader.h"

#include <algorithm>
#include <cstdio>
#include <algorithm>
#include <cstring>

#include <sys/stat.h>

#include <zlib.h>

namespace skygraph {
namespace {
constexpr int kBufferSize = 1 << 16;
}

Result<std::unique_ptr<LineReader>> LineReader::Open(const std::string& path) {
  FILE* probe = std::fopen(path.c_str(), "rb");
  if (probe == nullptr) {
    return Result<std::unique_ptr<LineReader>>::Error(path + ": cannot open: " + std::strerror(errno));
  }
  unsigned char magic[4] = {0, 0, 0, 0};
  const size_t n = std::fread(magic, 1, 4, probe);
  std::fclose(probe);
  if (n >= 2 && magic[0] == 0x1f && magic[1] == 0x9d) {
    return Result<std::unique_ptr<LineReader>>::Error(
        path + ":1: Unix compress (.Z) file: not supported, decompress it first (gzip -d)");
  }
  if (n >= 4 && magic[0] == 'P' && magic[1] == 'K' && magic[2] == 3 && magic[3] == 4) {
    return Result<std::unique_ptr<LineReader>>::Error(path + ":1: zip archive: not supported, unzip it first");
  }
  if (n >= 3 && magic[0] == 'B' && magic[1] == 'Z' && magic[2] == 'h') {
    return Result<std::unique_ptr<LineReader>>::Error(path + ":1: bzip2 file: not supported, decompress it first");
  }
  gzFile f = gzopen(path.c_str(), "rb");
  if (f == nullptr) {
    return Result<std::unique_ptr<LineReader>>::Error(path + ": cannot open");
  }
  gzbuffer(f, 1 << 17);
  std::unique_ptr<LineReader> reader(new LineReader());
  reader->file_ = f;
  reader->path_ = path;
  reader->buffer_.reset(new char[kBufferSize]);
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) reader->size_bytes_ = static_cast<long long>(st.st_size);
  return reader;
}

double LineReader::FractionRead() const {
  if (size_bytes_ <= 0) return -1.0;
  const long long offset = static_cast<long long>(gzoffset(static_cast<gzFile>(file_)));
  if (offset < 0) return -1.0;
  return std::min(1.0, static_cast<double>(offset) / static_cast<double>(size_bytes_));
}

LineReader::~LineReader() {
  if (file_ != nullptr) gzclose(static_cast<gzFile>(file_));
}

bool LineReader::Next(std::string* line) {
  if (pushed_back_) {
    pushed_back_ = false;
    ++line_number_;
    *line = last_;
    return true;
  }
  gzFile f = static_cast<gzFile>(file_);
  line->clear();
  bool got_any = false;
  bool cut = false;
  while (true) {
    if (begin_ == end_) {
      const int n = eof_ ? 0 : gzread(f, buffer_.get(), kBufferSize);
      if (n <= 0) {
        eof_ = true;
        int errnum = 0;
        const char* msg = gzerror(f, &errnum);
        if (n < 0 || (errnum != Z_OK && errnum != Z_BUF_ERROR)) {
          error_ = Where(std::string("read error: ") + msg);
        } else if (errnum == Z_BUF_ERROR) {
          error_ = Where("compressed file is truncated");
        }
        break;
      }
      begin_ = 0;
      end_ = n;
    }
    got_any = true;
    // Bytes are taken as they are (a NUL is a character like any other).
    const char* start = buffer_.get() + begin_;
    const char* nl = static_cast<const char*>(std::memchr(start, '\n', end_ - begin_));
    const size_t len = nl != nullptr ? static_cast<size_t>(nl - start) : static_cast<size_t>(end_ - begin_);
    const size_t keep = std::min(len, kMaxLineBytes - std::min(kMaxLineBytes, line->size()));
    line->append(start, keep);
    cut = cut || keep < len;
    begin_ += static_cast<int>(len) + (nl != nullptr ? 1 : 0);
    if (nl != nullptr) break;
  }
  if (!got_any) return false;
  while (!line->empty() && line->back() == '\r') line->pop_back();
  ++line_number_;
  if (cut && long_lines_++ == 0) first_long_line_ = line_number_;
  last_ = *line;
  return true;
}

void LineReader::Unread() {
  pushed_back_ = true;
  --line_number_;
}

std::string LineReader::Where(const std::string& message) const {
  return path_ + ":" + std::to_string(line_number_) + ": " + message;
}

}  // namespace skygraph
