#include "master/job_wire.h"

#include "proto/wire_codec.h"

namespace ercs {

wire::Job JobToWire(const Job& job) {
  wire::Job w;
  w.set_job_id(job.id);
  w.set_attempt(job.attempt);
  w.set_morphology_text(job.morphology_text);
  w.set_task(job.task);
  for (double g : job.genes) w.add_genes(g);
  w.set_seed(job.seed);
  *w.mutable_simulation() = ToWire(job.simulation);
  *w.mutable_controller() = ToWire(job.controller);
  if (!job.fault.empty()) w.set_fault(job.fault);
  if (job.time_limit_s > 0) w.set_time_limit_s(job.time_limit_s);
  if (job.perturbation) *w.mutable_perturbation() = ToWire(*job.perturbation);
  return w;
}

JobResult JobResultFromWire(const wire::Result& result) {
  JobResult r;
  r.job_id = result.job_id();
  r.attempt = result.attempt();
  r.fitness = result.fitness();
  r.valid = result.valid();
  r.energy = result.energy();
  r.steps = result.steps();
  r.wall_s = result.wall_s();
  r.host = result.host();
  r.invalid_reason = result.invalid_reason();
  return r;
}

}  // namespace ercs
