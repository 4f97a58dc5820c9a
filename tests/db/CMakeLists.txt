# tests/db: the ledger and ercs-query.
ercs_add_test(ercs_db_test
  SOURCES gene_blob_test.cc ledger_test.cc ledger_jobs_test.cc ledger_migration_test.cc ledger_extras_test.cc query_test.cc report_test.cc
  LIBS ercs_query SQLite::SQLite3 nlohmann_json::nlohmann_json
  LABELS db)
# BinaryExitsWith2OnErrors runs the real ercs-query.
add_dependencies(ercs_db_test ercs-query)
