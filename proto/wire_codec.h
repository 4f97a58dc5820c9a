// Wire codec: the one reporting path from raw ZeroMQ frames to wire::Envelope,
// and back. Every message is exactly one frame holding one serialized Envelope
// with protocol_version == VERSION_CURRENT and a body (proto/PROTOCOL.md).
//
// Part of ercs_proto, which both the master (ROUTER) and the worker (DEALER)
// link. Pure functions, safe from any thread.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "common/job.h"
#include "common/perturbation.h"
#include "common/spine_controller.h"
#include "common/status.h"
#include "common/task.h"
#include "proto/ercs.pb.h"

namespace ercs {

// Name of the body case, for logs ("hello", "job", ...; "none" if unset).
std::string_view BodyName(const wire::Envelope& envelope);

// Decodes one frame. Errors: empty frame, bytes that are not an Envelope,
// missing or unsupported protocol version, no body.
[[nodiscard]] StatusOr<wire::Envelope> DecodeFrame(std::string_view frame);

// Decodes one whole message (all its frames, routing id already removed):
// anything but exactly one frame is an error.
[[nodiscard]] StatusOr<wire::Envelope> DecodeMessage(std::span<const std::string_view> frames);

// Serializes `envelope` with protocol_version set to VERSION_CURRENT.
std::string EncodeEnvelope(wire::Envelope envelope);

// Convenience encoders for the body-less and small messages.
std::string EncodeHeartbeat();
std::string EncodeBye();
std::string EncodeReady(uint32_t credits);
std::string EncodeError(uint64_t job_id, uint32_t attempt, std::string_view message);

// A result the master may commit: its numbers are finite. The error names the
// job, the attempt and the field.
[[nodiscard]] Status ValidateResult(const wire::Result& result);

// Settings between their common/ structs and the wire. FromWire does not
// validate; the worker checks the values before simulating.
wire::SimulationSettings ToWire(const SimulationSettings& s);
SimulationSettings FromWire(const wire::SimulationSettings& w);
wire::ControllerSettings ToWire(const ControllerSettings& c);
ControllerSettings FromWire(const wire::ControllerSettings& w);
wire::Perturbation ToWire(const ScenarioDraw& d);
// Error if an array has the wrong length (a job from another ERCS).
StatusOr<ScenarioDraw> FromWire(const wire::Perturbation& w);

// A board's Job and JobResult (common/job.h) and the wire's Job and Result,
// field for field: the broker's edge.
wire::Job JobToWire(const Job& job);
// Error only for a perturbation whose arrays have the wrong length.
StatusOr<Job> JobFromWire(const wire::Job& job);
JobResult JobResultFromWire(const wire::Result& result);
wire::Result JobResultToWire(const JobResult& result);

}  // namespace ercs
