#!/usr/bin/env bash
# Does the order of the nodes in memory matter to the vdW kernel? A probe, not part of the
# engine: HEAD's vdW kernel and full build with a scene's nodes laid out in four orders
# (scripts/probes/order.rs, a test copied into a git worktree of HEAD).
#
#   scripts/probe-order.sh [SCENE]      # default: scenes/rve_1m.toml (10^6 nodes), every pair listed
#   ROUNDS=3 THREADS=2 scripts/probe-order.sh scenes/s2_biaxial_vdw.toml
#
# The orders: own (the network's: fibre after fibre); fibres (whole fibres sorted by the
# Morton key of their centroid's 8 nm cell); runs (runs of up to 16 consecutive nodes of one
# fibre sorted by the Morton key of their first node's cell); shuffled (those runs in a
# scrambled order). At the reference positions; the list built in full for each order, then
# the kernel timed (medians of 7 rounds of 50 passes, 5 above 10^5 nodes) and a full build
# (median of 5), after a warm-up pass over all four orders that is not printed; on 1 thread
# and on THREADS (default 2), ROUNDS rounds (default 2). The list holds the same pairs in
# every order only when it keeps every pair: the scene is used with
# `bonded_pairs = "include"` added to its [effects.vdw] (target/probe-order/scene.toml), as
# the engine's crosslinked pairs follow the network's own order. Printed: each line, then per
# order and thread count the medians over the rounds, and order / own.
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=${1:-scenes/rve_1m.toml}
ROUNDS=${ROUNDS:-2}
THREADS=${THREADS:-2}
if [ ! -f "$SCENE" ]; then
  echo "probe-order.sh: no scene $SCENE" >&2
  exit 2
fi
if ! grep -q '^\[effects\.vdw\]' "$SCENE"; then
  echo "probe-order.sh: $SCENE has no [effects.vdw]" >&2
  exit 2
fi
. scripts/load.sh
. scripts/probes/engine.sh
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/probe-order
mkdir -p "$WORK"
sed '/^\[effects\.vdw\]/a bonded_pairs = "include"' "$SCENE" >"$WORK/scene.toml"
probe_test_tree order

echo "probe-order (HEAD $(git rev-parse --short HEAD)): $SCENE with every pair listed"
: >"$WORK/lines.txt"
for ((k = 1; k <= ROUNDS; k++)); do
  for t in 1 "$THREADS"; do
    load_start
    out=$(probe_test order THREADS="$t" PERINET_PROBE_SCENE="$WORK/scene.toml" |
      grep "^probe-order:")
    echo "round $k, $t thread(s): load $LOAD at the start, stolen $(stolen) %"
    while read -r l; do echo "  ${l#probe-order: }"; done <<<"$out"
    echo "$out" >>"$WORK/lines.txt"
  done
done

python3 - "$WORK/lines.txt" <<'PY'
import re, statistics, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.search(r"(\d+) thread\(s\), (\d+) nodes, (\d+) pairs, order (\w+): vdw forces ([0-9.]+) ms, build ([0-9.]+) ms", line)
    if m:
        rows.setdefault((int(m[1]), m[4]), []).append((int(m[3]), float(m[5]), float(m[6])))
for t in sorted({t for t, _ in rows}):
    own = rows[(t, "own")]
    k0, b0 = statistics.median(r[1] for r in own), statistics.median(r[2] for r in own)
    print(f"{t} thread(s), medians (ms): order, pairs, vdW forces, / own, build, / own")
    for name in ("own", "fibres", "runs", "shuffled"):
        rs = rows[(t, name)]
        k, b = statistics.median(r[1] for r in rs), statistics.median(r[2] for r in rs)
        pairs = ", ".join(sorted({str(r[0]) for r in rs}))
        print(f"  {name:<9} {pairs:>9} {k:9.3f} {k / k0:6.3f} {b:9.2f} {b / b0:6.3f}")
PY
git worktree remove --force "$WORK/tree"
