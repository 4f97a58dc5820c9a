#include "db/gene_blob.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdlib>
#include <limits>

namespace ercs {
namespace {

TEST(GeneBlob, EncodesLittleEndianDoubles) {
  const std::vector<double> genes = {1.0, -2.0};
  const std::vector<unsigned char> expected = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f, 0, 0, 0, 0, 0, 0, 0, 0xc0};
  EXPECT_EQ(EncodeGeneBlob(genes), expected);
}

TEST(GeneBlob, RoundTripsAwkwardValuesBitExactly) {
  const std::vector<double> genes = {0.1, 1.0 / 3.0, std::numeric_limits<double>::denorm_min(), -0.0,
                                     std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest()};
  auto back = DecodeGeneBlob(EncodeGeneBlob(genes));
  ASSERT_TRUE(back.ok());
  ASSERT_EQ(back->size(), genes.size());
  for (size_t i = 0; i < genes.size(); ++i) {
    EXPECT_EQ(std::bit_cast<uint64_t>((*back)[i]), std::bit_cast<uint64_t>(genes[i])) << i;
  }
}

TEST(GeneBlob, RejectsBlobThatIsNotWholeDoubles) {
  const std::vector<unsigned char> blob(12, 0);
  auto genes = DecodeGeneBlob(blob);
  ASSERT_FALSE(genes.ok());
  EXPECT_EQ(genes.status().message(), "gene blob of 12 bytes is not a whole number of doubles");
}

TEST(GeneBlob, TextFormIsExactAndParsesBackToTheSameBits) {
  const std::vector<double> genes = {0.1, 1.0 / 3.0, 5e-324, -0.0, 0.5};
  const std::string text = FormatGenes(genes);
  EXPECT_EQ(text, "0.10000000000000001;0.33333333333333331;4.9406564584124654e-324;-0;0.5");
  const char* p = text.c_str();
  for (double g : genes) {
    char* end = nullptr;
    double v = std::strtod(p, &end);
    EXPECT_EQ(std::bit_cast<uint64_t>(v), std::bit_cast<uint64_t>(g));
    p = *end == ';' ? end + 1 : end;
  }
  EXPECT_EQ(FormatGenes(std::vector<double>{}), "");
}

}  // namespace
}  // namespace ercs
