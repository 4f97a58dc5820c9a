// Running one wire Job: check it, build its body plan, simulate it and fill
// the Result the master expects (proto/PROTOCOL.md, "Job" and "Result").
//
// A bad job (unparsable morphology, wrong gene count, settings that would
// make the simulation meaningless or endless, a fault hook the worker was not
// started to honour) is an error whose text names what is wrong; the serve
// loop sends it to the master as an Error message. Nothing here touches a
// socket. Thread-compatible: each call owns all its state, so evaluation
// threads call it concurrently.
#pragma once

#include <memory>
#include <string_view>

#include "common/body_plan.h"
#include "common/status.h"
#include "proto/ercs.pb.h"
#include "worker/evaluate.h"

namespace ercs {

struct JobRunOptions {
  // Honour Job.fault ("crash": abort the process; "hang": sleep forever), for
  // the quarantine and deadline tests. Off in production: a job asking for a
  // fault is then refused like any other bad job.
  bool enable_test_faults = false;
  // Test only (needs enable_test_faults): every valid result's fitness is
  // moved by one ulp (std::nextafter towards +inf), a worker that is wrong
  // by one bit, for the verification test (docs/guarantees.md). Invalid
  // results keep kInvalidFitness, so plausibility checks pass them.
  bool perturb_fitness = false;
  // Test only (needs enable_test_faults): a liar. The valid results of the
  // jobs it picks (MixSeed({lie_seed, job id}) % lie_one_in == 0) have their
  // fitness multiplied by scale_fitness; 1 (the default) lies about none.
  double scale_fitness = 1;
  uint64_t lie_one_in = 1;
  uint64_t lie_seed = 0;
};

// A job that passed every check, ready for Evaluate: `input.plan` points at
// `plan`, which it owns (so a PreparedJob may be moved).
struct PreparedJob {
  std::unique_ptr<BodyPlan> plan;
  EvaluationInput input;
};

// Every check of RunJob, without evaluating: builds the plan
// (ParseMorphology, BuildBodyPlan), checks the task, the scene version, the
// scenario draw, the genes (ValidateGenes) and the settings. Error
// (InvalidArgument): the job is bad, and the text says why. The fault hook
// is not looked at. tests/fuzz/job_fuzzer.cc holds it to its contract.
[[nodiscard]] StatusOr<PreparedJob> PrepareJob(const wire::Job& job);

// PrepareJob, then the fault hook if allowed, then Evaluate; fills a Result
// (job id and attempt echoed, `host`). Error (InvalidArgument): the job is bad.
[[nodiscard]] StatusOr<wire::Result> RunJob(const wire::Job& job, std::string_view host,
                                            const JobRunOptions& options = {});

// Test-only null evaluator: a valid Result at once, without simulating; the
// fitness, -sum((g - 0.5)^2) (180 / (1 + sum) for rotation, so that it lies
// in what the task can score), is a deterministic function of the genes so a
// GA still makes progress. Steps are the job's (ExpectedSteps), wall time 0.
[[nodiscard]] wire::Result RunNullJob(const wire::Job& job, std::string_view host);

// The wall-clock limit of `job` (s): the job's own time_limit_s if set (the
// sweep's), else `worker_limit_s` if > 0 (--eval-time-limit-s), else
// DefaultEvaluationTimeLimit of its steps and parts (common/eval_limit.h).
[[nodiscard]] double EvaluationTimeLimit(const wire::Job& job, double worker_limit_s);

}  // namespace ercs
