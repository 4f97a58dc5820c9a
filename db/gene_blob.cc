#include "db/gene_blob.h"

#include <bit>
#include <cstdint>
#include <cstring>

#include "common/format.h"

namespace ercs {

std::vector<unsigned char> EncodeGeneBlob(std::span<const double> genes) {
  std::vector<unsigned char> out(genes.size() * 8);
  for (size_t i = 0; i < genes.size(); ++i) {
    uint64_t bits = std::bit_cast<uint64_t>(genes[i]);
    for (int b = 0; b < 8; ++b) out[i * 8 + b] = static_cast<unsigned char>(bits >> (8 * b));
  }
  return out;
}

StatusOr<std::vector<double>> DecodeGeneBlob(std::span<const unsigned char> blob) {
  if (blob.size() % 8 != 0) {
    return Status::InvalidArgument("gene blob of " + std::to_string(blob.size()) +
                         " bytes is not a whole number of doubles");
  }
  std::vector<double> genes(blob.size() / 8);
  for (size_t i = 0; i < genes.size(); ++i) {
    uint64_t bits = 0;
    for (int b = 0; b < 8; ++b) bits |= static_cast<uint64_t>(blob[i * 8 + b]) << (8 * b);
    genes[i] = std::bit_cast<double>(bits);
  }
  return genes;
}

std::string FormatGenes(std::span<const double> genes) {
  std::string out;
  for (size_t i = 0; i < genes.size(); ++i) {
    if (i) out += ';';
    out += FormatExact(genes[i]);
  }
  return out;
}

}  // namespace ercs
