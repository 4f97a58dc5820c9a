// Number formatting shared by every output that must round-trip or read well.
//
// FormatExact prints a double with 17 significant digits (%.17g), so that
// parsing the text gives the same bits back: exports, genes, JSON results.
// FormatShort prints %g (6 significant digits) for messages to people.
#pragma once

#include <string>

namespace ercs {

std::string FormatExact(double value);
std::string FormatShort(double value);

}  // namespace ercs
