# db/: two libraries and the ercs-query binary.
#
# ercs_ledger: the SQLite ledger (schema and migrations, the Ledger, gene
# blobs). The master writes it; replay and the benchmarks read it.
add_library(ercs_ledger
  gene_blob.cc
  ledger.cc
  ledger_extras.cc
  ledger_read.cc
  ledger_trust.cc
  schema.cc)
ercs_include_root(ercs_ledger db)
target_link_libraries(ercs_ledger
  PUBLIC ercs_common
  PRIVATE ercs_os SQLite::SQLite3 spdlog::spdlog)

# ercs_query: read-only reports over a ledger (ercs-query's commands, the
# report's tables, plots and page, its gaits replayed by ercs-worker child
# processes). Never linked by the master or the worker.
set(ERCS_REFERENCE_CC ${CMAKE_CURRENT_BINARY_DIR}/report_reference.cc)
add_custom_command(
  OUTPUT ${ERCS_REFERENCE_CC}
  COMMAND ${CMAKE_COMMAND} -DOUT=${ERCS_REFERENCE_CC} -DCSV=${CMAKE_SOURCE_DIR}/docs/results/report/tables-A1-A3.csv
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_reference.cmake
  DEPENDS ${CMAKE_SOURCE_DIR}/docs/results/report/tables-A1-A3.csv ${CMAKE_CURRENT_SOURCE_DIR}/embed_reference.cmake
  COMMENT "Embedding the report's Tables A.1-A.3" VERBATIM)
add_library(ercs_query
  ${ERCS_REFERENCE_CC}
  query.cc
  report.cc
  report_bodies.cc
  report_data.cc
  report_findings.cc
  report_gaits.cc
  report_headline.cc
  report_page.cc
  report_plots.cc
  report_optimizers.cc
  report_robustness.cc
  report_tables.cc
  replay_job.cc
  robustness.cc
  serve.cc
  serve_page.cc)
target_link_libraries(ercs_query
  PUBLIC ercs_ledger ercs_proto
  PRIVATE ercs_os ercs_dashboard_script CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)

add_executable(ercs-query query_main.cc)
target_link_libraries(ercs-query PRIVATE ercs_query)
