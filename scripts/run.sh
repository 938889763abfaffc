#!/usr/bin/env bash
# The demo. Installs what is missing, builds Release (scripts/setup.sh), then simulates the
# subt_course (room → corridor → elevator shaft → dark room), runs the estimator in the three modes
# (lio: LiDAR + IMU, vio: camera + IMU, fused: all three), prints a table and writes into demo/ (or
# --out DIR): each mode's trajectory.tum, gate.csv, updates.csv and one picture, demo.svg.
# A mode the build cannot run yet is shown as "not available (exit N: message)".
#
#   scripts/run.sh [--out DIR] [--seed N] [--duration S]
#   scripts/run.sh --pose-graph [pose_graph options…]   the sphere2500 pose graph (LM), as before
#
# The simulated dataset is kept in BUILD_DIR/demo_data/ and reused while seed and duration match.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/demo"
seed=0
duration=90
pose_graph=0
usage() { sed -n '2,11p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="${2:?--out needs a folder}"; shift 2 ;;
    --seed) seed="${2:?--seed needs a number}"; shift 2 ;;
    --duration) duration="${2:?--duration needs seconds}"; shift 2 ;;
    --pose-graph) pose_graph=1; shift; break ;;
    -h | --help) usage; exit 0 ;;
    *) echo "error: unknown option '$1', command line (see --help)" >&2; exit 2 ;;
  esac
done

"$root/scripts/setup.sh"
build_dir="${BUILD_DIR:-$root/build}"
bin_dir="$build_dir/bin"

if [ "$pose_graph" -eq 1 ]; then
  data="$root/../shared/data/pose_graphs/sphere2500.g2o"
  if [ ! -f "$data" ]; then
    echo "error: demo data not found, $data (the shared data folder must sit beside the repository)" >&2
    exit 2
  fi
  exec "$bin_dir/pose_graph" "$data" --solver lm --output "$build_dir/sphere2500_optimized.g2o" "$@"
fi

# shellcheck source=demo_lib.sh
source "$root/scripts/demo_lib.sh"
t_start=$SECONDS
mkdir -p "$out"
out="$(cd "$out" && pwd)"
data="$build_dir/demo_data/subt_course_seed${seed}_${duration}s"
simulate_once "$data" subt_course "$seed" "$duration"

modes=(lio vio fused)
declare -A status
for mode in "${modes[@]}"; do
  run_mode "$data" "$mode" "$out/$mode"
  if [ "$run_rc" -eq 0 ]; then status[$mode]=ok; else status[$mode]="exit $run_rc: $run_error"; fi
done

# The table (markdown), also kept as demo/summary.md.
{
  echo "subt_course, seed $seed, $duration s (room → corridor → elevator shaft → dark room)"
  echo
  echo "| mode | ATE [m] | final drift [m] | real-time factor | LiDAR accepted / partial / rejected | visual rejected |"
  echo "|---|---|---|---|---|---|"
  for mode in "${modes[@]}"; do
    d="$out/$mode"
    if [ "${status[$mode]}" = ok ]; then
      echo "| $mode | $(fmt "$(result "$d" ate_m)" 3) | $(fmt "$(result "$d" final_drift_m)" 3) |" \
        "$(fmt "$(result "$d" realtime_factor)" 1)× | $(fmt "$(result "$d" lidar_accepted)" 0) / $(fmt "$(result "$d" lidar_partial)" 0) /" \
        "$(fmt "$(result "$d" lidar_rejected)" 0) | $(fmt "$(result "$d" visual_rejected)" 0) |"
    else
      echo "| $mode | not available (${status[$mode]}) | | | | |"
    fi
  done
} | tee "$out/summary.md"

plot_args=(--dataset "$data" --scenario subt_course --out "$out/demo.svg"
  --title "Strata on the simulated subt_course (seed $seed, $duration s): LiDAR-inertial, visual-inertial, fused")
for mode in "${modes[@]}"; do
  if [ "${status[$mode]}" = ok ]; then
    plot_args+=(--run "$mode=$out/$mode")
  else
    plot_args+=(--unavailable "$mode=${status[$mode]}")
  fi
done
if [ "${status[lio]}" = ok ] || [ "${status[vio]}" = ok ] || [ "${status[fused]}" = ok ]; then
  if "$bin_dir/plot_runs" "${plot_args[@]}" >"$out/plot.log" 2>&1; then
    head -n 1 "$out/plot.log"
  else
    echo "picture failed: $(cat "$out/plot.log")" >&2
  fi
else
  echo "error: no mode ran (see $out/*/run.err), no picture" >&2
  exit 1
fi
echo "outputs: $out/{lio,vio,fused}/{trajectory.tum,gate.csv,updates.csv}, $out/demo.svg, $out/summary.md"
echo "demo time: $((SECONDS - t_start)) s (after the build)"
