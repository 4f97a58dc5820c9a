// `ercs-master run`.
#include "master/sweep_runner.h"

#include "master/body_search.h"

#include "master/sweep_extension.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <iomanip>
#include <sstream>

#include <spdlog/spdlog.h>

#include "common/genes.h"
#include "common/os/file.h"
#include "db/ledger.h"
#include "master/launcher.h"
#include "master/local_worker_keys.h"
#include "master/master_access.h"
#include "master/sweep_board.h"

namespace ercs {
namespace {

// As the workers name themselves in Hello (worker/serve.cc).
std::string HostName() {
  char buf[256] = {};
  if (gethostname(buf, sizeof(buf) - 1) != 0) return "unknown";
  return buf;
}

// Where local workers connect for a given bind endpoint.
std::string ConnectEndpoint(const std::string& bound) {
  std::string e = bound;
  for (const char* any : {"tcp://0.0.0.0:", "tcp://*:"}) {
    if (e.rfind(any, 0) == 0) e = "tcp://127.0.0.1:" + e.substr(std::strlen(any));
  }
  return e;
}

void PrintBest(Ledger& ledger, int64_t sweep_id, std::ostream& out) {
  auto experiments = ledger.Experiments(sweep_id);
  auto best = ledger.BestPerExperiment(sweep_id);
  if (!experiments.ok() || !best.ok()) return;
  size_t width = 14;  // the morphology column fits the longest name (bodies: "body-" + 12 hex digits)
  for (const ExperimentRecord& e : *experiments) width = std::max(width, e.morphology.size() + 2);
  out << "experiment  " << std::left << std::setw(static_cast<int>(width)) << "morphology"
      << "task      rep  best fitness          best found in\n";
  for (const BestRecord& b : *best) {
    const ExperimentRecord& e = (*experiments)[b.experiment];
    out << std::left << std::setw(12) << b.experiment << std::setw(static_cast<int>(width)) << e.morphology
        << std::setw(10)
        << TaskName(static_cast<Task>(e.task)) << std::setw(5) << e.replicate << std::setw(22)
        << std::setprecision(10) << b.fitness << b.generation << "\n";
  }
}

// The sweep file and the morphologies it names, resolved; nothing written.
StatusOr<ResolvedSweep> LoadSweep(const std::string& path) {
  auto text = ReadFile(path);
  if (!text.ok()) return text.status().WithContext("sweep file");
  return ResolveSweep(*text, path, ReadFile);
}

// --resume: the database must exist and hold this sweep. Checked read-only
// before the master opens it for writing, so a wrong path creates nothing.
Status CheckResumable(const std::string& db_path, const std::string& sweep_name) {
  const std::string hint = "; --resume continues an existing sweep only (check the --db path)";
  auto ledger = Ledger::Open(db_path, OpenMode::kReadOnly);
  if (!ledger.ok()) {
    if (ledger.status().IsNotFound()) return Status::NotFound("--resume: database " + db_path + " does not exist" + hint);
    return ledger.status().WithContext("--resume");
  }
  auto found = (*ledger)->FindSweep(sweep_name);
  if (!found.ok()) return found.status().WithContext("--resume");
  if (!found->has_value()) {
    return Status::NotFound("--resume: database " + db_path + " holds no sweep named '" + sweep_name + "'" + hint);
  }
  return OkStatus();
}

struct PoolArgs {
  const RunOptions& options;
  const std::string& endpoint;
  const LocalWorkerKeys* keys;
  const std::string& token;
};

// 128 random bits in hex, from the OS (std::random_device reads /dev/urandom).
std::string RandomToken() {
  std::random_device rd;
  std::string out;
  char buf[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(rd()));
    out += buf;
  }
  return out;
}

StatusOr<std::unique_ptr<LocalWorkerPool>> StartPool(const PoolArgs& a, Clock& clock) {
  LocalWorkerPoolOptions po;
  po.count = a.options.local_workers;
  po.endpoint = ConnectEndpoint(a.endpoint);
  po.worker_binary = a.options.worker_binary;
  // the liveness settings must be the same on both sides (PROTOCOL.md)
  po.extra_args = {"--capacity", std::to_string(a.options.worker_capacity),
                   "--prefetch", std::to_string(a.options.worker_prefetch),
                   "--heartbeat-ms", std::to_string(std::lround(a.options.broker.heartbeat_interval_s * 1000)),
                   "--liveness", std::to_string(a.options.broker.liveness)};
  if (a.keys) {
    for (std::string& arg : a.keys->WorkerArgs()) po.extra_args.push_back(std::move(arg));
  }
  // a test's --fault reaches only workers started to honour it
  if (!a.options.fault.empty()) po.extra_args.push_back("--enable-test-faults");
  po.env = {{"ERCS_WORKER_TOKEN", a.token}};
  auto started = LocalWorkerPool::Start(po, clock);
  if (!started.ok()) return started.status().WithContext("local workers");
  return started;
}

}  // namespace

