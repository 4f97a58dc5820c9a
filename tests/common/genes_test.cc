#include "common/genes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace ercs {
namespace {

std::vector<double> ValidGenes(int spines) {
  std::vector<double> g;
  for (int i = 0; i < spines * kGenesPerSpine; ++i) g.push_back(0.1 * (i % 10));
  return g;
}

TEST(Genes, FourNamedGenesPerSpineInTickOrder) {
  EXPECT_EQ(kGenesPerSpine, 4);
  EXPECT_STREQ(NameOfGene(0), "frequency");
  EXPECT_STREQ(NameOfGene(1), "phase_shift");
  EXPECT_STREQ(NameOfGene(2), "raise_or_swing");
  EXPECT_STREQ(NameOfGene(3), "propagation_delay");
}

TEST(Genes, EveryDomainIsTheUnitInterval) {
  for (int i = 0; i < kGenesPerSpine; ++i) {
    EXPECT_EQ(DomainOfGene(i).lo, 0.0);
    EXPECT_EQ(DomainOfGene(i).hi, 1.0);
  }
}

TEST(ValidateGenes, AcceptsGenesInsideDomainsIncludingBounds) {
  EXPECT_TRUE(ValidateGenes(ValidGenes(2), 2).ok());
  EXPECT_TRUE(ValidateGenes(std::vector<double>{0, 1, 0, 1}, 1).ok());
  EXPECT_TRUE(ValidateGenes(std::vector<double>{}, 0).ok());
}

TEST(ValidateGenes, RejectsWrongCount) {
  const std::vector<double> g(7, 0.5);
  EXPECT_EQ(ValidateGenes(g, 2).message(), "expected 8 genes (4 per spine x 2 spines), got 7");
  EXPECT_EQ(ValidateGenes(std::vector<double>{}, 1).message(),
            "expected 4 genes (4 per spine x 1 spine), got 0");
}

TEST(ValidateGenes, RejectsNonFiniteGene) {
  std::vector<double> g = ValidGenes(2);
  g[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ValidateGenes(g, 2).message(), "gene 3 (propagation_delay of spine 0) is nan");
  g[3] = 0.5;
  g[4] = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(ValidateGenes(g, 2).message(), "gene 4 (frequency of spine 1) is -inf");
}

TEST(ValidateGenes, RejectsGeneOutsideDomain) {
  std::vector<double> g = ValidGenes(2);
  g[6] = 1.5;
  EXPECT_EQ(ValidateGenes(g, 2).message(), "gene 6 (raise_or_swing of spine 1) is 1.5, outside [0, 1]");
  g[6] = 0.5;
  g[1] = -0.25;
  EXPECT_EQ(ValidateGenes(g, 2).message(), "gene 1 (phase_shift of spine 0) is -0.25, outside [0, 1]");
}

TEST(ValidateGenes, NamesTheFirstOffendingGene) {
  std::vector<double> g = ValidGenes(3);
  g[9] = 2;
  g[2] = 3;
  EXPECT_EQ(ValidateGenes(g, 3).message(), "gene 2 (raise_or_swing of spine 0) is 3, outside [0, 1]");
}

TEST(GenesOfSpine, ReadsFourConsecutiveGenes) {
  const std::vector<double> g = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  const SpineGenes s = GenesOfSpine(g, 1);
  EXPECT_EQ(s.frequency, 0.5);
  EXPECT_EQ(s.phase_shift, 0.6);
  EXPECT_EQ(s.raise_or_swing, 0.7);
  EXPECT_EQ(s.propagation_delay, 0.8);
}

TEST(ParseGeneList, ParsesCommaSeparatedNumbers) {
  StatusOr<std::vector<double>> g = ParseGeneList("0.5,0.1,1,0,-2,3e-1");
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(*g, (std::vector<double>{0.5, 0.1, 1, 0, -2, 0.3}));
}

TEST(ParseGeneList, AllowsBlanksAroundFields) {
  StatusOr<std::vector<double>> g = ParseGeneList(" 0.5, 0.25 ,\t1");
  ASSERT_TRUE(g.ok()) << g.status().message();
  EXPECT_EQ(*g, (std::vector<double>{0.5, 0.25, 1}));
}

TEST(ParseGeneList, RoundTripsShortestDecimalExactly) {
  StatusOr<std::vector<double>> g = ParseGeneList("0.30000000000000004,0.1");
  ASSERT_TRUE(g.ok());
  EXPECT_EQ((*g)[0], 0.1 + 0.2);
}

TEST(ParseGeneList, RejectsEmptyFields) {
  EXPECT_EQ(ParseGeneList("").status().message(), "gene list field 1 is empty");
  EXPECT_EQ(ParseGeneList("0.5,,0.1").status().message(), "gene list field 2 is empty");
  EXPECT_EQ(ParseGeneList("0.5,").status().message(), "gene list field 2 is empty");
  EXPECT_EQ(ParseGeneList(" , 1").status().message(), "gene list field 1 is empty");
}

TEST(ParseGeneList, RejectsTrailingJunk) {
  EXPECT_EQ(ParseGeneList("0.5,0.1x").status().message(), "gene list field 2 '0.1x' is not a number");
  EXPECT_EQ(ParseGeneList("0.5 0.1").status().message(), "gene list field 1 '0.5 0.1' is not a number");
  EXPECT_EQ(ParseGeneList("0x1p-2").status().message(), "gene list field 1 '0x1p-2' is not a number");
  EXPECT_EQ(ParseGeneList("+1").status().message(), "gene list field 1 '+1' is not a number");
  EXPECT_EQ(ParseGeneList("a").status().message(), "gene list field 1 'a' is not a number");
}

TEST(ParseGeneList, RejectsOverflow) {
  EXPECT_EQ(ParseGeneList("0.5,1e400").status().message(), "gene list field 2 '1e400' is out of range");
}

TEST(ParseGeneList, RejectsNonFiniteText) {
  EXPECT_EQ(ParseGeneList("nan").status().message(), "gene list field 1 'nan' is not a finite number");
  EXPECT_EQ(ParseGeneList("1,-inf").status().message(), "gene list field 2 '-inf' is not a finite number");
}

}  // namespace
}  // namespace ercs
