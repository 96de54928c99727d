#!/usr/bin/env bash
# Does a speed change keep the numbers? Runs the first 10 ns of the default scene (S2, every
# effect) with the engine at a reference commit and with the working tree, at the same time
# step, and prints the largest relative difference of the cut-plane forces and the work.
#
#   scripts/agreement.sh REF [DURATION_NS]     # REF: a commit, e.g. HEAD~1; default 10 ns
#
# The reference is built in a git worktree under target/agreement/ (its own target folder);
# the time step is the reference's (written into both scenes as `run.dt`), so the engines
# step the same trajectory. Exits 1 when a difference exceeds 1e-9 of the largest |F| (forces)
# or of the largest |W| (work).
set -euo pipefail
cd "$(dirname "$0")/.."
REF=${1:?usage: scripts/agreement.sh REF [DURATION_NS]}
DURATION=${2:-10}
TOL=${TOL:-1e-9}
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/agreement
. scripts/engines.sh
build_engines "$REF" "$WORK"

scene=$WORK/scene.toml
sed -e "s/^duration = .*/duration = $DURATION/" -e 's/^vtk_times = .*/vtk = false/' \
  -e 's/^checkpoint_every = .*/checkpoint_every = 0.0/' scenes/s2_biaxial_vdw.toml > "$scene"
dt=$("$REF_BIN" check "$scene" | awk -F': ' '/"dt(_ns)?":/ {gsub(/,/,"",$2); print $2; exit}')
sed -i "s/^\[run\]/[run]\ndt = $dt/" "$scene"
echo "reference $SHA, time step $dt ns, $DURATION ns"
"$REF_BIN" run "$scene" --out "$WORK/ref" --quiet >/dev/null
"$NEW_BIN" run "$scene" --out "$WORK/new" --quiet >/dev/null
python3 - "$WORK/ref/history.csv" "$WORK/new/history.csv" "$TOL" <<'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1])))
b = list(csv.DictReader(open(sys.argv[2])))
tol = float(sys.argv[3])
assert len(a) == len(b), f"{len(a)} vs {len(b)} rows"
bad = False
for cols in (["force_x_pN", "force_y_pN"], ["work_zJ"]):
    scale = max(abs(float(r[c])) for r in a for c in cols)
    err = max(abs(float(r[c]) - float(s[c])) for r, s in zip(a, b) for c in cols)
    print(f"{'+'.join(cols)}: max |difference| {err:.3e} = {err / scale:.3e} of the largest value")
    bad |= err > tol * scale
sys.exit(1 if bad else 0)
PY
