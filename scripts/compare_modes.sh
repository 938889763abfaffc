#!/usr/bin/env bash
# Fused against the single-source modes on the simulator's single-failure scenes: every scene ×
# seed is simulated, vlio_run runs in each mode, and a markdown table gives the ATE per mode (mean
# and worst over the seeds) and on how many seeds fused is within 10 % of the better single-source
# mode (lio or vio) of that seed. Modes that do not run (exit code ≠ 0) are "n/a".
#
#   scripts/compare_modes.sh [--modes "lio vio fused"] [--seeds 5] [--duration 60]
#                            [--scenes "corridor elevator_shaft dark_room room textureless_corridor"]
#                            [--out DIR] [--keep-data]
#   scripts/compare_modes.sh --table RESULTS.csv    the table again from an earlier results.csv
#
# Writes DIR/results.csv (scene, seed, mode, exit code, ATE, final drift, real-time factor, duration) and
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
table_only=""
usage() { sed -n '2,16p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --modes) modes="${2:?}"; shift 2 ;;
    --seeds) seeds="${2:?}"; shift 2 ;;
    --duration) duration="${2:?}"; shift 2 ;;
    --scenes) scenes="${2:?}"; shift 2 ;;
    --out) out="${2:?}"; shift 2 ;;
    --keep-data) keep=1; shift ;;
    --table) table_only="${2:?}"; shift 2 ;;
    -h | --help) usage; exit 0 ;;
    *) echo "error: unknown option '$1', command line (see --help)" >&2; exit 2 ;;
  esac
done

# The table of a results.csv: per scene, each mode's mean (worst) ATE over the seeds that ran, and the
# seeds where fused ≤ 1.1 × min(lio, vio) of the same seed.
table() {
  awk -F, '
    NR == 1 { next }
    {
      scene = $1; seed = $2; mode = $3
      if (!(scene in seen_scene)) { seen_scene[scene] = 1; scenes[++n_scenes] = scene }
      if (!(mode in seen_mode)) { seen_mode[mode] = 1; modes[++n_modes] = mode }
      if (!((scene, seed) in seen_seed)) { seen_seed[scene, seed] = 1; n_seeds[scene]++; seed_list[scene, n_seeds[scene]] = seed }
      duration = $8
      if ($4 == 0 && $5 != "") {
        k = scene SUBSEP mode
        sum[k] += $5; cnt[k]++; if (!(k in worst) || $5 > worst[k]) worst[k] = $5
        ate[scene, seed, mode] = $5
      }
    }
    END {
      printf "ATE [m] (position + yaw alignment), mean (worst) over the seeds, %s s per run\n\n", duration
      header = "| scene | seeds |"; rule = "|---|---|"
      for (i = 1; i <= n_modes; i++) { header = header " " modes[i] " |"; rule = rule "---|" }
      print header " fused ≤ 1.1 × better single mode |"; print rule "---|"
      for (s = 1; s <= n_scenes; s++) {
        sc = scenes[s]; line = "| " sc " | " n_seeds[sc] " |"
        for (i = 1; i <= n_modes; i++) {
          k = sc SUBSEP modes[i]
          line = line (cnt[k] ? sprintf(" %.3f (%.3f) |", sum[k] / cnt[k], worst[k]) : " n/a |")
        }
        ok = 0; judged = 0
        for (j = 1; j <= n_seeds[sc]; j++) {
          seed = seed_list[sc, j]
          if (!((sc, seed, "fused") in ate)) continue
          best = ""
          if ((sc, seed, "lio") in ate) best = ate[sc, seed, "lio"]
          if ((sc, seed, "vio") in ate && (best == "" || ate[sc, seed, "vio"] < best)) best = ate[sc, seed, "vio"]
          if (best == "") continue
          judged++; if (ate[sc, seed, "fused"] <= 1.1 * best) ok++
        }
        print line (judged ? sprintf(" %d / %d seeds |", ok, judged) : " n/a |")
      }
      # Per seed: the rule "fused never worse than the better single-source mode by more than 10 %".
      printf "\nPer seed: fused / better single mode (rule: ≤ 1.10)\n\n"
      print "| scene | seed | lio | vio | fused | fused / better | holds |"; print "|---|---|---|---|---|---|---|"
      for (s = 1; s <= n_scenes; s++) {
        sc = scenes[s]
        for (j = 1; j <= n_seeds[sc]; j++) {
          seed = seed_list[sc, j]; line = "| " sc " | " seed " |"
          for (m = 1; m <= 3; m++) {
            mode = (m == 1 ? "lio" : (m == 2 ? "vio" : "fused"))
            line = line (((sc, seed, mode) in ate) ? sprintf(" %.3f |", ate[sc, seed, mode]) : " n/a |")
          }
          best = ""
          if ((sc, seed, "lio") in ate) best = ate[sc, seed, "lio"]
          if ((sc, seed, "vio") in ate && (best == "" || ate[sc, seed, "vio"] < best)) best = ate[sc, seed, "vio"]
          if (best == "" || !((sc, seed, "fused") in ate)) { print line " n/a | n/a |"; continue }
          ratio = best > 0 ? ate[sc, seed, "fused"] / best : 0
          print line sprintf(" %.2f | %s |", ratio, ate[sc, seed, "fused"] <= 1.1 * best ? "yes" : "**no**")
        }
      }
    }' "$1"
}
if [ -n "$table_only" ]; then
  [ -f "$table_only" ] || { echo "error: file not found, $table_only" >&2; exit 2; }
  table "$table_only"
  exit 0
fi
for p in simulate vlio_run; do
  [ -x "$bin_dir/$p" ] || { echo "error: $bin_dir/$p not built, run scripts/setup.sh first" >&2; exit 2; }
done
# shellcheck source=demo_lib.sh
source "$root/scripts/demo_lib.sh"
mkdir -p "$out"
camera=--no-camera
case " $modes " in *" vio "* | *" fused "*) camera="" ;; esac

csv="$out/results.csv"
echo "scene,seed,mode,exit_code,ate_m,final_drift_m,realtime_factor,duration_s" >"$csv"
t_start=$SECONDS
for scene in $scenes; do
  for ((seed = 0; seed < seeds; ++seed)); do
    data="$out/data/${scene}_seed${seed}"
    echo "$scene seed $seed" >&2
    simulate_once "$data" "$scene" "$seed" "$duration" $camera
    for mode in $modes; do
      run_mode "$data" "$mode" "$out/runs/${scene}_seed${seed}/$mode"
      d="$out/runs/${scene}_seed${seed}/$mode"
      echo "$scene,$seed,$mode,$run_rc,$(result "$d" ate_m),$(result "$d" final_drift_m),$(result "$d" realtime_factor),$duration" >>"$csv"
    done
    [ "$keep" -eq 1 ] || rm -rf "$data"
  done
done


table "$csv" | tee "$out/table.md"
echo "results: $csv, $out/table.md ($((SECONDS - t_start)) s)" >&2
