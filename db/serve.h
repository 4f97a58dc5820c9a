// ercs-query serve: a read-only live dashboard over a ledger, in the
// browser (docs/usage.md, "The dashboard"). The pages and their data come
// from the ledger alone, so the dashboard works while a sweep runs and
// against a copy on another host; it never writes.
//
// The JSON documents are built by pure functions over a Ledger (tested
// without sockets); Serve adds the HTTP edge: GET only, fixed routes (no
// files are served, so no path can reach the disk), small requests.
#pragma once

#include <nlohmann/json.hpp>

#include <atomic>
#include <ostream>
#include <string>
#include <string_view>

#include "common/status.h"
#include "db/ledger.h"

namespace ercs {

// Every sweep in the ledger with its progress: [{name, finished,
// experiments, experiments_done, generation (mean over experiments),
// generations, evaluations, individuals}].
StatusOr<std::string> DashboardSweepsJson(Ledger& ledger);

// One sweep: progress as above, the counters of `ercs-query stats`, the
// best-so-far curve of every experiment ([generation, best so far]), the
// morphology x task map of best scores (mean over replicates of each
// experiment's best, and that normalised per task to [0, 1] over the
// morphologies: (x - min) / (max - min)), and evaluations per 10 s of wall
// clock. NotFound if the ledger has no such sweep.
StatusOr<std::string> DashboardSweepJson(Ledger& ledger, const std::string& name);

// One worker connection as the dashboard and `ercs-query workers --json`
// give it: {worker, own, state, quarantined, threads, leases, results,
// joined_at, seen_at, left_at (null while connected)}.
nlohmann::json WorkerJson(const WorkerRecord& w);

// The page: one self-contained HTML document (its script and style inline;
// nothing fetched but this server's /api/ documents, polled every second).
const std::string& DashboardPage();
// The page's script, bundled with uPlot from viewer/src/dashboard.js
// (viewer/viewer.cmake); empty in a build without npm.
std::string_view DashboardScript();

struct ServeOptions {
  std::string db;
  std::string host = "127.0.0.1";  // loopback unless told otherwise
  int port = 8765;                 // ours; 0: any free port
};

// Serves until `stop` is set (SIGINT/SIGTERM in ercs-query). Prints the URL
// on `out` once listening. InvalidArgument if the address cannot be bound.
Status Serve(const ServeOptions& options, const std::atomic<bool>& stop, std::ostream& out, std::ostream& err);

}  // namespace ercs
