ercs_add_test(ercs_findings_test SOURCES findings_test.cc LIBS ercs_common LABELS unit)
