#!/bin/bash
# Farm benchmark (docs/optimize.md): 8 candidates x 0.5 s sleep, 1 rank vs
# 2 ranks, 3 repetitions each.  Usage: bench_farm.sh [path/to/bionicwear]
set -euo pipefail
BW=${1:-build/bionicwear}
STUDY=$(dirname "$0")/bench_sleep_sweep.toml
TMP=$(mktemp -d)
for rep in 1 2 3; do
  for n in 1 2; do
    out=$TMP/r${rep}_n$n
    t0=$(date +%s.%N)
    if [ $n -eq 1 ]; then
      "$BW" sweep "$STUDY" -o "$out" --no-plots -q
    else
      mpirun --allow-run-as-root --oversubscribe -n $n "$BW" sweep "$STUDY" -o "$out" --no-plots -q
    fi
    t1=$(date +%s.%N)
    python3 - "$out/summary.json" "$n" "$t0" "$t1" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
proc = float(sys.argv[4]) - float(sys.argv[3])
print(f"ranks {sys.argv[2]}: run wall {s['wall_s']:.3f} s, process wall {proc:.3f} s, "
      f"eval sum {s['eval_wall_s']:.3f} s, coordinator {s['coordinator_s']*1000:.1f} ms "
      f"({100*s['coordinator_s']/s['eval_wall_s']:.2f} % of evaluation time)")
PY
  done
done
rm -rf "$TMP"
