#!/usr/bin/env bash
# The body search's finding (issue 30; the report's §5.2 question): do
# evolved champions beat the best of the 12 hand-drawn bodies at the same
# inner budget, and are they more symmetric or simpler than generation 0?
# The protocol is docs/study.md, "Evolved bodies (pre-registered)":
#
#  1. For each task T and replicate r = 1..R, a body search (generation 0 the
#     12 hand-drawn bodies, POP bodies x GENS outer generations, each body's
#     controllers searched by the report's GA, population 10 x 10
#     generations) with seed 2016 + r.
#  2. Its champion: the fittest body of the last outer generation (ties: the
#     lowest index).
#  3. Out of sample, per task: one ordinary sweep of the 12 hand-drawn bodies
#     and the R champions with FRESH new replicates of the same inner search
#     (seed 7001, so no inner search of step 1 is reused). A body's score is
#     the mean of its replicates' best fitness; the best hand-drawn body is
#     the one with the highest such mean (it gets the selection, which favours
#     the hand-drawn side).
#  4. Statistics (tests/bench/body_finding.py): each champion minus the best
#     hand-drawn body, the Welch 95% interval over the fresh replicates, and
#     the mean over the R champions; traits (parts, spines, mirror symmetry)
#     of the last generation's population minus generation 0's per search,
#     with a t interval over the searches.
#
#   tests/bench/body_finding.sh OUT [--db DB] [--tasks "level rough"]
#       [--replicates R] [--population POP] [--generations GENS] [--fresh F]
#       [--inner-population P] [--inner-generations G] [--seconds S]
#       [--workers N] [--inherit] [--names PREFIX]
#
# Defaults: tasks level and rough, R = 3, POP = 12, GENS = 8, F = 5, the
# report's 10 x 10 inner GA, 2 workers. --inherit sets the searches'
# inherit_genes (a child starts from its parent's best genes); --names
# prefixes the sweeps' names (default "bodies"), so that two variants share
# one database (the hand-drawn bodies' fresh runs are then reused). OUT receives the tables and a
# summary; DB (default OUT/bodies.db) holds every search and may be resumed
# by running the same command again.
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BIN=${ERCS_BIN_DIR:-$ROOT/build/bin}
usage() {
  echo "usage: $0 OUT [--db DB] [--tasks \"T ...\"] [--replicates R] [--population POP] [--generations GENS]" \
    "[--fresh F] [--inner-population P] [--inner-generations G] [--seconds S] [--workers N]" >&2
  exit 2
}
[ $# -ge 1 ] || usage
OUT=$1; shift
DB=""
TASKS="level rough"
REPLICATES=3
POPULATION=12
GENERATIONS=8
FRESH=5
INNER_POP=10
INNER_GENS=10
SECONDS_LINE=""
WORKERS=2
INHERIT=""
PREFIX=bodies
while [ $# -gt 0 ]; do
  case $1 in
    --inherit) INHERIT="inherit_genes = true"; shift; continue ;;
  esac
  [ $# -ge 2 ] || usage
  case $1 in
    --names) PREFIX=$2 ;;
    --db) DB=$2 ;;
    --tasks) TASKS=$2 ;;
    --replicates) REPLICATES=$2 ;;
    --population) POPULATION=$2 ;;
    --generations) GENERATIONS=$2 ;;
    --fresh) FRESH=$2 ;;
    --inner-population) INNER_POP=$2 ;;
    --inner-generations) INNER_GENS=$2 ;;
    --seconds) SECONDS_LINE="locomotion_seconds = $2" ;;
    --workers) WORKERS=$2 ;;
    *) usage ;;
  esac
  shift 2
done
for n in "$REPLICATES" "$POPULATION" "$GENERATIONS" "$FRESH" "$INNER_POP" "$INNER_GENS" "$WORKERS"; do
  case $n in '' | *[!0-9]*) echo "body_finding.sh: '$n' is not a count" >&2; exit 2 ;; esac
