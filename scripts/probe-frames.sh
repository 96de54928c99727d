#!/usr/bin/env bash
# Does list upkeep in frames that move with the network spare the vdW list's full builds?
# A probe, not part of the engine: it applies scripts/probes/frames.patch to HEAD in a git
# worktree (target/probe-frames/tree), builds that engine into its own target folder and
# runs the scene with it once per block side, between runs of HEAD's engine.
#
#   scripts/probe-frames.sh [SCENE]          # default: the built-in S2 (the default run)
#   SIDES="2 3 5" scripts/probe-frames.sh    # block sides in list reaches (cutoff + skin)
#
# The patched engine groups the nodes by where they were at the full build into cubic
# blocks; each step every block gets a frame (the centre of the box bounding its nodes'
# moves since their references) and a node is a mover when it is off its block's frame by
# more than (skin - D)/2, D the largest distance from its block's frame to a neighbouring
# block's. The proof is in the patch (Vdw::upkeep). It builds the list again when a block's
# D exceeds the skin ("spread"), when a node has moved farther since the build than the
# blocks allow ("moved", (side - cutoff - 2 skin)/2), when more than one node in 64 is a mover
# ("movers") or when more than 32 nodes are off their frame by more than the skin since the
# build ("strays"). A probe's run must have HEAD's physics: the script checks every column of
# its history.csv but the list's three counters against HEAD's. Printed, per engine: full
# builds (by cause for the probe), row searches, the vdW upkeep's seconds and the wall
# time (one run each, in turn: read the times with the load printed beside them). The patch
# is written against the engine at the commit that added it; a later src/ may need it
# written again. Its tests are HEAD's: on the patched tree the brute-force check of
# kept_list_holds_every_pair_in_reach (every pair within the cut-off listed, at each of 400
# steps of drifting and whipping nodes) passes in its first setting (32 strays; the test
# stops there, so its second does not run), while that test's bound on full builds and
# upkeep_follows_the_moves (a lone node's move asks for a search; with frames a node alone
# in its block moves with its frame) fail: they are HEAD's upkeep policy, not the guarantee.
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=${1:-}
SIDES=${SIDES:-2 3 5}
. scripts/load.sh
. scripts/probes/engine.sh
probe_engine frames
rm -rf "$WORK"/out-*
runs=()
load_start
echo "HEAD load $LOAD" >"$WORK/loads.txt"
# shellcheck disable=SC2086 # SCENE is one path or nothing
./target/release/perinet run $SCENE --out "$WORK/out-head" --quiet >/dev/null
for side in $SIDES; do
  load_start
  echo "$side load $LOAD" >>"$WORK/loads.txt"
  # shellcheck disable=SC2086
  PERINET_PROBE_BLOCK=$side "$PROBE" run $SCENE \
    --out "$WORK/out-$side" --quiet 2>"$WORK/probe-$side.txt" >/dev/null
  runs+=("$side")
done
python3 - "$WORK" "${runs[@]}" <<'PY'
import csv, json, sys

work, sides = sys.argv[1], sys.argv[2:]
loads = dict(line.split(" load ") for line in open(f"{work}/loads.txt").read().splitlines())
counters = {"vdw_pairs", "neighbour_rebuilds", "neighbour_row_searches"}
head = list(csv.DictReader(open(f"{work}/out-head/history.csv")))


def figures(out):
    s = json.load(open(f"{out}/summary.json"))
    vdw = next(e for e in s["timing"]["effects"] if e["name"] == "vdw")
    return s["neighbour_rebuilds"], s["neighbour_row_searches"], vdw["upkeep_s"], s["wall_s"]


print("| engine | load at start | full builds | by cause: spread, moved, movers, strays | "
      "row searches | vdW upkeep (s) | wall (s) |")
print("|---|---|---|---|---|---|---|")
b, r, u, w = figures(f"{work}/out-head")
print(f"| HEAD | {loads['HEAD']} | {b} | — | {r} | {u:.1f} | {w:.1f} |")
failed = False
for side in sides:
    rows = list(csv.DictReader(open(f"{work}/out-{side}/history.csv")))
    same = len(rows) == len(head) and all(
        a[c] == h[c] for a, h in zip(rows, head) for c in h if c not in counters)
    if not same:
        print(f"blocks of {side} reaches: the physics differs from HEAD's", file=sys.stderr)
        failed = True
    line = next(l for l in open(f"{work}/probe-{side}.txt") if l.startswith("PROBE "))
    p = line.split()
    v = {p[k]: int(p[k + 1]) for k in range(1, len(p) - 1, 2)}
    b, r, u, w = figures(f"{work}/out-{side}")
    print(f"| blocks of {side} reaches | {loads[side]} | {b} | {v['spread']}, {v['moved']}, "
          f"{v['movers']}, {v['strays']} | {r} | {u:.1f} | {w:.1f} |")
sys.exit(1 if failed else 0)
PY
probe_done
