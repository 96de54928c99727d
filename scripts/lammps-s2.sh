#!/usr/bin/env bash
# The full S2 scene (or another) in LAMMPS with breakage, against perinet.
#
#   scripts/lammps-s2.sh [SCENE]           # export, run everything, compare (hours for S2)
#   scripts/lammps-s2.sh compare [SCENE]   # only compare what an earlier call left in WORK
#   STEPS=6000 BIN_TOLERANCE=1e-3 RANKS="1 2" WORK=target/lammps-s2 scripts/lammps-s2.sh
#
# The scene is exported with binned bond types (`--bin-tolerance`, so that breakage fits in
# LAMMPS as one `fix bond/break` per type) into WORK/deck, and run by LAMMPS serially and under
# `mpirun -np 2` (WORK/lammps-npN, STEPS steps; default the scene's whole run). perinet runs
# the original scene (WORK/perinet-exact) and the export's scene.toml, which reads the binned
# bonds back (WORK/perinet-binned): the binned run is the deck's model, the exact run the
# scene's, so their difference is what binning explains. The comparison prints, over the steps
# all runs have, the largest difference of the cut-plane force histories F_x, F_y relative to
# the exact run's peak force, pair by pair, and the peak forces themselves.
set -euo pipefail
cd "$(dirname "$0")/.."

MODE=run
if [ "${1:-}" = compare ]; then MODE=compare; shift; fi
SCENE=${1:-scenes/s2_biaxial_vdw.toml}
BIN_TOLERANCE=${BIN_TOLERANCE:-1e-3}
RANKS=${RANKS:-1 2}
TARGET=${CARGO_TARGET_DIR:-target}
WORK=${WORK:-$TARGET/lammps-s2}
PERINET=$TARGET/release/perinet
MPIRUN=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && MPIRUN=(mpirun --allow-run-as-root --oversubscribe)

if [ "$MODE" = run ]; then
  command -v lmp >/dev/null || { echo "lmp not found (apt-get install lammps)"; exit 1; }
  cargo build --release -q
  steps=()
  [ -n "${STEPS:-}" ] && steps=(--steps "$STEPS")
  mkdir -p "$WORK"
  echo "== exporting $SCENE (--bin-tolerance $BIN_TOLERANCE) into $WORK/deck" >&2
  "$PERINET" export-lammps "$SCENE" --out "$WORK/deck" --deck run \
    --bin-tolerance "$BIN_TOLERANCE" --dump-every 1000000 "${steps[@]}" | tee "$WORK/export.txt"
  echo "== perinet: the scene, and the binned deck's scene.toml" >&2
  "$PERINET" run "$SCENE" --out "$WORK/perinet-exact" --quiet
  "$PERINET" run "$WORK/deck/scene.toml" --out "$WORK/perinet-binned" --quiet
  for r in $RANKS; do
    dir="$WORK/lammps-np$r"
    rm -rf "$dir" && cp -r "$WORK/deck" "$dir"
    echo "== LAMMPS, $r rank(s), in $dir" >&2
    cmd=(lmp)
    [ "$r" -gt 1 ] && cmd=("${MPIRUN[@]}" -np "$r" lmp)
    (cd "$dir" && "${cmd[@]}" -in in.run -log log.lammps -screen none)
  done
fi

python3 - "$WORK" $RANKS <<'EOF'
import csv, sys, os
work, ranks = sys.argv[1], sys.argv[2:]

def perinet(name):
    path = os.path.join(work, name, "history.csv")
    with open(path) as f:
        return {int(r["step"]): (float(r["force_x_pN"]), float(r["force_y_pN"]), float(r["strain"]))
                for r in csv.DictReader(f)}

def lammps(name):
    out = {}
    path = os.path.join(work, name, "history.txt")
    title = None
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                title = line[1:].split()
                continue
            v = line.split()
            if len(v) == len(title):
                r = dict(zip(title, v))
                out[int(r["step"])] = (float(r["force_x_pN"]), float(r["force_y_pN"]), None)
    return out

runs = {"perinet exact": perinet("perinet-exact"), "perinet binned": perinet("perinet-binned")}
for r in ranks:
    if os.path.exists(os.path.join(work, f"lammps-np{r}", "history.txt")):
        runs[f"LAMMPS np {r}"] = lammps(f"lammps-np{r}")
steps = sorted(set.intersection(*(set(h) for h in runs.values())))
exact = runs["perinet exact"]
last = steps[-1]
peak = max(max(abs(exact[s][0]), abs(exact[s][1])) for s in steps)
print(f"compared steps: 0..{last} ({len(steps)} history rows, strain up to {exact[last][2]:.4f}); "
      f"exact run's peak |F| over them: {peak:.2f} pN")
for name, h in runs.items():
    s_pk = max(steps, key=lambda s: max(h[s][0], h[s][1]))
    print(f"  {name:15} peak F_x {max(h[s][0] for s in steps):9.2f} pN, "
          f"peak F_y {max(h[s][1] for s in steps):9.2f} pN (at step {s_pk}), "
          f"F_x, F_y at step {last}: {h[last][0]:.3f}, {h[last][1]:.3f} pN")
names = list(runs)
for i, a in enumerate(names):
    for b in names[i + 1:]:
        d = max(max(abs(runs[a][s][0] - runs[b][s][0]), abs(runs[a][s][1] - runs[b][s][1]))
                for s in steps)
        print(f"  max |F({a}) - F({b})| / peak = {d / peak:.3e}")
EOF
