# Writes a C++ file holding the report's Tables A.1-A.3
# (docs/results/report/tables-A1-A3.csv, as printed) as a string, for the
# report's headline (report_headline.cc).
file(READ ${CSV} text)
file(WRITE ${OUT} "// Generated from docs/results/report/tables-A1-A3.csv; do not edit.\n#include <string_view>\nnamespace ercs::report {\nextern const std::string_view kReportTablesA1A3;\nconst std::string_view kReportTablesA1A3 = R\"CSV(${text})CSV\";\n}  // namespace ercs::report\n")
