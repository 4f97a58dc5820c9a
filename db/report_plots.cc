// The report's plots: a gnuplot script and a data file per figure, and the
// gnuplot child processes that turn them into SVG.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <system_error>

#include "common/findings.h"
#include "common/os/subprocess.h"
#include "db/report_internal.h"

namespace ercs::report {

namespace fs = std::filesystem;

// A string safe inside a double-quoted gnuplot string.
std::string GnuplotString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n' || c == '\t') c = ' ';
    out += c;
  }
  return out + "\"";
}

// A token for file names: letters, digits, '-' and '_'.
std::string FileToken(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return out.empty() ? "_" : out;
}

// --- scripts and data ---

std::string Terminal(const std::string& name, int width, int height) {
  return "reset session\nset terminal svg size " + std::to_string(width) + "," + std::to_string(height) +
         " noenhanced font \"sans,10\" background \"#ffffff\"\nset output \"" + name +
         ".svg\"\nset datafile separator \"\\t\"\nset datafile missing \"?\"\n";
}

std::string DataNumber(const std::optional<double>& v) { return v && std::isfinite(*v) ? CsvNumber(*v) : "?"; }

// One legend entry per type: invisible points in the type's colour.
std::string TypeKeys(const Model& m, const std::string& style) {
  std::string out;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    out += ", NaN with " + style + " lc " + std::to_string(ty + 1) + " title " + GnuplotString(m.types[ty]);
  }
  return out;
}

std::pair<int, int> Layout(size_t panels) {
  const int cols = static_cast<int>(std::min<size_t>(3, std::max<size_t>(1, panels)));
  const int rows = static_cast<int>((std::max<size_t>(1, panels) + cols - 1) / cols);
  return {rows, cols};
}

namespace {

// --- gnuplot ---

// Runs gnuplot on script files in `dir`, output appended to dir/gnuplot.log.
class Gnuplot {
 public:
  Gnuplot(std::string exe, fs::path dir) : exe_(std::move(exe)), dir_(std::move(dir)) {}

  // Checks that gnuplot runs and has the svg terminal; `why` says what failed.
  bool Probe(std::string& why) {
    if (exe_.empty()) {
      why = "plots were skipped: no gnuplot configured";
      return false;
    }
    std::string error;
    std::optional<Subprocess> child = Start({exe_, "-e", "set terminal svg"}, error);
    const int code = child ? child->Wait().ShellCode() : -1;
    if (!child || code == 127) {
      why = "plots were skipped: cannot run gnuplot '" + exe_ + "' (" + (child ? "not found" : error) +
            "); install it with `apt-get install gnuplot-nox`";
      return false;
    }
    if (code != 0) {
      why = "plots were skipped: gnuplot '" + exe_ + "' exited with status " + std::to_string(code) +
            " for `set terminal svg` (see plots/gnuplot.log)";
      return false;
    }
    return true;
  }

  // Runs every script; returns each one's success. One gnuplot process for
  // all is fast (its start-up dominates) but stops at the first error, so on
  // an error each script runs alone, at most `parallel` at a time.
  std::vector<bool> RunAll(const std::vector<std::string>& scripts, size_t parallel) {
    std::vector<std::string> argv = {exe_};
    argv.insert(argv.end(), scripts.begin(), scripts.end());
    std::string error;
    std::optional<Subprocess> all = Start(argv, error);
    if (all && all->Wait().ShellCode() == 0) return std::vector<bool>(scripts.size(), true);

    std::vector<bool> ok(scripts.size(), false);
    std::vector<std::pair<Subprocess, size_t>> running;
    auto reap_oldest = [&] {
      ok[running.front().second] = running.front().first.Wait().ShellCode() == 0;
      running.erase(running.begin());
    };
    for (size_t i = 0; i < scripts.size(); ++i) {
      if (running.size() >= parallel) reap_oldest();
      std::optional<Subprocess> child = Start({exe_, scripts[i]}, error);
      if (child) running.emplace_back(std::move(*child), i);
    }
    while (!running.empty()) reap_oldest();
    return ok;
  }

