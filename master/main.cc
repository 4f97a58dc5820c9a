// ercs-master: runs sweeps. See README "Running a sweep".
#include <algorithm>
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "common/build_info.h"
#include "common/log.h"
#include "master/sweep_runner.h"
#include "proto/curve_keys.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

// The exit status of a failed run or check (README "Running a sweep"):
// 2 refused (bad input, a missing file or sweep, a database in use or
// damaged, an endpoint that cannot be bound; nothing was written), 1 failed
// on the way (a full disk, an I/O error; the database is intact and the
// sweep resumable).
int ExitCodeOf(const ercs::Status& s) {
  return s.IsInvalidArgument() || s.IsNotFound() || s.IsBusy() || s.IsCorruption() ? 2 : 1;
}

int ReportFailure(const ercs::Status& s) {
  const int code = ExitCodeOf(s);
  if (code == 2) {
    spdlog::error("{}", s.message());
  } else {
    spdlog::error("master stopped: {}", s.message());
    spdlog::error("the database is intact; fix the cause and run again to resume");
    if (s.message().find("full") != std::string::npos) {
      spdlog::error("the database's -wal file holds committed results: to move or copy the database, take its "
                    "-wal file with it (or resume here first, which folds it in)");
    }
  }
  return code;
}
// What `run` reads from the command line: RunOptions plus the two flags that
// reach it converted (milliseconds to seconds, "no batch" to "batch").
struct RunFlags {
  ercs::RunOptions run;
  double heartbeat_ms = 1000;
  bool no_batch = false;
  bool no_reuse = false;
  bool allow_quarantined = false;
  bool allow_unverified = false;
  CLI::Option* bind_option = nullptr;
};

void AddRunCommand(CLI::App& app, RunFlags& flags) {
  ercs::RunOptions& run = flags.run;
  CLI::App* cmd = app.add_subcommand("run", "run or resume a sweep to the end");
  cmd->add_option("--sweep", run.sweep_path, "sweep file (TOML)")->required();
  cmd->add_option("--db", run.db_path, "results database (SQLite), created if missing")->required();
  cmd->add_flag("--resume", run.resume_only,
                "only resume: refuse if the database does not exist or holds no such sweep (nothing written)");
  flags.bind_option = cmd->add_option("--bind", run.broker.bind,
                                      "endpoint the master binds; without it a master with --local-workers admits "
                                      "only its own workers")
                          ->capture_default_str();
  cmd->add_option("--local-workers", run.local_workers, "worker processes to start on this machine")
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--worker-capacity", run.worker_capacity, "evaluation threads per local worker")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--worker-prefetch", run.worker_prefetch,
                  "jobs queued per local worker behind its running ones (hides the round trip)")
      ->check(CLI::Range(0, 64))
      ->capture_default_str();
  cmd->add_option("--worker-binary", run.worker_binary, "ercs-worker to start (default: beside ercs-master)");
  cmd->add_option("--job-deadline", run.broker.job_deadline_s, "seconds before a leased job is re-leased")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--allow-mixed-physics", run.allow_mixed_physics,
                "admit workers whose physics fingerprint differs from the sweep's (recorded in the ledger); "
                "without it they are refused");
  cmd->add_flag("--no-reuse", flags.no_reuse,
                "evaluate every job, even one another sweep of the database already evaluated identically "
                "(by default its result is reused: docs/usage.md, \"Results reused across sweeps\")");
  cmd->add_flag("--allow-quarantined", flags.allow_quarantined,
                "exit 0 even if the sweep finished with quarantined jobs (else exit 3)");
  cmd->add_flag("--allow-unverified", flags.allow_unverified,
                "exit 0 even if results the verification policy asked to check are left unverified or "
                "unresolved by two or more workers (else exit 4)");
  cmd->add_option("--heartbeat-ms", flags.heartbeat_ms, "heartbeat interval")->check(CLI::Range(10.0, 60000.0));
  cmd->add_option("--liveness", run.broker.liveness, "missed heartbeats before a worker is dead")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--curve-secret-key", run.curve_secret_key_file,
                  "CURVE: the master's secret key file (see ercs-master keygen); needed for non-loopback binds");
  cmd->add_option("--curve-allow", run.curve_allow,
                  "CURVE: worker public keys to admit (a file, one key per line, or a folder of *.pub)");
  cmd->add_flag("--no-batch-commits", flags.no_batch, "benchmarks only: one commit per result and lease")->group("");
  cmd->add_option("--fault", run.fault, "test only: fault for jobs with --fault-genes")->group("");
  cmd->add_option("--fault-genes", run.fault_genes, "test only")->group("");
}

int Keygen(const std::string& out) {
  ercs::StatusOr<std::string> public_key = ercs::WriteKeyPairFiles(out);
  if (!public_key.ok()) {
    std::cerr << "ercs-master keygen: " << public_key.status().message() << "\n";
    return 2;
  }
  std::cout << "wrote " << out << ".key (secret: keep it private) and " << out << ".pub (public key "
            << *public_key << ")\n";
  return 0;
}

int Check(const std::string& sweep, const std::string& db) {
  ercs::Status s = ercs::CheckSweep(sweep, db, std::cout);
  if (!s.ok()) {
    std::cerr << "ercs-master check: " << s.message() << "\n";
    return ExitCodeOf(s);
  }
  return 0;
}