done
mkdir -p "$OUT/files" "$OUT/champions" "$OUT/raw"
OUT=$(cd "$OUT" && pwd)
DB=${DB:-$OUT/bodies.db}
BUILTINS='"snake-0", "snake-1", "snake-2", "snake-3", "starfish-0", "starfish-1", "starfish-2", "starfish-3",
  "insect-0", "insect-1", "insect-2", "insect-3"'

# The shared body of every file: the inner search and the simulation.
common() {
  cat <<EOF
experiment_seeds = "identity"
tasks = ["$1"]

[ga]
population = $INNER_POP
generations = $INNER_GENS
elitism = 2
EOF
  if [ -n "$SECONDS_LINE" ]; then printf '\n[simulation]\n%s\n' "$SECONDS_LINE"; fi
}

run_master() {  # FILE LOG
  local t0 t1
  t0=$(date +%s)
  "$BIN/ercs-master" run --sweep "$1" --db "$DB" --local-workers "$WORKERS" >>"$2" 2>&1 ||
    { echo "body_finding.sh: $1 failed; its log's tail:" >&2; tail -20 "$2" >&2; exit 1; }
  t1=$(date +%s)
  echo "$(basename "$1") $((t1 - t0))" >>"$OUT/wall_seconds.txt"
}

: >"$OUT/wall_seconds.txt"
: >"$OUT/searches.txt"
for task in $TASKS; do
  champions=()
  for r in $(seq 1 "$REPLICATES"); do
    name="$PREFIX-$task-r$r"
    file=$OUT/files/$name.toml
    {
      echo "name = \"$name\""
      echo "seed = $((2016 + r))"
      echo "morphologies = [$BUILTINS]"
      echo "replicates = 1"
      common "$task"
      printf '\n[body_search]\npopulation = %s\ngenerations = %s\nelitism = 2\n%s\n' "$POPULATION" "$GENERATIONS" "$INHERIT"
    } >"$file"
    run_master "$file" "$OUT/master.log"
    "$BIN/ercs-query" --db "$DB" bodies --search "$name" --json >"$OUT/bodies-$name.json"
    for g in $(seq 0 $((GENERATIONS - 1))); do
      "$BIN/ercs-query" --db "$DB" --sweep "$name.g$g" best --json >"$OUT/raw/$name.g$g.json"
    done
    champion=$(python3 - "$OUT/bodies-$name.json" "$((GENERATIONS - 1))" <<'EOF'
import json, sys
bodies = [b for b in json.load(open(sys.argv[1])) if b["generation"] == int(sys.argv[2]) and b["fitness"] is not None]
best = max(bodies, key=lambda b: (b["fitness"], -b["index"]))
print(best["body"])
EOF
)
    "$BIN/ercs-query" --db "$DB" body "$champion" >"$OUT/champions/$champion.ercs"
    echo "$task $r $name $champion" >>"$OUT/searches.txt"
    # a hand-drawn body that survived runs fresh under its hash name too
    # (generation 0's bodies are named by their hash): its own replicates
    champions+=("\"$OUT/champions/$champion.ercs\"")
  done
  # Out of sample: the hand-drawn bodies and the champions, fresh replicates.
  fresh=$OUT/files/$PREFIX-fresh-$task.toml
  list=""
  if [ ${#champions[@]} -gt 0 ]; then list=", $(printf '%s\n' "${champions[@]}" | sort -u | paste -sd, -)"; fi
  {
    echo "name = \"$PREFIX-fresh-$task\""
    echo "seed = 7001"
    echo "morphologies = [$BUILTINS$list]"
    echo "replicates = $FRESH"
    common "$task"
  } >"$fresh"
  run_master "$fresh" "$OUT/master.log"
  "$BIN/ercs-query" --db "$DB" --sweep "$PREFIX-fresh-$task" best --json >"$OUT/fresh-$task.json"
done
python3 "$HERE/body_finding.py" "$OUT"
