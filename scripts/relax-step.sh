#!/usr/bin/env bash
# What FIRE's largest step costs and buys: relaxes map scenes (from docs/results/map, the
# relaxation only: `run.duration` cut to 0.01 ns) at several `relax.step_factor` values and
# prints one table row per scene and factor: converged, FIRE steps, largest force at the
# end, bonds broken while relaxing, relaxed energy, wall time. Two runs at a time, 1 thread
# each (a 2-core machine).
#
#   scripts/relax-step.sh [FACTORS]     # default "1 2 4"; scenes: SCENES="name ..."
set -euo pipefail
cd "$(dirname "$0")/.."
FACTORS=${1:-1 2 4}
SCENES=${SCENES:-bi_vdw0.1_relaxed_seed2 uni_vdw1_relaxed_sd0.5_seed1 uni_vdw1_relaxed_C_seed1 uni_vdw100_relaxed_A_seed1 uni_vdw100_relaxed_sd0.5_seed1}
cargo build --release -q --bin perinet
BIN=$(realpath -m "${CARGO_TARGET_DIR:-target}")/release/perinet
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
one() {
  local name=$1 factor=$2 dir=$WORK/$1_$2
  mkdir -p "$dir"
  sed -e '/^step_factor = /d' -e "s/^\[relax\]$/[relax]\nstep_factor = $factor/" \
    -e 's/^duration = .*/duration = 0.01/' "docs/results/map/$name/scene.toml" > "$dir/scene.toml"
  "$BIN" run "$dir/scene.toml" --out "$dir/out" --threads 1 --quiet > "$dir/log" 2>&1 || true
  python3 - "$dir/out/summary.json" "$name" "$factor" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["relax"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | {'yes' if r['converged'] else 'no'} | {r['steps']} "
      f"| {r['max_force_pN']:.4f} | {r['broken_bonds']} | {r['energy_end_zJ']:.1f} | {r['wall_s']:.1f} |")
PY
}
export -f one
export BIN WORK
echo "| scene | step_factor | converged | FIRE steps | largest force (pN) | bonds broken | energy (zJ) | wall (s) |"
echo "|---|---|---|---|---|---|---|---|"
for s in $SCENES; do for f in $FACTORS; do echo "$s $f"; done; done |
  xargs -P 2 -n 2 bash -c 'one "$0" "$1"' | sort -t'|' -k2,2 -k3,3n
