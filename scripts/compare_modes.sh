#!/usr/bin/env bash
# Fused against the single-source modes on the simulator's single-failure scenes: every scene ×
# seed is simulated, vlio_run runs in each mode, and a markdown table gives the ATE per mode (mean
# and worst over the seeds) and on how many seeds fused is within 10 % of the better single-source
# mode (lio or vio) of that seed. Modes that do not run (exit code ≠ 0) are "n/a".
#
#   scripts/compare_modes.sh [--modes "lio vio fused"] [--seeds 5] [--duration 60]
#                            [--scenes "corridor elevator_shaft dark_room room textureless_corridor"]
#                            [--out DIR] [--keep-data]
#
# Writes DIR/results.csv (scene, seed, mode, exit code, ATE, final drift, real-time factor) and
# DIR/table.md; default DIR is BUILD_DIR/compare_modes. Builds nothing: run scripts/run.sh (or
# setup.sh) first. Datasets (~0.4 GB per minute with the camera) are deleted after use unless
# --keep-data. The camera is simulated only when a mode needs it (vio, fused).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
bin_dir="$build_dir/bin"
modes="lio vio fused"
seeds=5
duration=60
scenes="corridor elevator_shaft dark_room room textureless_corridor"
out="$build_dir/compare_modes"
keep=0
usage() { sed -n '2,15p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --modes) modes="${2:?}"; shift 2 ;;
    --seeds) seeds="${2:?}"; shift 2 ;;
    --duration) duration="${2:?}"; shift 2 ;;
    --scenes) scenes="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --keep-data) keep=1; shift ;;
    -h | --help) usage; exit 0 ;;
    *) echo "error: unknown option '$1', command line (see --help)" >&2; exit 2 ;;
  esac
done
for p in simulate vlio_run; do
  [ -x "$bin_dir/$p" ] || { echo "error: $bin_dir/$p not built, run scripts/setup.sh first" >&2; exit 2; }
done
# shellcheck source=demo_lib.sh
source "$root/scripts/demo_lib.sh"
mkdir -p "$out"
camera=--no-camera
case " $modes " in *" vio "* | *" fused "*) camera="" ;; esac

csv="$out/results.csv"
echo "scene,seed,mode,exit_code,ate_m,final_drift_m,realtime_factor" >"$csv"
t_start=$SECONDS
for scene in $scenes; do
  for ((seed = 0; seed < seeds; ++seed)); do
    data="$out/data/${scene}_seed${seed}"
    echo "$scene seed $seed" >&2
    simulate_once "$data" "$scene" "$seed" "$duration" $camera
    for mode in $modes; do
      run_mode "$data" "$mode" "$out/runs/${scene}_seed${seed}/$mode"
      d="$out/runs/${scene}_seed${seed}/$mode"
      echo "$scene,$seed,$mode,$run_rc,$(result "$d" ate_m),$(result "$d" final_drift_m),$(result "$d" realtime_factor)" >>"$csv"
    done
    [ "$keep" -eq 1 ] || rm -rf "$data"
  done
done

# The table: per scene, each mode's mean (worst) ATE over the seeds that ran, and the seeds where
# fused ≤ 1.1 × min(lio, vio) of the same seed.
awk -F, -v modes="$modes" -v seeds="$seeds" -v duration="$duration" '
  NR == 1 { next }
  {
    key = $1 SUBSEP $3
    if (!($1 in seen)) { seen[$1] = 1; order[++n] = $1 }
    if ($4 == 0 && $5 != "") {
      sum[key] += $5; cnt[key]++; if ($5 > worst[key]) worst[key] = $5
      ate[$1, $2, $3] = $5
    }
  }
  END {
    m = split(modes, mode, " ")
    printf "ATE [m] (position + yaw alignment), mean (worst) over %d seeds, %s s per run\n\n", seeds, duration
    header = "| scene |"; rule = "|---|"
    for (i = 1; i <= m; i++) { header = header " " mode[i] " |"; rule = rule "---|" }
    print header " fused within 10 % of the better single mode |"; print rule "---|"
    for (s = 1; s <= n; s++) {
      line = "| " order[s] " |"
      for (i = 1; i <= m; i++) {
        k = order[s] SUBSEP mode[i]
        line = line (cnt[k] ? sprintf(" %.3f (%.3f) |", sum[k] / cnt[k], worst[k]) : " n/a |")
      }
      ok = 0; judged = 0
      for (seed = 0; seed < seeds; seed++) {
        f = (order[s], seed, "fused") in ate; l = (order[s], seed, "lio") in ate; v = (order[s], seed, "vio") in ate
        if (!f || (!l && !v)) continue
        best = l ? ate[order[s], seed, "lio"] : ate[order[s], seed, "vio"]
        if (v && ate[order[s], seed, "vio"] < best) best = ate[order[s], seed, "vio"]
        judged++; if (ate[order[s], seed, "fused"] <= 1.1 * best) ok++
      }
      print line (judged ? sprintf(" %d / %d seeds |", ok, judged) : " n/a |")
    }
  }' "$csv" | tee "$out/table.md"
echo "results: $csv, $out/table.md ($((SECONDS - t_start)) s)" >&2
