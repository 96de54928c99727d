#!/usr/bin/env bash
# How the machine's speed moves within one process: a probe, not part of the engine. Copies
# scripts/probes/drift.rs into a git worktree of HEAD (target/probe-drift/tree) as a test
# and runs it RUNS times (default 3) on THREADS threads (default 2): the engine's vdW kernel
# at the positions of a checkpoint, ROUNDS rounds (default 60) of 200 passes back to back,
# each round's time printed. The same work in every round, so any change between rounds is
# the machine's. Prints the load and the share of CPU time stolen at each start.
#
#   scripts/probe-drift.sh
#   RUNS=2 THREADS=1 PERINET_PROBE_CHECKPOINT=OUT/checkpoint.bin scripts/probe-drift.sh
#
# Without PERINET_PROBE_CHECKPOINT, HEAD's engine first runs the default scene into
# target/probe-drift/run and its last checkpoint (at 80 ns) is used.
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${RUNS:-3}
THREADS=${THREADS:-2}
ROUNDS=${ROUNDS:-60}
. scripts/load.sh
. scripts/probes/engine.sh
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/probe-drift
mkdir -p "$WORK"
probe_checkpoint
probe_test_tree drift
echo "probe drift (HEAD $(git rev-parse --short HEAD)); positions of $CHECKPOINT"
for ((k = 1; k <= RUNS; k++)); do
  load_start
  started=$(date +%T)
  line=$(probe_test drift THREADS="$THREADS" ROUNDS="$ROUNDS" PERINET_PROBE_CHECKPOINT="$CHECKPOINT" |
    grep "^probe-drift:")
  echo "run $k, $started, load $LOAD, stolen $(stolen) %: ${line#probe-drift: }"
done
git worktree remove --force "$WORK/tree"
