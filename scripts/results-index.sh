#!/usr/bin/env bash
# Writes docs/results/README.md: one table row per run record kept in
# docs/results/ (every DIR/summary.json and DIR/*/summary.json), with the
# study, the model hash, the seeds, the main figures and links to the
# folder's plots.  Needs jq (Debian package jq); exits 2 without it.
#
#   bash scripts/results-index.sh [RESULTS_DIR]     # default docs/results
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v jq >/dev/null 2>&1; then
  echo "results-index: jq not found; install the Debian package jq (apt-get install jq)" >&2
  exit 2
fi

DIR=${1:-docs/results}
if [ ! -d "$DIR" ]; then
  echo "results-index: $DIR: not a folder" >&2
  exit 2
fi
OUT="$DIR/README.md"

# One Markdown row from one summary.json; $folder is the record's folder
# relative to $DIR, $figs the figure links already joined.
read -r -d '' ROW <<'JQ' || true
def rnd(d): pow(10; d) as $p | (. * $p | round) / $p;
def fix(d): if . == null then "–"
            else (rnd(d) | fabs | tostring | split(".")) as $p
            | (if . < 0 and rnd(d) != 0 then "-" else "" end) + $p[0]
              + (if d > 0 then "." + (($p[1] // "") + "0000000000")[0:d] else "" end) end;
def sefix(d): if . == null then null elif . == 0 or rnd(d) != 0 then fix(d)
              else fix(-(log10 | floor)) end;
def signed(d): (if . > 0 then "+" else "" end) + fix(d);
def sci(d): if . == null then "–" elif . == 0 then "0"
            else (fabs | log10 | floor) as $e | ((. / pow(10; $e)) | rnd(d) | tostring) + "e" + ($e | tostring) end;
def pm(v; se; d): (v | fix(d)) + (if se == null then "" else " ± " + (se | sefix(d)) end);
def model: .metadata.model // ((.model_version // "") | split("+") | .[1]) // null;
def seeds: if .seeds then (.seeds | map(tostring) | join(", ")) elif .seed then (.seed | tostring) else "–" end;
def one_factor:
  [ (.levels[0].one_factor // {}) | to_entries[] | .key as $k
    | (.value | map(.reduction_percent) | map(select(. != null))) as $r
    | select($r | length > 0)
    | "\($k) \($r | min | fix(1))–\($r | max | fix(1)) %" ] | join("; ");
def main:
  if .s1 and .s2 then
    "S1 wear per revolution \(.s1.reference.wear_per_revolution_m3 | sci(4)) m³ (analytic \(.s1.reference.wear_per_revolution_analytic_m3 | sci(4))); "
    + "S2 E_c \(.s2.reference.cutting_energy_J | sci(3)) J, E_d \(.s2.reference.deformation_energy_J | sci(3)) J; "
    + "\((.s1.points | length) + (.s2.points | length)) sensitivity points"
  elif .life_ratio then
    (.designs | to_entries) as $d
    | "life " + ($d | map("\(.key) \(.value.life_hours | if . == null then "not reached" else (fix(0) + " h") end)") | join(", "))
      + "; life ratio " + (.life_ratio | to_entries | map("\(.key) \(.value | fix(2))") | join(", "))
      + "; wear over the smooth life " + (.reduction_over_life_percent | to_entries | map("\(.key) \(.value | fix(1)) % less") | join(", "))
  elif .best then
    "best " + (.best.x | to_entries | map("\(.key) \(.value)") | join(", "))
    + ": \(pm(.best.reduction_pct; null; 1)) % less wear than smooth, throughput ratio \(.best.throughput_ratio | fix(3))"
    + (if .evaluations.history_total then " (\(.evaluations.history_total) evaluations)" else "" end)
  elif .ladder then
    (.ladder[-1].fidelity) as $finest
    | "wear ratio bionic/smooth " + (.ladder | map("\(.fidelity) \(.wear_ratio | fix(3))") | join(", "))
      + " (" + (.ladder | map(select(.fidelity != $finest)) | map("\(.fidelity) \(.deviation_percent | signed(1)) %") | join(", "))
      + " against \($finest)); \(.levels[0].bionic.name // "bionic") at \(.fidelity // "fast"): \(.reduction_percent | fix(1)) % less wear"
  else
    (.levels[0].bionic) as $b
    | "\($b.name // "bionic"): \(pm($b.reduction_percent // .reduction_percent; $b.reduction_se_percent; 1)) % less wear, "
      + "throughput ratio \(pm($b.throughput_ratio // .throughput_ratio; $b.throughput_ratio_se; 3))"
      + (one_factor | if . == "" then "" else "; one factor at a time: " + . end)
      + (if ((.reduced_step_cases // []) | length) > 0 then "; \(.reduced_step_cases | length) reduced-step case(s)" else "" end)
      + (if ((.short_fed_cases // []) | length) > 0 then "; \(.short_fed_cases | length) short-fed case(s)" else "" end)
  end;
"| [\($folder)](\($folder)/) | \(.study // "verify --sensitivity") | "
+ "\(model // "– (git \(.metadata.git // "?"))") | \((.metadata.created_utc // "–") | .[0:10]) | \(seeds) | "
+ "\(main) | \($figs) |"
JQ

rows=()
while IFS= read -r summary; do
  folder=${summary#"$DIR"/}
  folder=${folder%/summary.json}
  figs=()
  for f in "$DIR/$folder"/*.png; do
    [ -e "$f" ] && figs+=("[$(basename "$f")]($folder/$(basename "$f"))")
  done
  if [ ${#figs[@]} -eq 0 ]; then        # SVG where a study wrote no PNG
    for f in "$DIR/$folder"/*.svg; do
      [ -e "$f" ] && figs+=("[$(basename "$f")]($folder/$(basename "$f"))")
    done
  fi
  [ -e "$DIR/$folder/report.md" ] && figs=("[report.md]($folder/report.md)" "${figs[@]}")
  joined="–"
  if [ ${#figs[@]} -gt 0 ]; then
    joined=$(printf '%s, ' "${figs[@]}")
    joined=${joined%, }
  fi
  rows+=("$(jq -r --arg folder "$folder" --arg figs "$joined" "$ROW" "$summary")")
done < <(find "$DIR" -mindepth 2 -maxdepth 3 -name summary.json | LC_ALL=C sort)

# Folders that hold a record but no summary.json (a single case's result.json).
others=()
for d in "$DIR"/*/; do
  d=${d%/}
  name=${d#"$DIR"/}
  if [ -z "$(find "$d" -maxdepth 2 -name summary.json -print -quit)" ]; then
    note="no summary.json"
    [ -e "$d/result.json" ] && note="one case: $(jq -r '"model \(.metadata.model // "?"), \((.metadata.created_utc // "–") | .[0:10])"' "$d/result.json")"
    link="–"
    [ -e "$d/README.md" ] && link="[README.md]($name/README.md)"
    others+=("| [$name]($name/) | $note | $link |")
  fi
done

tmp=$(mktemp "$OUT.XXXXXX")
{
  echo "# Run records"
  echo
  echo "Generated by \`scripts/results-index.sh\` from each folder's \`summary.json\`;"
  echo "do not edit by hand (rerun the script after adding or rerunning a record)."
  echo "The model hash is the one stamped into the binary that ran the study"
  echo "(older records carry only the git revision); a case folder is valid for"
  echo "that model only.  What each study is and how its figures compare with the"
  echo "thesis: [docs/studies.md](../studies.md)."
  echo
  echo "| folder | study | model | date (UTC) | seeds | main result | report and figures |"
  echo "|---|---|---|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
  if [ ${#others[@]} -gt 0 ]; then
    echo
    echo "Records without a \`summary.json\`:"
    echo
    echo "| folder | what | description |"
    echo "|---|---|---|"
    printf '%s\n' "${others[@]}"
  fi
} > "$tmp"
mv "$tmp" "$OUT"
echo "results-index: $OUT (${#rows[@]} records)"
