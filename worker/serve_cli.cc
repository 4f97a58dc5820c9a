#include "worker/serve_cli.h"

#include <iostream>
#include <string>
#include <utility>

#include <CLI/CLI.hpp>

#include "common/log.h"
#include "worker/master_connection.h"

namespace ercs {
namespace {

constexpr int kExitBadFlags = 2;

void AddOptions(CLI::App& app, ServeOptions& options) {
  app.add_option("--connect", options.connect, "master endpoint, e.g. tcp://host:5555")->required();
  app.add_option("--capacity", options.capacity, "evaluation threads (jobs running at once)")
      ->check(CLI::Range(1, 1024))
      ->capture_default_str();
  app.add_option("--prefetch", options.prefetch,
                 "jobs queued behind the running ones, so no round trip to the master idles a thread")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  app.add_option("--heartbeat-ms", options.heartbeat_ms, "heartbeat period (ms)")
      ->check(CLI::Range(10, 600000))
      ->capture_default_str();
  app.add_option("--liveness", options.liveness, "missed heartbeats before reconnecting")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  app.add_option("--max-message-bytes", options.max_message_bytes, "largest frame accepted")
      ->check(CLI::Range(int64_t{1024}, int64_t{1} << 40))
      ->capture_default_str();
  app.add_option("--stop-grace-s", options.stop_grace_s,
                 "on SIGTERM, how long running jobs may finish before being abandoned")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  app.add_option("--eval-time-limit-s", options.eval_time_limit_s,
                 "wall-clock limit of one evaluation when the sweep sets none; 0: derived from the job's size. "
                 "Past it the worker reports a timeout and exits (exit status 3)")
      ->check(CLI::Range(0.0, 7 * 86400.0))
      ->capture_default_str();
  app.add_flag("--null-evaluator", options.null_evaluator,
               "test only: answer every job at once without simulating (load benchmarks)")
      ->group("");
  app.add_flag("--enable-test-faults", options.enable_test_faults,
               "test only: honour the fault hooks of jobs (crash, hang); without it such jobs are refused")
      ->group("");
  app.add_flag("--fault-perturb-fitness", options.perturb_fitness,
               "test only (with --enable-test-faults): move every valid fitness by one ulp, a worker wrong by one bit")
      ->group("");
  app.add_option("--fault-scale-fitness", options.scale_fitness,
                 "test only (with --enable-test-faults): multiply the fitness of the jobs picked by "
                 "--fault-lie-one-in by this, a liar")
      ->check(CLI::Range(0.0, 10.0))
      ->group("");
  app.add_option("--fault-lie-one-in", options.lie_one_in,
                 "test only: lie about one job in this many (picked by job id and --fault-lie-seed)")
      ->check(CLI::Range(uint64_t{1}, uint64_t{1000000}))
      ->group("");
  app.add_option("--fault-lie-seed", options.lie_seed, "test only: which jobs the liar picks")->group("");
}

}  // namespace

ServeCommand ParseServeCommand(int argc, char** argv) {
  ServeOptions options;
  CLI::App app{"Evaluate jobs for an ERCS master", "ercs-worker serve"};
  AddOptions(app, options);
  std::string server_key_file, secret_key_file;
  app.add_option("--curve-server-key", server_key_file,
                 "CURVE: the master's public key file (needed unless the master binds loopback)");
  app.add_option("--curve-secret-key", secret_key_file,
                 "CURVE: this worker's secret key file (mode 0600; from ercs-master keygen)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return {std::nullopt, code == 0 ? 0 : kExitBadFlags};
  }
  if (server_key_file.empty() != secret_key_file.empty()) {
    std::cerr << "ercs-worker serve: --curve-server-key and --curve-secret-key go together\n";
    return {std::nullopt, kExitBadFlags};
  }
  if (!server_key_file.empty()) {
    StatusOr<CurveClientKeys> keys = ReadCurveKeyFiles(server_key_file, secret_key_file);
    if (!keys.ok()) {
      std::cerr << "ercs-worker serve: " << keys.status().message() << "\n";
      return {std::nullopt, kExitBadFlags};
    }
    options.curve_server_key = std::move(keys->server_key);
    options.curve_secret_key = std::move(keys->secret_key);
  } else if (!IsLocalOnlyMasterEndpoint(options.connect)) {
    Logger("ercs.worker")->warn("connecting to {} without CURVE keys: a master off this host refuses plain workers",
                                options.connect);
  }
  if ((options.perturb_fitness || options.scale_fitness != 1) && !options.enable_test_faults) {
    std::cerr << "ercs-worker serve: --fault-perturb-fitness and --fault-scale-fitness need --enable-test-faults\n";
    return {std::nullopt, kExitBadFlags};
  }
  if (options.scale_fitness != 1) {
    Logger("ercs.worker")->warn("test fault hook enabled: the fitness of 1 job in {} is multiplied by {}",
                                options.lie_one_in, options.scale_fitness);
  }
  if (options.perturb_fitness) {
    Logger("ercs.worker")->warn("test fault hook enabled: every valid fitness is moved by one ulp");
  }
  if (options.enable_test_faults) {
    Logger("ercs.worker")->warn("test fault hooks enabled: a job may crash or hang this worker on request");
  }
  return {std::move(options), 0};
}

}  // namespace ercs
