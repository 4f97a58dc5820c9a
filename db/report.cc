// WriteReport: the order in which the report's parts run (db/report_internal.h).
#include "db/report.h"

#include <system_error>

#include "db/report_internal.h"

namespace ercs {
namespace {

namespace fs = std::filesystem;

struct RenderedGaits {
  std::map<int, const Gait*> best, worst;  // by experiment: its best, its worst held-out scenario
};

// Replays every experiment's best and, with a panel, each champion's worst
// held-out scenario into out/gaits (or says why not).
RenderedGaits RenderReportGaits(Ledger& ledger, const report::Model& m, const ReportOptions& options,
                                ReportSummary& summary) {
  RenderedGaits gait_of;
  if (!options.gaits) {
    summary.gait_note = "gaits were not rendered (--no-gaits)";
    return gait_of;
  }
  std::vector<GaitRequest> requests;
  for (const ExperimentRecord& e : m.experiments) {
    auto b = m.best.find(e.index);
    if (b == m.best.end()) continue;
    requests.push_back(
        {e.index, b->second.generation, b->second.index, e.morphology + ", " + report::TaskLabel(e.task), std::nullopt});
  }
  for (GaitRequest& r : report::WorstScenarioGaitRequests(m)) requests.push_back(std::move(r));
  GaitOptions go;
  go.worker_binary = options.worker_binary;
  go.job_file = [&](const GaitRequest& r) {
    return ReplayJobText(ledger, options.db_path, ReplayQueryOf(m.sweep.name, r));
  };
  go.jobs = options.jobs;
  go.progress = options.progress;
  GaitRun run = RenderGaits(options.out_dir, requests, go);
  summary.gaits = std::move(run.gaits);
  summary.gait_note = run.note;
  summary.gaits_not_reproduced = run.not_reproduced;
  summary.gaits_failed = run.failed;
  for (const Gait& g : summary.gaits) (g.panel ? gait_of.worst : gait_of.best)[g.experiment] = &g;
  return gait_of;
}

}  // namespace

StatusOr<ReportSummary> WriteReport(Ledger& ledger, const SweepRecord& sweep, const ReportOptions& options) {
  if (options.out_dir.empty()) return Status::InvalidArgument("cannot write report: no output directory given");
  const fs::path out = options.out_dir;
  const fs::path plot_dir = out / report::kPlotDir;
  std::error_code ec;
  fs::create_directories(plot_dir, ec);
  if (ec || !fs::is_directory(plot_dir)) {
    return Status::IOError("cannot write report: cannot create directory " + plot_dir.string() + ": " +
                           (ec ? ec.message() : "not a directory"));
  }

  StatusOr<report::Model> model = report::LoadModel(ledger, sweep, options.optimizer);
  if (!model.ok()) return model.status();
  const report::Model& m = *model;

  ReportSummary summary;
  summary.unfinished = m.Unfinished();
  // the gaits first: the experiments table links them
  const RenderedGaits gait_of = RenderReportGaits(ledger, m, options, summary);
  // the files name the ledger by its file name: no local path in what is published
  const std::string db_name = fs::path(options.db_path).filename().string();
  const report::Analysis a = report::Analyse(m, db_name, gait_of.best, gait_of.worst);
  if (Status s = report::WriteTables(out, a, summary.tables); !s.ok()) return s;

  const std::vector<report::Plot> plots = report::BuildPlots(m, a);
  StatusOr<std::set<std::string>> drawn = report::DrawPlots(plot_dir, plots, options.gnuplot, summary);
  if (!drawn.ok()) return drawn.status();

  const std::string page = report::BuildPage(m, a, plots, *drawn, summary, db_name);
  if (Status s = report::WriteFile(out / "index.html", page); !s.ok()) return s;
  return summary;
}

}  // namespace ercs
