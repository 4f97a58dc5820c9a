// ercs-query serve (db/serve.h).
#include "db/serve.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/os/file.h"
#include "common/sweep_config.h"
#include "common/task.h"
#include "db/report_gaits.h"
// last: it includes <resolv.h>, whose `_res` macro breaks Eigen's headers
// (included above through common/)
#include <httplib.h>

namespace ercs {
namespace {

using nlohmann::json;

// Ours: the largest request body accepted (the dashboard takes none).
constexpr size_t kMaxRequestBytes = 1024;
// Ours: evaluation-rate buckets shown (10 s each: the last 30 min).
constexpr int kTimelineBuckets = 180;

struct Progress {
  int experiments = 0, done = 0, generations = 0;
  double mean_generation = 0;
};

StatusOr<Progress> ProgressOf(Ledger& ledger, const SweepRecord& sweep) {
  auto experiments = ledger.Experiments(sweep.id);
  if (!experiments.ok()) return experiments.status();
  Progress p;
  p.experiments = static_cast<int>(experiments->size());
  double sum = 0;
  for (const ExperimentRecord& e : *experiments) {
    p.done += e.finished ? 1 : 0;
    sum += std::max(0, e.generation + (e.finished ? 1 : 0));
  }
  p.mean_generation = p.experiments > 0 ? sum / p.experiments : 0;
  auto config = ParseStoredSweepConfig(sweep.config_text, sweep.name + " (stored)");
  p.generations = config.ok() ? config->ga.generations : 0;
  return p;
}

json ProgressJson(const SweepRecord& sweep, const Progress& p, const LedgerStats& st) {
  return {{"name", sweep.name},
          {"finished", sweep.finished},
          {"created_at", sweep.created_at},
          {"experiments", p.experiments},
          {"experiments_done", p.done},
          {"generation", p.mean_generation},
          {"generations", p.generations},
          {"evaluations", st.evaluations},
          {"individuals", st.individuals}};
}

StatusOr<SweepRecord> FindByName(Ledger& ledger, const std::string& name) {
  auto found = ledger.FindSweep(name);
  if (!found.ok()) return found.status();
  if (!found->has_value()) return Status::NotFound("no sweep named '" + name + "' in this ledger");
  return **found;
}

}  // namespace

StatusOr<std::string> DashboardSweepsJson(Ledger& ledger) {
  auto sweeps = ledger.Sweeps();
  if (!sweeps.ok()) return sweeps.status();
  json out = json::array();
  for (const SweepRecord& s : *sweeps) {
    auto p = ProgressOf(ledger, s);
    if (!p.ok()) return p.status();
    auto st = ledger.Stats(s.id);
    if (!st.ok()) return st.status();
    out.push_back(ProgressJson(s, *p, *st));
  }
  return out.dump();
}

json WorkerJson(const WorkerRecord& w) {
  return {{"worker", w.worker},       {"own", w.own},         {"state", w.state},
          {"quarantined", w.quarantined}, {"threads", w.threads}, {"leases", w.leases},
          {"results", w.results},     {"joined_at", w.joined_at}, {"seen_at", w.seen_at},
          {"left_at", w.left_at ? json(*w.left_at) : json(nullptr)}};
}

StatusOr<std::string> DashboardSweepJson(Ledger& ledger, const std::string& name) {
  auto sweep = FindByName(ledger, name);
  if (!sweep.ok()) return sweep.status();
  auto p = ProgressOf(ledger, *sweep);
  if (!p.ok()) return p.status();
  auto st = ledger.Stats(sweep->id);
  if (!st.ok()) return st.status();
  json doc = ProgressJson(*sweep, *p, *st);
  doc["stats"] = {{"evaluations", st->evaluations},       {"results_reused", st->results_reused},
                  {"requeued", st->requeues},             {"quarantined_jobs", st->quarantined},
                  {"pending", st->pending},               {"verified", st->verified},
                  {"mismatches", st->verification_mismatches}, {"unverified", st->unverified},
                  {"results_corrected", st->results_corrected}, {"workers_quarantined", st->workers_quarantined},
                  {"workers_barred", st->workers_barred}, {"workers_drained", st->workers_drained},
                  {"workers_refused", st->workers_refused}, {"rebreeds", st->rebreeds},
                  {"workers_connected", st->workers_connected}, {"workers_seen", st->workers_seen}};

  auto experiments = ledger.Experiments(sweep->id);
  if (!experiments.ok()) return experiments.status();
  auto bests = ledger.GenerationBests(sweep->id);
  if (!bests.ok()) return bests.status();
  // best so far per experiment, and each experiment's best overall
  std::map<int, json> curves;
  std::map<int, double> best_of;
  for (const GenerationStatsRecord& g : *bests) {
    if (!g.best) continue;
    auto [it, fresh] = best_of.try_emplace(g.experiment, *g.best);
    if (!fresh) it->second = std::max(it->second, *g.best);
    curves[g.experiment].push_back({g.generation, it->second});
  }
  json exps = json::array();
  for (const ExperimentRecord& e : *experiments) {
    json x = {{"index", e.index},       {"morphology", e.morphology}, {"task", std::string(TaskName(static_cast<Task>(e.task)))},
              {"replicate", e.replicate}, {"generation", e.generation}, {"finished", e.finished},
              {"optimizer", e.optimizer}, {"curve", curves.count(e.index) ? curves[e.index] : json::array()}};
    if (best_of.count(e.index)) x["best"] = best_of[e.index];
    exps.push_back(std::move(x));
  }
  doc["experiments_detail"] = std::move(exps);

  // morphology x task: the mean over replicates of each experiment's best,
  // normalised per task over the morphologies
  std::vector<std::string> morphologies;
  std::vector<int> tasks;
  std::map<std::pair<std::string, int>, std::pair<double, int>> sums;
  std::map<std::pair<std::string, int>, int> champion;  // the replicate with the highest best: its gait
  for (const ExperimentRecord& e : *experiments) {
    if (std::find(morphologies.begin(), morphologies.end(), e.morphology) == morphologies.end())
      morphologies.push_back(e.morphology);
    if (std::find(tasks.begin(), tasks.end(), e.task) == tasks.end()) tasks.push_back(e.task);
    if (!best_of.count(e.index)) continue;
    auto& [sum, n] = sums[{e.morphology, e.task}];
    sum += best_of[e.index];
    ++n;
    auto [c, fresh] = champion.try_emplace({e.morphology, e.task}, e.index);
    if (!fresh && best_of[e.index] > best_of[c->second]) c->second = e.index;
  }
  std::sort(tasks.begin(), tasks.end());
  json cells = json::array();
  for (int t : tasks) {
    double lo = INFINITY, hi = -INFINITY;
    for (const std::string& m : morphologies) {
      if (auto it = sums.find({m, t}); it != sums.end()) {
        const double mean = it->second.first / it->second.second;
        lo = std::min(lo, mean);
        hi = std::max(hi, mean);
      }
    }
    for (const std::string& m : morphologies) {
      auto it = sums.find({m, t});
      if (it == sums.end()) continue;
      const double mean = it->second.first / it->second.second;
      cells.push_back({{"morphology", m},
                       {"task", std::string(TaskName(static_cast<Task>(t)))},
                       {"score", mean},
                       {"replicates", it->second.second},
                       {"champion", champion[{m, t}]},
                       {"normalised", hi > lo ? (mean - lo) / (hi - lo) : 1.0}});
    }
  }
  json task_names = json::array();
  for (int t : tasks) task_names.push_back(std::string(TaskName(static_cast<Task>(t))));
  doc["heatmap"] = {{"morphologies", morphologies}, {"tasks", task_names}, {"cells", cells}};

  auto timeline = ledger.EvaluationTimeline(sweep->id, kTimelineBuckets);
  if (!timeline.ok()) return timeline.status();
  json rate = json::array();
  for (const auto& [t, n] : *timeline) rate.push_back({t, n});
  doc["timeline"] = std::move(rate);
  // the worker connections the master recorded (schema 8)
  auto workers = ledger.Workers(sweep->id);
  if (!workers.ok()) return workers.status();
  json ws = json::array();
  for (const WorkerRecord& w : *workers) ws.push_back(WorkerJson(w));
  doc["workers"] = std::move(ws);
  return doc.dump();
}

Status Serve(const ServeOptions& options, const std::atomic<bool>& stop, std::ostream& out, std::ostream& err) {
  auto opened = Ledger::Open(options.db, OpenMode::kReadOnly);
  if (!opened.ok()) return opened.status();
  std::unique_ptr<Ledger> ledger = std::move(opened).value();
  std::mutex mu;  // the ledger's connection is one; requests take turns
  // documents by path, rebuilt only when another connection has committed
  std::map<std::string, std::pair<int64_t, std::string>> cache;

  auto document = [&](const std::string& key, auto build) -> StatusOr<std::string> {
    std::lock_guard<std::mutex> lock(mu);
    auto version = ledger->DataVersion();
    if (!version.ok()) return version.status();
    if (auto it = cache.find(key); it != cache.end() && it->second.first == *version) return it->second.second;
    StatusOr<std::string> built = build();
    if (built.ok()) cache[key] = {*version, *built};
    return built;
  };
  auto reply = [](httplib::Response& res, const StatusOr<std::string>& body, const char* type) {
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    if (body.ok()) {
      res.set_content(*body, type);
      return;
    }
    res.status = body.status().IsNotFound() ? 404 : 500;
    res.set_content(json{{"error", body.status().message()}}.dump(), "application/json");
  };

  httplib::Server server;
  server.set_payload_max_length(kMaxRequestBytes);
  server.set_read_timeout(5, 0);
  server.set_write_timeout(5, 0);
  // read-only: every method but GET (and HEAD) is refused before routing
  server.set_pre_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    if (req.method == "GET" || req.method == "HEAD") return httplib::Server::HandlerResponse::Unhandled;
    res.status = 405;
    res.set_header("Allow", "GET, HEAD");
    res.set_content("read-only: only GET\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
  server.Get("/", [&](const httplib::Request&, httplib::Response& res) {
    res.set_header("Content-Security-Policy",
                   "default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; connect-src 'self'; "
                   "img-src data:");
    reply(res, DashboardPage(), "text/html; charset=utf-8");
  });
  server.Get("/api/sweeps", [&](const httplib::Request&, httplib::Response& res) {
    reply(res, document("sweeps", [&] { return DashboardSweepsJson(*ledger); }), "application/json");
  });
  server.Get("/api/sweep", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.get_param_value("name");
    if (name.empty()) {
      reply(res, Status::NotFound("/api/sweep needs ?name=SWEEP"), "application/json");
      return;
    }
    reply(res, document("sweep:" + name, [&] { return DashboardSweepJson(*ledger, name); }), "application/json");
  });
  // an experiment's best gait in the viewer: replayed on first request by
  // the ercs-worker beside this binary (bit for bit against the ledger, as
  // `ercs-worker replay` checks), kept for the life of the server
  std::string scratch = (std::filesystem::temp_directory_path() / "ercs-serve-XXXXXX").string();
  if (mkdtemp(scratch.data()) == nullptr) return Status::IOError("cannot create a scratch folder for gaits");
  std::mutex gait_mu;  // one replay at a time
  std::map<std::string, std::string> gait_pages;  // key -> page path
  int gait_dirs = 0;
  server.Get("/gait", [&](const httplib::Request& req, httplib::Response& res) {
    const std::string name = req.get_param_value("name");
    const std::string which = req.get_param_value("experiment");
    char* end = nullptr;
    const long experiment = std::strtol(which.c_str(), &end, 10);
    if (name.empty() || which.empty() || end == nullptr || *end != '\0' || experiment < 0) {
      reply(res, Status::NotFound("/gait needs ?name=SWEEP&experiment=N"), "application/json");
      return;
    }
    std::optional<BestRecord> best;
    {
      std::lock_guard<std::mutex> lock(mu);
      auto sweep = FindByName(*ledger, name);
      if (!sweep.ok()) return reply(res, sweep.status(), "application/json");
      auto bests = ledger->BestPerExperiment(sweep->id);
      if (!bests.ok()) return reply(res, bests.status(), "application/json");
      for (const BestRecord& b : *bests) {
        if (b.experiment == experiment) best = b;
      }
    }
    if (!best) {
      return reply(res, Status::NotFound("sweep '" + name + "' has no evaluated experiment " + which),
                   "application/json");
    }
    std::lock_guard<std::mutex> lock(gait_mu);
    const std::string key =
        name + "/" + which + "/" + std::to_string(best->generation) + "/" + std::to_string(best->index);
    auto cached = gait_pages.find(key);
    if (cached == gait_pages.end()) {
      const std::string dir = scratch + "/g" + std::to_string(gait_dirs++);
      GaitOptions go;
      go.job_file = [&](const GaitRequest& r) {
        std::lock_guard<std::mutex> ledger_lock(mu);  // after gait_mu, as everywhere
        return ReplayJobText(*ledger, options.db, ReplayQueryOf(name, r));
      };
      go.jobs = 1;
      GaitRun run = RenderGaits(dir, {GaitRequest{static_cast<int>(experiment), best->generation, best->index,
                                                  name + " experiment " + which, std::nullopt}},
                                go);
      if (!run.note.empty() || run.gaits.empty() || run.gaits[0].page.empty()) {
        const std::string why = !run.note.empty() ? run.note : run.gaits.empty() ? "no replay" : run.gaits[0].message;
        return reply(res, Status::Internal("the replay failed: " + why), "application/json");
      }
      cached = gait_pages.emplace(key, dir + "/" + run.gaits[0].page).first;
    }
    reply(res, ReadFile(cached->second), "text/html; charset=utf-8");
  });
  // the viewer's script that the gait pages load (relative "viewer.js"),
  // as the replays wrote it beside their pages
  server.Get("/viewer.js", [&](const httplib::Request&, httplib::Response& res) {
    std::string path;
    {
      std::lock_guard<std::mutex> lock(gait_mu);
      if (!gait_pages.empty()) {
        path = (std::filesystem::path(gait_pages.begin()->second).parent_path() / "viewer.js").string();
      }
    }
    if (path.empty()) return reply(res, Status::NotFound("no gait was replayed yet"), "application/json");
    reply(res, ReadFile(path), "text/javascript");
  });
  // nothing else exists (no files are served): 404 for every other path

  int port = options.port;
  if (port == 0) {
    port = server.bind_to_any_port(options.host);
    if (port < 0) return Status::InvalidArgument("cannot bind " + options.host + ": no free port");
  } else if (!server.bind_to_port(options.host, port)) {
    return Status::InvalidArgument("cannot bind " + options.host + ":" + std::to_string(port) +
                                   " (in use, or not an address of this host)");
  }
  if (options.host != "127.0.0.1" && options.host != "localhost" && options.host != "::1") {
    err << "ercs-query serve: listening on " << options.host
        << ", reachable from other hosts: anyone who can reach it reads this ledger (no authentication)\n";
  }
  out << "dashboard of " << options.db << " at http://" << (options.host == "0.0.0.0" ? "127.0.0.1" : options.host)
      << ":" << port << "/ (read-only; Ctrl-C stops)" << std::endl;
  std::thread listener([&] { server.listen_after_bind(); });
  while (!stop.load()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  server.stop();
  listener.join();
  std::error_code ec;
  std::filesystem::remove_all(scratch, ec);
  return OkStatus();
}

}  // namespace ercs
