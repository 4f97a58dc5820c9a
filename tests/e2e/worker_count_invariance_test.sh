#!/usr/bin/env bash
# The same sweep with 1 and with 2 workers gives an identical export.
source "$(dirname "$0")/lib.sh"
reference_export
run_sweep "$TMP/two.db" 2 || fail "two-worker run failed"
export_csv "$TMP/two.db" >"$TMP/two.csv"
cmp "$TMP/reference.csv" "$TMP/two.csv" || fail "exports differ between 1 and 2 workers"
[ "$(wc -l <"$TMP/reference.csv")" -gt 10 ] || fail "export is suspiciously short"
[ "$(stat "$TMP/two.db" quarantined)" -eq 0 ] || fail "jobs were quarantined"
echo "ok: identical exports ($(wc -l <"$TMP/reference.csv") lines)"
