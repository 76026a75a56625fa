#!/usr/bin/env bash
# Side-by-side drum benchmark: `bionicwear bench` against LIGGGHTS 3.8 on the
# same drum (bench/liggghts/in.drum), at 1 and 2 cores. Prints one JSON
# object on stdout; logs and intermediate files stay in $WORK.
# docs/benchmarks-liggghts.md describes the deck and the figures.
#
#   scripts/bench-liggghts.sh                # defaults below
#   STEPS=2000 NSETTLE=10000 BIN=build/bionicwear scripts/bench-liggghts.sh
#   REPS=3 scripts/bench-liggghts.sh         # three rounds, medians reported
#
# Environment (defaults are `bionicwear bench`'s):
#   BIN          bionicwear binary (build/bionicwear, relative to the repository)
#   STEPS        timed steps (5000)
#   NSETTLE      steps at rest before the drum starts: 80 % under 50 g, 20 % under 1 g (10000)
#   NWARM        steps after the drum starts, before the timed block (200)
#   PARTICLES    spheres (20000)
#   SEED         seed of the fill (1)
#   REPS         rounds of the four timed runs (1); each round runs LIGGGHTS and
#                bionicwear at 1 core, then both at 2 cores, one right after the
#                other.  The speeds reported are the medians over the rounds, the
#                ratios the medians of each round's own ratios (a round's two runs
#                are minutes apart, so the machine's drift cancels better); every
#                round's figures are listed too.
#   CONTACT_TOL  largest relative difference of the contacts per particle (0.15)
#   THERMO       LIGGGHTS sampling interval of the contacts in the timed block (100)
#   WORK         folder for the logs (a new mktemp -d folder)
#   LIGGGHTS     LIGGGHTS binary (liggghts);  MPIRUN (mpirun --allow-run-as-root)
#
# Exit status: 0; 1 when a run fails; 2 when the contacts per particle of the
# two codes differ by more than CONTACT_TOL (the JSON is printed first).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
DECK=$ROOT/bench/liggghts
# OpenMP threads that wait in a barrier sleep instead of spinning: on this
# virtual machine spinning threads ran the drum at 1.11-1.46x one thread,
# sleeping ones at 1.51-1.61x (docs/benchmarks.md, "Threads").  An
# OMP_WAIT_POLICY set in the environment is kept.
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
BIN=${BIN:-$ROOT/build/bionicwear}
[[ $BIN == /* ]] || BIN=$PWD/$BIN
STEPS=${STEPS:-5000}
NSETTLE=${NSETTLE:-10000}
NWARM=${NWARM:-200}
PARTICLES=${PARTICLES:-20000}
SEED=${SEED:-1}
CONTACT_TOL=${CONTACT_TOL:-0.15}
THERMO=${THERMO:-100}
LIGGGHTS=${LIGGGHTS:-liggghts}
MPIRUN=${MPIRUN:-mpirun --allow-run-as-root}

die() {
  echo "bench-liggghts: $*" >&2
  exit 1
}
note() { echo "bench-liggghts: $*" >&2; }

REPS=${REPS:-1}
for v in STEPS NSETTLE NWARM PARTICLES SEED THERMO REPS; do
  [[ ${!v} =~ ^[0-9]+$ ]] || die "$v must be a non-negative integer (got '${!v}')"
done
((STEPS > 0 && PARTICLES > 0 && THERMO > 0 && REPS > 0)) || die "STEPS, PARTICLES, THERMO and REPS must be > 0"

# --- tools -------------------------------------------------------------------
apt_install() {
  local sudo=""
  [[ $(id -u) == 0 ]] || sudo="sudo"
  note "installing $* (apt-get)"
  $sudo apt-get install -y "$@" >&2 || { $sudo apt-get update >&2 && $sudo apt-get install -y "$@" >&2; } ||
    die "apt-get install -y $* failed"
}
command -v "$LIGGGHTS" >/dev/null 2>&1 || apt_install liggghts
command -v "$LIGGGHTS" >/dev/null 2>&1 || die "no '$LIGGGHTS' after installing the liggghts package"
command -v mpirun >/dev/null 2>&1 || apt_install openmpi-bin
command -v jq >/dev/null 2>&1 || apt_install jq
[[ -x $BIN ]] || die "no bionicwear binary at $BIN (build it: scripts/build.sh, or set BIN)"

WORK=${WORK:-$(mktemp -d "${TMPDIR:-/tmp}/bench-liggghts.XXXXXX")}
mkdir -p "$WORK"
WORK=$(cd "$WORK" && pwd)
note "logs in $WORK"
# Run a copy, so that a rebuild of $BIN during the benchmark cannot mix builds.
cp "$BIN" "$WORK/bionicwear" || die "cannot copy $BIN to $WORK"
BW_VERSION=$("$WORK/bionicwear" --version 2>/dev/null | head -1) || die "$BIN --version failed"
BIN_SRC=$BIN
BIN=$WORK/bionicwear
LOAD0=$(cut -d' ' -f1-3 /proc/loadavg)

# --- inputs: the drum wall and the fill -----------------------------------------
awk -v R=0.13 -v L=0.1 -v SEG=64 -f "$DECK/drum-stl.awk" >"$WORK/drum.stl" || die "drum-stl.awk failed"
awk -v NP="$PARTICLES" -v SEED="$SEED" -f "$DECK/drum-fill.awk" >"$WORK/fill.data" || die "drum-fill.awk failed"

# run_liggghts RANKS LOG -var ... : LIGGGHTS on in.drum in $WORK
run_liggghts() {
  local np=$1 log=$2
  shift 2
  note "LIGGGHTS, $np rank(s): $log"
  (cd "$WORK" && $MPIRUN -n "$np" "$LIGGGHTS" -in "$DECK/in.drum" -log "$log" -echo none \
    -var STL drum.stl -var DATA fill.data -var RST drum.restart "$@" >"$log.screen" 2>&1) ||
    die "LIGGGHTS ($np rank(s)) failed; see $WORK/$log.screen"
  ! grep -q '^ERROR' "$WORK/$log" || die "LIGGGHTS ($np rank(s)) reported an error; see $WORK/$log"
}

# parse_log LOG: "particle_steps_per_s atoms steps loop_s procs contacts_per_particle"
# of the last run block (the timed one): atoms x steps / loop time, and
# c_zavg averaged over the block's thermo rows after its first (the first
# row is the state at the block's start).
parse_log() {
  awk '
    /^ *Step / { zc = 0; for (i = 1; i <= NF; ++i) if ($i == "zavg") zc = i; n = 0; s = 0; rows = 0; inblk = 1; next }
    /^Loop time of / { loop = $4; procs = $6; steps = $9; atoms = $12; zavg = (n > 0) ? s / n : -1; inblk = 0; next }
    inblk && zc > 0 && $1 ~ /^[0-9]+$/ && NF >= zc { if (rows++ > 0) { s += $zc; n++ }; next }
    END {
      if (loop == "" || loop <= 0) exit 1
      printf "%.6e %d %d %s %d %.6f\n", atoms * steps / loop, atoms, steps, loop, procs, zavg
    }' "$1"
}

# run_bionicwear THREADS ROUND: the JSON of `bionicwear bench` in bionicwear_THREADS.ROUND.json
run_bionicwear() {
  local t=$1 out=$WORK/bionicwear_$1.$2.json
  note "bionicwear bench, $t thread(s), round $2"
  OMP_NUM_THREADS=$t "$BIN" bench --threads "$t" --json --steps "$STEPS" --settle-steps "$NSETTLE" \
    --particles "$PARTICLES" --seed "$SEED" >"$out" 2>"$WORK/bionicwear_$t.$2.err" ||
    die "bionicwear bench --threads $t failed; see $WORK/bionicwear_$t.$2.err"
  jq -e '.particle_steps_per_s > 0 and (.contacts_per_particle | type == "number")' "$out" >/dev/null ||
    die "bionicwear bench --threads $t: no particle_steps_per_s / contacts_per_particle in $out"
}

# --- fill once (1 rank, untimed), then the timed runs, interleaved ---------------
run_liggghts 1 log.fill -var FILL 1 -var NSETTLE "$NSETTLE"
[[ -s $WORK/drum.restart ]] || die "LIGGGHTS wrote no restart; see $WORK/log.fill"
fill_atoms=$(awk '/^Loop time of /{a = $12} END {print a + 0}' "$WORK/log.fill")
((fill_atoms == PARTICLES)) || die "LIGGGHTS has $fill_atoms spheres after the settle, not $PARTICLES"

timed=(-var FILL 0 -var NWARM "$NWARM" -var STEPS "$STEPS" -var THERMO "$THERMO")
# rounds.jsonl: one line per round with both codes' speeds and contacts
: >"$WORK/rounds.jsonl"
for ((rep = 1; rep <= REPS; ++rep)); do
  run_liggghts 1 "log.run1.$rep" "${timed[@]}"
  run_bionicwear 1 "$rep"
  run_liggghts 2 "log.run2.$rep" "${timed[@]}"
  run_bionicwear 2 "$rep"
  read -r L1 A1 S1 T1 P1 Z1 < <(parse_log "$WORK/log.run1.$rep") || die "no Loop time line in $WORK/log.run1.$rep"
  read -r L2 A2 S2 T2 P2 Z2 < <(parse_log "$WORK/log.run2.$rep") || die "no Loop time line in $WORK/log.run2.$rep"
  for a in "$A1" "$A2"; do
    ((a == PARTICLES)) || die "LIGGGHTS timed run with $a spheres, not $PARTICLES (lost particles?)"
  done
  ((S1 == STEPS && S2 == STEPS && P1 == 1 && P2 == 2)) || die "unexpected timed block in the LIGGGHTS logs"
  [[ $(jq -r .metadata.model "$WORK/bionicwear_1.$rep.json") == $(jq -r .metadata.model "$WORK/bionicwear_2.$rep.json") ]] ||
    die "the bionicwear runs at 1 and 2 threads report different models"
  jq -nc --argjson l1 "$L1" --argjson l2 "$L2" --argjson t1 "$T1" --argjson t2 "$T2" \
    --argjson z1 "$Z1" --argjson z2 "$Z2" \
    --slurpfile b1 "$WORK/bionicwear_1.$rep.json" --slurpfile b2 "$WORK/bionicwear_2.$rep.json" \
    '{l1: $l1, l2: $l2, t1: $t1, t2: $t2, z1: $z1, z2: $z2, b1: $b1[0], b2: $b2[0]}' >>"$WORK/rounds.jsonl" ||
    die "jq could not record round $rep"
done

LIG_VERSION=$(sed -n '1s/^LIGGGHTS (Version \([^,]*\),.*/\1/p' "$WORK/log.run1.1")
CPU=$(awk -F': *' '/^model name/ {print $2; exit}' /proc/cpuinfo)
MACHINE="$(uname -n), ${CPU:-$(uname -m)}, $(nproc) cores, load $LOAD0 at the start"

json=$(jq -s \
  --argjson tol "$CONTACT_TOL" \
  --argjson np "$PARTICLES" --argjson steps "$STEPS" --argjson nsettle "$NSETTLE" --argjson nwarm "$NWARM" \
  --argjson thermo "$THERMO" \
  --arg machine "$MACHINE" --arg date "$(date -u +%Y-%m-%dT%H:%M:%SZ)" \
  --arg bwv "$BW_VERSION" --arg ligv "$LIG_VERSION" --arg work "$WORK" --arg bin "$BIN_SRC" \
  --arg load1 "$(cut -d' ' -f1-3 /proc/loadavg)" --arg owp "$OMP_WAIT_POLICY" '
  def median: sort | if length % 2 == 1 then .[length / 2 | floor] else (.[length / 2 - 1] + .[length / 2]) / 2 end;
  . as $R |
  ($R | map(.b1.particle_steps_per_s)) as $bw1 | ($R | map(.b2.particle_steps_per_s)) as $bw2 |
  ($R | map(.l1)) as $lg1 | ($R | map(.l2)) as $lg2 |
  ($R | map(.b1.contacts_per_particle) | median) as $zb |
  ($R | map((.z1 + .z2) / 2) | median) as $zl |
  (if $zb > 0 then ((($zl - $zb) | fabs) / $zb) elif $zl == $zb then 0 else null end) as $rel |
  {
    liggghts_1: ($lg1 | median), liggghts_2: ($lg2 | median),
    bionicwear_1: ($bw1 | median), bionicwear_2: ($bw2 | median),
    ratio_1: ($R | map(.b1.particle_steps_per_s / .l1) | median),
    ratio_2: ($R | map(.b2.particle_steps_per_s / .l2) | median),
    scaling_bionicwear: ($R | map(.b2.particle_steps_per_s / .b1.particle_steps_per_s) | median),
    scaling_liggghts: ($R | map(.l2 / .l1) | median),
    rounds: ($R | length),
    per_round: ($R | map({liggghts_1: .l1, liggghts_2: .l2,
                          bionicwear_1: .b1.particle_steps_per_s, bionicwear_2: .b2.particle_steps_per_s,
                          ratio_1: (.b1.particle_steps_per_s / .l1), ratio_2: (.b2.particle_steps_per_s / .l2),
                          liggghts_loop_s_1_2: [.t1, .t2], bionicwear_seconds_1_2: [.b1.seconds, .b2.seconds]})),
    contacts_per_particle_liggghts: $zl,
    contacts_per_particle_bionicwear: $zb,
    contacts_per_particle_liggghts_1_2: [($R | map(.z1) | median), ($R | map(.z2) | median)],
    contacts_per_particle_bionicwear_1_2: [$zb, ($R | map(.b2.contacts_per_particle) | median)],
    contacts_rel_diff: $rel,
    contacts_tolerance: $tol,
    contacts_agree: ($rel != null and $rel <= $tol),
    contacts_definition: ("particle-particle contacts (overlapping pairs) x 2 / N, walls excluded, averaged over the timed block: LIGGGHTS compute contact/atom reduced ave every \($thermo) steps (1- and 2-rank runs averaged); bionicwear bench contacts_per_particle every 100 steps; medians over the rounds"),
    wall_contacts_per_particle_bionicwear: ($R | map(.b1.wall_contacts_per_particle) | median),
    particles: $np, steps: $steps, settle_steps: $nsettle, warm_steps: $nwarm,
    machine: $machine, load_at_end: $load1, date: $date, omp_wait_policy: $owp,
    bionicwear_version: $bwv, bionicwear_model: $R[0].b1.metadata.model, bionicwear_binary: $bin,
    liggghts_version: $ligv, logs: $work
  }' "$WORK/rounds.jsonl") || die "jq could not assemble the result"
echo "$json"
if [[ $(jq -r .contacts_agree <<<"$json") != true ]]; then
  echo "bench-liggghts: contacts per particle differ: LIGGGHTS $(jq -r .contacts_per_particle_liggghts <<<"$json")," \
    "bionicwear $(jq -r .contacts_per_particle_bionicwear <<<"$json") (tolerance $CONTACT_TOL relative);" \
    "the two beds are not the same, do not compare the speeds" >&2
  exit 2
fi
