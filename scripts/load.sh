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
#   timed_rounds ROUNDS DIR A BIN_A B BIN_B [ARGS...]
#                 # ROUNDS rounds of timed_run, A's engine then B's in odd rounds and the
#                 # other way round in even ones (the machine's drift falls on both), each
#                 # into DIR/NAME-K, labelled "round K NAME"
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
timed_rounds() {
  local rounds=$1 dir=$2 k who
  local -A bin=([$3]=$4 [$5]=$6)
  local -a names=("$3" "$5")
  local width=$((${#3} > ${#5} ? ${#3} : ${#5}))
  shift 6
  for ((k = 1; k <= rounds; k++)); do
    for who in "${names[@]}"; do
      timed_run "$(printf 'round %d %-*s' "$k" "$width" "$who")" "${bin[$who]}" \
        "$dir/$who-$k" "$@"
    done
    names=("${names[1]}" "${names[0]}")
  done
}
