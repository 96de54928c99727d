# shellcheck shell=bash
# Sourced by scripts that time runs (scripts/bench-ab.sh, scripts/profile.sh): how loaded the
# machine was, the way every timing in the docs is qualified.
#
#   load_start    # sets LOAD (the 1-minute load average now) and notes the CPU times
#   stolen        # prints the share (%) of the CPU time the hypervisor stole since load_start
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
