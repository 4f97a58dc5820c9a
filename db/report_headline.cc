// The report's first screen (issue 32 item 3): this sweep's morphology x task
// map of normalised scores (eq. 4.1) beside the report's own Tables A.1-A.3
// normalised the same way, and the verdicts on the report's claims at the
// sweep's own budget, each in a compact table.
#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>

#include "common/task.h"
#include "db/report_internal.h"

namespace ercs::report {

extern const std::string_view kReportTablesA1A3;  // generated: docs/results/report/tables-A1-A3.csv

namespace {

// (morphology, task) -> the report's normalised score F', as printed.
std::map<std::pair<std::string, int>, double> ReportNormalised() {
  std::map<std::pair<std::string, int>, double> out;
  std::istringstream in{std::string(kReportTablesA1A3)};
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.starts_with("morphology,")) continue;
    std::vector<std::string> f;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) f.push_back(cell);
    if (f.size() < 5) continue;
    out[{f[0], std::stoi(f[1])}] = std::stod(f[4]);
  }
  return out;
}

// A cell shaded by its normalised score in [0, 1] (darker is better).
std::string HeatCell(std::optional<double> v) {
  if (!v) return "<td class=\"heat none\">&ndash;</td>";
  char buf[160];
  std::snprintf(buf, sizeof buf, "<td class=\"heat\" style=\"background:hsl(150,55%%,%.0f%%)\">%.2f</td>",
                95 - 55 * std::clamp(*v, 0.0, 1.0), *v);
  return buf;
}

std::string HeatTable(const Model& m, const std::string& id, const std::string& caption,
                      const std::function<std::optional<double>(size_t instance, size_t task)>& value) {
  std::string out = "<table class=\"heatmap\" id=\"" + id + "\"><caption>" + caption + "</caption><tr><th></th>";
  for (int t : m.tasks) out += "<th>" + Html(TaskLabel(t)) + "</th>";
  out += "</tr>\n";
  for (size_t i = 0; i < m.instances.size(); ++i) {
    out += "<tr><th>" + Html(m.instances[i].name) + "</th>";
    for (size_t t = 0; t < m.tasks.size(); ++t) out += HeatCell(value(i, t));
    out += "</tr>\n";
  }
  return out + "</table>";
}

}  // namespace

std::string HeadlineSection(const Model& m, const Analysis& a) {
  const auto report = ReportNormalised();
  std::string out = "<div id=\"headline\">\n<div class=\"maps\">\n";
  out += HeatTable(m, "headline-map", "This sweep: best score per (morphology, task), normalised per task (eq. 4.1)",
                   [&](size_t i, size_t t) { return m.cells[i][t].normalised; });
  bool any_report = false;
  for (const Instance& inst : m.instances) {
    for (int t : m.tasks) any_report = any_report || report.count({inst.name, t}) != 0;
  }
  if (any_report) {
    out += HeatTable(m, "report-map", "The report's Tables A.1-A.3, normalised the same way (as printed)",
                     [&](size_t i, size_t t) -> std::optional<double> {
                       auto it = report.find({m.instances[i].name, m.tasks[t]});
                       if (it == report.end()) return std::nullopt;
                       return it->second;
                     });
  }
  out += "</div>\n";
  const ReplicateAnalysis& r = a.replicates;
  if (!r.budgets.empty()) {
    const BudgetFindings& f = r.budgets.back();
    out += "<table class=\"verdicts-summary\" id=\"verdicts-summary\"><caption>Verdicts on the report's claims at " +
           Html(f.Label()) + ": " + std::to_string(f.holds) + " hold, " + std::to_string(f.fails) + " fail, " +
           std::to_string(f.undecided) + " undecided (<a href=\"#verdicts\">evidence below</a>)</caption>"
           "<tr><th>claim</th><th>report</th><th>this sweep</th><th>verdict</th></tr>\n";
    for (const auto& row : f.verdicts.rows) {
      if (row.size() < 5) continue;
      const std::string& verdict = row[4].text;
      out += "<tr><td>" + Html(row[1].text) + "</td><td>" + Html(row[2].text) + "</td><td>" + Html(row[3].text) +
             "</td><td class=\"verdict " + Html(verdict) + "\">" + Html(verdict) + "</td></tr>\n";
    }
    out += "</table>\n";
  }
  return out + "</div>\n";
}

}  // namespace ercs::report
