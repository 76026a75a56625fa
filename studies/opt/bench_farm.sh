#!/bin/bash
# Farm benchmark (docs/benchmarks.md, "MPI farm"): one study run on 1 rank
# and on 2 ranks, REPS times each, alternating.  Prints per run the run wall,
# the evaluations' summed and mean wall (a mean that grows with the ranks:
# the evaluations slow each other down, e.g. sharing memory bandwidth), the
# coordinator's time and the wall time of the largest batch (summary.json
# `batches`: a generation, without the baselines before it).
# With CEILING=1 each repetition also runs two 1-rank copies of the study at
# once, pinned to CPUs 0 and 1 (taskset): T1/Ta + T1/Tb, from their walls
# and the 1-rank run's, is the most any 2-rank run can gain on this machine
# at that time (2.0 on two free cores; less when a virtual CPU is shared).
# Usage: bench_farm.sh [path/to/bionicwear] [study.toml] [REPS]
#   default study: bench_sleep_sweep.toml (8 candidates x 0.5 s sleep)
#   the DEM:       bench_farm_dem.toml (one NSGA-II generation of 8 chute cases)
# Every rank runs one OpenMP thread (OMP_NUM_THREADS, default 1), so that
# the runs compare ranks, not a 1-rank run on all cores' threads.
set -euo pipefail
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}
BW=$(realpath "${1:-build/bionicwear}")
STUDY=$(realpath "${2:-$(dirname "$0")/bench_sleep_sweep.toml}")
REPS=${3:-3}
command -v python3 >/dev/null || { echo "bench_farm.sh: needs python3" >&2; exit 2; }
CMD=optimize
grep -q '^\[sweep\]' "$STUDY" && CMD=sweep
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for rep in $(seq 1 "$REPS"); do
  for n in 1 2; do
    out=$TMP/r${rep}_n$n
    t0=$(date +%s.%N)
    if [ "$n" -eq 1 ]; then
      "$BW" "$CMD" "$STUDY" -o "$out" --no-plots -q
    else
      mpirun --allow-run-as-root --oversubscribe -x OMP_NUM_THREADS -n "$n" "$BW" "$CMD" "$STUDY" -o "$out" --no-plots -q
    fi
    t1=$(date +%s.%N)
    python3 - "$out" "$n" "$t0" "$t1" <<'PY'
import json, sys
out, n, t0, t1 = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
s = json.load(open(f"{out}/summary.json"))
walls = []
for line in open(f"{out}/history.jsonl"):
    r = json.loads(line)
    walls.append(r.get("eval", {}).get("wall_s", 0.0) or 0.0)
# the largest batch: a sweep's grid, a population's generation
big = max(s.get("batches", []), key=lambda b: b["evaluated"], default=None)
gen = (f", largest batch {big['evaluated']} evaluations in {big['wall_s']:.2f} s"
       if big else "")
print(f"ranks {n}: run wall {s['wall_s']:.2f} s (process {t1 - t0:.2f} s), {len(walls)} evaluations: "
      f"summed {sum(walls):.2f} s, mean {sum(walls) / max(1, len(walls)):.2f} s, "
      f"coordinator {s['coordinator_s'] * 1000:.1f} ms{gen}", flush=True)
PY
  done
  if [ "${CEILING:-0}" = 1 ]; then
    t0=$(date +%s.%N)
    taskset -c 0 "$BW" "$CMD" "$STUDY" -o "$TMP/r${rep}_c0" --no-plots -q &
    taskset -c 1 "$BW" "$CMD" "$STUDY" -o "$TMP/r${rep}_c1" --no-plots -q
    wait
    python3 - "$TMP/r${rep}_n1" "$TMP/r${rep}_c0" "$TMP/r${rep}_c1" <<'PY'
import json, sys
one, a, b = (json.load(open(f"{d}/summary.json"))["wall_s"] for d in sys.argv[1:4])
print(f"ceiling: two 1-rank runs at once on CPUs 0 and 1: {a:.2f} s and {b:.2f} s against {one:.2f} s alone, "
      f"at most {one / a + one / b:.2f}x from a second rank now", flush=True)
PY
  fi
done