Status RunBroker(const RunOptions& options, const MasterAccess& access, JobBoard& board,
                 const std::atomic<bool>& stop) {
  SteadyClock clock;
  BrokerOptions broker_options = options.broker;
  std::unique_ptr<LocalWorkerKeys> local_keys;
  if (access.curve) {
    broker_options.curve_secret_key = access.secret_key;
    broker_options.curve_allowed_keys = access.allowed_keys;
    if (options.local_workers > 0) {
      // the local pool gets a key pair of its own, valid for this run only
      auto keys = LocalWorkerKeys::Create(access.public_key);
      if (!keys.ok()) return keys.status().WithContext("local workers");
      local_keys = std::move(keys).value();
      broker_options.curve_allowed_keys.push_back(local_keys->public_key());
    }
  }
  // a hung local worker is killed and restarted (its leases are already back)
  std::unique_ptr<LocalWorkerPool> pool;
  const std::string this_host = HostName();
  broker_options.on_hung_worker = [&pool, this_host](const std::string& host, uint32_t pid) {
    if (pool && host == this_host && pid > 0) (void)pool->KillHung(static_cast<pid_t>(pid));
  };
  std::string token;
  if (options.local_workers > 0) {
    // the workers this master starts show a per-run token (never logged)
    token = RandomToken();
    broker_options.local_token = token;
    broker_options.require_local_token = !options.bind_given;
    // only its own workers connect: any free loopback port will do, so two
    // such masters on one machine never collide
    if (!options.bind_given) broker_options.bind = "tcp://127.0.0.1:*";
  }
  Broker broker(broker_options, board, clock);
  if (Status s = broker.Bind(); !s.ok()) return s;
  spdlog::info("master listening on {}", broker.endpoint());
  if (options.local_workers > 0) {
    auto started = StartPool({options, broker.endpoint(), local_keys.get(), token}, clock);
    if (!started.ok()) return started.status();
    pool = std::move(started).value();
  }
  Status run = broker.Run(stop, [&] {
    if (pool) pool->Poll();
  });
  if (pool) pool->Stop();
  // a failure on the way is never "refused" (exit 2): the master had started
  if (!run.ok() && !run.IsIOError()) run = Status::Internal(run.message());
  return run;
}

StatusOr<RunEnd> RunSweep(const RunOptions& options, const std::atomic<bool>& stop, std::ostream& out) {
  // Everything that can be refused is checked before the database is touched.
  auto sweep = LoadSweep(options.sweep_path);
  if (!sweep.ok()) return sweep.status();
  if (sweep->config.body_search.enabled) return RunBodySearch(options, *sweep, stop, out);
  return RunResolvedSweep(options, *sweep, stop, out);
}

