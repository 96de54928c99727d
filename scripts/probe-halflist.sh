#!/usr/bin/env bash
# Would a half list pay for the vdW kernel? A probe, not part of the engine: copies
# scripts/probes/halflist.rs into a git worktree of HEAD (target/probe-halflist/tree) as a
# test and runs it ROUNDS times (default 3) on 1 and on THREADS (default 2) threads, at the
# positions of a checkpoint, printing the load at each start.
#
#   scripts/probe-halflist.sh                        # the default run's last checkpoint
#   ROUNDS=5 PERINET_PROBE_CHECKPOINT=OUT/checkpoint.bin scripts/probe-halflist.sh
#
# The test (its doc comment says more) lays the engine's list out as a half list (each pair
# once, under its lower node) and times two kernels over it, each with a deterministic
# reduction (a pair's force written to its slot, then taken off its partner in a fixed
# order), against the engine's kernel over the full list (every pair twice); medians of 7
# rounds of 50 passes, in turns. It checks both give the forces of the pairs added one by
# one to 1e-9 of the largest. Without PERINET_PROBE_CHECKPOINT, HEAD's engine first runs the
# default scene into target/probe-halflist/run and its last checkpoint (at 80 ns) is used.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-3}
THREADS=${THREADS:-2}
. scripts/load.sh
. scripts/probes/engine.sh
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/probe-halflist
mkdir -p "$WORK"
probe_checkpoint
probe_test_tree halflist
echo "probe halflist (HEAD $(git rev-parse --short HEAD)); positions of $CHECKPOINT"
for ((k = 1; k <= ROUNDS; k++)); do
  for threads in 1 "$THREADS"; do
    load_start
    out=$(probe_test halflist THREADS="$threads" PERINET_PROBE_CHECKPOINT="$CHECKPOINT")
    echo "$out" | grep "^probe-halflist check:" | sed "s/^/round $k, /"
    line=$(echo "$out" | grep "^probe-halflist:")
    echo "round $k, load $LOAD, stolen $(stolen) %: ${line#probe-halflist: }"
  done
done
git worktree remove --force "$WORK/tree"
