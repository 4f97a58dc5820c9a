# ercs_db: the SQLite ledger, and the ercs-query binary.
add_library(ercs_db
  gene_blob.cc
  ledger.cc
  query.cc
  report.cc
  report_gaits.cc
  schema.cc
  subprocess.cc)
target_link_libraries(ercs_db
  PUBLIC ercs_common
  PRIVATE SQLite::SQLite3 spdlog::spdlog CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(ercs-query query_main.cc)
target_link_libraries(ercs-query PRIVATE ercs_db)
