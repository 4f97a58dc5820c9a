// genes: the chromosome layout of report §2.3.1 (four genes per spine, in
// the order of Spine::tick's arguments, Appendix D) and strict checks of gene
// vectors that come from users or the network.
#include "common/check.h"
#include "common/genes.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>
#include <system_error>

namespace ercs {
namespace {

// Shortest text that reads back as the same double ("0.1", "1.5", "nan").
std::string FormatDouble(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, x);
  if (ec != std::errc()) return "?";
  return std::string(buf, end);
}

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

}  // namespace

GeneDomain DomainOfGene(int index_in_spine) {
  // every gene is a fraction: frequency of max_frequency, phase shift of
  // 2*pi, raise share, and delay of pi/2 per rank (Spine::tick)
  ERCS_CHECK(index_in_spine >= 0 && index_in_spine < kGenesPerSpine);
  return GeneDomain{0.0, 1.0};
}

const char* NameOfGene(int index_in_spine) {
  switch (index_in_spine) {
    case 0:
      return "frequency";
    case 1:
      return "phase_shift";
    case 2:
      return "raise_or_swing";
    case 3:
      return "propagation_delay";
  }
  ERCS_CHECK_MSG(false, "gene index outside a spine's four genes");
  return "";
}

Status ValidateGenes(std::span<const double> genes, int num_spines) {
  if (num_spines < 0) {
    return Status::InvalidArgument("invalid number of spines " + std::to_string(num_spines));
  }
  const size_t expected = static_cast<size_t>(num_spines) * kGenesPerSpine;
  if (genes.size() != expected) {
    return Status::InvalidArgument("expected " + std::to_string(expected) + " genes (" +
                         std::to_string(kGenesPerSpine) + " per spine x " + std::to_string(num_spines) +
                         (num_spines == 1 ? " spine" : " spines") + "), got " + std::to_string(genes.size()));
  }
  for (size_t i = 0; i < genes.size(); ++i) {
    const int within = static_cast<int>(i % kGenesPerSpine);
    const std::string what = "gene " + std::to_string(i) + " (" + NameOfGene(within) + " of spine " +
                             std::to_string(i / kGenesPerSpine) + ") is " + FormatDouble(genes[i]);
    if (!std::isfinite(genes[i])) return Status::InvalidArgument(what);
    const GeneDomain d = DomainOfGene(within);
    if (genes[i] < d.lo || genes[i] > d.hi) {
      return Status::InvalidArgument(what + ", outside [" + FormatDouble(d.lo) + ", " + FormatDouble(d.hi) + "]");
    }
  }
  return OkStatus();
}

SpineGenes GenesOfSpine(std::span<const double> genes, int spine) {
  const size_t first = static_cast<size_t>(spine) * kGenesPerSpine;
  ERCS_CHECK(spine >= 0 && first + kGenesPerSpine <= genes.size());
  return SpineGenes{genes[first], genes[first + 1], genes[first + 2], genes[first + 3]};
}

StatusOr<std::vector<double>> ParseGeneList(std::string_view text) {
  std::vector<double> genes;
  size_t start = 0;
  for (int field = 1;; ++field) {
    const size_t comma = text.find(',', start);
    std::string_view raw = text.substr(start, comma == std::string_view::npos ? text.npos : comma - start);
    // blanks around a field are allowed; anything else must be the number
    std::string_view f = raw;
    while (!f.empty() && IsBlank(f.front())) f.remove_prefix(1);
    while (!f.empty() && IsBlank(f.back())) f.remove_suffix(1);
    const std::string where = "gene list field " + std::to_string(field);
    if (f.empty()) return Status::InvalidArgument(where + " is empty");
    double value = 0;
    const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
    if (ec == std::errc::result_out_of_range) {
      return Status::InvalidArgument(where + " '" + std::string(f) + "' is out of range");
    }
    if (ec != std::errc() || end != f.data() + f.size()) {
      return Status::InvalidArgument(where + " '" + std::string(f) + "' is not a number");
    }
    if (!std::isfinite(value)) {
      return Status::InvalidArgument(where + " '" + std::string(f) + "' is not a finite number");
    }
    genes.push_back(value);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return genes;
}

}  // namespace ercs
