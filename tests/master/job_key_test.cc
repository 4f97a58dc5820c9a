// The job key (master/job_key.h): every input that decides a result changes
// it; who asks (job id), how often (attempt) and the time limit (a timeout
// is never a result) do not; a job with a test
// fault has none.
#include "master/job_key.h"

#include "proto/wire_codec.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

namespace ercs {
namespace {

Job SampleJob() {
  Job job;
  job.id = 42;
  job.attempt = 1;
  job.morphology_text = "name x\nroot A\ndepth 0\nnode A\n";
  job.task = 1;
  job.genes = {0.25, -1.5, 1e-300};
  job.seed = 0x1234567890abcdefULL;
  job.time_limit_s = 30;
  return job;
}

std::string Key(const Job& job) {
  std::optional<std::string> key = JobKey(job);
  EXPECT_TRUE(key.has_value());
  return key.value_or("");
}

TEST(JobKey, IsSixtyFourHexDigits) {
  const std::string key = Key(SampleJob());
  ASSERT_EQ(key.size(), 64u);
  EXPECT_EQ(key.find_first_not_of("0123456789abcdef"), std::string::npos);
}

TEST(JobKey, IgnoresJobIdAttemptAndTimeLimit) {
  Job other = SampleJob();
  other.id = 7;
  other.attempt = 5;
  other.time_limit_s = 0;
  EXPECT_EQ(Key(other), Key(SampleJob()));
}

TEST(JobKey, ChangesWithEveryInputThatDecidesTheResult) {
  const std::vector<std::pair<const char*, std::function<void(Job&)>>> changes = {
      {"genes", [](Job& j) { j.genes[1] = std::nextafter(-1.5, 0.0); }},
      {"gene count", [](Job& j) { j.genes.push_back(0); }},
      {"seed", [](Job& j) { j.seed += 1; }},
      {"task", [](Job& j) { j.task = 2; }},
      {"morphology", [](Job& j) { j.morphology_text += "\n"; }},
      {"physics hz", [](Job& j) { j.simulation.physics_hz += 1; }},
      {"locomotion seconds", [](Job& j) { j.simulation.locomotion_seconds = 7.5; }},
      {"spawn jitter", [](Job& j) { j.simulation.spawn_jitter = 0.1; }},
      {"ground friction", [](Job& j) { j.simulation.ground_friction += 0.25; }},
      {"controller spring", [](Job& j) { j.controller.spring = 12; }},
      {"spring drive", [](Job& j) { j.simulation.drive = Drive::kSpring; }},
      {"spring drive ratio", [](Job& j) {
         j.simulation.drive = Drive::kSpring;
         j.simulation.drive_ratio = 3.16;
       }},
      {"controller frequency", [](Job& j) { j.controller.max_frequency = 3; }},
      {"a nominal draw", [](Job& j) { j.perturbation = ScenarioDraw{}; }},
      {"a perturbation", [](Job& j) {
         ScenarioDraw d;
         d.friction_scale = 0.9;
         j.perturbation = d;
       }},
  };
  const std::string base = Key(SampleJob());
  std::vector<std::string> seen = {base};
  for (const auto& [what, change] : changes) {
    Job job = SampleJob();
    change(job);
    const std::string key = Key(job);
    EXPECT_NE(key, base) << what;
    for (const std::string& s : seen) EXPECT_NE(key, s) << what << " collides with an earlier change";
    seen.push_back(key);
  }
}

// The key of a servo job is that of the same job before the drive was a
// setting: the spring's fields travel only with a spring job, so every
// stored servo result still matches (resume, reuse across sweeps).
TEST(JobKey, TheSpringsFieldsDoNotChangeAServoJobsKey) {
  const std::string base = Key(SampleJob());
  Job job = SampleJob();
  job.simulation.drive_ratio = 7;
  job.simulation.spring_damping = 0.5;
  job.simulation.spring_force_limit = 3;
  EXPECT_EQ(Key(job), base);
  // absent from the wire form: the bytes are those of a job without the fields
  const wire::Job w = JobToWire(job);
  EXPECT_FALSE(w.simulation().drive() || w.simulation().drive_ratio() || w.simulation().spring_damping() ||
               w.simulation().spring_force_limit());
  wire::Job stripped = w;
  stripped.mutable_simulation()->clear_drive();
  stripped.mutable_simulation()->clear_drive_ratio();
  EXPECT_EQ(w.SerializeAsString(), stripped.SerializeAsString());
}

TEST(JobKey, DistinguishesTwoScenarioDraws) {
  Job a = SampleJob(), b = SampleJob();
  ScenarioDraw d;
  d.noise_seed = 1;
  a.perturbation = d;
  d.noise_seed = 2;
  b.perturbation = d;
  EXPECT_NE(Key(a), Key(b));
}

TEST(JobKey, AJobWithATestFaultHasNoKey) {
  Job job = SampleJob();
  job.fault = "crash";
  EXPECT_FALSE(JobKey(job).has_value());
}

// The encoding is part of the database's contract: keys stored by one build
// must match those of the next. A change of this value needs a new
// kJobKeyVersion (old keys then never match) and a note in docs/database.md.
TEST(JobKey, IsStableAcrossBuilds) {
  EXPECT_EQ(Key(SampleJob()), "8a5a38b4b66eab01c6def7ba55652255724a79150c9b2effda50ee8cea128dcc");
}

}  // namespace
}  // namespace ercs