StatusOr<RunEnd> RunResolvedSweep(const RunOptions& options, const ResolvedSweep& given,
                                  const std::atomic<bool>& stop, std::ostream& out) {
  // access rules: a bind reachable from other hosts needs CURVE
  auto access = ResolveMasterAccess(options.broker.bind, options.curve_secret_key_file, options.curve_allow);
  if (!access.ok()) return access.status();
  // an address in use or a bad endpoint is refused before the database is
  // created or touched (the master's own workers alone bind any free port)
  if (options.local_workers == 0 || options.bind_given) {
    if (Status s = ProbeBind(options.broker.bind); !s.ok()) return s;
  }
  std::vector<double> fault_genes;
  if (!options.fault.empty()) {
    auto g = ParseGeneList(options.fault_genes);
    if (!g.ok()) return g.status().WithContext("--fault-genes");
    fault_genes = *g;
  }
  if (given.config.limits.evaluation_seconds > options.broker.job_deadline_s) {
    // the lease then expires first: the same outcome, later and without the worker's own report
    spdlog::warn("[limits] evaluation_seconds = {} exceeds --job-deadline {} s: hung jobs will end at the deadline",
                 given.config.limits.evaluation_seconds, options.broker.job_deadline_s);
  }
  if (options.resume_only) {
    if (Status s = CheckResumable(options.db_path, given.config.name); !s.ok()) return s;
  }
  auto ledger = Ledger::Open(options.db_path, OpenMode::kMaster);
  if (!ledger.ok()) return ledger.status();
  // a file that does not say its defaults version continues a stored sweep under that sweep's
  auto stored = (*ledger)->FindSweep(given.config.name);
  if (!stored.ok()) return stored.status();
  std::optional<ResolvedSweep> rebased;
  if (stored->has_value()) {
    auto r = RebaseOnStored(given, **stored);
    if (!r.ok()) return r.status();
    rebased = std::move(r).value();
  }
  const ResolvedSweep& sweep = rebased ? *rebased : given;  // the file, or as it continues the stored sweep
  auto board = SweepBoard::Open(**ledger, sweep);
  if (!board.ok()) return board.status();
  if (!options.fault.empty()) (*board)->SetFaultForTesting(options.fault, fault_genes);
  (*board)->SetAllowMixedPhysics(options.allow_mixed_physics);
  (*board)->SetReuse(options.reuse);
  (*board)->ExpectOwnWorkers(options.local_workers > 0);
  const SweepProgress start = (*board)->Progress();
  spdlog::info("sweep '{}': {} experiments, {} ({} of {} jobs done)", sweep.config.name, start.experiments,
               (*board)->resumed() ? "resuming" : "new", start.jobs_done, start.jobs_total);

  RunEnd end = RunEnd::kFinished;
  if (!(*board)->Finished()) {
    RunOptions run = options;
    run.broker.require_spring_drive = sweep.config.simulation.drive == Drive::kSpring;
    Status ran = RunBroker(run, *access, **board, stop);
    for (const auto& [from, n] : (*board)->ReusedFrom()) {
      spdlog::info("reused {} results from sweep '{}' (same job keys and physics; --no-reuse evaluates them)", n,
                   from);
    }
    if (!ran.ok()) return ran;
    if (!(*board)->Finished()) {
      spdlog::warn("interrupted; run the same command again to resume");
      end = RunEnd::kInterrupted;
    }
  }
  if ((*board)->Finished()) {
    const SweepProgress p = (*board)->Progress();
    spdlog::info("sweep '{}' finished: {} evaluations this run", sweep.config.name, p.evaluations);
    PrintBest(**ledger, (*board)->sweep_id(), out);
    auto stats = (*ledger)->Stats((*board)->sweep_id());
    if (!stats.ok()) return stats.status();
    if (stats->quarantined > 0) {
      spdlog::error("sweep '{}' finished with {} quarantined job(s): they count as invalid, so these results are not "
                    "a fault-free run's (ercs-query stats; exit 3, --allow-quarantined for 0)",
                    sweep.config.name, stats->quarantined);
      end = RunEnd::kQuarantined;
    }
    const int64_t unchecked = stats->unverified + stats->unresolved;
    if (unchecked > 0 && stats->result_workers < 2) {
      spdlog::warn("sweep '{}': {} result(s) unverified: one worker ran this sweep, and verification needs a second "
                   "(docs/guarantees.md)", sweep.config.name, unchecked);
    } else if (unchecked > 0) {
      spdlog::error("sweep '{}' finished with {} result(s) the verification policy asked to check left unverified "
                    "and {} unresolved (two workers differed, no third settled it): their values stand on one "
                    "worker's word (ercs-query verifications; exit 4, --allow-unverified for 0)",
                    sweep.config.name, stats->unverified, stats->unresolved);
      if (end == RunEnd::kFinished) end = RunEnd::kUnverified;
    }
  }
  return end;
}

