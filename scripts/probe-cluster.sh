#!/usr/bin/env bash
# What a cluster-pair vdW list would cost against the engine's: a probe, not part of the
# engine. It applies scripts/probes/cluster.patch to HEAD in a git worktree
# (target/probe-cluster/tree) and runs one of the two tests the patch adds (ignored unless
# asked for), ROUNDS times (default 3), printing the load at each start.
#
#   scripts/probe-cluster.sh                     # TEST=kernel
#   ROUNDS=5 scripts/probe-cluster.sh
#   TEST=list scripts/probe-cluster.sh
#   TEST=list PERINET_PROBE_CHECKPOINT=OUT/checkpoint.bin scripts/probe-cluster.sh
#
# TEST=kernel (`effects::vdw::tests::probe_cluster_kernel`) takes the built-in S2 network at
# t = 0 and its pairs of nodes of other fibres within the list's reach (cutoff + skin, 4 nm).
# It times, on one thread, two passes of the LJ law (the engine's function) over them,
# medians of 7 x 50 passes in turns:
#   gather    the engine's kernel: the full list (each pair under both nodes), partners'
#             positions gathered BLOCK at a time;
#   clusters  clusters of up to 4 consecutive nodes of one fibre (cut at gaps over 2 nm),
#             their positions four lanes each; a half list of cluster pairs, a pair
#             wherever the pair list has a pair of their nodes; each cluster pair's 16 node
#             pairs in one block, the forces added to both clusters.
# It checks that both give the same forces to 1e-9 of the largest (the order of summation
# differs), and prints the counts and both times. This half list adds to both of a pair's
# clusters, which a parallel kernel cannot do as it stands; TEST=list does it.
#
# TEST=list (`effects::vdw::tests::probe_cluster_list`) times a cluster-pair list whole on
# 1 and 2 threads, medians of 7 rounds, over the S2 network at t = 0 or at the positions of
# the checkpoint PERINET_PROBE_CHECKPOINT names (a `perinet run --out OUT` keeps
# its last checkpoint in OUT/checkpoint.bin: the default run's at 80 ns):
#   build     `Vdw::rebuild` (the engine's full build) against a build of the cluster
#             list: clusters of up to 4 consecutive nodes of one fibre, cut where two are
#             over 2 nm apart, their bounding boxes binned by centre, a cluster pair kept
#             when the boxes come within the reach; a half list, rows increasing, and each
#             cluster's incoming pairs;
#   kernel    the engine's gather over the full list, in parallel, against the cluster
#             kernel in parallel with a deterministic reduction: positions copied into
#             lanes, each row's own cluster summed in the row and the partner's 4 forces
#             written to the pair's slot, then each cluster's slots added in increasing
#             order (the same sums for any number of threads).
# It checks that both kernels give the same forces to 1e-9 of the largest.
#
# The patch is written against the engine at the commit that added it; a later
# src/effects/vdw.rs may need it written again.
set -euo pipefail
cd "$(dirname "$0")/.."
ROUNDS=${ROUNDS:-3}
TEST=${TEST:-kernel}
case $TEST in
  kernel) name=probe_cluster_kernel prefix=probe-cluster ;;
  list) name=probe_cluster_list prefix=probe-cluster-list ;;
  *)
    echo "TEST=$TEST: kernel or list" >&2
    exit 2
    ;;
esac
. scripts/load.sh
. scripts/probes/engine.sh
probe_tree cluster
echo "probe cluster, $name (HEAD $(git rev-parse --short HEAD) + scripts/probes/cluster.patch)"
for ((k = 1; k <= ROUNDS; k++)); do
  load_start
  line=$(cd "$WORK/tree" && CARGO_TARGET_DIR="$WORK/target" cargo test --release -q --lib \
    "$name" -- --ignored --nocapture 2>&1 | grep "^$prefix:")
  echo "round $k, load $LOAD, stolen $(stolen) %: ${line#"$prefix": }"
done
probe_done
