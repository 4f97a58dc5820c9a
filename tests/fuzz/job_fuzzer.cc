// libFuzzer harness for the worker's side of a Job: each input is one frame
// as the master would send it, decoded as the serve loop decodes it
// (DecodeFrame) and checked by PrepareJob (worker/job_runner.h), the code
// between the network and the simulation. A job it accepts is evaluated
// when it is short (kMaxFuzzSteps, kMaxFuzzParts), so that the
// fuzzer also drives Bullet with whatever settings and draws pass the checks.
//
// Invariants checked (a violation aborts with a message):
// - decoding and PrepareJob never crash, and a refusal is InvalidArgument
//   with a non-empty text (the text the master logs);
// - an accepted job's input points at its own plan, with 4 genes per spine;
// - the evaluation of an accepted job is one the master takes: valid with
//   exactly ExpectedSteps steps, inside FitnessBounds and a finite energy,
//   or invalid with kInvalidFitness and a reason (CheckResultPlausible),
//   so an honest worker is never struck for its physics.
// ERCS_FUZZ_LOG=1 prints each input's refusal or result (for seeds).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include <google/protobuf/stubs/logging.h>

#include "common/eval_limit.h"
#include "common/fitness.h"
#include "common/perturbation.h"
#include "proto/wire_codec.h"
#include "worker/evaluate.h"
#include "worker/job_runner.h"

namespace {

// ours: at most 1 s at 240 Hz of a body no larger than the built-ins
// (42 parts), a few milliseconds per input; a 1,000-part body would take
// seconds and trip libFuzzer's timeout
constexpr int64_t kMaxFuzzSteps = 240;
constexpr size_t kMaxFuzzParts = 64;

[[noreturn]] void Fail(const std::string& what) {
  std::fprintf(stderr, "job_fuzzer: invariant broken: %s\n", what.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  google::protobuf::SetLogHandler(nullptr);  // malformed input is expected
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace ercs;
  auto envelope = DecodeFrame(std::string_view(reinterpret_cast<const char*>(data), size));
  if (!envelope.ok() || !envelope->has_job()) return 0;
  const wire::Job& job = envelope->job();
  StatusOr<PreparedJob> prepared = PrepareJob(job);
  static const bool log = std::getenv("ERCS_FUZZ_LOG") != nullptr;
  if (!prepared.ok()) {
    if (log) std::fprintf(stderr, "refused: %s\n", prepared.status().message().c_str());
    if (prepared.status().code() != StatusCode::kInvalidArgument) Fail("a refusal that is not InvalidArgument");
    if (prepared.status().message().empty()) Fail("a refusal without a text");
    return 0;
  }
  const EvaluationInput& input = prepared->input;
  if (input.plan != prepared->plan.get()) Fail("the input does not point at its own plan");
  if (input.genes.size() != 4 * prepared->plan->spines.size()) Fail("genes accepted for another number of spines");
  if (ExpectedSteps(input.task, input.simulation) > kMaxFuzzSteps || prepared->plan->parts.size() > kMaxFuzzParts)
    return 0;
  const EvaluationResult r = Evaluate(input);
  // as master/sweep_board.cc checks a result: against the settings the job
  // names, with the bounds of its perturbed scene
  const SimulationSettings bounding = BoundingSettings(input.simulation, input.perturbation);
  const int64_t steps = ExpectedSteps(input.task, bounding);
  if (Status s = CheckResultPlausible(input.task, bounding, steps, r.fitness, r.valid, r.energy, r.steps); !s.ok())
    Fail("an accepted job's result would be refused by the master: " + s.message());
  if (!r.valid && r.invalid_reason.empty()) Fail("an invalid result without a reason");
  if (log) std::fprintf(stderr, "evaluated: valid %d, fitness %.17g, %lld steps\n", r.valid, r.fitness,
                        static_cast<long long>(r.steps));
  return 0;
}
