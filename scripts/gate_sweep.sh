#!/usr/bin/env bash
# Point-count and range-noise sweep of the gate (issue 21): for each scene, LiDAR pattern and range
# noise, simulate a flight, run gate_confusion (estimator defaults) and print one table row:
# the share of decisions whose condition number exceeds the gate's condition_enter, whose smallest
# eigenvalue is below each fixed threshold, and the confusion cells of the scene's free direction.
# Usage: scripts/gate_sweep.sh [BUILD_DIR] [DURATION_S] [SEED]   (datasets go to a temporary folder
# and are deleted after scoring; rows on stdout, progress on stderr)
set -euo pipefail
BIN=${1:-build}/bin
DURATION=${2:-20}
SEED=${3:-0}
TMP=$(mktemp -d /tmp/gate_sweep.XXXXXX)
trap 'rm -rf "$TMP"' EXIT
SCENES=${SCENES:-"room elevator_shaft corridor"}
# beams:azimuth step (deg) -> points per sweep 16x900 = 14 400, 16x1800 = 28 800, 32x3600 = 115 200
PATTERNS=${PATTERNS:-"16:0.4 16:0.2 32:0.1"}
NOISES=${NOISES:-"0.01 0.02 0.03"}
THRESHOLDS=${THRESHOLDS:-"1000 3000"}
printf "| scene | beams x columns | points/sweep | range noise m | kappa p50 | kappa > enter | lambda_min p50 | lambda_min < 100 |"
for t in $THRESHOLDS; do printf " lambda_min < %s |" "$t"; done
printf " free dir TP/FN | FP (any class) | scored / skipped |\n"
for scene in $SCENES; do
  for pat in $PATTERNS; do
    beams=${pat%%:*}; res=${pat##*:}
    for noise in $NOISES; do
      d="$TMP/$scene"
      echo "$scene $beams x $res deg, noise $noise" >&2
      "$BIN/simulate" --scenario "$scene" --duration "$DURATION" --seed "$SEED" --no-camera --beams "$beams" \
        --horizontal-resolution "$res" --range-noise "$noise" --out "$d" > /dev/null 2>&1
      args=()
      for t in $THRESHOLDS; do args+=(--min-eigenvalue "$t"); done
      json=$("$BIN/gate_confusion" "$d" "${args[@]}" --json 2>/dev/null | tail -1)
      python3 - "$json" "$scene" "$beams" "$res" "$noise" <<'PY'
import json, sys
j = json.loads(sys.argv[1]); scene, beams, res, noise = sys.argv[2:]
n = j["eigen_decisions"]; cols = round(360 / float(res))  # decisions with an eigen-analysis
pct = lambda k: f"{100.0 * k / n:.0f} %" if n else "-"
free = {"elevator_shaft": "vertical", "corridor": "horizontal"}.get(scene)
c = j["classes"]
tpfn = f'{c[free]["tp"]}/{c[free]["fn"]}' if free else "-"
fp = sum(v["fp"] for v in c.values())
row = [scene, f"{beams} x {cols}", str(int(beams) * cols), noise, f'{j["condition_p50"]:.0f}',
       pct(j["condition_flagged"]), f'{j["min_eigenvalue_p50"]:.0f}']
row += [pct(f["decisions"]) for f in j["min_eigenvalue_flagged"]]
row += [tpfn, str(fp), f'{j["decisions"]} / {j["skipped"]}']
print("| " + " | ".join(row) + " |")
PY
      rm -rf "$d"
    done
  done
done
