// Writes the job fuzzer's seed inputs (tests/fuzz/corpus/job/) into the
// folder given as the only argument: one short Job frame per task, built-in
// bodies of every type, nominal and perturbed, and two the worker refuses.
// Committed output; rebuild with
//   build-fuzz/bin/ercs_fuzz_make_job_seeds tests/fuzz/corpus/job
#include <cstdio>
#include <fstream>
#include <string>

#include "common/morphology.h"
#include "common/perturbation.h"
#include "common/task.h"
#include "proto/wire_codec.h"

namespace {

using namespace ercs;

// every perturbation at its widest documented range (common/perturbation.h)
PerturbationSettings Widest() {
  PerturbationSettings p;
  p.friction = p.mass = p.motor = p.block_height = 0.9;
  p.motor_failure = 1;
  p.heading_degrees = 180;
  p.offset = 5;
  p.ramp_degrees = 10;
  p.block_shift = 2;
  p.servo_noise_degrees = 30;
  return p;
}

std::string JobFrame(const std::string& body, Task task, int spines_genes, bool perturbed, int draw) {
  wire::Envelope e;
  wire::Job* job = e.mutable_job();
  job->set_job_id(draw + 1);
  job->set_attempt(1);
  job->set_morphology_text(BuiltinMorphologyText(body).value());
  job->set_task(static_cast<uint32_t>(task));
  for (int i = 0; i < spines_genes; ++i) job->add_genes(0.1 + 0.8 * ((i * 7 + draw) % 10) / 9.0);
  job->set_seed(2009 + draw);
  SimulationSettings sim;  // short, so that the fuzzer evaluates it (kMaxFuzzSteps)
  sim.locomotion_seconds = 1;
  sim.rotation_seconds = 0.5;
  *job->mutable_simulation() = ToWire(sim);
  *job->mutable_controller() = ToWire(ControllerSettings{});
  if (perturbed) *job->mutable_perturbation() = ToWire(DrawTrainingScenario(Widest(), 2009, 0, draw, 0));
  return EncodeEnvelope(e);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  struct Seed {
    const char* name;
    std::string frame;
  };
  const Seed seeds[] = {
      {"snake-level", JobFrame("snake-1", Task::kLevel, 4, false, 0)},
      {"starfish-rotation", JobFrame("starfish-0", Task::kRotation, 4 * 3, false, 1)},
      {"snake-slippery-perturbed", JobFrame("snake-0", Task::kSlippery, 4, true, 2)},
      {"starfish-weighted", JobFrame("starfish-2", Task::kWeighted, 4 * 5, false, 3)},
      {"insect-unlevel-perturbed", JobFrame("insect-0", Task::kUnlevel, 4 * 7, true, 4)},
      {"insect-rough-perturbed", JobFrame("insect-2", Task::kRough, 4 * 11, true, 5)},
      {"refused-gene-count", JobFrame("snake-1", Task::kLevel, 3, false, 6)},
      {"refused-task", JobFrame("snake-1", static_cast<Task>(9), 4, false, 7)},
  };
  for (const Seed& s : seeds) {
    const std::string path = std::string(argv[1]) + "/" + s.name;
    std::ofstream out(path, std::ios::binary);
    out << s.frame;
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", path.c_str());
      return 1;
    }
  }
  return 0;
}
