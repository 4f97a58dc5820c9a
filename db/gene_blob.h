// Gene vectors as stored in the ledger: a BLOB of little-endian IEEE-754
// doubles (bit-exact round trip, usable as a UNIQUE key), and a text form
// ("%.17g" joined by ';') that is exact too and readable in sqlite3 or a CSV.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "common/status.h"

namespace ercs {

std::vector<unsigned char> EncodeGeneBlob(std::span<const double> genes);

// Fails if the blob's size is not a multiple of 8 bytes.
StatusOr<std::vector<double>> DecodeGeneBlob(std::span<const unsigned char> blob);

// "0.10000000000000001;0.33333333333333331" — parsing it back gives the same bits.
std::string FormatGenes(std::span<const double> genes);

}  // namespace ercs
