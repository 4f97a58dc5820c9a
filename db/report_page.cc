// The report's page: index.html, one section per part of Chapter 4, built
// from the tables and the plots that were drawn.
#include <algorithm>

#include "common/findings.h"
#include "db/report_internal.h"

namespace ercs::report {

std::string TableHtml(const Table& table, const std::string& caption) {
  // a wide table scrolls in its own box, never the page
  std::string out = "<div class=\"tablebox\"><table>\n<caption>" + Html(caption) + " <a href=\"" +
                    Html(table.file) + "\">(" + Html(table.file) + ")</a></caption>\n<tr>";
  for (const auto& h : table.header) out += "<th>" + Html(h) + "</th>";
  out += "</tr>\n";
  for (const auto& row : table.rows) {
    out += "<tr>";
    for (const auto& v : row) {
      const std::string text = v.Page();
      std::string cell = text.empty() ? "&ndash;" : Html(text);
      if (!v.href.empty() && !text.empty()) cell = "<a href=\"" + Html(v.href) + "\">" + cell + "</a>";
      out += std::string(v.alarm ? "<td class=\"alarm\">" : v.IsNumeric() ? "<td class=\"n\">" : "<td>") + cell +
             "</td>";
    }
    out += "</tr>\n";
  }
  return out + "</table></div>\n";
}

// The figures of the plots named "<prefix>..." that were drawn.
std::string FiguresHtml(const std::vector<Plot>& plots, const std::set<std::string>& drawn, const std::string& prefix) {
  std::string out;
  for (const Plot& p : plots) {
    if (p.name.rfind(prefix, 0) != 0 || !drawn.count(p.name)) continue;
    out += "<figure><img src=\"plots/" + Html(p.name) + ".svg\" alt=\"" + Html(p.caption) + "\"><figcaption>" +
           Html(p.caption) + "</figcaption></figure>\n";
  }
  return out;
}

namespace {

const char* kStyle = R"(body{font-family:sans-serif;max-width:75em;margin:1em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:.5em 0 1.5em}caption{text-align:left;font-style:italic;padding:.3em 0}
th,td{border:1px solid #bbb;padding:.15em .5em}th{background:#eee}td.n{text-align:right;font-variant-numeric:tabular-nums}
.banner{padding:.6em 1em;border-radius:4px;margin:1em 0}.unfinished{background:#fff3cd;border:1px solid #e0b000}
.finished{background:#e6f4ea;border:1px solid #5a9}.note{color:#555}figure{display:inline-block;margin:.5em}
figcaption{font-size:.85em;color:#444;max-width:40em}img{max-width:100%}code{background:#f4f4f4;padding:0 .2em}
.grid figure img{width:26em}.failure{background:#fde8e8;border:2px solid #b00020;color:#6d0012}
td.alarm{background:#fde8e8;color:#b00020;font-weight:bold}
.tablebox{overflow-x:auto;max-width:100%}pre{overflow-x:auto}
#headline{display:flex;flex-wrap:wrap;column-gap:1.5em;align-items:flex-start}.maps{display:flex;gap:1.5em}
#headline table{margin:.2em 0 .4em}
table.heatmap th,table.heatmap td{font-size:.8em;padding:.05em .35em}table.heatmap td.heat{text-align:center;min-width:2.6em}
table.heatmap caption{font-size:.85em;max-width:24em}table.verdicts-summary caption{font-size:.85em}
table.verdicts-summary td,table.verdicts-summary th{font-size:.78em;padding:0 .4em}
.stills{display:flex;flex-wrap:wrap;gap:.6em}.stills figure.still{margin:0;width:15em}
.stills figure.still img{width:15em;border:1px solid #ccc}td.verdict.holds{background:#e6f4ea}td.verdict.fails{background:#fde8e8}td.verdict.undecided{color:#666})";

// What every section needs.
struct PageInput {
  const Model& m;
  const Analysis& a;
  const std::vector<Plot>& plots;
  const std::set<std::string>& drawn;
  const ReportSummary& summary;
};

struct Page {
  std::string body;
  void H(int level, const std::string& text) {
    body += "<h" + std::to_string(level) + ">" + Html(text) + "</h" + std::to_string(level) + ">\n";
  }
  void P(const std::string& html) { body += "<p>" + html + "</p>\n"; }
  void Raw(const std::string& html) { body += html; }
};

std::string Figures(const PageInput& in, const std::string& prefix) { return FiguresHtml(in.plots, in.drawn, prefix); }

std::string TaskList(const Model& m) {
  std::string out;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    out += (t ? ", " : "") + std::to_string(m.tasks[t]) + " (" + TaskLabel(m.tasks[t]) + ")";
  }
  return out;
}

// §4.2's summary: types ranked by mean normalised score, the best instance per task.
std::string RankingSentence(const Model& m) {
  std::vector<std::pair<double, size_t>> ranking;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    std::vector<double> v;
    for (size_t i = 0; i < m.instances.size(); ++i) {
      if (m.instances[i].type != static_cast<int>(ty)) continue;
      for (const Cell& c : m.cells[i]) {
        if (c.normalised) v.push_back(*c.normalised);
      }
    }
    if (!v.empty()) ranking.emplace_back(Mean(v), ty);
  }
  std::stable_sort(ranking.begin(), ranking.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::string out = "Mean normalised score over all morphologies and tasks of a type: ";
  for (size_t r = 0; r < ranking.size(); ++r) {
    out += (r ? ", " : "") + Html(m.types[ranking[r].second]) + " " + PageNumber(ranking[r].first);
  }
  out += ". Best morphology at each task: ";
  std::map<int, int> wins;
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    std::optional<size_t> best;
    for (size_t i = 0; i < m.instances.size(); ++i) {
      const auto& s = m.cells[i][t].score;
      if (s && (!best || *s > *m.cells[*best][t].score)) best = i;
    }
    out += (t ? "; " : "") + Html(TaskLabel(m.tasks[t])) + " ";
    if (best) {
      out += Html(m.instances[*best].name);
      ++wins[m.instances[*best].type];
    } else {
      out += "&ndash;";
    }
  }
  out += ".";
  for (const auto& [ty, n] : wins) {
    out += " A " + Html(m.types[ty]) + " is best at " + std::to_string(n) + " of " + std::to_string(m.tasks.size()) +
           (m.tasks.size() == 1 ? " task." : " tasks.");
  }
  return out;
}

// The replays that went wrong, one list item each, with links to what exists.
std::string GaitProblems(const Model& m, const ReportSummary& summary, GaitCheck check) {
  std::string out;
  for (const Gait& g : summary.gaits) {
    if (g.check != check) continue;
    std::string label = "experiment " + std::to_string(g.experiment);
    for (const ExperimentRecord& e : m.experiments) {
      if (e.index == g.experiment) label += " (" + e.morphology + ", " + TaskLabel(e.task) + ")";
    }
    if (g.panel) {
      label += ", held-out scenario " + std::to_string(g.panel->scenario) + " of panel " +
               std::to_string(g.panel->panel) + " on " + TaskLabel(g.panel->task);
    }
    out += "<li>" + (g.page.empty() ? Html(label) : "<a href=\"" + Html(g.page) + "\">" + Html(label) + "</a>") +
           ": " + Html(g.message) + " <a href=\"" + Html(g.log) + "\">(log)</a></li>\n";
  }
  return out.empty() ? out : "<ul>\n" + out + "</ul>\n";
}

// What the sweep is, where it came from, and whether it is finished.
void Introduction(const PageInput& in, const std::string& db_name, Page& pg) {
  const Model& m = in.m;
  pg.H(1, "ERCS results: sweep " + m.sweep.name);
  pg.P("Chapter 4 (Results and Evaluation) of the report, rebuilt from the ledger <code>" + Html(db_name) +
       "</code>. Sweep <b>" + Html(m.sweep.name) + "</b>, seed " + std::to_string(m.sweep.seed) + ", created " +
       Html(m.sweep.created_at) + "; ercs " + Html(m.sweep.ercs_version) + " (" + Html(m.sweep.git_revision) +
       "), Bullet " + Html(m.sweep.bullet_version) + ". " + std::to_string(m.experiments.size()) + " experiments: " +
       std::to_string(m.instances.size()) + " morphologies &times; " + std::to_string(m.tasks.size()) +
       " tasks &times; up to " + std::to_string(m.max_replicates) + " replicates. Tasks: " + Html(TaskList(m)) + ".");
  if (m.Unfinished()) {
    pg.Raw("<div class=\"banner unfinished\"><b>This sweep is unfinished.</b> " + std::to_string(m.finished) + " of " +
           std::to_string(m.experiments.size()) + " experiments finished, " + std::to_string(m.running) + " running, " +
           std::to_string(m.not_started) +
           " not started. Every table is computed from what is committed so far: a running experiment "
           "contributes its best fitness so far (column <code>unfinished</code> of scores.csv counts them), and "
           "experiments without results are left out.</div>\n");
  } else {
    pg.Raw("<div class=\"banner finished\">The sweep is finished: all " + std::to_string(m.experiments.size()) +
           " experiments completed.</div>\n");
  }
}

// What verification found (docs/guarantees.md, "Results are verified").
void Verification(const Model& m, Page& pg) {
  const LedgerStats& st = m.stats;
  const std::string counts = std::to_string(st.verified) + " results reproduced bit for bit by a second worker, " +
                             std::to_string(st.unverified) + " left unverified (no other worker to run them on), " +
                             std::to_string(st.verification_mismatches) + " not reproduced; " +
                             std::to_string(st.workers_quarantined) + " worker(s) quarantined, " +
                             std::to_string(st.reruns) + " of their results run again, " +
                             std::to_string(st.results_corrected) + " stored result(s) corrected, " +
                             std::to_string(st.rebred_generations) + " generation(s) bred from a corrected result bred "
                             "again (" + std::to_string(st.rebreeds) + " rewind(s), " +
                             std::to_string(st.discarded_evaluations) + " evaluation(s) discarded).";
  if (st.verification_mismatches > 0 || st.workers_quarantined > 0) {
    pg.Raw("<div class=\"banner failure\"><b>VERIFICATION MISMATCH:</b> " + Html(counts) +
           " The tables use the results two workers agreed on; the table <code>verifications</code> of the ledger "
           "says which jobs and workers (docs/guarantees.md).</div>\n");
  } else {
    pg.P("<b>Verification:</b> " + Html(counts));
  }
}

// Replays that went wrong, and why gaits or plots are missing.
void Alarms(const PageInput& in, Page& pg) {
  const ReportSummary& summary = in.summary;
  Verification(in.m, pg);
  if (summary.gaits_not_reproduced > 0) {
    pg.Raw("<div class=\"banner failure\"><b>DETERMINISM FAILURE: the replays of " +
           std::to_string(summary.gaits_not_reproduced) + " of " + std::to_string(summary.gaits.size()) +
           " experiments do not reproduce the stored fitness bit for bit.</b> Their gaits are shown as replayed "
           "now, which is not what the sweep evaluated. Likely causes: a different ercs-worker build or Bullet "
           "version than the one that ran the sweep, different compiler flags, or an edited database "
           "(docs/replay.md).\n" +
           GaitProblems(in.m, summary, GaitCheck::kNotReproduced) + "</div>\n");
  }
  if (summary.gaits_failed > 0) {
    pg.Raw("<div class=\"banner failure\"><b>" + std::to_string(summary.gaits_failed) + " of " +
           std::to_string(summary.gaits.size()) + " replays failed</b>; those experiments have no gait.\n" +
           GaitProblems(in.m, summary, GaitCheck::kFailed) + "</div>\n");
  }
  if (!summary.gait_note.empty()) pg.P("<b>Gaits:</b> " + Html(summary.gait_note));
  if (!summary.plot_note.empty()) pg.P("<b>Plots:</b> " + Html(summary.plot_note));
}

// Rows of `table` whose first column is `generations`.
Table AtBudget(const Table& table, int generations) {
  Table t{table.file, table.header, {}};
  for (const auto& row : table.rows) {
    if (!row.empty() && row[0].text == std::to_string(generations)) t.rows.push_back(row);
  }
  return t;
}

// Issue 16: verdicts on the report's claims at each budget, the replicate
// statistics and comparisons, and what each experiment was given.
void Findings(const PageInput& in, Page& pg) {
  const ReplicateAnalysis& r = in.a.replicates;
  pg.Raw("<h2 id=\"verdicts\">Verdicts on the report's claims</h2>\n");
  pg.P("Each claim of the report (Chapter 4, &sect;1.2's hypotheses) gets a verdict from this sweep: <b>holds</b> "
       "(the test that decides it is significant at &alpha; = " + PageNumber(kSignificance) +
       " after Holm's correction, in the claim's direction), <b>fails</b> (significant against it) or "
       "<b>undecided</b> at this budget. Types are compared with their instances as units (each instance's mean "
       "over its replicates, Welch's t, Hedges' g), instances with their replicates as units. Since generation g "
       "never depends on how many generations a sweep runs, the same runs give the findings at smaller budgets: "
       "each experiment's best within its first g generations.");
  std::string summary;
  for (const BudgetFindings& f : r.budgets) {
    summary += "<li>" + Html(f.Label()) + ": " + std::to_string(f.holds) + " hold, " + std::to_string(f.fails) +
               " fail, " + std::to_string(f.undecided) + " undecided; at least " + std::to_string(f.min_replicates) +
               " replicates per (morphology, task)</li>\n";
  }
  pg.Raw("<ul>\n" + summary + "</ul>\n");
  for (const BudgetFindings& f : r.budgets) {
    const std::string at = f.Label();
    pg.H(3, "At " + at);
    if (!f.cannot_state.empty()) {
      std::string list;
      for (const std::string& c : f.cannot_state) list += "<li>" + Html(c) + "</li>\n";
      pg.Raw("<div class=\"banner unfinished\"><b>Fewer than " + std::to_string(kMinReplicates) +
             " replicates: statements this report cannot make</b><ul>\n" + list + "</ul></div>\n");
    }
    pg.Raw(TableHtml(AtBudget(r.verdicts, f.generations), "Verdicts at " + at + "."));
    pg.Raw(TableHtml(AtBudget(r.type_comparisons, f.generations),
                     "Best type per task against the runner-up (instance means as units; Holm across tasks)."));
    if (!f.instance_comparisons.rows.empty()) {
      pg.Raw(TableHtml(AtBudget(r.instance_comparisons, f.generations),
                       "Best instance per task against the runner-up (replicates as units; Holm across tasks)."));
    }
  }
  const BudgetFindings& last = r.budgets.back();
  if (last.min_replicates >= kMinReplicates) {
    pg.Raw(TableHtml(AtBudget(r.replicate_stats, last.generations),
                     "Per (morphology, task), everything stored: mean over replicates, 95% percentile-bootstrap "
                     "interval (" + std::to_string(kBootstrapResamples) +
                     " resamples, fixed seed), interquartile mean, spread, and the 95% t interval. With few "
                     "replicates the bootstrap interval is too narrow (with 3 its bounds are the minimum and the "
                     "maximum; with 5 it is about 0.6 of the t interval's width), so quote the t interval."));
  } else {
    pg.P("Per (morphology, task) spread over replicates: <a href=\"replicate_stats.csv\">replicate_stats.csv</a> "
         "(intervals and interquartile means left empty below " + std::to_string(kMinReplicates) + " replicates).");
  }
  pg.H(3, "Convergence");
  pg.P("Best fitness so far against evaluations run, per type: the line is the mean over the type's instances of "
       "each instance's mean over replicates, the band its 95% t interval over the instances "
       "(<a href=\"convergence.csv\">convergence.csv</a>).");
  pg.Raw(Figures(in, "convergence_"));
  pg.H(3, "Budget, said plainly");
  int64_t lo = -1, hi = 0, glo = -1, ghi = 0;
  for (const auto& row : r.budget.rows) {
    const int64_t ev = std::stoll(row[8].text), g = std::stoll(row[6].text);
    lo = lo < 0 ? ev : std::min(lo, ev);
    hi = std::max(hi, ev);
    glo = glo < 0 ? g : std::min(glo, g);
    ghi = std::max(ghi, g);
  }
  pg.P(std::to_string(in.m.experiments.size()) + " experiments bred " + std::to_string(r.chromosomes) +
       " chromosomes and ran " + std::to_string(r.evaluations) +
       " evaluations (the rest were elites or repeats, evaluated once); each experiment ran " +
       (glo == ghi ? std::to_string(ghi) : std::to_string(glo) + " to " + std::to_string(ghi)) +
       " generations and " + std::to_string(lo < 0 ? 0 : lo) + " to " + std::to_string(hi) +
       " evaluations. Per experiment: <a href=\"budgets.csv\">budgets.csv</a>.");
}

void Methods(Page& pg) {
  pg.H(2, "How the numbers are computed");
  pg.Raw(
      "<ul>\n<li><b>Score</b> of a morphology at a task: the best fitness of its experiment; with replicates, the "
      "mean over the replicates' best fitnesses. An experiment whose best individual is invalid (every evaluation "
      "invalid) is left out.</li>\n"
      "<li><b>Normalised score</b> (eq. 4.1): per task, (F &minus; min) / (max &minus; min) over all morphologies "
      "with a score. When every score of a task is equal (max = min, e.g. a single morphology) the normalised score "
      "is defined as 0.5.</li>\n"
      "<li><b>Type</b>: the family prefix snake / starfish / insect; for other names the part before the last "
      "'-' (or the whole name).</li>\n"
      "<li><b>Variance</b> (Table 4.1): the <i>sample</i> variance (divisor n &minus; 1) of a morphology's "
      "normalised scores across tasks. This is the one that reproduces the report's Table 4.1 from its Tables "
      "A.1&ndash;A.3 (snake-0: 0.0371; the population variance would give 0.0309).</li>\n"
      "<li><b>Correlation</b> (&sect;4.4): Pearson's r between a feature and the scores of a task, two-sided p from "
      "Student's t with n &minus; 2 degrees of freedom; Spearman's &rho; (mean ranks for ties) with the same t "
      "approximation. r does not change under the normalisation.</li>\n"
      "<li><b>Simplex</b> (&sect;4.5): the normalised scores (a, b, c) at three tasks are projected along the ray "
      "from the origin onto the plane a + b + c = 1 (barycentric coordinates a/(a+b+c), ...); corner a is at "
      "(0, 0), b at (1, 0), c at (&frac12;, &radic;3/2). Dot radius = 0.01 + 0.06 &middot; |(a, b, c)|/&radic;3 "
      "(so a morphology best at all three tasks has the largest dot).</li>\n"
      "<li><b>Intervals</b>: 95% two-sided t intervals of the mean over replicates (confidence_intervals.csv) and "
      "95% percentile-bootstrap intervals (replicate_stats.csv, below, with the t interval beside them; the "
      "percentile bootstrap under-covers with few replicates, Efron &amp; Tibshirani 1993 &sect;13.3). <b>Type differences</b>: one-way ANOVA "
      "(F test, effect size &eta;&sup2;) and the Kruskal&ndash;Wallis H test (tie-corrected, chi-square p, effect "
      "size &epsilon;&sup2; = H/(N&minus;1)) across morphology types, per task, with the <i>instances</i> as units "
      "(each instance's mean over its replicates); Holm-adjusted p across the tasks beside the raw p.</li>\n"
      "<li>CSV files print numbers with 12 significant digits; the page shows 4. An empty cell means undefined "
      "(too few values, or no variation).</li>\n</ul>\n");
}

void Scores(const PageInput& in, Page& pg) {
  pg.H(2, "4.2 Scores and normalisation (Tables A.1-A.3)");
  if (in.m.tasks.empty() || in.m.instances.empty()) {
    pg.P("No experiments in this sweep.");
    return;
  }
  pg.Raw(TableHtml(in.a.score_matrix, "Score (best fitness; mean over replicates) per morphology and task."));
  pg.Raw(TableHtml(in.a.normalised_matrix, "Normalised score (eq. 4.1) per morphology and task."));
  pg.Raw(TableHtml(in.a.type_means, "Mean score and normalised score per morphology type and task."));
  pg.P(RankingSentence(in.m));
  pg.Raw(Figures(in, "scores_"));
  pg.P("The long form of these tables, one row per (morphology, task), is <a href=\"scores.csv\">scores.csv</a>.");
}

void Specialisation(const PageInput& in, Page& pg) {
  const Model& m = in.m;
  pg.H(2, "4.3 Specialisation or generalisation (Table 4.1)");
  if (m.tasks.size() < 2) {
    pg.P("Fewer than two tasks: the variance across tasks is undefined.");
  }
  pg.Raw(TableHtml(in.a.variance, "Sample variance of each morphology's normalised scores across tasks (Table 4.1)."));
  pg.Raw(TableHtml(in.a.type_variance, "Mean variance per type: highest = specialist, lowest = generalist."));
  std::string spec, gen;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    if (in.a.type_role[ty] == "specialist") spec = m.types[ty];
    if (in.a.type_role[ty] == "generalist") gen = m.types[ty];
  }
  if (!spec.empty()) {
    pg.P("By mean variance the <b>" + Html(spec) + "</b> type comes out the specialist and the <b>" + Html(gen) +
         "</b> type the generalist.");
  } else {
    pg.P(
        "No specialist or generalist can be named: fewer than two types with a defined mean variance, or equal "
        "variances.");
  }
}

void FeatureCorrelations(const PageInput& in, Page& pg) {
  const Analysis& a = in.a;
  pg.H(2, "4.4 Feature-aptitude correlation (Tables B.1-B.3)");
  pg.Raw(
      TableHtml(a.features, "Parts, spines and length (parts in the longest spine) of each morphology, counted "
                            "from the body plan of its stored morphology text."));
  for (const Instance& inst : in.m.instances) {
    if (!inst.features) pg.P("Features of " + Html(inst.name) + " unavailable: " + Html(inst.feature_error));
  }
  pg.Raw(TableHtml(a.correlations, "Correlation of each feature with the scores of each task."));
  pg.P(std::to_string(a.significant_correlations) + " of " + std::to_string(a.tested_correlations) +
       " feature-task Pearson correlations with a p-value are significant at p &lt; 0.05 (uncorrected for multiple "
       "comparisons; at this many tests about " +
       PageNumber(kSignificance * a.tested_correlations) + " would be expected by chance).");
  pg.Raw(Figures(in, "feature_"));
}

void Simplices(const PageInput& in, Page& pg) {
  const size_t n_task = in.m.tasks.size();
  pg.H(2, "4.5 Morphology-task correlation (simplex projections)");
  if (n_task < 3) {
    pg.P("This sweep has " + std::to_string(n_task) + (n_task == 1 ? " task" : " tasks") +
         ": simplex projections need at least 3 tasks, so there are none.");
    return;
  }
  pg.P(std::to_string(in.a.triples.size()) + " triples of tasks (C(" + std::to_string(n_task) +
       ", 3)); coordinates in <a href=\"simplex.csv\">simplex.csv</a>. Colours are types.");
  pg.Raw("<div class=\"grid\">\n");
  pg.Raw(Figures(in, "simplex_"));
  pg.Raw("</div>\n");
}

void Significance(const PageInput& in, Page& pg) {
  pg.H(2, "Confidence intervals and significance of type differences");
  if (in.m.max_replicates > 1) {
    pg.Raw(TableHtml(in.a.intervals, "95% t confidence interval of the mean score over replicates."));
  } else {
    pg.P(
        "One replicate per morphology and task: no confidence intervals (the table in "
        "<a href=\"confidence_intervals.csv\">confidence_intervals.csv</a> has them empty).");
  }
  pg.P("The type tests below treat the instances (morphologies) of a type as its observations, each instance "
       "scored by its mean over replicates: replicates of one morphology are not independent samples of its type.");
  pg.Raw(TableHtml(in.a.type_tests, "Do the types differ at each task? One-way ANOVA (F) and Kruskal-Wallis (H)."));
  std::string sig;
  for (const auto& row : in.a.type_tests.rows) {
    if (row[8].number && *row[8].number < kSignificance) sig += (sig.empty() ? "" : ", ") + row[1].text;
  }
  if (!in.a.type_tests_missing.empty()) {
    pg.P("Type tests " + Html(in.a.type_tests_missing) + ".");
    return;
  }
  pg.P(sig.empty() ? "At no task is the difference between types significant by ANOVA at p &lt; 0.05."
                   : "The difference between types is significant by ANOVA at p &lt; 0.05 (uncorrected) at: " +
                         Html(sig) + "; the Holm-adjusted p across tasks is in column anova_p_holm.");
}

void Evolution(const PageInput& in, Page& pg) {
  pg.H(2, "Best and mean fitness per generation");
  pg.P(
      "All values in <a href=\"generations.csv\">generations.csv</a> (from <code>v_generation_stats</code>; "
      "the mean counts invalid individuals at their stored fitness, as the GA ranked them).");
  pg.Raw(Figures(in, "generations_"));
}

void Experiments(const PageInput& in, Page& pg) {
  const ReportSummary& summary = in.summary;
  pg.Raw("<h2 id=\"gaits\">Experiments and their best gaits</h2>\n");
  int best = 0, good = 0;  // the experiments' best gaits (a panel's worst scenarios are in its section)
  for (const Gait& g : summary.gaits) {
    best += !g.panel;
    good += !g.panel && g.check == GaitCheck::kReproduced;
  }
  if (best > 0) {
    pg.P("Each experiment's best individual (the one in this report) was re-simulated by <code>ercs-worker "
         "replay</code> into <code>gaits/</code>: <i>watch</i> opens its viewer page (three.js, works offline; "
         "the pages share <code>gaits/viewer.js</code>), <i>glTF</i> is the animation for any glTF viewer. " +
         std::to_string(good) + " of " + std::to_string(best) +
         " replays reproduced the stored fitness bit for bit." +
         (in.m.Unfinished() ? " The sweep is unfinished: a running experiment shows its best so far." : ""));
  } else if (summary.gait_note.empty()) {
    pg.P("No experiment has an evaluated individual yet: no gaits.");
  } else {
    pg.P(Html(summary.gait_note) + ".");
  }
  // the champions' stills: per (morphology, task), its best replicate's gait
  std::map<int, const Gait*> still_of;
  for (const Gait& g : summary.gaits) {
    if (!g.panel && g.check == GaitCheck::kReproduced && !g.still.empty()) still_of[g.experiment] = &g;
  }
  std::string gallery;
  for (size_t i = 0; i < in.m.instances.size(); ++i) {
    for (size_t t = 0; t < in.m.tasks.size(); ++t) {
      const Cell& c = in.m.cells[i][t];
      std::optional<int> champion;
      double best_score = 0;
      for (size_t k = 0; k < c.experiments.size() && k < c.replicate_scores.size(); ++k) {
        if (!champion || c.replicate_scores[k] > best_score) {
          champion = c.experiments[k];
          best_score = c.replicate_scores[k];
        }
      }
      if (!champion || !still_of.count(*champion)) continue;
      const Gait& g = *still_of.at(*champion);
      gallery += "<figure class=\"still\"><a href=\"" + Html(g.page.empty() ? g.still : g.page) + "\"><img src=\"" +
                 Html(g.still) + "\" loading=\"lazy\" alt=\"" + Html(in.m.instances[i].name) + " at " +
                 Html(TaskLabel(in.m.tasks[t])) + "\"></a><figcaption>" + Html(in.m.instances[i].name) + ", " +
                 Html(TaskLabel(in.m.tasks[t])) + ": " + PageNumber(best_score) + " (experiment " +
                 std::to_string(*champion) + ")</figcaption></figure>\n";
    }
  }
  if (!gallery.empty()) {
    pg.P("The champions' gaits, each (morphology, task)'s best replicate seen from above at four moments (light: "
         "start, dark: end; red: the head's path; the grey footprints are the scene's boxes); a picture opens its "
         "viewer.");
    pg.Raw("<div class=\"stills\">\n" + gallery + "</div>\n");
  }
  pg.P("The <code>replay</code> column is the command that renders a gait by hand, run in the ledger's "
       "directory (add <code>--fps 0</code> for every control tick).");
  pg.Raw(TableHtml(in.a.experiments, "Every experiment: state, best fitness, replay command, gait."));
}

void Files(const PageInput& in, Page& pg) {
  pg.H(2, "Files");
  std::string files = "<ul>\n";
  for (const Table* t : AllTables(in.a)) {
    files += "<li><a href=\"" + Html(t->file) + "\">" + Html(t->file) + "</a> (" + std::to_string(t->rows.size()) +
             " rows)</li>\n";
  }
  files += "<li><code>plots/</code>: each plot's gnuplot script (.gp), data (.dat) and SVG</li>\n";
  if (!in.summary.gaits.empty()) {
    files += "<li><code>gaits/</code>: per experiment a glTF (<code>experiment-ID.gltf</code>), a still (<code>.svg</code>, top view), its viewer page "
             "(<code>.html</code>) and the replay's output (<code>.log</code>); with a panel, each champion's worst "
             "held-out scenario likewise (<code>experiment-ID-panel-P-task-T-scenario-N.*</code>); "
             "<code>viewer.js</code>, the viewer the pages share</li>\n";
  }
  files += "</ul>\n";
  pg.Raw(files);
}

}  // namespace

std::string BuildPage(const Model& m, const Analysis& a, const std::vector<Plot>& plots,
                      const std::set<std::string>& drawn, const ReportSummary& summary, const std::string& db_name) {
  const PageInput in{m, a, plots, drawn, summary};
  Page pg;
  Introduction(in, db_name, pg);
  pg.Raw(HeadlineSection(m, a));
  pg.Raw(StudyOptimizerNote(m));
  Alarms(in, pg);
  Findings(in, pg);
  Methods(pg);
  Scores(in, pg);
  Specialisation(in, pg);
  FeatureCorrelations(in, pg);
  Simplices(in, pg);
  Significance(in, pg);
  Evolution(in, pg);
  pg.Raw(RobustnessSection(m, a.robustness, plots, drawn));
  pg.Raw(OptimizersSection(m, a.optimizers, plots, drawn));
  pg.Raw(BodySearchSection(m, a.body_search));
  Experiments(in, pg);
  Files(in, pg);
  const std::string title = "ERCS results: sweep " + m.sweep.name;
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" + Html(title) +
         "</title>\n<style>\n" + kStyle + "\n</style>\n</head>\n<body>\n" + pg.body + "</body>\n</html>\n";
}

}  // namespace ercs::report
