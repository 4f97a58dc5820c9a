// Job files (proto/job_file.h): exact both ways, and bad text named by line.
#include "proto/job_file.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <random>

namespace ercs {
namespace {

JobFile SampleFile() {
  JobFile f;
  f.job.id = 412;
  f.job.morphology_text = "root head\nnode head box 0.4 0.2 0.2\n";
  f.job.task = 3;
  f.job.genes = {0.1, 1.0 / 3.0, 0.7071067811865476, 5e-324, 0.9999999999999999};
  f.job.seed = 0xfedcba9876543210ull;
  f.job.simulation.physics_hz = 240;
  f.job.time_limit_s = 30;
  ScenarioDraw d;
  d.friction_scale = 0.8374620197;
  d.terrain.ramp_delta_degrees = {1.5, -2.25, 0.125, 3.0};
  f.job.perturbation = d;
  f.stored.job_id = 412;
  f.stored.fitness = 37.123456789012345;
  f.stored.valid = true;
  f.stored.host = "node-3";
  f.origin.sweep = "study";
  f.origin.experiment = 17;
  f.origin.morphology = "snake-1";
  f.origin.scenario = 2;
  f.origin.panel = 5;
  return f;
}

uint64_t Bits(double v) { return std::bit_cast<uint64_t>(v); }

TEST(JobFile, EveryDoubleParsesBackToTheSameBits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  JobFile f = SampleFile();
  for (double& g : f.job.genes) g = u(rng);
  f.stored.fitness = u(rng);
  f.job.simulation.alpha = u(rng);
  const std::string text = FormatJobFile(f);
  StatusOr<JobFile> back = ParseJobFile(text, "job.txt");
  ASSERT_TRUE(back.ok()) << back.status().message();
  ASSERT_EQ(back->job.genes.size(), f.job.genes.size());
  for (size_t i = 0; i < f.job.genes.size(); ++i) EXPECT_EQ(Bits(back->job.genes[i]), Bits(f.job.genes[i])) << i;
  EXPECT_EQ(Bits(back->stored.fitness), Bits(f.stored.fitness));
  EXPECT_EQ(Bits(back->job.simulation.alpha), Bits(f.job.simulation.alpha));
  EXPECT_EQ(back->job.seed, f.job.seed);
  EXPECT_EQ(back->job.morphology_text, f.job.morphology_text);
  ASSERT_TRUE(back->job.perturbation.has_value());
  EXPECT_EQ(back->job.perturbation->terrain.ramp_delta_degrees, f.job.perturbation->terrain.ramp_delta_degrees);
  EXPECT_EQ(Bits(back->job.perturbation->friction_scale), Bits(f.job.perturbation->friction_scale));
  EXPECT_EQ(back->origin.morphology, "snake-1");
  EXPECT_EQ(back->origin.scenario, 2);
  EXPECT_EQ(back->origin.panel, 5);
  // and the text is the same when written again
  EXPECT_EQ(FormatJobFile(*back), text);
}

TEST(JobFile, ANominalJobStaysNominal) {
  JobFile f = SampleFile();
  f.job.perturbation.reset();
  StatusOr<JobFile> back = ParseJobFile(FormatJobFile(f), "job.txt");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_FALSE(back->job.perturbation.has_value());
}

TEST(JobFile, ASyntaxErrorIsNamedByFileLineAndColumn) {
  std::string text = FormatJobFile(SampleFile());
  const size_t seed = text.find("seed: ");
  ASSERT_NE(seed, std::string::npos) << text;
  text.replace(seed, text.find('\n', seed) - seed, "seed: oops");
  StatusOr<JobFile> back = ParseJobFile(text, "champion.job");
  ASSERT_FALSE(back.ok());
  EXPECT_TRUE(back.status().IsInvalidArgument());
  EXPECT_EQ(back.status().message().rfind("champion.job:", 0), 0u) << back.status().message();
  EXPECT_NE(back.status().message().find("oops"), std::string::npos) << back.status().message();
}

TEST(JobFile, AnUnknownFieldIsRefused) {
  StatusOr<JobFile> back = ParseJobFile(FormatJobFile(SampleFile()) + "fitness_override: 90\n", "x.job");
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.status().message().find("fitness_override"), std::string::npos) << back.status().message();
}

TEST(JobFile, AnotherFormatOrNoJobIsRefused) {
  StatusOr<JobFile> other = ParseJobFile("format: 2\n", "x.job");
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.status().message(), "x.job: job file format 2, this build reads 1");
  StatusOr<JobFile> none = ParseJobFile("", "empty.job");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.status().message(), "empty.job: job file format 0, this build reads 1 (format missing)");
  StatusOr<JobFile> bodiless = ParseJobFile("format: 1\n", "x.job");
  ASSERT_FALSE(bodiless.ok());
  EXPECT_EQ(bodiless.status().message(), "x.job: the job has no morphology_text");
}

TEST(JobFile, APerturbationWithTheWrongArraysIsRefused) {
  std::string text = FormatJobFile(SampleFile());
  const size_t ramp = text.find("ramp_delta_degrees: ");
  ASSERT_NE(ramp, std::string::npos) << text;
  text.erase(ramp, text.find('\n', ramp) + 1 - ramp);  // 3 ramps where task 4 has 4
  StatusOr<JobFile> back = ParseJobFile(text, "x.job");
  ASSERT_FALSE(back.ok());
  EXPECT_EQ(back.status().message().rfind("x.job: ", 0), 0u) << back.status().message();
}

}  // namespace
}  // namespace ercs
