// The report's Chapter 4 from a ledger: `ercs-query --db FILE report --out DIR`.
//
// Writes DIR/index.html (one page, viewable offline: no external URLs, plots
// as SVG files in DIR/plots) and every table as a CSV in DIR:
//
//   scores.csv               best fitness per (morphology, task), mean over
//                            replicates, and normalised (eq. 4.1): Tables A.1-A.3
//   score_matrix.csv         the same, one row per morphology, one column per task
//   normalised_matrix.csv
//   type_means.csv           mean score and normalised score per (type, task)
//   variance.csv             sample variance of each morphology's normalised
//                            scores across tasks (Table 4.1)
//   type_variance.csv        mean variance per type, specialist / generalist
//   features.csv             parts, spines, length (Tables B.1-B.3)
//   feature_correlations.csv Pearson and Spearman r with two-sided p (§4.4)
//   simplex.csv              projections of every task triple (§4.5)
//   confidence_intervals.csv 95% t intervals per (morphology, task) (replicates > 1)
//   type_tests.csv           one-way ANOVA and Kruskal-Wallis across types per task
//                            (instances as units), effect sizes, Holm p
//   generations.csv          best and mean fitness per generation (v_generation_stats)
//   experiments.csv          state, best fitness, replay command, gait files and
//                            replay check per experiment
//   replicate_stats.csv      per budget and (morphology, task): mean over replicates,
//                            95% bootstrap interval, interquartile mean, spread,
//                            95% t interval
//   type_comparisons.csv     per budget and task: best type against the runner-up
//                            (instances as units, Welch, Hedges' g, Holm)
//   instance_comparisons.csv the same for instances (replicates as units; >= 3)
//   verdicts.csv             per budget: holds / fails / undecided for each
//                            of the report's claims, with the deciding numbers
//   convergence.csv          best so far against evaluations per type and task
//   budgets.csv              generations, chromosomes bred, evaluations run
//                            per experiment
//
// with a held-out panel (ercs-master panel; db/robustness.h), also
//
//   robustness.csv           per (experiment, task scored): nominal, held-out mean,
//                            IQM, worst, CVaR10, 95% interval, worst scenario and
//                            the command replaying it (= ercs-query robustness)
//   transfer_matrix.csv      per (type, task trained on, task scored): mean over
//                            the type's champions
//   robustness_types.csv     per (type, task): held-out mean / nominal and
//                            CVaR10 / nominal over instances, 95% bootstrap interval
//
// with several optimizers (an `optimizers` axis; docs/optimizers.md), also
//
//   optimizer_curves.csv     per (morphology, task, optimizer) and distinct
//                            evaluations: mean best so far over replicates, 95% t interval
//   optimizer_summary.csv    per (morphology, task, optimizer): budget, evaluations,
//                            final best, evaluations to reach the GA's final best
//
// and, unless `gaits` is off, every experiment's best gait in DIR/gaits
// (db/report_gaits.h): a glTF and a viewer page each, linked from the page;
// with a panel, each champion's worst held-out scenario likewise.
// The replays run as `ercs-worker replay` child processes; one that does not
// reproduce the stored fitness is shown in red at the top of the page.
//
// Plots are drawn by gnuplot, run as a subprocess on scripts and data files
// written into DIR/plots; without gnuplot the tables and page are still
// written and the page says the plots were skipped. Reads the ledger only, so
// it can run while a master is writing: an unfinished sweep is reported from
// what is committed so far, and the page says so. Not thread-safe (one Ledger).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "common/status.h"
#include "db/ledger.h"
#include "db/report_gaits.h"

namespace ercs {

struct ReportOptions {
  std::string out_dir;              // created if missing (with parents)
  // The ledger, as the replays are given it. The page and the replay
  // commands in it and in experiments.csv show its file name only, so that
  // no generated file names a local path (the commands run beside the ledger).
  std::string db_path;
  std::string gnuplot = "gnuplot";  // executable, looked up in PATH; empty: no plots
  bool gaits = true;                // replay every experiment's best into gaits/
  std::string worker_binary;        // ercs-worker for the gaits; empty: the one beside this executable
  int jobs = 0;                     // replays at a time; <= 0: one per usable CPU
  std::ostream* progress = nullptr;  // gait progress lines; null: quiet
  // The study sections cover the experiments of this optimizer only; empty:
  // `ga` if the sweep runs it, else the first of its `optimizers`. The
  // Optimizers compared section covers every optimizer regardless.
  std::string optimizer;
};

struct ReportSummary {
  std::vector<std::string> tables;  // CSV files written, relative to out_dir
  std::vector<std::string> plots;   // SVG files written, relative to out_dir
  std::string plot_note;            // why plots were skipped or failed; empty if none
  bool unfinished = false;          // the sweep has experiments still to finish
  std::vector<Gait> gaits;          // one per experiment with a result, when gaits were rendered
  std::string gait_note;            // why gaits were not rendered; empty if they were
  int gaits_not_reproduced = 0;     // DETERMINISM FAILUREs among `gaits`
  int gaits_failed = 0;             // replays that wrote nothing
};

// Errors: the output directory cannot be created or written ("cannot write
// report: ..."), or the ledger cannot be read. A failing gnuplot is not an
// error: it ends up in `plot_note` and on the page; neither is a missing
// ercs-worker (`gait_note`) nor a failed or unfaithful replay (in `gaits`,
// counted, and on the page).
StatusOr<ReportSummary> WriteReport(Ledger& ledger, const SweepRecord& sweep, const ReportOptions& options);

}  // namespace ercs
