# shellcheck shell=bash
# Sourced by scripts that time runs (scripts/bench-ab.sh, scripts/probe-ab.sh, scripts/profile.sh):
# how loaded the machine was, the way every timing in the docs is qualified.
#
#   load_start    # sets LOAD (the 1-minute load average now) and notes the CPU times
#   stolen        # prints the share (%) of the CPU time the hypervisor stole since load_start
#   timed_run LABEL BIN OUT [ARGS...]
#                 # `BIN run ARGS --out OUT --quiet --threads $THREADS`, its stderr kept in
#                 # OUT.stderr (printed if the run fails), then one line: LABEL, the load at
#                 # the run's start, the share stolen over it, its wall time and its checks
#
# /proc/stat's first line: user, nice, system, idle, iowait, irq, softirq, steal.
cpu_times() { awk '/^cpu /{t=0; for (i = 2; i <= 9; i++) t += $i; print t, $9}' /proc/stat; }
load_start() {
  LOAD=$(cut -d' ' -f1 /proc/loadavg)
  CPU_START=$(cpu_times)
}
# (0 when no CPU time passed at all, as over a run shorter than the kernel's clock tick)
stolen() {
  echo "$CPU_START $(cpu_times)" |
    awk '{d = $3 - $1; printf "%.3f", (d > 0 ? 100 * ($4 - $2) / d : 0)}'
}
timed_run() {
  local label=$1 bin=$2 out=$3 status=0
  shift 3
  load_start
  "$bin" run "$@" --out "$out" --quiet --threads "$THREADS" >/dev/null 2>"$out.stderr" ||
    status=$?
  if [ "$status" -ne 0 ]; then
    tail -n 20 "$out.stderr" >&2
    return "$status"
  fi
  printf '%s load %5s  stolen %6s %%  ' "$label" "$LOAD" "$(stolen)"
  python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))
print("wall %.3f s, checks %s" % (s["wall_s"], "passed" if s["checks"]["valid"] else "FAILED"))' \
    "$out/summary.json"
}
