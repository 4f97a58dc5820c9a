// Verification: which results a second worker re-runs (docs/guarantees.md,
// "Results are verified"). Evaluations are deterministic, so any worker can
// check another's result bit for bit.
//
// The choice is a pure function of the sweep seed, the experiment, the
// generation that first needed the job and its chromosome: a hash below
// fraction * 2^64. So which jobs are verified does not depend on worker
// count, arrival order, crashes or resumes. Pure, thread-safe.
#pragma once

#include <cstdint>
#include <span>

namespace ercs {

struct VerificationSettings {
  // Share of jobs re-run on a second worker, in [0, 1]. Ours: 0.02 costs
  // about 2% more evaluations and, with the 50-odd results a worker commits
  // between two of its checked ones, catches a worker that is wrong every
  // time within its first hundred results or so (P(missed) = 0.98^n). Every
  // experiment's final champion is verified whatever the fraction.
  double fraction = 0.02;
  // Trust is earned (docs/guarantees.md): every result of a worker's first
  // `newcomer_results` is verified, then `fraction` of them. Ours: 100
  // catches a worker wrong in 1 result of 25 before it is trusted with
  // probability 1 - (24/25)^100 = 0.983 (the sampled share after it adds
  // to that); it costs at most 100 evaluations per worker connection. The
  // master's own local workers (its token) are exempt.
  int newcomer_results = 100;
  // Before a generation is bred from, its best result is verified unless a
  // second worker has reproduced it already, so no experiment's best so far
  // (the elites the report's GA carries, the CMA-ES mean's pull) stands on
  // one worker's word. Ours; about one check per experiment and generation
  // at most (the best changes less often), and a generation waits for it.
  bool best_before_breeding = true;
  // Both apply only with fraction > 0: fraction = 0 verifies the final
  // champions alone.
};

// True if the job (sweep `seed`, `experiment`, first needed in `generation`,
// with these genes) is in the verified share `fraction` (0: none, 1: all).
bool SelectedForVerification(uint64_t seed, int experiment, int generation, std::span<const double> genes,
                             double fraction);

}  // namespace ercs
