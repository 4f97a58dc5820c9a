#!/usr/bin/env bash
# The drive ratio's pre-registered calibration (docs/simulation.md, "Drive"):
# ercs-bench-sensitivity over the spring grid and the servo at three GA
# seeds, the motionless gate, then tests/bench/drive_calibration.py.
#
#   tests/bench/drive_calibration.sh OUT_DIR [extra ercs-bench-sensitivity options]
#
# RATIOS (default "0.1 0.316 1 3.16 10 31.6 100") and SEEDS (default
# "2009 2010 2011") override the grid and the seeds. Each seed's scores are
# kept in OUT_DIR, so a seed already done is not run again.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:?usage: $0 OUT_DIR [bench options]}
shift
bin=${ERCS_BIN:-build/bin}
ratios=${RATIOS:-"0.1 0.316 1 3.16 10 31.6 100"}
seeds=${SEEDS:-"2009 2010 2011"}
mkdir -p "$out"
variants=()
for r in $ratios; do variants+=(--variant "spring-$r:drive=spring,ratio=$r"); done
scores=()
for seed in $seeds; do
  f="$out/scores-$seed.csv"
  if [ ! -s "$f" ]; then
    start=$SECONDS
    "$bin/ercs-bench-sensitivity" --seed "$seed" --noise-seeds 0 "${variants[@]}" --scores "$f.tmp" "$@" \
      > "$out/bench-$seed.txt"
    mv "$f.tmp" "$f"
    echo "seed $seed: $((SECONDS - start)) s" | tee -a "$out/wall-times.txt"
  fi
  scores+=("$f")
done
# the motionless gate: snake-1 with every frequency gene 0 (the drive is off)
m="$out/motionless.csv"
echo "drive_ratio,task,fitness" > "$m"
for r in servo $ratios; do
  for t in level weighted; do
    drive=()
    [ "$r" = servo ] || drive=(--drive spring --drive-ratio "$r")
    fit=$("$bin/ercs-worker" eval --morphology snake-1 --task "$t" --genes 0,0.5,0.5,0.5 "${drive[@]}" |
          python3 -c 'import json,sys; print(json.load(sys.stdin)["fitness"])')
    echo "$r,$t,$fit" >> "$m"
  done
done
python3 tests/bench/drive_calibration.py "${scores[@]}" --motionless "$m" --out "$out"
