# Sourced by .ci/run and scripts/ci_sanitize.sh: `timed NAME LIMIT_S COMMAND...` runs COMMAND,
# killed after LIMIT_S seconds (0: no limit; a killed part fails, with exit code 124), and prints
# on stderr "ci: NAME: W s wall, C s CPU (user+sys), load A -> B". CPU is that of the command and
# all it waited for; on a shared machine it tells the work apart from the waiting (a quiet 2-core
# machine needs about CPU / 2 wall for the parallel parts).

_timed_cpu() {  # sets _timed_cpu_s: CPU seconds (user + sys) of the shell's finished children
  local f
  f="$(mktemp)"
  times >"$f"  # in this shell: in a $(...) subshell, times reports the subshell's own children
  _timed_cpu_s=$(tail -n 1 "$f" | awk '{ s = 0; for (i = 1; i <= 2; i++) { split($i, a, "m"); sub("s", "", a[2]); s += a[1] * 60 + a[2] } printf "%.0f", s }')
  rm -f "$f"
}

timed() {
  local name="$1" limit="$2" t0=$SECONDS c0 load0 status=0
  shift 2
  _timed_cpu
  c0=$_timed_cpu_s
  load0="$(cut -d' ' -f1 /proc/loadavg)"
  if [ "$limit" -gt 0 ]; then
    timeout --kill-after=30 "$limit" "$@" || status=$?
  else
    "$@" || status=$?
  fi
  _timed_cpu
  echo "ci: $name: $((SECONDS - t0)) s wall, $((_timed_cpu_s - c0)) s CPU (user+sys)," \
    "load $load0 -> $(cut -d' ' -f1 /proc/loadavg)" >&2
  if [ "$status" -eq 124 ]; then
    echo "ci: $name: stopped after its limit of $limit s" >&2
  fi
  return "$status"
}
