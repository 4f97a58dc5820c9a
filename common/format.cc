#include "common/format.h"

#include <cstdio>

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

}  // namespace ercs
