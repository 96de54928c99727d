#!/usr/bin/env bash
# Is a speed change faster, and does it keep the bits? Times whole runs of a scene with the
# engine at a reference commit and with the working tree's, interleaved so that the machine's
# drift falls on both, and checks that every run wrote the same files.
#
#   scripts/bench-ab.sh REF [SCENE]      # REF: a commit, e.g. HEAD~1; default the built-in S2
#   ROUNDS=3 THREADS=1 scripts/bench-ab.sh HEAD~1 scenes/s5_uniaxial_vdw.toml
#
# Round k runs the reference then the working tree for odd k, the other way round for even k
# (ROUNDS, default 2: two runs of each). Every run is `perinet run SCENE --out DIR --quiet
# --threads THREADS` (default 2), the run `perinet bench --run` times; its summary.json gives
# the wall time, the breakdown by phase and the run's own checks. Printed: each run's wall
# time, its checks, the load average at its start and the share of the CPU time the
# hypervisor stole over it (/proc/stat); then per engine the median of the run and of each
# phase, and new / reference. The reference is built in a git worktree under
# target/bench-ab/, in its own target folder (scripts/engines.sh). Exits 1 when a run's
# history.csv, run.pvd or VTK frames differ from the reference's first run
# (scripts/agreement.sh REF then says by how much).
set -euo pipefail
cd "$(dirname "$0")/.."
REF=${1:?usage: scripts/bench-ab.sh REF [SCENE]}
SCENE=${2:-}
ROUNDS=${ROUNDS:-2}
THREADS=${THREADS:-2}
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/bench-ab
. scripts/engines.sh
. scripts/load.sh
build_engines "$REF" "$WORK"

rm -rf "$WORK"/runs && mkdir -p "$WORK"/runs
echo "reference: $SHA; new: the working tree; ${SCENE:-the built-in S2}, $THREADS threads, $ROUNDS rounds"
# shellcheck disable=SC2086 # SCENE is one path or nothing
timed_rounds "$ROUNDS" "$WORK/runs" ref "$REF_BIN" new "$NEW_BIN" $SCENE

same=0
base=$WORK/runs/ref-1
for out in "$WORK"/runs/*-*/; do
  out=${out%/}
  [ "$out" = "$base" ] && continue
  for f in history.csv $(cd "$base" && ls run.pvd vtk/* 2>/dev/null); do
    if ! cmp -s "$base/$f" "$out/$f"; then
      echo "differs from ref-1: $(basename "$out")/$f"
      same=1
    fi
  done
done
[ "$same" -eq 0 ] && echo "every run's history.csv and VTK frames are ref-1's, byte for byte"

python3 - "$WORK/runs" "$ROUNDS" <<'PY'
import json, os, sys
sys.path.insert(0, "scripts")
from runs import print_medians
root, rounds = sys.argv[1], int(sys.argv[2])
runs = {w: [json.load(open(os.path.join(root, f"{w}-{k}", "summary.json")))
            for k in range(1, rounds + 1)] for w in ("ref", "new")}
for w, rs in runs.items():
    print(f"{w}: engine {rs[0]['engine']}")
print_medians(runs["ref"], runs["new"], ("reference", "new", "new / ref"))
PY
exit $same
