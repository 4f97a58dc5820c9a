// The report's tables as text: number formats, cells, and the CSV files.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "common/task.h"
#include "db/csv.h"
#include "db/report_internal.h"

namespace ercs::report {

std::string Format(const char* format, double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string CsvNumber(double v) { return Format("%.12g", v); }
std::string PageNumber(double v) { return Format("%.4g", v); }

std::string TaskLabel(int task) {
  if (task >= 0 && task < kNumTasks) return std::string(TaskName(static_cast<Task>(task)));
  return "task " + std::to_string(task);
}

std::string Html(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string ShellWord(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./=+:,") ==
                        std::string::npos) {
    return s;
  }
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string Value::Csv() const { return number ? CsvNumber(*number) : text; }

std::string Value::Page() const {
  if (number) return Format(page_format, *number);
  return page_text.empty() ? text : page_text;
}

bool Value::IsNumeric() const {
  return number.has_value() || (!text.empty() && text.find_first_not_of("-0123456789") == std::string::npos);
}

std::string Table::Csv() const {
  std::string out;
  for (size_t c = 0; c < header.size(); ++c) out += (c ? "," : "") + CsvField(header[c]);
  out += '\n';
  for (const auto& row : rows) {
    for (size_t c = 0; c < row.size(); ++c) out += (c ? "," : "") + CsvField(row[c].Csv());
    out += '\n';
  }
  return out;
}

Status WriteFile(const std::filesystem::path& path, const std::string& content) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (f) f << content;
  if (f) f.close();
  if (!f) return Status::IOError("cannot write report: cannot write " + path.string() + ": " + std::strerror(errno));
  return OkStatus();
}

Status WriteTables(const std::filesystem::path& out, const Analysis& a, std::vector<std::string>& written) {
  for (const Table* t : AllTables(a)) {
    if (Status s = WriteFile(out / t->file, t->Csv()); !s.ok()) return s;
    written.push_back(t->file);
  }
  return OkStatus();
}

}  // namespace ercs::report
