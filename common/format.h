// Number formatting shared by every output that must round-trip or read well.
//
// FormatExact prints a double with 17 significant digits (%.17g), so that
// parsing the text gives the same bits back: exports, genes, JSON results.
// FormatShort prints %g (6 significant digits) for messages to people.
// FormatShortestExact prints the fewest significant digits that still parse
// back to the same bits (1e+300, 0.1, 16.008331000000002): messages where a
// value and a bound must not look equal when they differ.
#pragma once

#include <string>

namespace ercs {

std::string FormatExact(double value);
std::string FormatShort(double value);
std::string FormatShortestExact(double value);

}  // namespace ercs
