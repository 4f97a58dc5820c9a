// `ercs-master run`.
#include "master/sweep_runner.h"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <spdlog/spdlog.h>

#include "common/genes.h"
#include "db/ledger.h"
#include "master/launcher.h"
#include "master/local_worker_keys.h"
#include "master/master_access.h"
#include "master/sweep_board.h"

namespace ercs {
namespace {

StatusOr<std::string> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::FromCode(errno == ENOENT ? StatusCode::kNotFound : StatusCode::kIOError, "cannot read '" + path + "': " + std::strerror(errno));
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) return Status::IOError("error reading '" + path + "'");
  return s.str();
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
  out << "experiment  morphology    task      rep  best fitness          generation\n";
  for (const BestRecord& b : *best) {
    const ExperimentRecord& e = (*experiments)[b.experiment];
    out << std::left << std::setw(12) << b.experiment << std::setw(14) << e.morphology << std::setw(10)
        << TaskName(static_cast<Task>(e.task)) << std::setw(5) << e.replicate << std::setw(22)
        << std::setprecision(10) << b.fitness << b.generation << "\n";
  }
}

}  // namespace

int RunSweep(const RunOptions& options, const std::atomic<bool>& stop, std::ostream& out) {
  // Everything that can be refused is checked before the database is touched.
  auto text = ReadFile(options.sweep_path);
  if (!text.ok()) {
    spdlog::error("sweep file: {}", text.status().message());
    return 2;
  }
  auto sweep = ResolveSweep(*text, options.sweep_path, ReadFile);
  if (!sweep.ok()) {
    spdlog::error("{}", sweep.status().message());
    return 2;
  }
  // access rules: a bind reachable from other hosts needs CURVE
  auto access = ResolveMasterAccess(options.broker.bind, options.curve_secret_key_file, options.curve_allow);
  if (!access.ok()) {
    spdlog::error("{}", access.status().message());
    return 2;
  }
  std::vector<double> fault_genes;
  if (!options.fault.empty()) {
    auto g = ParseGeneList(options.fault_genes);
    if (!g.ok()) {
      spdlog::error("--fault-genes: {}", g.status().message());
      return 2;
    }
    fault_genes = *g;
  }
  auto ledger = Ledger::Open(options.db_path, OpenMode::kMaster);
  if (!ledger.ok()) {
    spdlog::error("{}", ledger.status().message());
    return 2;
  }
  auto board = SweepBoard::Open(**ledger, *sweep);
  if (!board.ok()) {
    spdlog::error("{}", board.status().message());
    return 2;
  }
  if (!options.fault.empty()) (*board)->SetFaultForTesting(options.fault, fault_genes);
  const SweepProgress start = (*board)->Progress();
  spdlog::info("sweep '{}': {} experiments, {} ({} of {} jobs done)", sweep->config.name, start.experiments,
               (*board)->resumed() ? "resuming" : "new", start.jobs_done, start.jobs_total);

  int status = 0;
  if (!(*board)->Finished()) {
    SteadyClock clock;
    BrokerOptions broker_options = options.broker;
    std::unique_ptr<LocalWorkerKeys> local_keys;
    if (access->curve) {
      broker_options.curve_secret_key = access->secret_key;
      broker_options.curve_allowed_keys = access->allowed_keys;
      if (options.local_workers > 0) {
        // the local pool gets a key pair of its own, valid for this run only
        auto keys = LocalWorkerKeys::Create(access->public_key);
        if (!keys.ok()) {
          spdlog::error("local workers: {}", keys.status().message());
          return 2;
        }
        local_keys = std::move(keys).value();
        broker_options.curve_allowed_keys.push_back(local_keys->public_key());
      }
    }
    Broker broker(broker_options, **board, clock);
    if (Status s = broker.Bind(); !s.ok()) {
      spdlog::error("{}", s.message());
      return 2;
    }
    spdlog::info("master listening on {}", broker.endpoint());
    std::unique_ptr<LocalWorkerPool> pool;
    if (options.local_workers > 0) {
      LocalWorkerPoolOptions po;
      po.count = options.local_workers;
      po.endpoint = ConnectEndpoint(broker.endpoint());
      po.worker_binary = options.worker_binary;
      // the liveness settings must be the same on both sides (PROTOCOL.md)
      po.extra_args = {"--capacity", std::to_string(options.worker_capacity),
                       "--prefetch", std::to_string(options.worker_prefetch),
                       "--heartbeat-ms", std::to_string(std::lround(options.broker.heartbeat_interval_s * 1000)),
                       "--liveness", std::to_string(options.broker.liveness)};
      if (local_keys) {
        for (std::string& arg : local_keys->WorkerArgs()) po.extra_args.push_back(std::move(arg));
      }
      auto started = LocalWorkerPool::Start(po, clock);
      if (!started.ok()) {
        spdlog::error("local workers: {}", started.status().message());
        return 2;
      }
      pool = std::move(started).value();
    }
    Status run = broker.Run(stop, [&] {
      if (pool) pool->Poll();
    });
    if (pool) pool->Stop();
    if (!run.ok()) {
      spdlog::error("master stopped: {}", run.message());
      spdlog::error("the database is intact; fix the cause and run again to resume");
      return 1;
    }
    if (!(*board)->Finished()) {
      spdlog::warn("interrupted; run the same command again to resume");
      status = 130;
    }
  }
  if ((*board)->Finished()) {
    const SweepProgress p = (*board)->Progress();
    spdlog::info("sweep '{}' finished: {} evaluations this run", sweep->config.name, p.evaluations);
    PrintBest(**ledger, (*board)->sweep_id(), out);
  }
  return status;
}

}  // namespace ercs
