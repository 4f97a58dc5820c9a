// CSV quoting shared by ercs-query's export and the report's tables (RFC 4180:
// a field with a comma, quote or line break is quoted, quotes doubled).
#pragma once

#include <string>

namespace ercs {

inline std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

}  // namespace ercs
