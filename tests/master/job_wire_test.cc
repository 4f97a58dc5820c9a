// The broker's edge between the board's Job/JobResult and the wire: every
// field crosses, and a Job encodes to exactly the bytes of the wire::Job the
// board used to build itself (the protocol bytes do not change).
#include "proto/wire_codec.h"

#include <string>

#include <gtest/gtest.h>

#include "proto/wire_codec.h"

namespace ercs {
namespace {

Job SampleJob() {
  Job job;
  job.id = 42;
  job.attempt = 3;
  job.morphology_text = "name x\nroot A\ndepth 0\nnode A\n";
  job.task = 4;
  job.genes = {0.25, -1.5, 1e-300};
  job.seed = 0x1234567890abcdefULL;
  job.simulation.locomotion_seconds = 7.5;
  job.simulation.spawn_jitter = 0.1;
  job.controller.spring = 12;
  return job;
}

TEST(JobWire, AJobEncodesToTheSameBytesAsTheWireJobBuiltByHand) {
  const Job job = SampleJob();
  wire::Job by_hand;
  by_hand.set_job_id(job.id);
  by_hand.set_attempt(job.attempt);
  by_hand.set_morphology_text(job.morphology_text);
  by_hand.set_task(job.task);
  for (double g : job.genes) by_hand.add_genes(g);
  by_hand.set_seed(job.seed);
  *by_hand.mutable_simulation() = ToWire(job.simulation);
  *by_hand.mutable_controller() = ToWire(job.controller);
  wire::Envelope a, b;
  *a.mutable_job() = JobToWire(job);
  *b.mutable_job() = by_hand;
  EXPECT_EQ(EncodeEnvelope(a), EncodeEnvelope(b));
  EXPECT_TRUE(a.job().fault().empty());  // production jobs carry no fault
}

TEST(JobWire, EveryJobFieldCrosses) {
  Job job = SampleJob();
  job.fault = "crash";
  const wire::Job w = JobToWire(job);
  EXPECT_EQ(w.job_id(), 42u);
  EXPECT_EQ(w.attempt(), 3u);
  EXPECT_EQ(w.morphology_text(), job.morphology_text);
  EXPECT_EQ(w.task(), 4u);
  ASSERT_EQ(w.genes_size(), 3);
  EXPECT_EQ(w.genes(2), 1e-300);
  EXPECT_EQ(w.seed(), job.seed);
  EXPECT_EQ(w.simulation().locomotion_seconds(), 7.5);
  EXPECT_EQ(w.simulation().physics_hz(), job.simulation.physics_hz);
  EXPECT_EQ(w.controller().spring(), 12);
  EXPECT_EQ(w.fault(), "crash");
}

TEST(JobWire, EveryResultFieldCrosses) {
  wire::Result w;
  w.set_job_id(9);
  w.set_attempt(2);
  w.set_fitness(-0.125);
  w.set_valid(true);
  w.set_energy(3.5);
  w.set_steps(1800);
  w.set_wall_s(0.75);
  w.set_host("node7:123");
  w.set_invalid_reason("fell over");
  const JobResult r = JobResultFromWire(w);
  EXPECT_EQ(r.job_id, 9u);
  EXPECT_EQ(r.attempt, 2u);
  EXPECT_EQ(r.fitness, -0.125);
  EXPECT_TRUE(r.valid);
  EXPECT_EQ(r.energy, 3.5);
  EXPECT_EQ(r.steps, 1800u);
  EXPECT_EQ(r.wall_s, 0.75);
  EXPECT_EQ(r.host, "node7:123");
  EXPECT_EQ(r.invalid_reason, "fell over");
}

}  // namespace
}  // namespace ercs
