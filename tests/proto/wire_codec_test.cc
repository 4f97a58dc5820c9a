#include "proto/wire_codec.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ercs {
namespace {

std::string Frame(uint32_t version, bool with_body) {
  wire::Envelope e;
  e.set_protocol_version(version);
  if (with_body) e.mutable_ready()->set_credits(2);
  std::string out;
  e.SerializeToString(&out);
  return out;
}

TEST(WireCodec, RoundTripsAnEnvelope) {
  wire::Envelope e;
  e.mutable_job()->set_job_id(7);
  e.mutable_job()->add_genes(0.25);
  StatusOr<wire::Envelope> back = DecodeFrame(EncodeEnvelope(e));
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->protocol_version(), static_cast<uint32_t>(wire::VERSION_CURRENT));
  EXPECT_EQ(back->job().job_id(), 7u);
  EXPECT_EQ(BodyName(*back), "job");
}

TEST(WireCodec, RejectsEmptyFrame) {
  EXPECT_EQ(DecodeFrame("").status().message(), "empty frame (expected one serialized Envelope)");
}

TEST(WireCodec, RejectsUnparseableBytes) {
  // a field header announcing 100 bytes that are not there
  const std::string truncated("\x12\x64\x01", 3);
  EXPECT_EQ(DecodeFrame(truncated).status().message(),
            "frame of 3 bytes is not a valid Envelope protobuf");
}

TEST(WireCodec, RejectsMissingVersion) {
  EXPECT_EQ(DecodeFrame(Frame(0, true)).status().message(), "protocol_version missing (expected 1)");
}

TEST(WireCodec, RejectsWrongVersion) {
  EXPECT_EQ(DecodeFrame(Frame(2, true)).status().message(),
            "protocol_version 2 not supported (expected 1)");
}

TEST(WireCodec, RejectsEnvelopeWithoutBody) {
  EXPECT_EQ(DecodeFrame(Frame(1, false)).status().message(), "Envelope has no body");
}

TEST(WireCodec, RejectsMultiFrameMessages) {
  const std::string good = EncodeHeartbeat();
  std::vector<std::string_view> two = {good, good};
  EXPECT_EQ(DecodeMessage(two).status().message(), "message has 2 frames; expected exactly 1");
  std::vector<std::string_view> none;
  EXPECT_EQ(DecodeMessage(none).status().message(), "message has 0 frames; expected exactly 1");
  std::vector<std::string_view> one = {good};
  EXPECT_TRUE(DecodeMessage(one).ok());
}

TEST(WireCodec, ResultWithNonFiniteFitnessIsInvalid) {
  wire::Result r;
  r.set_job_id(3);
  r.set_attempt(2);
  r.set_fitness(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(ValidateResult(r).message(), "result for job 3 attempt 2 has non-finite fitness (nan)");
  r.set_fitness(1.5);
  r.set_energy(std::numeric_limits<double>::infinity());
  EXPECT_EQ(ValidateResult(r).message(), "result for job 3 attempt 2 has non-finite energy (inf)");
  r.set_energy(0);
  EXPECT_TRUE(ValidateResult(r).ok());
}

TEST(WireCodec, SettingsRoundTripThroughTheWire) {
  SimulationSettings s;
  s.physics_hz = 120;
  s.spawn_jitter = 0.3;
  const SimulationSettings back = FromWire(ToWire(s));
  EXPECT_EQ(back.physics_hz, 120);
  EXPECT_EQ(back.solver_iterations, s.solver_iterations);
  EXPECT_EQ(back.spawn_jitter, 0.3);
  ControllerSettings c;
  c.spring = 7;
  EXPECT_EQ(FromWire(ToWire(c)).spring, 7);
  EXPECT_EQ(FromWire(ToWire(c)).raise_amount, c.raise_amount);
}

TEST(WireCodec, PerturbationDrawRoundTripsBitForBit) {
  PerturbationSettings p;
  p.friction = 0.3;
  p.motor_failure = 1;
  p.offset = 1;
  p.block_shift = 0.5;
  p.servo_noise_degrees = 2;
  const ScenarioDraw d = DrawTrainingScenario(p, 7, 1, 2, 3);
  StatusOr<ScenarioDraw> back = FromWire(ToWire(d));
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(*back, d);
  wire::Perturbation short_arrays = ToWire(d);
  short_arrays.clear_block_dx();
  EXPECT_FALSE(FromWire(short_arrays).ok());
}

}  // namespace
}  // namespace ercs
