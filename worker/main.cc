// ercs-worker: `describe` and `eval` run one command and exit; `serve`
// connects to a master and evaluates jobs until told to stop; `replay`
// re-simulates a stored result and writes a glTF and an HTML viewer.
#include <iostream>
#include <string>
#include <vector>

#include "worker/worker_cli.h"
#ifdef ERCS_HAVE_SERVE
#include "worker/serve.h"
#endif
#ifdef ERCS_HAVE_REPLAY
#include "worker/replay.h"
#endif

namespace {

constexpr const char* kUsage =
    "usage: ercs-worker describe --morphology NAME|PATH\n"
    "       ercs-worker eval --morphology NAME|PATH --task 0..5|NAME --genes g1,g2,... [--seed N]\n"
    "       ercs-worker serve ...   (see ercs-worker serve --help)\n"
    "       ercs-worker replay --db FILE --experiment ID [--generation G [--index I]] --out PATH\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "ercs-worker: missing command (describe, eval or serve)\n";
    return ercs::kExitBadInput;
  }
  const std::string command = argv[1];
  if (command == "--help" || command == "-h" || command == "help") {
    std::cout << kUsage;
    return ercs::kExitOk;
  }
  if (command == "serve") {
#ifdef ERCS_HAVE_SERVE
    return ercs::ServeMain(argc - 1, argv + 1);
#else
    std::cerr << "ercs-worker: this build has no serve command (worker/serve.cc was absent)\n";
    return ercs::kExitBadInput;
#endif
  }
  if (command == "replay") {
#ifdef ERCS_HAVE_REPLAY
    return ercs::RunReplayCommand(std::vector<std::string>(argv + 1, argv + argc), std::cout, std::cerr);
#else
    std::cerr << "ercs-worker: this build has no replay command (tiny_gltf.h was not found)\n";
    return ercs::kExitBadInput;
#endif
  }
  return ercs::RunWorkerCommand(std::vector<std::string>(argv + 1, argv + argc), std::cout,
                                std::cerr);
}
