#!/usr/bin/env bash
# Runs the two small sweeps the replay tests read, with the real ercs-master
# and one local worker on a free loopback port: DIR/tiny.db (tests/e2e/tiny.toml)
# and DIR/scenes.db (tests/replay/scenes.toml). Usage: make_dbs.sh DIR
source "$(dirname "$0")/../lib.sh"
BIN=${ERCS_BIN_DIR:?ERCS_BIN_DIR must point at the build bin folder}
SRC=${ERCS_SOURCE_DIR:?ERCS_SOURCE_DIR must point at the source tree}
DIR=${1:?usage: make_dbs.sh DIR}
mkdir -p "$DIR"
need_tool sqlite3
for pair in "tiny:$SRC/tests/e2e/tiny.toml" "scenes:$SRC/tests/replay/scenes.toml"; do
  name=${pair%%:*} sweep=${pair#*:}
  rm -f "$DIR/$name.db" "$DIR/$name.db-wal" "$DIR/$name.db-shm" "$DIR/$name.db.lock"
  if ! "$BIN/ercs-master" run --sweep "$sweep" --db "$DIR/$name.db.tmp" --local-workers 1 \
       --bind "tcp://127.0.0.1:$(free_port)" >"$DIR/$name.log" 2>&1; then
    echo "make_dbs.sh: the $name sweep failed; log:" >&2
    tail -20 "$DIR/$name.log" >&2
    exit 1
  fi
  # a single self-contained file (WAL folded in) that tests may copy
  sqlite3 "$DIR/$name.db.tmp" ".backup '$DIR/$name.db'"
  rm -f "$DIR/$name.db.tmp"*
done
echo "make_dbs.sh: wrote $DIR/tiny.db and $DIR/scenes.db"
