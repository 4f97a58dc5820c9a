// `ercs-master panel`: the held-out panel of a finished sweep (issue 15).
#include <filesystem>

#include <spdlog/spdlog.h>

#include "common/os/file.h"
#include "db/ledger.h"
#include "master/master_access.h"
#include "master/panel_board.h"
#include "master/sweep_runner.h"

namespace ercs {

StatusOr<RunEnd> RunPanel(const PanelRunOptions& options, const std::atomic<bool>& stop, std::ostream& out) {
  if (options.tasks != "own" && options.tasks != "all") {
    return Status::InvalidArgument("--tasks '" + options.tasks + "' (expected own or all)");
  }
  if (options.scenarios < 1 || options.scenarios > 100000) {
    return Status::InvalidArgument("--scenarios " + std::to_string(options.scenarios) + " is outside [1, 100000]");
  }
  PanelOptions panel;
  panel.sweep = options.sweep;
  panel.scenarios = options.scenarios;
  panel.all_tasks = options.tasks == "all";
  panel.seed = options.seed;
  panel.perturbation_file = options.perturbation_file;
  if (!panel.perturbation_file.empty()) {
    StatusOr<std::string> text = ReadFile(panel.perturbation_file);
    if (!text.ok()) return text.status().WithContext("--perturbation");
    panel.perturbation_text = *text;
  }
  auto access = ResolveMasterAccess(options.run.broker.bind, options.run.curve_secret_key_file, options.run.curve_allow);
  if (!access.ok()) return access.status();
  // a panel measures an existing sweep: never create a database
  if (std::error_code ec; !std::filesystem::exists(options.run.db_path, ec)) {
    return Status::NotFound("database " + options.run.db_path + " does not exist: no sweep to measure");
  }
  auto ledger = Ledger::Open(options.run.db_path, OpenMode::kMaster);
  if (!ledger.ok()) return ledger.status();
  auto board = PanelBoard::Open(**ledger, panel);
  if (!board.ok()) return board.status();
  PanelBoard& b = **board;
  spdlog::info("panel {} of sweep '{}': {} held-out scenarios per champion and task ({} tasks), {} of {} jobs done",
               b.panel().id, b.sweep_name(), options.scenarios, options.tasks, b.resolved(), b.jobs());
  RunEnd end = RunEnd::kFinished;
  if (!b.Finished()) {
    if (Status s = RunBroker(options.run, *access, b, stop); !s.ok()) return s;
    if (!b.Finished()) {
      spdlog::warn("interrupted; run the same command again to resume");
      end = RunEnd::kInterrupted;
    }
  }
  if (b.Finished()) {
    if (Status s = b.MarkFinished(); !s.ok()) return Status::Internal(s.message());
    spdlog::info("panel {} finished: {} evaluations this run", b.panel().id, b.evaluations());
    out << "panel " << b.panel().id << " of sweep '" << b.sweep_name() << "': " << b.jobs()
        << " evaluations (ercs-query --db " << options.run.db_path << " robustness)\n";
  }
  return end;
}

}  // namespace ercs