// Runs until the sweep ends or SIGINT/SIGTERM asks it to stop (exit 130).
int Run(RunFlags& flags) {
  flags.run.broker.heartbeat_interval_s = flags.heartbeat_ms / 1000.0;
  flags.run.bind_given = flags.bind_option->count() > 0;
  flags.run.broker.batch_commits = !flags.no_batch;
  flags.run.reuse = !flags.no_reuse;
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGPIPE, SIG_IGN);
  ercs::StatusOr<ercs::RunEnd> end = ercs::RunSweep(flags.run, g_stop, std::cout);
  if (!end.ok()) return ReportFailure(end.status());
  if (*end == ercs::RunEnd::kQuarantined) return flags.allow_quarantined ? 0 : 3;
  if (*end == ercs::RunEnd::kUnverified) return flags.allow_unverified ? 0 : 4;
  return *end == ercs::RunEnd::kInterrupted ? 130 : 0;
}
}  // namespace

int main(int argc, char** argv) {
  spdlog::set_default_logger(ercs::StderrLogger("ercs-master"));
  spdlog::set_pattern(ercs::kLogPattern);

  CLI::App app{"ERCS master: runs genetic-algorithm sweeps over ZeroMQ workers"};
  app.set_version_flag("--version", std::string("ercs-master ") + ERCS_VERSION + " (" + ercs::GitRevision() + ")");
  app.require_subcommand(1);
  RunFlags run;
  AddRunCommand(app, run);

  std::string check_sweep, check_db;
  CLI::App* check = app.add_subcommand(
      "check", "check a sweep file and the morphologies it names (and, with --db, what run would do); writes nothing");
  check->add_option("--sweep", check_sweep, "sweep file (TOML)")->required();
  check->add_option("--db", check_db, "results database to check it against (opened read-only)");

  ercs::PanelRunOptions panel;
  double panel_heartbeat_ms = 1000;
  CLI::App* panel_cmd = app.add_subcommand(
      "panel", "evaluate every finished experiment's champion on M held-out perturbed scenarios (resumable)");
  panel_cmd->add_option("--db", panel.run.db_path, "the sweep's results database")->required();
  panel_cmd->add_option("--sweep", panel.sweep, "sweep name (needed when the database holds several)");
  panel_cmd->add_option("--scenarios", panel.scenarios, "held-out scenarios per champion and task")
      ->capture_default_str();
  panel_cmd->add_option("--tasks", panel.tasks, "own: the champion's task; all: every task of the sweep")
      ->capture_default_str();
  panel_cmd->add_option("--seed", panel.seed, "the panel's draws (the same seed: the same panel for any sweep)");
  panel_cmd->add_option("--perturbation", panel.perturbation_file,
                        "a sweep file whose [perturbation] ranges to draw from (default: the sweep's own)");
  CLI::Option* panel_bind = panel_cmd->add_option("--bind", panel.run.broker.bind,
                                            "endpoint the master binds; without it a master with --local-workers "
                                            "admits only its own workers")
                          ->capture_default_str();
  panel_cmd->add_option("--local-workers", panel.run.local_workers, "worker processes to start on this machine")
      ->check(CLI::Range(0, 1024));
  panel_cmd->add_option("--worker-binary", panel.run.worker_binary, "ercs-worker to start (default: beside ercs-master)");
  panel_cmd->add_option("--heartbeat-ms", panel_heartbeat_ms, "heartbeat interval")->check(CLI::Range(10.0, 60000.0));
  panel_cmd->add_option("--curve-secret-key", panel.run.curve_secret_key_file, "CURVE: as for run");
  panel_cmd->add_option("--curve-allow", panel.run.curve_allow, "CURVE: as for run");

  std::string keygen_out;
  CLI::App* keygen = app.add_subcommand("keygen", "write a CURVE key pair: PREFIX.key (secret, 0600) and PREFIX.pub");
  keygen->add_option("--out", keygen_out, "path prefix of the two files")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    // the command comes first: name it if it is none of ours
    if (argc > 1 && argv[1][0] != '-') {
      std::vector<std::string> names;
      for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) names.push_back(sub->get_name());
      if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
        std::string known;
        for (size_t i = 0; i < names.size(); ++i)
          known += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
        std::cerr << "ercs-master: unknown command '" << argv[1] << "' (expected " << known << ")\n";
        return 2;
      }
    }
    std::cerr << "ercs-master: " << e.what() << "\n";
    return 2;
  }
  if (keygen->parsed()) return Keygen(keygen_out);
  if (check->parsed()) return Check(check_sweep, check_db);
  if (panel_cmd->parsed()) {
    panel.run.broker.heartbeat_interval_s = panel_heartbeat_ms / 1000.0;
    panel.run.bind_given = panel_bind->count() > 0;
    std::signal(SIGINT, OnSignal);
    std::signal(SIGTERM, OnSignal);
    std::signal(SIGPIPE, SIG_IGN);
    ercs::StatusOr<ercs::RunEnd> end = ercs::RunPanel(panel, g_stop, std::cout);
    if (!end.ok()) return ReportFailure(end.status());
    return *end == ercs::RunEnd::kInterrupted ? 130 : 0;
  }
  return Run(run);
}
