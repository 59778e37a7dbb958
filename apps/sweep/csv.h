// CSV rows as RFC 4180 writes them: a field holding a comma, a double quote
// or a line break is quoted, its quotes doubled (the settings of a sweep hold
// commas: systems=G,C).
#pragma once

#include <string>
#include <vector>

namespace skygraph::sweep {

inline std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

inline std::string CsvRow(const std::vector<std::string>& fields) {
  std::string out;
  for (size_t i = 0; i < fields.size(); ++i) out += (i ? "," : "") + CsvField(fields[i]);
  return out + "\n";
}

}  // namespace skygraph::sweep
