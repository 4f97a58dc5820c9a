#include "common/format.h"

#include <cstdio>
#include <cstdlib>

namespace ercs {

std::string FormatExact(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

std::string FormatShort(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

std::string FormatShortestExact(double value) {
  for (int precision = 1; precision < 17; ++precision) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", precision, value);
    if (std::strtod(text, nullptr) == value) return text;
  }
  return FormatExact(value);
}

}  // namespace ercs
