// Internals of the report (db/report.h), shared by its parts and by nothing
// else:
//
//   report_data.cc    the sweep as read from the ledger (Model) and its
//                     analyses, each a Table (Analysis)
//   report_findings.cc replicates: intervals, comparisons with instances as
//                     units, verdicts on the report's claims, at several
//                     generation budgets (ReplicateAnalysis)
//   report_tables.cc  table cells, their CSV and page text; the CSV files
//   report_plots.cc   gnuplot scripts and data, and running gnuplot
//   report_page.cc    index.html
//   report_robustness.cc the held-out panel: its tables, heat maps, scatter
//                     plot, worst-scenario gaits and the page's section
//   report_optimizers.cc the optimizers of a sweep compared (issue 17): their
//                     best-so-far curves, tables, plots and the page's section
//   report.cc         WriteReport: the order in which they run
//
// Everything here is a plain value computed from the ledger once; nothing is
// shared between threads.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "common/status.h"
#include "db/ledger.h"
#include "db/report.h"
#include "db/report_gaits.h"
#include "db/robustness.h"

namespace ercs::report {

inline constexpr double kConfidenceLevel = 0.95;
inline constexpr double kSignificance = 0.05;
inline constexpr const char* kPlotDir = "plots";
inline constexpr size_t kParallelPlots = 2;  // gnuplot processes at a time

// --- text (report_tables.cc) ---

// printf of `v` with `format`; "" for NaN, "inf" / "-inf".
std::string Format(const char* format, double v);
// CSV: enough digits for analysis; the page: short.
std::string CsvNumber(double v);
std::string PageNumber(double v);
// "level", or "task 7" for a task this build does not know.
std::string TaskLabel(int task);
// HTML-escaped text.
std::string Html(const std::string& s);
// `s` quoted for the shell when it needs to be.
std::string ShellWord(const std::string& s);

// --- tables: one definition, written as CSV and rendered as HTML ---

struct Value {
  std::string text;
  std::optional<double> number;
  const char* page_format = "%.4g";
  std::string href = {};       // the page shows a link (to a file in the report)
  std::string page_text = {};  // the page shows this instead of `text`, if set
  bool alarm = false;          // the page shows the cell in red

  // `text` in the CSV, a link reading `page_text` on the page
  static Value Link(std::string text, std::string page_text) {
    Value v{text, std::nullopt};
    v.href = std::move(text);
    v.page_text = std::move(page_text);
    return v;
  }
  static Value Text(std::string t) { return Value{std::move(t), std::nullopt}; }
  static Value Int(int64_t v) { return Value{std::to_string(v), std::nullopt}; }
  static Value Num(std::optional<double> v, const char* page_format = "%.4g") {
    Value x;
    x.number = v;
    x.page_format = page_format;
    return x;
  }
  std::string Csv() const;
  std::string Page() const;
  // right-aligned in the page
  bool IsNumeric() const;
};

struct Table {
  std::string file;  // CSV name in the output directory
  std::vector<std::string> header;
  std::vector<std::vector<Value>> rows;

  std::string Csv() const;
};

// --- the sweep's results, arranged by morphology and task (report_data.cc) ---

struct Features {
  int parts = 0, spines = 0, length = 0;
};

// The features in the order of the tables and plots.
const std::vector<std::pair<std::string, int Features::*>>& FeatureList();

struct Instance {
  std::string name;
  int type = 0;  // index into Model::types
  std::optional<Features> features;
  std::string feature_error;
};

struct Cell {
  std::vector<double> replicate_scores;  // valid best fitness of each replicate with a result
  std::vector<int> experiments;
  int unfinished = 0;  // of the experiments with a score, still running
  int invalid = 0;     // experiments whose best is invalid (left out)
  std::optional<double> score, normalised;
};

// One experiment's search as the optimizer comparison sees it
// (report_optimizers.cc).
struct OptimizerRun {
  int experiment = 0;
  std::string morphology, optimizer;
  int task = 0, replicate = 0;
  int64_t individuals = 0;  // bred: the budget spent
  // [k]: the best valid fitness after k + 1 distinct evaluations (a
  // chromosome the experiment had not evaluated before, in the order the
  // master proposed them); empty while none was valid
  std::vector<std::optional<double>> best_so_far;
};

// The body search whose outer generation the sweep is (report_bodies.cc).
struct BodySearchModel {
  bool present = false;
  std::string search;
  int generation = 0;  // the reported sweep's outer generation
  struct Body {
    BodyRecord record;
    int parts = 0, spines = 0;
    double symmetry = 0;
    std::map<int, double> raw;  // task -> mean over replicates of its experiments' best
  };
  std::vector<Body> bodies;  // generations 0..generation, by generation and index
};

struct Model {
  SweepRecord sweep;
  std::vector<ExperimentRecord> experiments;
  std::map<int, BestRecord> best;
  std::map<int, std::vector<GenerationStatsRecord>> generations;
  // evaluations run: per experiment and generation, the done jobs that
  // generation first needed (elites and repeats re-use an earlier one)
  std::map<int, std::map<int, int64_t>> evaluations;