Status CheckSweep(const std::string& sweep_path, const std::string& db_path, std::ostream& out) {
  auto sweep = LoadSweep(sweep_path);
  if (!sweep.ok()) return sweep.status();
  const SweepConfig& c = sweep->config;
  if (c.body_search.enabled) {
    const BodySearchSettings& b = c.body_search;
    // generation 0 as run would breed it: a body past the rules is refused here too
    Rng rng0 = BodyGenerationRng(c.seed, 0);
    if (auto bodies = InitialBodies(b, GivenBodies(*sweep), rng0); !bodies.ok()) {
      return Status::InvalidArgument(sweep_path + ": " + bodies.status().message());
    }
  }
  const int experiments = static_cast<int>(ExpandExperiments(c).size());
  std::string optimizers;
  for (const OptimizerSpec& o : c.optimizers) {
    optimizers += (optimizers.empty() ? "" : ", ") + std::string(OptimizerName(o.kind));
  }
  out << sweep_path << ": sweep '" << c.name << "' is valid: " << c.morphologies.size() << " morphologies x "
      << c.tasks.size() << " tasks x " << c.replicates << " replicate(s)"
      << (c.optimizers.size() > 1 ? " x " + std::to_string(c.optimizers.size()) + " optimizers" : "") << " = "
      << experiments
      << " experiments; population " << c.ga.population << ", " << c.ga.generations << " generations ("
      << static_cast<int64_t>(experiments) * c.ga.population * c.ga.generations << " chromosomes bred at most)\n"
      << "  optimizer" << (c.optimizers.size() > 1 ? "s " : " ") << optimizers << "\n"
      << "  defaults version " << c.defaults
      << (c.defaults_written ? " (written in the file)\n"
                             : " (the newest; a stored sweep this file continues keeps its own)\n");
  if (c.robustness.scenarios > 0) {
    // every (individual, scenario) is a job, and an elite is evaluated again each generation
    out << "  robustness: each individual on " << c.robustness.scenarios << " scenarios, aggregate "
        << AggregateName(c.robustness.aggregate) << " (up to "
        << static_cast<int64_t>(experiments) * c.ga.population * c.ga.generations * c.robustness.scenarios
        << " scenario jobs)\n";
  }
  for (size_t i = 0; i < c.morphologies.size(); ++i) {
    out << "  " << c.morphologies[i] << ": " << sweep->gene_counts[i] << " genes\n";
  }
  if (c.body_search.enabled) {
    const BodySearchSettings& b = c.body_search;
    out << "  body search: " << b.population << " bodies x " << b.generations
        << " outer generations, each a sweep '" << c.name << ".g<k>' of the experiments above with its bodies "
        << "for morphologies (generation 0 from " << (b.origin == BodyOrigin::kRandom ? "random bodies" : "these")
        << "); the database check below is of the file itself\n";
  }
  if (db_path.empty()) return OkStatus();
  auto ledger = Ledger::Open(db_path, OpenMode::kReadOnly);
  if (!ledger.ok()) {
    if (!ledger.status().IsNotFound()) return ledger.status();
    out << db_path << ": does not exist; `run` would create it and start the sweep\n";
    return OkStatus();
  }
  if (Status s = (*ledger)->CheckIntegrity(); !s.ok()) return s;  // what run would refuse
  auto found = (*ledger)->FindSweep(c.name);
  if (!found.ok()) return found.status();
  // what other sweeps could lend (the exact count needs the run's breeding)
  auto keyed = (*ledger)->KeyedResults(found->has_value() ? (**found).id : 0);
  if (!keyed.ok()) return keyed.status();
  for (const auto& [name, n] : *keyed) {
    out << db_path << ": sweep '" << name << "' holds " << n
        << " keyed results; jobs of this sweep identical to its, under the same physics, take them instead of "
           "being evaluated (run --no-reuse evaluates them)\n";
  }
  if (!found->has_value()) {
    out << db_path << ": holds no sweep '" << c.name << "'; `run` would start it (`run --resume` would refuse)\n";
  } else if (auto as_stored = RebaseOnStored(*sweep, **found); !as_stored.ok()) {
    return as_stored.status();
  } else if ((**found).config_hash != as_stored->settings_hash) {
    auto plan = PlanStoredExtension(**ledger, **found, *as_stored);
    if (!plan.ok()) return Status::InvalidArgument(db_path + ": " + plan.status().message() + "; `run` would refuse it");
    out << db_path << ": holds sweep '" << c.name << "', which this file grows (" << plan->summary << ": "
        << plan->added.size() << " experiments added); `run` would extend it\n";
  } else {
    out << db_path << ": holds sweep '" << c.name << "' with the same settings; `run` would resume it\n";
  }
  return OkStatus();
}

}  // namespace ercs
