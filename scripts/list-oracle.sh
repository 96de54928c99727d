#!/usr/bin/env bash
# How long could one full build of the vdW list serve, at best, in the default run, before,
# during and after the tear? Runs the built-in S2 scene at HEAD's engine with VTK frames in
# windows (every STRIDE steps, default 2, for SPAN steps, default 180, from each of the
# times in WINDOWS, default "10 32 45 60 75 88" ns; the last must end by 90 ns) into OUT
# (default target/list-oracle/run), then scripts/list-oracle.py on it: per window, the
# oracle interval (until a pair within the cut-off was not listed at the build) and a plain
# Verlet list's, against the engine's full builds and row searches there. The default run's
# physics and step (the frames change what is written, not the run).
#
#   scripts/list-oracle.sh
#   WINDOWS="60 75" OUT=/tmp/oracle scripts/list-oracle.sh
#
# The frames take about 5 MB each (540 with the defaults); OUT/vtk is removed at the end
# unless KEEP=1.
set -euo pipefail
cd "$(dirname "$0")/.."
WINDOWS=${WINDOWS:-10 32 45 60 75 88}
STRIDE=${STRIDE:-2}
SPAN=${SPAN:-180}
if ! [[ $STRIDE =~ ^[1-9][0-9]*$ && $SPAN =~ ^[0-9]+$ ]] || ((SPAN < 11 * STRIDE)); then
  echo "list-oracle.sh: STRIDE must be a whole number >= 1 and SPAN one >= 11 STRIDE (a window needs more than 10 frames); got STRIDE=$STRIDE, SPAN=$SPAN" >&2
  exit 2
fi
OUT=$(realpath -m "${OUT:-${CARGO_TARGET_DIR:-target}/list-oracle/run}")
. scripts/load.sh
cargo build --release -q --bin perinet
PY=target/pyenv/bin/python3
if ! "$PY" -c "import numpy" 2>/dev/null; then
  PY=/usr/bin/python3
fi
dt=$(./target/release/perinet check scenes/s2_biaxial_vdw.toml | sed -n 's/ *"dt_ns": \([0-9.e-]*\),/\1/p')
if [ -z "$dt" ]; then
  echo "list-oracle.sh: no dt_ns in \`perinet check scenes/s2_biaxial_vdw.toml\`" >&2
  exit 1
fi
times=$(awk -v dt="$dt" -v stride="$STRIDE" -v span="$SPAN" -v w="$WINDOWS" 'BEGIN {
  n = split(w, t, " "); sep = ""
  for (i = 1; i <= n; i++) {
    k0 = int(t[i] / dt + 0.5)
    for (k = 0; k <= span; k += stride) { printf "%s%.9f", sep, (k0 + k + 0.25) * dt; sep = ", " }
  }
}')
rm -rf "$OUT"
mkdir -p "$OUT"
# (The whole run: its duration sets the step, so the frames' times fall on steps as planned.)
sed -e "s/^vtk_times = .*/vtk_times = [$times]/" scenes/s2_biaxial_vdw.toml >"$OUT.toml"
load_start
echo "list-oracle: the S2 scene with frame windows at $WINDOWS ns into $OUT (load $LOAD)"
./target/release/perinet run "$OUT.toml" --out "$OUT" --quiet --threads 2 | tail -2
"$PY" scripts/list-oracle.py "$OUT"
if [ "${KEEP:-0}" != 1 ]; then
  rm -rf "$OUT/vtk"
fi
