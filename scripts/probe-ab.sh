#!/usr/bin/env bash
# Would a change to the engine pay? Times a probe engine (HEAD with scripts/probes/NAME.patch)
# against HEAD's, the kernels and whole runs in turns, and checks that the probe computes the
# same run. A probe, not part of the engine: the patches here are speed experiments that did
# not land, kept so that anyone can measure them again.
#
#   scripts/probe-ab.sh NAME [SCENE]     # default: the built-in S2 (the default run)
#   KERNEL_ROUNDS=3 ROUNDS=2 THREADS=2 scripts/probe-ab.sh lanes
#   PERINET_PROBE_BULK_SEARCH=0.5 scripts/probe-ab.sh bulk
#
# The patches:
#   lanes    the vdW kernel reads its partners' positions from a copy padded to four lanes
#            and aligned (one load per partner, not three), written again at each force pass
#   compact  the vdW kernel finds a row's separations first and evaluates the LJ law only for
#            the pairs within the cut-off (the others add zeros), instead of for every
#            listed pair in blocks without branches
#   bulk     instead of a full build when more than one node in 64 is a mover, the rows of
#            every node more than PERINET_PROBE_BULK_SEARCH (default 0.25) of the skin from
#            its reference are searched again and every row is written again in one
#            parallel pass (0.5: the movers' rows only); it prints each pass to stderr
#   cutsum   the vdW cut force summed in fixed chunks of 256 pairs, the chunks' sums then
#            added in order (in parallel, the same bits for any number of threads, but not
#            the one serial sum's: its history.csv differs in the force columns, so the
#            script exits 1; scripts/agreement.sh in its tree measures by how much)
#   planebuf the vdW cut force's buffer of pair forces one per plane, so that both planes,
#            run side by side, find their pair forces in parallel (now the one that finds
#            the single buffer taken sums serially); the same bits
#   near     the vdW kernel sums near rows: each row's partners within cutoff + 2 m when
#            the near rows were all decided (m, the move a node may make, the skin over
#            PERINET_PROBE_NEAR_MOVE, default 8), decided again at every full build and
#            whenever more than one node in PERINET_PROBE_NEAR_LOOSE (default 16) is loose
#            (moved more than m since: its near row is then its whole row, and it joins
#            its partners'); rows whose entries a row search changed are decided anew
#            within cutoff + 4 m. The same bits (a pair beyond the cut-off adds a zero);
#            summary.json gains near_builds
# (scripts/probe-kernels.sh times the vdW kernel's patches after the tear.)
#
# First KERNEL_ROUNDS (default 3) rounds of `perinet bench SCENE` on 1 thread and on THREADS
# (default 2), HEAD then the probe in odd rounds and the other way round in even ones; printed: the medians over the
# rounds of the full step, the bond and vdW kernels and a vdW list build, and probe / HEAD.
# Then ROUNDS (default 2) rounds of whole runs (`perinet run SCENE --quiet --threads THREADS`,
# the order swapped each round): each run's wall time, checks, load at its start and the
# share of CPU time stolen; per engine the medians of the run and of each phase of its
# summary.json, and probe / HEAD; and, since the machine's speed drifts between runs, the
# vdW forces over the bond forces of each run (the bond kernel is the same code in both).
# It exits 1 when a probe run's history.csv differs from HEAD's in any column but the
# list's counters (vdw_pairs, neighbour_rebuilds, neighbour_row_searches), or its VTK
# frames differ. With bulk, the number of passes and the rows searched per pass (stderr).
# The patches are written against the engine at the commit that added them; a later
# src/effects/vdw.rs may need them written again.
set -euo pipefail
cd "$(dirname "$0")/.."
NAME=${1:?usage: scripts/probe-ab.sh NAME [SCENE]}
SCENE=${2:-}
KERNEL_ROUNDS=${KERNEL_ROUNDS:-3}
ROUNDS=${ROUNDS:-2}
THREADS=${THREADS:-2}
if [ ! -f "scripts/probes/$NAME.patch" ]; then
  echo "probe-ab.sh: no scripts/probes/$NAME.patch" >&2
  exit 2
fi
. scripts/load.sh
. scripts/probes/engine.sh
probe_engine "$NAME"
declare -A BIN=([head]=./target/release/perinet [probe]=$PROBE)
rm -rf "$WORK/kernels" "$WORK/runs" && mkdir -p "$WORK/kernels" "$WORK/runs"

echo "probe $NAME (HEAD $(git rev-parse --short HEAD) + scripts/probes/$NAME.patch)" \
  "against HEAD; ${SCENE:-the built-in S2}"