  std::vector<std::string> types;
  std::vector<Instance> instances;
  std::vector<int> tasks;
  std::vector<std::vector<Cell>> cells;  // [instance][task position]
  int max_replicates = 0;                // per (morphology, task) in the sweep
  int finished = 0, running = 0, not_started = 0;
  LedgerStats stats;                     // the sweep's counters (verification)
  SweepRobustness robustness;            // the newest panel, rows of `experiments` only (db/robustness.h)
  // Every optimizer of the sweep (the order of its `optimizers` list: the
  // experiments nest optimizer inside task), the one `experiments` holds, and
  // whether --optimizer named it (else the default, SelectOptimizer).
  std::vector<std::string> optimizers;
  std::string optimizer;
  bool optimizer_chosen = false;
  std::vector<OptimizerRun> optimizer_runs;  // every optimizer's experiments; only when there are several
  BodySearchModel body_search;
  bool Unfinished() const { return !sweep.finished || finished < static_cast<int>(experiments.size()); }
};

// Reads the sweep (one read snapshot per ledger call) and arranges it.
// `optimizer`: the experiments of that optimizer only; empty: `ga` if the
// sweep runs it, else the first of its optimizers (the study sections never
// mix optimizers in one set of replicates; the comparison covers them all).
StatusOr<Model> LoadModel(Ledger& ledger, const SweepRecord& sweep, const std::string& optimizer);

// --- replicates, comparisons, verdicts, budgets (report_findings.cc) ---

// Issue 16: with fewer replicates per (morphology, task) the page names the
// statements it cannot make instead of printing them.
inline constexpr int kMinReplicates = 3;
// Ours: percentile-bootstrap resamples per interval; the Monte Carlo error of
// a 2.5% bound is about sqrt(0.025 * 0.975 / 10000) = 0.16 percentile points.
inline constexpr int kBootstrapResamples = 10000;
// Ours: the bootstrap's seed (mixed with the cell), so a report is bit-identical.
inline constexpr uint64_t kBootstrapSeed = 16;
// Issue 16: the generation budgets the findings are shown at (those the
// ledger holds for every experiment), besides everything stored.
inline constexpr std::array<int, 3> kBudgets = {10, 30, 100};
// Ours: H3 "fails" only when no correlation is significant and every 95%
// interval of r lies inside (-0.5, 0.5): a correlation weaker than this
// explains less than a quarter of the variance.
inline constexpr double kCorrelationMargin = 0.5;
// Ours: the fewest instances H3 tests a feature-task correlation over (two
// per type). With three, one per type as in study-30, a single body decides
// r: three near-collinear means gave length/rotation r = -1, Holm p 0.003.
inline constexpr int kMinCorrelationInstances = 6;

// The findings at one budget: each experiment's best valid fitness within
// its first `generations` generations. The tables hold this budget's rows.
struct BudgetFindings {
  int generations = 0;
  bool everything = false;  // every stored generation: the sweep's own budget
  // fewest complete generations of any experiment at this budget: below
  // `generations` only for `everything` while the sweep runs (a running
  // experiment's best so far stands in for its final best)
  int fewest = 0;
  int min_replicates = 0;   // fewest replicates with a score of any (morphology, task)
  Table replicate_stats, type_comparisons, instance_comparisons, verdicts;
  std::vector<std::string> cannot_state;  // left out, with why
  // "30 generations (everything stored)", and what a running sweep lacks
  std::string Label() const;
  int holds = 0, fails = 0, undecided = 0;
};

struct ReplicateAnalysis {
  std::vector<BudgetFindings> budgets;  // ascending; the last is everything stored
  // every budget in one CSV each (column `generations`), the convergence
  // curves, and each experiment's budget
  Table replicate_stats, type_comparisons, instance_comparisons, verdicts, convergence, budget;
  int64_t chromosomes = 0, evaluations = 0;  // over the sweep
};

ReplicateAnalysis AnalyseReplicates(const Model& m);

// --- robustness: the held-out panel (report_robustness.cc) ---

// The section's tables; without panel results, `statement` is the one line
// the page prints instead and no table is written.
struct RobustnessAnalysis {
  bool present = false;
  std::string statement;
  std::string db_name;  // how the page's commands name the ledger
  Table rows, transfer, types;  // robustness.csv, transfer_matrix.csv, robustness_types.csv
};

// Each champion's worst held-out scenario on its own task, to be rendered
// like the gaits.
std::vector<GaitRequest> WorstScenarioGaitRequests(const Model& m);
// `replay_db` as in Analyse; `worst_gaits` the rendered worst scenario of
// each experiment that has one.
RobustnessAnalysis AnalyseRobustness(const Model& m, const std::string& replay_db,
                                     const std::map<int, const Gait*>& worst_gaits);

// --- optimizers compared (report_optimizers.cc) ---

// Per (morphology, task, optimizer) over the replicates: the mean best-so-far
// against distinct evaluations with its 95% t band, the final best, and the
// evaluations needed to reach the GA's final best (the figure of merit of
// issue 17). Without several optimizers, `statement` is the page's one line.
struct OptimizerAnalysis {
  bool present = false;
  std::string statement;
  bool has_ga = false;
  std::vector<std::string> morphologies, optimizers;  // in the sweep's order
  std::vector<int> tasks;                             // ascending
  Table curves, summary;  // optimizer_curves.csv, optimizer_summary.csv
  struct Tally {
    std::string optimizer;
    int pairs = 0;         // (morphology, task) pairs with a GA target and runs of this optimizer
    int reached = 0;       // of those, pairs where some replicate reached the target (a ratio exists)
    int at_most_half = 0;  // ratio to the GA <= 0.5
    int art_at_most_half = 0;  // average runtime over the GA's <= 0.5
  };
  std::vector<Tally> tallies;  // every optimizer but ga, when the sweep runs ga
};

// The runs of every experiment of the sweep from the ledger (before
// SelectOptimizer narrows `m.experiments`); `m.generations` must be read.
StatusOr<std::vector<OptimizerRun>> LoadOptimizerRuns(Ledger& ledger, const Model& m);
OptimizerAnalysis AnalyseOptimizers(const Model& m);

// --- the analyses, each as tables (report_data.cc) ---

struct BodySearchAnalysis {
  bool present = false;
  Table generations, bodies;
  std::string champion;
  std::vector<std::string> lineage;  // the champion's first parents, back to generation 0
  std::array<double, 3> traits_first{}, traits_last{};  // mean parts, spines, symmetry
};

// Reads the body search of `m.sweep`, if it is an outer generation of one.
Status LoadBodySearch(Ledger& ledger, Model& m);
BodySearchAnalysis AnalyseBodySearch(const Model& m);
// Empty unless the sweep is an outer generation of a body search.
std::string BodySearchSection(const Model& m, const BodySearchAnalysis& a);

struct Analysis {
  Table scores, score_matrix, normalised_matrix, type_means, variance, type_variance, features, correlations, simplex,
      intervals, type_tests, generations, experiments;
  std::vector<std::optional<double>> instance_variance;
  std::vector<std::optional<double>> type_mean_variance;
  std::vector<std::string> type_role;
  int significant_correlations = 0, tested_correlations = 0;
  std::vector<std::array<int, 3>> triples;  // task positions
  std::string test_unit;                    // "replicates" or "instances"
  // Why the type tests were not computed (a type with a single instance:
  // no within-type spread to test against); empty when they were.
  std::string type_tests_missing;
  ReplicateAnalysis replicates;
  RobustnessAnalysis robustness;
  OptimizerAnalysis optimizers;
  BodySearchAnalysis body_search;
};

// The first screen: this sweep's normalised map beside the report's Tables
// A.1-A.3 and the verdicts at the sweep's own budget (report_headline.cc).
std::string HeadlineSection(const Model& m, const Analysis& a);

// `replay_db` is the --db of the replay commands shown; `gaits` the rendered
// gait of each experiment that has one, `worst_gaits` of its worst held-out
// scenario.
Analysis Analyse(const Model& m, const std::string& replay_db, const std::map<int, const Gait*>& gaits,
                 const std::map<int, const Gait*>& worst_gaits);

// Every table, in the order of the files list.
std::vector<const Table*> AllTables(const Analysis& a);

// --- files (report_tables.cc) ---

// Errors: IOError "cannot write report: cannot write PATH: ...".
Status WriteFile(const std::filesystem::path& path, const std::string& content);
// Writes every table as out/<file>; their names go to `written`.
Status WriteTables(const std::filesystem::path& out, const Analysis& a, std::vector<std::string>& written);

// --- plots (report_plots.cc) ---

struct Plot {
  std::string name;  // file stem in plots/
  std::string caption;
  std::string data;    // plots/<name>.dat
  std::string script;  // plots/<name>.gp
};

std::vector<Plot> BuildPlots(const Model& m, const Analysis& a);

// Shared by the plots of report_plots.cc and report_robustness.cc:
std::string GnuplotString(const std::string& s);  // a double-quoted gnuplot string
std::string FileToken(const std::string& s);      // letters, digits, '-' and '_'
// The preamble of a script writing <name>.svg of that size.
std::string Terminal(const std::string& name, int width, int height);
std::string DataNumber(const std::optional<double>& v);  // "?" (missing) unless finite
// One legend entry per type, in the type's colour (lc = type + 1).
std::string TypeKeys(const Model& m, const std::string& style);
std::pair<int, int> Layout(size_t panels);  // rows, columns of a multiplot

// The transfer-matrix heat maps and the nominal / held-out scatter plot.
void AddRobustnessPlots(const Model& m, const Analysis& a, std::vector<Plot>& plots);
// The optimizers' curves: one figure per task, a panel per morphology, a line
// and band per optimizer.
void AddOptimizerPlots(const OptimizerAnalysis& o, std::vector<Plot>& plots);

// Writes every plot's data and script into `plot_dir` and, when `gnuplot`
// runs, its SVG; names the SVGs in summary.plots and says what failed in
// summary.plot_note. Returns the names of the plots drawn. Errors: only
// writing the files (a failing gnuplot is a note).
StatusOr<std::set<std::string>> DrawPlots(const std::filesystem::path& plot_dir, const std::vector<Plot>& plots,
                                          const std::string& gnuplot, ReportSummary& summary);

// --- the page (report_page.cc) ---

// A table with its caption and a link to its CSV; the figures of the drawn
// plots whose names start with `prefix`.
std::string TableHtml(const Table& table, const std::string& caption);
std::string FiguresHtml(const std::vector<Plot>& plots, const std::set<std::string>& drawn, const std::string& prefix);
// The Robustness section (its heading, plots and tables, or its one line).
std::string RobustnessSection(const Model& m, const RobustnessAnalysis& r, const std::vector<Plot>& plots,
                              const std::set<std::string>& drawn);

// Which optimizer the study sections cover, when the sweep has several ("" if not).
std::string StudyOptimizerNote(const Model& m);
// The Optimizers compared section (its heading, plots and tables, or its one line).
std::string OptimizersSection(const Model& m, const OptimizerAnalysis& o, const std::vector<Plot>& plots,
                              const std::set<std::string>& drawn);

// index.html; `db_name` is how the page names the ledger.
std::string BuildPage(const Model& m, const Analysis& a, const std::vector<Plot>& plots,
                      const std::set<std::string>& drawn, const ReportSummary& summary, const std::string& db_name);

}  // namespace ercs::report
