# Shared by run.sh and compare_modes.sh (sourced, not run): simulate a dataset once, run vlio_run in
# one mode with a progress line, read its --json result. Needs bin_dir set to the programs' folder.

# simulate_once DIR SCENARIO SEED DURATION [simulate options…]: simulates into DIR unless DIR holds
# a complete simulation made with the same arguments (DIR/.simulated records them).
simulate_once() {
  local dir="$1" scenario="$2" seed="$3" duration="$4"
  shift 4
  local args="--scenario $scenario --seed $seed --duration $duration $*"
  if [ -f "$dir/.simulated" ] && [ "$(cat "$dir/.simulated")" = "$args" ]; then
    echo "dataset: $dir (reused: $args)" >&2
    return 0
  fi
  rm -rf "$dir"
  mkdir -p "$dir"
  local t0=$SECONDS
  # shellcheck disable=SC2086
  "$bin_dir/simulate" $args --out "$dir" >"$dir/simulate.log"
  echo "$args" >"$dir/.simulated"
  echo "dataset: $dir (simulated in $((SECONDS - t0)) s: $args)" >&2
}

# run_mode DATASET MODE OUT_DIR [vlio_run options…]: runs vlio_run --json into OUT_DIR; stdout goes
# to OUT_DIR/run.out, stderr to OUT_DIR/run.err except vlio_run's "sweep i/n" lines, shown as one
# progress line. Sets run_rc (exit code) and run_error (vlio_run's "error: …" line, without the prefix).
run_mode() {
  local data="$1" mode="$2" out="$3"
  shift 3
  rm -rf "$out"
  mkdir -p "$out"
  local t0=$SECONDS
  {
    rc=0
    "$bin_dir/vlio_run" "$data" --mode "$mode" --out "$out" --json "$@" 2>&1 >"$out/run.out" || rc=$?
    echo "$rc" >"$out/exit_code"
  } | while IFS= read -r line; do
    case "$line" in
      sweep\ *) printf '\r  %-6s %s, %d s ' "$mode" "$line" "$((SECONDS - t0))" >&2 ;;
      *) echo "$line" >>"$out/run.err" ;;
    esac
  done
  run_rc=$(cat "$out/exit_code")
  run_error=""
  if [ "$run_rc" -ne 0 ]; then
    run_error=$(grep -m1 '^error: ' "$out/run.err" 2>/dev/null | sed 's/^error: //' || true)
    printf '\r  %-6s exit %s: %s\n' "$mode" "$run_rc" "$run_error" >&2
  else
    printf '\r  %-6s done in %d s%40s\n' "$mode" "$((SECONDS - t0))" "" >&2
  fi
}

# result OUT_DIR KEY: a number from the run's --json line (last line of run.out), "" when absent or null.
result() {
  tail -n 1 "$1/run.out" | jq -r --arg k "$2" '.[$k] // empty' 2>/dev/null || true
}

# fmt VALUE DIGITS: fixed-point, or "–" when empty.
fmt() {
  if [ -z "$1" ]; then echo "–"; else printf "%.${2}f" "$1"; fi
}
