// Streaming line reader for text files, plain or gzip-compressed (zlib reads
// both transparently). Keeps one line in memory; counts lines for messages of
// the form "file:line: what was expected".
#pragma once

#include <memory>
#include <string>

#include "core/status.h"

namespace skygraph {

class LineReader {
 public:
  static constexpr size_t kMaxLineBytes = size_t{1} << 20;  // bytes kept of one line (1 MiB)

  // Opens path. Unix compress (.Z), zip and bzip2 files are refused with a
  // message saying so (gunzip/unzip them first).
  static Result<std::unique_ptr<LineReader>> Open(const std::string& path);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  // Reads the next line without its end-of-line ("\n" or "\r\n"), bytes as
  // they are (NUL included). A line longer than kMaxLineBytes keeps its first
  // kMaxLineBytes; the rest is read past, never stored, and the line is
  // counted in long_lines() (memory stays bounded on any input, e.g. a file of
  // zeros without a newline). Returns false at end of file or on a read error
  // (see error()).
  bool Next(std::string* line);
  // Pushes the last line back so the next Next() returns it again.
  void Unread();

  int line_number() const { return line_number_; }
  int long_lines() const { return long_lines_; }            // lines cut to kMaxLineBytes
  int first_long_line() const { return first_long_line_; }  // line number of the first, 0 when none
  const std::string& path() const { return path_; }
  // "path:line: message"
  std::string Where(const std::string& message) const;
  // Non-empty after a decompression or I/O error.
  const std::string& error() const { return error_; }
  // Fraction of the file's bytes (compressed ones for a .gz) read so far,
  // in [0, 1], ahead by up to the 128 kB read buffer; -1 when unknown.
  double FractionRead() const;

 private:
  LineReader() = default;
  void* file_ = nullptr;  // gzFile
  std::string path_;
  std::string last_;
  bool pushed_back_ = false;
  int line_number_ = 0;
  int long_lines_ = 0;
  int first_long_line_ = 0;
  int begin_ = 0, end_ = 0;  // unread bytes of buffer_
  bool eof_ = false;
  std::string error_;
  std::unique_ptr<char[]> buffer_;
  long long size_bytes_ = 0;
};

}  // namespace skygraph
