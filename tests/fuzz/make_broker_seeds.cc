// Writes the broker fuzzer's seed inputs (tests/fuzz/corpus/broker/) into
// the folder given as the only argument: conversations that reach dispatch
// (Hello, Ready, Result, Error, Bye from up to three workers) and a few kinds
// of garbage. Committed output; rebuild with
//   build-fuzz/bin/ercs_fuzz_make_broker_seeds tests/fuzz/corpus/broker
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "proto/wire_codec.h"
#include "tests/fuzz/broker_fuzz_input.h"

namespace {

using ercs::fuzz::FuzzMessage;

std::string Hello(uint32_t capacity, uint32_t pid) {
  ercs::wire::Envelope e;
  e.mutable_hello()->set_host("fuzzhost");
  e.mutable_hello()->set_pid(pid);
  e.mutable_hello()->set_capacity(capacity);
  e.mutable_hello()->set_version("0.1.0");
  return ercs::EncodeEnvelope(e);
}

std::string Result(uint64_t job, uint32_t attempt, double fitness) {
  ercs::wire::Envelope e;
  ercs::wire::Result* r = e.mutable_result();
  r->set_job_id(job);
  r->set_attempt(attempt);
  r->set_fitness(fitness);
  r->set_valid(true);
  r->set_energy(2.5);
  r->set_steps(360);
  r->set_wall_s(0.1);
  r->set_host("fuzzhost");
  return ercs::EncodeEnvelope(e);
}

// clock_step indexes kClockSteps (6: 5 s, past liveness; 7: 200 s, past the deadline)
FuzzMessage M(int peer, std::string frame, int clock_step = 0) { return {peer, clock_step, {std::move(frame)}}; }

void Write(const std::string& dir, const std::string& name, const std::vector<FuzzMessage>& messages) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << ercs::fuzz::JoinInput(messages);
  std::printf("%s\n", path.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  const double nan = std::numeric_limits<double>::quiet_NaN();

  // one worker: jobs 1 and 2 leased, 1 answered, 2 failed, then bye
  Write(dir, "hello-ready-result-error-bye",
        {M(0, Hello(2, 11)), M(0, ercs::EncodeReady(2)), M(0, Result(1, 1, 1.5)), M(0, ercs::EncodeReady(1)),
         M(0, ercs::EncodeError(2, 1, "cannot build")), M(0, ercs::EncodeHeartbeat()), M(0, ercs::EncodeBye())});

  // two workers; the first goes silent (dead, strike), its job goes to the
  // second, then the dead one's late result arrives (duplicate or unheld)
  Write(dir, "two-workers-death-late-result",
        {M(0, Hello(1, 21)), M(0, ercs::EncodeReady(1)), M(1, Hello(1, 22)), M(1, ercs::EncodeReady(1)),
         M(1, ercs::EncodeHeartbeat(), 6), M(1, Result(2, 1, 0.25)), M(1, ercs::EncodeReady(1)),
         M(0, Result(1, 1, 3.0)), M(2, Result(3, 1, 1.0))});

  // a lease past its deadline while the worker keeps heartbeating
  Write(dir, "lease-deadline",
        {M(2, Hello(3, 31)), M(2, ercs::EncodeReady(3)), M(2, ercs::EncodeHeartbeat(), 7),
         M(2, Result(1, 1, 1.0)), M(2, ercs::EncodeReady(1))});

  // non-finite results from the holder: strikes, never committed
  Write(dir, "non-finite-results",
        {M(0, Hello(1, 41)), M(0, ercs::EncodeReady(1)), M(0, Result(1, 1, nan)), M(0, ercs::EncodeReady(1)),
         M(0, Result(2, 1, std::numeric_limits<double>::infinity())), M(0, ercs::EncodeReady(5))});

  // garbage: empty frame, not a protobuf, no version, another version, no
  // body, two frames, a job from a worker, ready before hello
  ercs::wire::Envelope v2;
  v2.set_protocol_version(2);
  v2.mutable_heartbeat();
  std::string v2_bytes, v0_bytes;
  v2.SerializeToString(&v2_bytes);
  v2.set_protocol_version(0);
  v2.SerializeToString(&v0_bytes);
  ercs::wire::Envelope job;
  job.mutable_job()->set_job_id(1);
  ercs::wire::Envelope none;
  none.set_protocol_version(1);
  std::string none_bytes;
  none.SerializeToString(&none_bytes);
  Write(dir, "garbage",
        {M(0, ""), M(1, "\xff\xff\xff\xff garbage"), M(2, v0_bytes), M(0, v2_bytes), M(1, none_bytes),
         FuzzMessage{2, 0, {ercs::EncodeHeartbeat(), ercs::EncodeHeartbeat()}}, M(0, ercs::EncodeEnvelope(job)),
         M(1, ercs::EncodeReady(3)), M(1, ercs::EncodeBye())});

  // hello again mid-lease, and a hello from a second socket with the same name
  Write(dir, "hello-again",
        {M(0, Hello(2, 51)), M(0, ercs::EncodeReady(2)), M(0, Hello(2, 51)), M(1, Hello(1, 51)),
         M(1, ercs::EncodeReady(1)), M(1, Result(3, 1, 2.0)), M(0, Result(3, 2, 2.0))});
  return 0;
}
