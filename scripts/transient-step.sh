#!/usr/bin/env bash
# Is an energy residual the integration error of a start-up transient? Runs the first
# DURATION ns of a map scene (from docs/results/map) at several `run.dt_fraction` values and
# prints, per fraction: the step, the steps, the largest |energy residual|, the grip work,
# and the bonds broken. A residual that falls with the step is the integrator's error (a
# booking leak would not fall).
#
#   scripts/transient-step.sh [SCENE] [DURATION_NS] [FRACTIONS]
#   # defaults: uni_vdw100_B_seed1, 1.0, "0.7 0.35 0.175"
set -euo pipefail
cd "$(dirname "$0")/.."
NAME=${1:-uni_vdw100_B_seed1}
DURATION=${2:-1.0}
FRACTIONS=${3:-0.7 0.35 0.175}
cargo build --release -q --bin perinet
BIN=$(realpath -m "${CARGO_TARGET_DIR:-target}")/release/perinet
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
echo "| dt_fraction | dt (ns) | steps | largest residual (zJ) | grip work (zJ) | bonds broken |"
echo "|---|---|---|---|---|---|"
for f in $FRACTIONS; do
  sed -e "s/^duration = .*/duration = $DURATION/" -e "s/^dt_fraction = .*/dt_fraction = $f/" \
    "docs/results/map/$NAME/scene.toml" > "$WORK/$f.toml"
  "$BIN" run "$WORK/$f.toml" --out "$WORK/$f" --threads 1 --quiet > "$WORK/$f.log" 2>&1 || true
  python3 - "$WORK/$f" "$f" <<'PY'
import csv, json, sys
d, f = sys.argv[1], sys.argv[2]
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(open(d + "/history.csv")))
res = max(abs(float(r["energy_residual_zJ"])) for r in rows)
print(f"| {f} | {s['dt_ns']:.3e} | {s['steps']} | {res:.1f} | {float(rows[-1]['grip_work_zJ']):.1f} "
      f"| {s['broken_bonds']} |")
PY
done
