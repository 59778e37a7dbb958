// LineReader: lines as bytes (NUL included), CRLF, a last line without a
// newline, lines longer than kMaxLineBytes cut and counted, gzip read alike.
#include "core/line_reader.h"

#include <cstdlib>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace skygraph {
namespace {

std::string Write(const std::string& name, const std::string& bytes) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(LineReader, KeepsNulBytesAndLineNumbers) {
  const std::string path = Write("nul.txt", std::string("a\0b\r\nc\n\0\0\nlast", 14));
  auto reader = LineReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.message();
  std::string line;
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, std::string("a\0b", 3));  // a NUL does not end (or merge) a line
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, "c");
  EXPECT_EQ(reader.value()->line_number(), 2);
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, std::string(2, '\0'));
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, "last");
  EXPECT_FALSE(reader.value()->Next(&line));
  EXPECT_EQ(reader.value()->line_number(), 4);
  EXPECT_EQ(reader.value()->long_lines(), 0);
  EXPECT_TRUE(reader.value()->error().empty());
}

TEST(LineReader, CutsLongLinesAndCountsThem) {
  const size_t max = LineReader::kMaxLineBytes;
  const std::string path = Write("long.txt", "first\n" + std::string(3 * max + 7, 'x') + "\nafter\n" +
                                                 std::string(max + 1, 'y') + "\n");
  auto reader = LineReader::Open(path);
  ASSERT_TRUE(reader.ok());
  std::string line;
  ASSERT_TRUE(reader.value()->Next(&line));
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, std::string(max, 'x'));
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, "after");  // the rest of the long line is read past
  EXPECT_EQ(reader.value()->line_number(), 3);
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line.size(), max);
  EXPECT_FALSE(reader.value()->Next(&line));
  EXPECT_EQ(reader.value()->long_lines(), 2);
  EXPECT_EQ(reader.value()->first_long_line(), 2);
}

TEST(LineReader, ReadsGzipAndReportsTruncation) {
  const std::string path = Write("lines.txt", "one\ntwo\n");
  ASSERT_EQ(std::system(("gzip -kf " + path).c_str()), 0);
  auto reader = LineReader::Open(path + ".gz");
  ASSERT_TRUE(reader.ok());
  std::string line;
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, "one");
  ASSERT_TRUE(reader.value()->Next(&line));
  EXPECT_EQ(line, "two");
  EXPECT_FALSE(reader.value()->Next(&line));
  EXPECT_TRUE(reader.value()->error().empty());

  // A gzip stream cut in half: the lines before the cut, then an error naming the file.
  std::string big;
  for (int i = 0; i < 20000; ++i) big += "line " + std::to_string(i) + " of a compressed file\n";
  const std::string bpath = Write("big.txt", big);
  ASSERT_EQ(std::system(("gzip -kf " + bpath + " && head -c 20000 " + bpath + ".gz > " + bpath + ".cut.gz").c_str()), 0);
  auto cut = LineReader::Open(bpath + ".cut.gz");
  ASSERT_TRUE(cut.ok());
  int n = 0;
  while (cut.value()->Next(&line)) ++n;
  EXPECT_GT(n, 100);
  EXPECT_LT(n, 20000);
  EXPECT_NE(cut.value()->error().find(bpath + ".cut.gz:"), std::string::npos) << cut.value()->error();
}

}  // namespace
}  // namespace skygraph
