// ercs-worker: `describe` and `eval` run one command and exit; `serve`
// connects to a master and evaluates jobs until told to stop; `replay`
// re-simulates a stored result and writes a glTF and an HTML viewer.
//
// The only place the worker's outcomes become exit codes, and the only
// place the process is ended early.
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "common/build_info.h"
#include "common/clock.h"
#include "common/log.h"
#include "worker/physics_fingerprint.h"
#include "worker/serve.h"
#include "worker/serve_cli.h"
#include "worker/worker_cli.h"
#ifdef ERCS_HAVE_REPLAY
#include "worker/replay.h"
#endif

namespace {

constexpr const char* kUsage =
    "usage: ercs-worker describe --morphology NAME|PATH\n"
    "       ercs-worker eval --morphology NAME|PATH --task 0..5|NAME --genes g1,g2,... [--seed N]\n"
    "                        [--sweep FILE --scenario N [--experiment E --generation G | --panel-seed S]]\n"
    "       ercs-worker scenario --sweep FILE --scenario N [--experiment E --generation G | --panel-seed S --task T]\n"
    "       ercs-worker serve ...   (see ercs-worker serve --help)\n"
    "       ercs-worker fingerprint   (the physics fingerprint this worker sends in Hello)\n"
    "       ercs-worker replay --job FILE --out PATH   (a job file: ercs-query job ...)\n"
    "       ercs-worker replay --db FILE --experiment ID [--generation G [--index I]] [--scenario N] --out PATH\n";

constexpr int kExitFailed = 1;  // serve: the socket or the CURVE keys could not be set up

int RunServe(int argc, char** argv) {
  const ercs::ServeCommand command = ercs::ParseServeCommand(argc, argv);
  if (!command.options) return command.exit_code;
  const std::atomic<bool>& stop = ercs::InstallStopSignalHandlers();
  const ercs::SteadyClock clock;
  const ercs::ServeOutcome outcome = ercs::Serve(*command.options, stop, clock);
  const auto log = ercs::Logger("ercs.worker");
  if (!outcome.status.ok()) log->error("{}", outcome.status.message());
  int code = outcome.status.ok() ? ercs::kExitOk : kExitFailed;
  if (outcome.timed_out) code = ercs::kExitTimedOut;
  if (outcome.abandoned_threads) {
    // evaluation threads still run: end without the static destructors
    spdlog::default_logger()->flush();
    log->flush();
    std::_Exit(code);
  }
  return code;
}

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
  if (command == "--version") {
    std::cout << "ercs-worker " << ERCS_VERSION << " (" << ercs::GitRevision() << ")\n";
    return ercs::kExitOk;
  }
  if (command == "serve") return RunServe(argc - 1, argv + 1);
  if (command == "fingerprint") {
    std::cout << ercs::PhysicsFingerprint() << "\n";
    return ercs::kExitOk;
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
