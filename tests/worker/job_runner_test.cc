// RunJob: a wire Job checked, built, evaluated and answered; bad jobs and
// fault hooks refused with a message, test faults only when enabled.
#include "worker/job_runner.h"

#include "common/fitness.h"

#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "common/body_plan.h"
#include "common/eval_limit.h"
#include "common/morphology.h"
#include "common/spine_controller.h"
#include "common/task.h"
#include "proto/wire_codec.h"
#include "tests/worker/quick_job.h"
#include "worker/evaluate.h"

namespace ercs {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(RunJob, EvaluatesAndEchoesJobAttemptAndHost) {
  const StatusOr<wire::Result> r = RunJob(QuickJob(7, /*attempt=*/3), "host-a");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(r->job_id(), 7u);
  EXPECT_EQ(r->attempt(), 3u);
  EXPECT_EQ(r->host(), "host-a");
  EXPECT_TRUE(r->valid());
  EXPECT_EQ(r->steps(), 48u);  // 0.2 s at the default 240 Hz
  EXPECT_TRUE(r->invalid_reason().empty());
}

TEST(RunJob, GivesTheSameBitsAsEvaluate) {
  const wire::Job job = QuickJob(1, /*attempt=*/3);
  const BodyPlan plan = BuildBodyPlan(ParseMorphology(job.morphology_text(), "snake-0").value()).value();
  EvaluationInput input;
  input.plan = &plan;
  input.task = Task::kLevel;
  input.genes.assign(job.genes().begin(), job.genes().end());
  input.seed = job.seed();
  input.simulation = FromWire(job.simulation());
  input.controller = FromWire(job.controller());
  const EvaluationResult direct = Evaluate(input);
  const StatusOr<wire::Result> r = RunJob(job, "h");
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_TRUE(SameBits(r->fitness(), direct.fitness));
  EXPECT_TRUE(SameBits(r->energy(), direct.energy));
  EXPECT_EQ(r->steps(), static_cast<uint64_t>(direct.steps));
}

TEST(RunJob, RefusesATaskOutOfRange) {
  wire::Job job = QuickJob(1, /*attempt=*/3);
  job.set_task(6);
  const StatusOr<wire::Result> r = RunJob(job, "h");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.status().IsInvalidArgument());
  EXPECT_EQ(r.status().message(), "task 6 is not one of 0..5");
}

TEST(RunJob, RefusesTheWrongGeneCount) {
  wire::Job job = QuickJob(1, /*attempt=*/3);
  job.clear_genes();
  job.add_genes(0.5);
  const StatusOr<wire::Result> r = RunJob(job, "h");
  ASSERT_FALSE(r.ok());
  EXPECT_TRUE(r.status().IsInvalidArgument());
  EXPECT_NE(r.status().message().find("genes"), std::string::npos) << r.status().message();
}

TEST(RunJob, RefusesSettingsOutOfRange) {
  wire::Job job = QuickJob(1, /*attempt=*/3);
  job.mutable_simulation()->set_box_distance(-1);
  const StatusOr<wire::Result> r = RunJob(job, "h");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "simulation.box_distance is -1, outside [0, 1e+06]");
}

TEST(RunJob, RefusesAJobForOtherScenes) {
  // A job from a master built with other scene definitions (or from before
  // scene versions, which reads as 0) is refused, never evaluated.
  for (int version : {0, 1, kSceneVersion + 1}) {
    wire::Job job = QuickJob(1, /*attempt=*/3);
    job.mutable_simulation()->set_scene_version(version);
    const StatusOr<wire::Result> r = RunJob(job, "h");
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().message(), "job asks for scene version " + std::to_string(version) +
                                        ", this worker implements scene version " + std::to_string(kSceneVersion));
  }
}

TEST(RunJob, RefusesAnUnparsableMorphology) {
  wire::Job job = QuickJob(12, /*attempt=*/3);
  job.set_morphology_text("not a morphology");
  const StatusOr<wire::Result> r = RunJob(job, "h");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("job 12"), std::string::npos) << r.status().message();
}

// A production worker (no --enable-test-faults) must never abort or hang on
// request: if it did, this test binary would die or time out.
TEST(RunJob, WithoutTheTestFlagRefusesCrashAndHangFaults) {
  for (const char* fault : {"crash", "hang"}) {
    wire::Job job = QuickJob(1, /*attempt=*/3);
    job.set_fault(fault);
    const StatusOr<wire::Result> r = RunJob(job, "h");
    ASSERT_FALSE(r.ok()) << fault;
    EXPECT_TRUE(r.status().IsInvalidArgument());
    EXPECT_EQ(r.status().message(), std::string("job asks for the test-only fault hook '") + fault +
                                        "', and this worker was not started with --enable-test-faults");
  }
}

TEST(RunJob, WithTheTestFlagRefusesAnUnknownFault) {
  wire::Job job = QuickJob(1, /*attempt=*/3);
  job.set_fault("explode");
  const StatusOr<wire::Result> r = RunJob(job, "h", {.enable_test_faults = true});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "unknown fault hook 'explode'");
}

TEST(RunJobDeathTest, WithTheTestFlagTheCrashFaultAborts) {
  wire::Job job = QuickJob(1, /*attempt=*/3);
  job.set_fault("crash");
  EXPECT_DEATH((void)RunJob(job, "h", {.enable_test_faults = true}), "");
}

TEST(RunJob, ABadJobIsRefusedBeforeItsFaultHookRuns) {
  wire::Job job = QuickJob(1, /*attempt=*/3);
  job.set_task(9);
  job.set_fault("crash");
  const StatusOr<wire::Result> r = RunJob(job, "h", {.enable_test_faults = true});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().message(), "task 9 is not one of 0..5");
}

TEST(RunNullJob, ScoresTheGenesWithoutSimulating) {
  wire::Job job = QuickJob(5, /*attempt=*/3);
  job.clear_genes();
  job.add_genes(0.5);
  job.add_genes(1.5);
  job.add_genes(0.0);
  const wire::Result r = RunNullJob(job, "h");
  EXPECT_EQ(r.job_id(), 5u);
  EXPECT_EQ(r.attempt(), 3u);
  // lo + (hi - lo) / (1 + distance), distance 1.25: inside the task's bounds
  const Task task = static_cast<Task>(job.task());
  const FitnessRange b = FitnessBounds(task, FromWire(job.simulation()));
  EXPECT_DOUBLE_EQ(r.fitness(), b.lo + (b.hi - b.lo) / 2.25);
  EXPECT_TRUE(r.valid());
  // the job's own step count, so the master's plausibility check takes it
  EXPECT_EQ(static_cast<int64_t>(r.steps()), ExpectedSteps(task, FromWire(job.simulation())));
  // and at every task the master takes it (the load benchmark's null workers)
  for (int t = 0; t < kNumTasks; ++t) {
    job.set_task(static_cast<uint32_t>(t));
    const wire::Result rt = RunNullJob(job, "h");
    const SimulationSettings s = FromWire(job.simulation());
    EXPECT_TRUE(CheckResultPlausible(static_cast<Task>(t), s, ExpectedSteps(static_cast<Task>(t), s), rt.fitness(),
                                     rt.valid(), rt.energy(), static_cast<int64_t>(rt.steps()))
                    .ok())
        << TaskName(static_cast<Task>(t));
  }
}

}  // namespace
}  // namespace ercs