 private:
  // Starts `argv` in dir_ with stdout and stderr appended to the log.
  std::optional<Subprocess> Start(std::vector<std::string> argv, std::string& error) {
    SubprocessOptions child;
    child.argv = std::move(argv);
    child.search_path = true;
    child.null_stdin = true;
    child.log = (dir_ / "gnuplot.log").string();
    child.append_log = true;
    child.cwd = dir_.string();
    StatusOr<Subprocess> started = Subprocess::Start(child);
    if (!started.ok()) {
      error = started.status().message();
      return std::nullopt;
    }
    return std::move(*started);
  }

  std::string exe_;
  fs::path dir_;
};

// --- scripts and data ---

// Figures 4.2-4.4: each type's normalised scores per task.
void AddScorePlots(const Model& m, std::vector<Plot>& plots) {
  const size_t n_task = m.tasks.size();
  for (size_t ty = 0; ty < m.types.size() && n_task > 0; ++ty) {
    std::vector<size_t> members;
    for (size_t i = 0; i < m.instances.size(); ++i) {
      if (m.instances[i].type == static_cast<int>(ty)) members.push_back(i);
    }
    Plot p;
    p.name = "scores_" + std::to_string(ty) + "_" + FileToken(m.types[ty]);
    p.caption = m.types[ty] + ": normalised score of each instance at each task (Figures 4.2-4.4).";
    p.data = "task";
    for (size_t i : members) p.data += "\t" + m.instances[i].name;
    p.data += "\n";
    for (size_t t = 0; t < n_task; ++t) {
      p.data += TaskLabel(m.tasks[t]);
      for (size_t i : members) p.data += "\t" + DataNumber(m.cells[i][t].normalised);
      p.data += "\n";
    }
    p.script = Terminal(p.name, 720, 360) + "set title " + GnuplotString(m.types[ty] + ": normalised scores") +
               "\nset style data histograms\nset style histogram clustered gap 1\n"
               "set style fill solid 0.85 border -1\nset yrange [0:1.05]\nset ylabel \"normalised score\"\n" +
               "set xrange [-0.5:" + Format("%g", static_cast<double>(n_task) - 0.5) + "]\n" +
               "set key outside right top\nset grid ytics\nplot for [i=2:" + std::to_string(members.size() + 1) +
               "] \"" + p.name + ".dat\" using i:xtic(1) title columnhead(i)\n";
    plots.push_back(std::move(p));
  }
}

// §4.4: feature `f` against the normalised scores, one panel per task;
// nothing when no instance has features.
std::optional<Plot> FeaturePlot(const Model& m, const Analysis& a, size_t f) {
  const auto& [fname, field] = FeatureList()[f];
  const size_t n_task = m.tasks.size();
  int lo = 0, hi = 1;
  bool any = false;
  for (const Instance& inst : m.instances) {
    if (!inst.features) continue;
    const int v = (*inst.features).*field;
    lo = any ? std::min(lo, v) : v;
    hi = any ? std::max(hi, v) : v;
    any = true;
  }
  if (!any) return std::nullopt;
  Plot p;
  p.name = "feature_" + fname;
  p.caption = "Normalised score against " + fname + ", one panel per task, coloured by type (§4.4); r is Pearson's.";
  const auto [rows, cols] = Layout(n_task);
  p.script = Terminal(p.name, 320 * cols, 260 * rows) + "set multiplot layout " + std::to_string(rows) + "," +
             std::to_string(cols) + " title " + GnuplotString("normalised score against " + fname) + "\n" +
             "set xrange [" + std::to_string(lo - 1) + ":" + std::to_string(hi + 1) +
             "]\nset yrange [-0.05:1.05]\nset xlabel " + GnuplotString(fname) +
             "\nset ylabel \"normalised score\"\nset key top right font \",8\"\n";
  for (size_t t = 0; t < n_task; ++t) {
    if (t) p.data += "\n\n";
    int points = 0;
    for (size_t i = 0; i < m.instances.size(); ++i) {
      if (!m.instances[i].features || !m.cells[i][t].normalised) continue;
      p.data += std::to_string((*m.instances[i].features).*field) + "\t" + CsvNumber(*m.cells[i][t].normalised) +
                "\t" + std::to_string(m.instances[i].type + 1) + "\t" + m.instances[i].name + "\n";
      ++points;
    }
    if (points == 0) p.data += "?\t?\t1\t-\n";  // keeps the block numbering
    const auto& row = a.correlations.rows[f * n_task + t];
    std::string title = TaskLabel(m.tasks[t]);
    if (row[4].number)
      title += "  (r = " + PageNumber(*row[4].number) +
               (row[5].number ? ", p = " + Format("%.3g", *row[5].number) : "") + ")";
    p.script += "set title " + GnuplotString(title) + "\nplot \"" + p.name + ".dat\" index " + std::to_string(t) +
                " using 1:2:3 with points pt 7 ps 0.8 lc variable notitle" +
                (t == 0 ? TypeKeys(m, "points pt 7") : "") + "\n";
  }
  p.script += "unset multiplot\n";
  return p;
}

// §4.5: one simplex for the triple of task positions `tr`.
Plot SimplexPlot(const Model& m, const std::array<int, 3>& tr) {
  Plot p;
  p.name = "simplex_" + std::to_string(m.tasks[tr[0]]) + "_" + std::to_string(m.tasks[tr[1]]) + "_" +
           std::to_string(m.tasks[tr[2]]);
  const std::string la = TaskLabel(m.tasks[tr[0]]), lb = TaskLabel(m.tasks[tr[1]]), lc = TaskLabel(m.tasks[tr[2]]);
  p.caption = "Tasks " + la + ", " + lb + ", " + lc + ".";
  int points = 0;
  for (size_t i = 0; i < m.instances.size(); ++i) {
    const Cell &ca = m.cells[i][tr[0]], &cb = m.cells[i][tr[1]], &cc = m.cells[i][tr[2]];
    if (!ca.normalised || !cb.normalised || !cc.normalised) continue;
    SimplexPoint s = ProjectToSimplex(*ca.normalised, *cb.normalised, *cc.normalised);
    p.data += CsvNumber(s.x) + "\t" + CsvNumber(s.y) + "\t" + CsvNumber(s.radius) + "\t" +
              std::to_string(m.instances[i].type + 1) + "\t" + m.instances[i].name + "\n";
    ++points;
  }
  if (points == 0) p.data = "?\t?\t?\t1\t-\n";
  p.script = Terminal(p.name, 420, 400) +
             "set size ratio -1\nunset border\nunset xtics\nunset ytics\n"
             "set xrange [-0.2:1.2]\nset yrange [-0.15:1.0]\nset key top left font \",8\"\n"
             "set object 1 polygon from 0,0 to 1,0 to 0.5,0.8660254 to 0,0 fillstyle empty border lc rgb "
             "\"#444444\"\n"
             "set label 1 " +
             GnuplotString(la) +
             " at 0,0 right offset -0.5,-0.8\n"
             "set label 2 " +
             GnuplotString(lb) +
             " at 1,0 left offset 0.5,-0.8\n"
             "set label 3 " +
             GnuplotString(lc) +
             " at 0.5,0.8660254 center offset 0,1\n"
             "set title " +
             GnuplotString(la + " / " + lb + " / " + lc) + "\nset style fill transparent solid 0.45 border\nplot \"" +
             p.name + ".dat\" using 1:2:(0.01+0.06*$3):4 with circles lc variable notitle" +
             TypeKeys(m, "points pt 7") + "\n";
  return p;
}

// The panel of instance `i` at task position `t` in its generations figure:
// one data block per replicate with something evaluated (numbered from
// `block`), and the plot command drawing them.
// The unit of a task's fitness: the rotation task scores degrees turned
// (eq. 3.3), the others metres (eq. 3.1)
std::string FitnessUnit(int task) { return static_cast<Task>(task) == Task::kRotation ? "degrees" : "m"; }

void GenerationPanel(const Model& m, size_t i, size_t t, Plot& p, int& block) {
  std::vector<std::string> series;
  for (const ExperimentRecord& e : m.experiments) {
    if (e.morphology != m.instances[i].name || e.task != m.tasks[t]) continue;
    const auto& gens = m.generations.at(e.index);
    // a series with nothing evaluated yet would leave gnuplot no range
    const bool any = std::any_of(gens.begin(), gens.end(), [](const GenerationStatsRecord& g) {
      return g.best && std::isfinite(*g.best) && g.mean && std::isfinite(*g.mean);
    });
    if (!any) continue;
    if (block) p.data += "\n\n";
    for (const GenerationStatsRecord& g : gens) {
      p.data += std::to_string(g.generation) + "\t" + DataNumber(g.best) + "\t" + DataNumber(g.mean) + "\n";
    }
    const std::string idx = " index " + std::to_string(block++);
    const bool first = series.empty();
    series.push_back("\"" + p.name + ".dat\"" + idx + " using 1:2 with linespoints pt 7 ps 0.4 lc 1 " +
                     (first ? "title \"best\"" : "notitle"));
    series.push_back("\"" + p.name + ".dat\"" + idx + " using 1:3 with lines dt 2 lc 2 " +
                     (first ? "title \"mean\"" : "notitle"));
  }
  p.script += "set title " + GnuplotString(TaskLabel(m.tasks[t])) + "\nset ylabel " +
              GnuplotString("fitness (" + FitnessUnit(m.tasks[t]) + ")") + "\n";
  if (series.empty()) {
    p.script +=
        "set xrange [0:1]\nset yrange [0:1]\nset label 9 \"no generations yet\" at graph 0.5,0.5 center\n"
        "plot NaN notitle\nunset label 9\nset autoscale\n";
  } else {
    p.script += "plot ";
    for (size_t s = 0; s < series.size(); ++s) p.script += (s ? ", " : "") + series[s];
    p.script += "\n";
  }
}

// Best and mean per generation of instance `i`: a panel per task.
Plot GenerationPlot(const Model& m, size_t i) {
  Plot p;
  p.name = "generations_" + std::to_string(i) + "_" + FileToken(m.instances[i].name);
  p.caption = m.instances[i].name + ": best (solid) and mean (dashed) fitness per generation, one line per replicate.";
  const auto [rows, cols] = Layout(m.tasks.size());
  p.script = Terminal(p.name, 320 * cols, 240 * rows) + "set multiplot layout " + std::to_string(rows) + "," +
             std::to_string(cols) + " title " + GnuplotString(m.instances[i].name) +
             "\nset xlabel \"generation\"\nset ylabel \"fitness\"\nset key bottom right font \",8\"\n";
  int last_generation = 0;
  for (const ExperimentRecord& e : m.experiments) {
    if (e.morphology == m.instances[i].name) last_generation = std::max(last_generation, e.generation);
  }
  p.script += "set xtics " + std::to_string(std::max(1, (last_generation + 5) / 6)) + "\n";
  int block = 0;
  for (size_t t = 0; t < m.tasks.size(); ++t) GenerationPanel(m, i, t, p, block);
  p.script += "unset multiplot\n";
  if (block == 0) p.data = "?\t?\t?\n";
  return p;
}

// Best-so-far against evaluations per type at task position `t`, with the
// 95% band over instances (from convergence.csv's rows).
std::optional<Plot> ConvergencePlot(const Model& m, const Analysis& a, size_t t) {
  const int task = m.tasks[t];
  Plot p;
  p.name = "convergence_" + std::to_string(task) + "_" + FileToken(TaskLabel(task));
  p.caption = TaskLabel(task) + ": best fitness so far against evaluations run, mean over instances of a type "
              "with its 95% band (drawn from 3 or more instances; from fewer, none).";
  std::string series;
  int block = 0;
  for (size_t ty = 0; ty < m.types.size(); ++ty) {
    std::string data;
    for (const auto& row : a.replicates.convergence.rows) {
      if (row[0].text != std::to_string(task) || row[2].text != m.types[ty]) continue;
      data += DataNumber(row[6].number) + "\t" + DataNumber(row[7].number) + "\t" +
              DataNumber(row[8].number ? row[8].number : row[7].number) + "\t" +
              DataNumber(row[9].number ? row[9].number : row[7].number) + "\n";
    }
    if (data.empty()) continue;
    p.data += (block ? "\n\n" : "") + data;
    const std::string idx = "\"" + p.name + ".dat\" index " + std::to_string(block++);
    const std::string lc = " lc " + std::to_string(ty + 1);
    series += std::string(series.empty() ? "" : ", ") + idx + " using 1:3:4 with filledcurves" + lc +
              " fs transparent solid 0.2 notitle, " + idx + " using 1:2 with lines lw 2" + lc + " title " +
              GnuplotString(m.types[ty]);
  }
  if (block == 0) return std::nullopt;
  p.script = Terminal(p.name, 560, 360) + "set title " + GnuplotString(TaskLabel(task)) +
             "\nset xlabel \"evaluations run\"\nset ylabel " +
             GnuplotString("best fitness so far (" + FitnessUnit(task) + ")") + "\nset key bottom right\n"
             "set grid\nplot " + series + "\n";
  return p;
}

// Runs gnuplot on every plot's script; fills summary.plots and plot_note.
std::set<std::string> RunGnuplot(const fs::path& plot_dir, const std::vector<Plot>& plots, const std::string& exe,
                                 ReportSummary& summary) {
  std::set<std::string> drawn;
  Gnuplot gnuplot(exe, plot_dir);
  std::string why;
  if (!gnuplot.Probe(why)) {
    summary.plot_note = why;
    return drawn;
  }
  std::error_code ec;
  std::vector<std::string> scripts;
  for (const Plot& p : plots) {
    fs::remove(plot_dir / (p.name + ".svg"), ec);
    scripts.push_back(p.name + ".gp");
  }
  const std::vector<bool> ok = gnuplot.RunAll(scripts, kParallelPlots);
  std::vector<std::string> failed;
  for (size_t i = 0; i < plots.size(); ++i) {
    if (ok[i] && fs::exists(plot_dir / (plots[i].name + ".svg"))) {
      drawn.insert(plots[i].name);
      summary.plots.push_back(std::string(kPlotDir) + "/" + plots[i].name + ".svg");
    } else {
      failed.push_back(plots[i].name);
    }
  }
  if (!failed.empty()) {
    summary.plot_note = std::to_string(failed.size()) + " of " + std::to_string(plots.size()) +
                        " plots failed (see plots/gnuplot.log): ";
    for (size_t i = 0; i < failed.size(); ++i) summary.plot_note += (i ? ", " : "") + failed[i];
  }
  return drawn;
}

}  // namespace

