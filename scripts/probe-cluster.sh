#!/usr/bin/env bash
# What a cluster-pair vdW kernel would cost against the engine's: a probe, not part of the
# engine. It applies scripts/probes/cluster.patch to HEAD in a git worktree
# (target/probe-cluster/tree) and runs the one test the patch adds,
# `effects::vdw::tests::probe_cluster_kernel` (ignored unless asked for), ROUNDS times
# (default 3), printing the load at each start.
#
#   scripts/probe-cluster.sh
#   ROUNDS=5 scripts/probe-cluster.sh
#
# The test takes the built-in S2 network at t = 0 and its pairs of nodes of other fibres
# within the list's reach (cutoff + skin, 4 nm). It times, on one thread, two passes of the
# LJ law (the engine's function) over them, medians of 7 x 50 passes in turns:
#   gather    the engine's kernel: the full list (each pair under both nodes), partners'
#             positions gathered BLOCK at a time;
#   clusters  clusters of up to 4 consecutive nodes of one fibre (cut at gaps over 2 nm),
#             their positions four lanes each; a half list of cluster pairs, a pair
#             wherever the pair list has a pair of their nodes; each cluster pair's 16 node
#             pairs in one block, the forces added to both clusters.
# It checks that both give the same forces to 1e-9 of the largest (the order of summation
# differs), and prints the counts and both times. The clusters' half list adds to both of
# a pair's clusters, which a parallel kernel could not do as it stands (it would need a
# deterministic reduction); the test runs on one thread. The patch is written against the
# engine at the commit that added it; a later src/effects/vdw.rs may need it written again.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-3}
. scripts/load.sh
. scripts/probes/engine.sh
probe_tree cluster
echo "probe cluster (HEAD $(git rev-parse --short HEAD) + scripts/probes/cluster.patch)"
for ((k = 1; k <= ROUNDS; k++)); do
  load_start
  line=$(cd "$WORK/tree" && CARGO_TARGET_DIR="$WORK/target" cargo test --release -q --lib \
    probe_cluster_kernel -- --ignored --nocapture 2>&1 | grep '^probe-cluster:')
  echo "round $k, load $LOAD, stolen $(stolen) %: ${line#probe-cluster: }"
done
probe_done
