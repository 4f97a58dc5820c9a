// The job key: what decides the bits of a job's result besides the
// worker's physics, as one digest, so that a result committed by one sweep
// can stand for an identical job of another sweep in the same database
// (docs/usage.md, "Results reused across sweeps").
//
// The key is SHA-256 (common/sha256.h) over a version tag and the wire::Job
// the worker would receive (JobToWire, proto/wire_codec.h), serialized deterministically
// with the fields that do not change the result cleared: job_id and attempt
// (who asks, and how often) and time_limit_s (a worker past it reports a
// timeout, never a result). A worker computes its result from the parsed
// wire::Job and its own physics (worker/physics_fingerprint.h) alone, so
// two jobs with the same key give the same bits on workers of the same
// physics; the physics is matched separately (evaluations.physics_id),
// because a job is keyed when it is created, before a worker is known.
// Every field the wire carries is in the key by construction: one added to
// the wire later enters it without a change here. A job with a test fault
// (`fault`) has no key: it is never reused and never serves as a source.
// Pure, thread-compatible.
#pragma once

#include <optional>
#include <string>

#include "common/job.h"

namespace ercs {

// Bumped if the encoding below ever changes meaning: keys of another
// version never match (a miss, never a wrong reuse).
inline constexpr const char* kJobKeyVersion = "ercs-job-key/1";

// 64 lower-case hex digits, or nullopt for a job with a test fault.
std::optional<std::string> JobKey(const Job& job);

}  // namespace ercs