std::vector<Plot> BuildPlots(const Model& m, const Analysis& a) {
  std::vector<Plot> plots;
  AddScorePlots(m, plots);
  for (size_t f = 0; f < FeatureList().size() && !m.tasks.empty(); ++f) {
    if (std::optional<Plot> p = FeaturePlot(m, a, f)) plots.push_back(std::move(*p));
  }
  for (const auto& tr : a.triples) plots.push_back(SimplexPlot(m, tr));
  for (size_t i = 0; i < m.instances.size(); ++i) plots.push_back(GenerationPlot(m, i));
  for (size_t t = 0; t < m.tasks.size(); ++t) {
    if (std::optional<Plot> p = ConvergencePlot(m, a, t)) plots.push_back(std::move(*p));
  }
  AddRobustnessPlots(m, a, plots);
  AddOptimizerPlots(a.optimizers, plots);
  return plots;
}

StatusOr<std::set<std::string>> DrawPlots(const fs::path& plot_dir, const std::vector<Plot>& plots,
                                          const std::string& gnuplot, ReportSummary& summary) {
  // data and scripts always, SVGs when gnuplot runs
  for (const Plot& p : plots) {
    if (Status s = WriteFile(plot_dir / (p.name + ".dat"), p.data); !s.ok()) return s;
    // closing the output completes the SVG before the next script runs
    if (Status s = WriteFile(plot_dir / (p.name + ".gp"), p.script + "unset output\n"); !s.ok()) return s;
  }
  // a fresh log per report
  if (Status s = WriteFile(plot_dir / "gnuplot.log", ""); !s.ok()) return s;
  if (plots.empty()) return std::set<std::string>();  // nothing to draw
  return RunGnuplot(plot_dir, plots, gnuplot, summary);
}

}  // namespace ercs::report
