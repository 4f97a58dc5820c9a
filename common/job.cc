#include "common/job.h"

#include "common/job_seed.h"

namespace ercs {

Job BuildJob(const SweepConfig& config, const JobSpec& spec) {
  Job job;
  job.morphology_text = spec.morphology_text;
  job.task = static_cast<uint32_t>(spec.task);
  job.genes = spec.genes;
  job.seed = JobSeed(config.seed, spec.experiment_key, spec.generation);
  job.simulation = config.simulation;
  job.controller = config.controller;
  job.time_limit_s = config.limits.evaluation_seconds;
  job.perturbation = spec.perturbation;
  return job;
}

}  // namespace ercs
