// QuickJob: a wire job the real worker runs in milliseconds (snake-0 for a
// fifth of a simulated second, every gene 0.5).
#pragma once

#include <cstdint>
#include <string>

#include "common/body_plan.h"
#include "common/morphology.h"
#include "common/spine_controller.h"
#include "common/task.h"
#include "proto/wire_codec.h"

namespace ercs {

inline wire::Job QuickJob(uint64_t id, uint32_t attempt = 1) {
  const std::string text = BuiltinMorphologyText("snake-0").value();
  const BodyPlan plan = BuildBodyPlan(ParseMorphology(text, "snake-0").value()).value();
  SimulationSettings sim;
  sim.locomotion_seconds = 0.2;
  wire::Job job;
  job.set_job_id(id);
  job.set_attempt(attempt);
  job.set_morphology_text(text);
  job.set_task(0);
  for (int i = 0; i < plan.GeneCount(); ++i) job.add_genes(0.5);
  job.set_seed(id);
  *job.mutable_simulation() = ToWire(sim);
  *job.mutable_controller() = ToWire(ControllerSettings{});
  return job;
}

}  // namespace ercs