for ((k = 1; k <= KERNEL_ROUNDS; k++)); do
  order=(head probe)
  ((k % 2 == 0)) && order=(probe head)
  for t in 1 "$THREADS"; do
    for who in "${order[@]}"; do
      load_start
      # shellcheck disable=SC2086 # SCENE is one path or nothing
      "${BIN[$who]}" bench $SCENE --threads "$t" --steps 200 --repeat 7 \
        >"$WORK/kernels/$who-t$t-$k.txt" 2>"$WORK/kernels/$who-t$t-$k.stderr"
      echo "kernels round $k, $t thread(s), $who: load $LOAD, stolen $(stolen) %"
    done
  done
done
python3 - "$WORK/kernels" "$KERNEL_ROUNDS" 1 "$THREADS" <<'PY'
import os, re, statistics, sys
root, rounds, threads = sys.argv[1], int(sys.argv[2]), sorted(set(sys.argv[3:]))
keys = {"full step": "ms/step", "bond forces": "ms/step", "vdw forces": "ms/step",
        "vdw rebuild": "ms each"}
def read(path):
    out = {}
    for line in open(path):
        m = re.match(r"([a-z ]+):\s+([0-9.]+) ms", line)
        if m and m.group(1) in keys:
            out[m.group(1)] = float(m.group(2))
    return out
for t in threads:
    print(f"kernels, {t} thread(s), medians of {rounds} rounds (ms): head, probe, probe / head")
    got = {w: [read(os.path.join(root, f"{w}-t{t}-{k}.txt")) for k in range(1, rounds + 1)]
           for w in ("head", "probe")}
    for key, unit in keys.items():
        a = statistics.median(r[key] for r in got["head"])
        b = statistics.median(r[key] for r in got["probe"])
        rounds_b = ", ".join(f"{r[key]:.3f}" for r in got["probe"])
        rounds_a = ", ".join(f"{r[key]:.3f}" for r in got["head"])
        print(f"  {key:<12} {a:8.3f} {b:8.3f} {b / a:7.3f}   ({unit}; head {rounds_a}; probe {rounds_b})")
PY

# shellcheck disable=SC2086 # SCENE is one path or nothing
timed_rounds "$ROUNDS" "$WORK/runs" head "${BIN[head]}" probe "${BIN[probe]}" $SCENE

status=0
python3 - "$WORK/runs" "$ROUNDS" <<'PY' || status=$?
import csv, filecmp, json, os, statistics, sys
sys.path.insert(0, "scripts")
from runs import phases, print_medians
root, rounds = sys.argv[1], int(sys.argv[2])
counters = {"vdw_pairs", "neighbour_rebuilds", "neighbour_row_searches"}
def columns(d):
    rows = list(csv.reader(open(os.path.join(d, "history.csv"))))
    keep = [c for c, name in enumerate(rows[0]) if name not in counters]
    return [[r[c] for c in keep] for r in rows]
base = os.path.join(root, "head-1")
same = True
for w in ("head", "probe"):
    for k in range(1, rounds + 1):
        d = os.path.join(root, f"{w}-{k}")
        if d == base:
            continue
        if columns(d) != columns(base):
            print(f"{w}-{k}: history.csv differs from head-1's beyond the list's counters")
            same = False
        for f in sorted(os.listdir(os.path.join(base, "vtk"))) if os.path.isdir(os.path.join(base, "vtk")) else []:
            if not filecmp.cmp(os.path.join(base, "vtk", f), os.path.join(d, "vtk", f), shallow=False):
                print(f"{w}-{k}: vtk/{f} differs from head-1's")
                same = False
if same:
    print("every run's history.csv (but the list's counters) and VTK frames are head-1's")
runs = {w: [json.load(open(os.path.join(root, f"{w}-{k}", "summary.json")))
            for k in range(1, rounds + 1)] for w in ("head", "probe")}
for w, rs in runs.items():
    last = list(csv.DictReader(open(os.path.join(root, f"{w}-1", "history.csv"))))[-1]
    print(f"{w}: engine {rs[0]['engine']}; full builds {last.get('neighbour_rebuilds')}, "
          f"row searches {last.get('neighbour_row_searches')}, pairs at the end {last.get('vdw_pairs')}")
print_medians(runs["head"], runs["probe"], ("head", "probe", "probe / head"))
for w, rs in runs.items():
    per = ", ".join(f"{phases(s)['vdw forces'] / phases(s)['bond forces']:.3f}" for s in rs)
    print(f"{w}: vdW forces / bond forces by run: {per}")
passes = [l for l in open(os.path.join(root, "probe-1.stderr")) if l.startswith("probe-bulk pass")]
if passes:
    searched = [int(l.split()[6]) for l in passes]
    print(f"probe-1: {len(passes)} bulk passes, rows searched per pass: median "
          f"{statistics.median(searched):.0f}, mean {statistics.mean(searched):.0f}")
sys.exit(0 if same else 1)
PY
probe_done
exit $status
