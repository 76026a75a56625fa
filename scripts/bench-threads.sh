#!/usr/bin/env bash
# Thread scaling (docs/benchmarks.md, "Threads"): the drum of `bionicwear
# bench` and a full-width S3 chute study (studies/bench/s3_full_width.toml,
# smooth and group 2 one after the other) at 1 and 2 OpenMP threads, REPS
# rounds, the thread counts alternating.  Prints one JSON object: every
# run's speed / wall time, the medians, the 2-thread / 1-thread ratios
# (drum_scaling, s3_scaling), whether the chute's wear came out bitwise the
# same on both thread counts, and the machine's ceiling: two single-thread
# drums run at once on CPUs 0 and 1, their summed speed over one alone
# (machine_ceiling; 2.0 on two free cores, less when a virtual CPU is
# shared with another guest).
#
#   scripts/bench-threads.sh                    # REPS=1
#   REPS=2 BIN=build/bionicwear scripts/bench-threads.sh
#
# Environment: BIN (build/bionicwear), REPS (1), STUDY (the S3 study),
# SKIP_DRUM=1 / SKIP_CHUTE=1 (leave one out), WORK (a new mktemp -d folder).
# Exit status: 0; 1 when a run fails or the chute's wear differs between
# thread counts.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# Waiting threads sleep instead of spinning (kept if the environment sets
# it): spinning ran the drum at 1.11-1.46x one thread here, sleeping at
# 1.51-1.61x (docs/benchmarks.md, "Threads").
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
BIN=${BIN:-$ROOT/build/bionicwear}
[[ $BIN == /* ]] || BIN=$PWD/$BIN
STUDY=${STUDY:-$ROOT/studies/bench/s3_full_width.toml}
REPS=${REPS:-1}
WORK=${WORK:-$(mktemp -d)}
mkdir -p "$WORK"
command -v python3 >/dev/null || { echo "bench-threads.sh: needs python3" >&2; exit 2; }
[ -x "$BIN" ] || { echo "bench-threads.sh: no binary at $BIN (build first or set BIN)" >&2; exit 2; }

for rep in $(seq 1 "$REPS"); do
  if [ "${SKIP_DRUM:-0}" != 1 ] && command -v taskset >/dev/null; then
    # The machine's own ceiling: two single-thread drums at once, one per
    # CPU.  Their summed speed over one alone is the most two threads can
    # give here (a virtual CPU shared with another guest runs slower).
    echo "round $rep: two single-thread drums at once (CPUs 0 and 1)" >&2
    OMP_NUM_THREADS=1 taskset -c 0 "$BIN" bench --threads 1 --json > "$WORK/pair_r${rep}_c0.json" &
    OMP_NUM_THREADS=1 taskset -c 1 "$BIN" bench --threads 1 --json > "$WORK/pair_r${rep}_c1.json"
    wait
  fi
  for n in 1 2; do
    if [ "${SKIP_DRUM:-0}" != 1 ]; then
      echo "round $rep: drum, $n thread(s)" >&2
      OMP_NUM_THREADS=$n "$BIN" bench --threads "$n" --json > "$WORK/drum_r${rep}_t$n.json"
    fi
    if [ "${SKIP_CHUTE:-0}" != 1 ]; then
      echo "round $rep: full-width S3, $n thread(s)" >&2
      rm -rf "$WORK/s3_r${rep}_t$n"
      t0=$(date +%s.%N)
      OMP_NUM_THREADS=$n "$BIN" study "$STUDY" --jobs 1 --quiet -o "$WORK/s3_r${rep}_t$n" > "$WORK/s3_r${rep}_t$n.log" 2>&1
      t1=$(date +%s.%N)
      echo "$t0 $t1" > "$WORK/s3_r${rep}_t$n.time"
    fi
  done
done

python3 - "$WORK" "$REPS" <<'PY'
import glob, json, os, statistics, sys
work, reps = sys.argv[1], int(sys.argv[2])
out = {"work": work, "reps": reps, "omp_wait_policy": os.environ.get("OMP_WAIT_POLICY"), "rounds": []}
ok = True
def med(v):
    return statistics.median(v) if v else None
drum = {1: [], 2: []}
chute = {1: [], 2: []}
wear = {1: [], 2: []}
for rep in range(1, reps + 1):
    rnd = {"round": rep}
    for n in (1, 2):
        f = f"{work}/drum_r{rep}_t{n}.json"
        if os.path.exists(f):
            d = json.load(open(f))
            drum[n].append(d["particle_steps_per_s"])
            rnd[f"drum_{n}"] = d["particle_steps_per_s"]
        s = f"{work}/s3_r{rep}_t{n}"
        if os.path.exists(f"{s}/summary.json"):
            summ = json.load(open(f"{s}/summary.json"))
            t0, t1 = map(float, open(f"{s}.time").read().split())
            chute[n].append(t1 - t0)
            rnd[f"s3_wall_{n}"] = t1 - t0
            w, steps, sec = [], 0.0, 0.0
            for rj in sorted(glob.glob(f"{s}/cases/*/result.json")):
                r = json.load(open(rj))["result"]
                w.append(repr(r["archard_m3"]))
                steps += r["particle_steps"]
                sec += r["wall_time_s"]
            rnd[f"s3_particle_steps_per_s_{n}"] = steps / sec if sec > 0 else None
            wear[n].append(w)
            rnd[f"s3_wear_{n}"] = w
    pair = [f"{work}/pair_r{rep}_c{c}.json" for c in (0, 1)]
    if all(os.path.exists(f) for f in pair):
        rnd["pair_cpu0"], rnd["pair_cpu1"] = (json.load(open(f))["particle_steps_per_s"] for f in pair)
        if "drum_1" in rnd:
            rnd["machine_ceiling"] = (rnd["pair_cpu0"] + rnd["pair_cpu1"]) / rnd["drum_1"]
    for a, b, key in ((drum[1], drum[2], "drum_scaling"), (chute[2], chute[1], "s3_scaling")):
        if len(a) == rep and len(b) == rep:
            rnd[key] = b[-1] / a[-1]
    out["rounds"].append(rnd)
if drum[1]:
    out["drum_1"], out["drum_2"] = med(drum[1]), med(drum[2])
    out["drum_scaling"] = med([r["drum_scaling"] for r in out["rounds"] if "drum_scaling" in r])
    ceil = [r["machine_ceiling"] for r in out["rounds"] if "machine_ceiling" in r]
    if ceil:
        out["machine_ceiling"] = med(ceil)
if chute[1]:
    out["s3_wall_1"], out["s3_wall_2"] = med(chute[1]), med(chute[2])
    out["s3_scaling"] = med([r["s3_scaling"] for r in out["rounds"] if "s3_scaling" in r])
    flat = [w for n in (1, 2) for w in wear[n]]
    out["s3_bitwise_same"] = all(w == flat[0] for w in flat)
    ok = ok and out["s3_bitwise_same"]
print(json.dumps(out, indent=1))
sys.exit(0 if ok else 1)
PY
