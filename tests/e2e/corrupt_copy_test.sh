#!/usr/bin/env bash
# Corruption is never silent: copies of a finished ledger with one byte
# flipped are refused with a message naming the damage, never exported as
# if intact. Three kinds of damage: the file header (not a database), a
# B-tree page's header (every open runs PRAGMA quick_check), and a byte of
# a stored gene vector (what `export` and `report` read only after PRAGMA
# integrity_check: the row no longer matches its index). Not covered: a
# flip inside an unindexed value (an evaluation's fitness) is invisible to
# SQLite's checks (docs/guarantees.md, "Corruption").
source "$(dirname "$0")/lib.sh"
SWEEP=$SRC/tests/e2e/tiny.toml
run_sweep "$TMP/done.db" 2 || fail "the sweep failed"
sqlite3 "$TMP/done.db" "PRAGMA wal_checkpoint(TRUNCATE)" >/dev/null
"$BIN/ercs-query" --db "$TMP/done.db" export --csv >"$TMP/intact.csv" || fail "intact export failed"
gene=$(sqlite3 "$TMP/done.db" "SELECT hex(genes) FROM jobs ORDER BY id LIMIT 1")
[ -n "$gene" ] || fail "no gene vector in the ledger"
# offsets: the header's magic, the first byte (page type) of the last page,
# a byte in the middle of the first job's gene vector (the table's or the
# index's copy: either breaks their agreement)
read -r header page gene <<<"$(python3 - "$TMP/done.db" "$gene" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
page_size = int.from_bytes(data[16:18], "big")
last = (len(data) // page_size - 1) * page_size
blob = bytes.fromhex(sys.argv[2])
at = data.find(blob)
assert at > 0, "gene vector not found in the file"
print(3, last, at + len(blob) // 2)
PY
)"
for kind in header page gene; do
  copy=$TMP/$kind.db
  cp "$TMP/done.db" "$copy"
  offset=${!kind}
  orig=$(dd if="$copy" bs=1 skip="$offset" count=1 status=none | od -An -tu1 | tr -d ' ')
  byte=$(( orig ^ 0x5a ))
  printf "\\x$(printf %02x "$byte")" | dd of="$copy" bs=1 seek="$offset" conv=notrunc status=none
  rc=0
  "$BIN/ercs-query" --db "$copy" export --csv >"$TMP/$kind.csv" 2>"$TMP/$kind.err" || rc=$?
  [ "$rc" -ne 0 ] || fail "the copy with a damaged $kind (byte $offset) exported with exit 0"
  grep -qiE "corrupt|malformed|not a database" "$TMP/$kind.err" ||
    fail "the copy with a damaged $kind was refused without naming the damage: $(cat "$TMP/$kind.err")"
  # nor does the master resume it (check says what run would do)
  rc=0
  "$BIN/ercs-master" check --sweep "$SWEEP" --db "$copy" >/dev/null 2>"$TMP/$kind.check" || rc=$?
  [ "$rc" -eq 2 ] || fail "ercs-master check of the copy with a damaged $kind exited $rc, not 2"
  rc=0
  run_sweep "$copy" 1 || rc=$?
  [ "$rc" -eq 2 ] || fail "ercs-master run on the copy with a damaged $kind exited $rc, not 2"
  echo "$kind: export, check and run refused ($(head -c 100 "$TMP/$kind.err"))"
done
echo "ok: every damaged copy was refused, naming the damage"
