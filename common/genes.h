// Chromosome layout: four genes per spine (report §2.3.1), their domains and
// validation of gene vectors arriving from users or the network.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "common/spine_controller.h"
#include "common/status.h"

namespace ercs {

inline constexpr int kGenesPerSpine = 4;

// Domain of each of the four genes; the GA draws initial genes uniformly in it
// and clamps mutations into it; evaluation rejects genes outside it.
struct GeneDomain {
  double lo;
  double hi;
};
GeneDomain DomainOfGene(int index_in_spine);
const char* NameOfGene(int index_in_spine);

// Checks count (4 per spine), finiteness and domains; the error names the
// first offending gene ("gene 6 (raise_or_swing of spine 1) is 1.5, outside [0, 1]").
Status ValidateGenes(std::span<const double> genes, int num_spines);

SpineGenes GenesOfSpine(std::span<const double> genes, int spine);

// "g1,g2,..." to numbers; the error names the bad field.
StatusOr<std::vector<double>> ParseGeneList(std::string_view text);

}  // namespace ercs
