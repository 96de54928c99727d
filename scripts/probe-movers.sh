#!/usr/bin/env bash
# What makes the vdW list's full builds: do the nodes that trigger them (the movers, more
# than skin/2 from where their rows were last searched) move with their neighbours, or
# against them? A probe, not part of the engine: it applies scripts/probes/movers.patch to
# HEAD in a git worktree (target/probe-movers/tree), builds that engine into its own target
# folder, runs the scene with PERINET_PROBE_MOVERS=1 and reads what each full build printed.
#
#   scripts/probe-movers.sh [SCENE]      # default: the built-in S2 (the default run)
#
# At every full build the patched engine prints, of that build's movers, how many are still
# more than skin/2 from where they would be if they had moved (since the last full build)
# as a whole with: the movers' mean move; their fibre's mean move; the mean move of the
# nodes within 8 places of them along their fibre; and how many moved more than skin/2
# against one of their own listed partners (nodes of other fibres within the list's reach),
# the motion that changes the pairs. The probe does not change the run: it checks that its
# history.csv is the one HEAD's engine writes. Printed: a table by window of the run's time
# (the builds dated by history.csv's neighbour_rebuilds column). The patch is written
# against the engine at the commit that added it; a later src/effects/vdw.rs may need it
# written again.
set -euo pipefail
cd "$(dirname "$0")/.."
SCENE=${1:-}
. scripts/probes/engine.sh
probe_engine movers
rm -rf "$WORK/out-probe" "$WORK/out-head"
# shellcheck disable=SC2086 # SCENE is one path or nothing
PERINET_PROBE_MOVERS=1 "$PROBE" run $SCENE --out "$WORK/out-probe" \
  --quiet 2>"$WORK/probe.txt" >/dev/null
# shellcheck disable=SC2086
./target/release/perinet run $SCENE --out "$WORK/out-head" --quiet >/dev/null
if ! cmp -s "$WORK/out-probe/history.csv" "$WORK/out-head/history.csv"; then
  echo "the probe's history.csv differs from HEAD's: the patch changed the run" >&2
  exit 1
fi
python3 - "$WORK/out-probe/history.csv" "$WORK/probe.txt" <<'PY'
import csv, sys

rows = list(csv.DictReader(open(sys.argv[1])))
dated = [(int(r["neighbour_rebuilds"]), float(r["time_ns"])) for r in rows]


def time_of(build):
    """The time of the first history row that counts this build."""
    return next((t for b, t in dated if b >= build), dated[-1][1])


builds = []
for line in open(sys.argv[2]):
    if line.startswith("PROBE "):
        w = line.split()
        v = {w[k]: int(w[k + 1]) for k in range(1, len(w) - 1, 2)}
        v["t"] = time_of(v["build"] + 1)
        builds.append(v)
if not builds:
    sys.exit("the probe printed no full build")
end = max(v["t"] for v in builds) + 1.0
print("the movers of each full build, the share still more than skin/2 off after taking away")
print("| window (ns) | full builds | movers per build | the movers' mean move | their fibre's | "
      "their ±8 fibre neighbours' | with a listed partner > skin/2 apart in move |")
print("|---|---|---|---|---|---|---|")
edges = [0.0, 20.0, 32.0, 45.0, 60.0, 75.0]
windows = [(a, b) for a, b in zip(edges, edges[1:] + [end]) if a < end] + [(0.0, end)]
for lo, hi in windows:
    sel = [v for v in builds if lo <= v["t"] < hi]
    movers = sum(v["movers"] for v in sel)
    if not sel or movers == 0:
        continue
    share = lambda key: sum(v[key] for v in sel) / movers
    print(f"| {lo:.0f}–{hi:.0f} | {len(sel)} | {movers / len(sel):.0f} | {share('global_left'):.3f} | "
          f"{share('fibre_left'):.3f} | {share('local_left'):.4f} | {share('pair_left'):.4f} |")
PY
probe_done
