#!/usr/bin/env bash
# Side-by-side benchmark: perinet and LAMMPS on the same network with the same physics.
#
#   scripts/bench-lammps.sh [SCENE]      # default: scenes/s2_biaxial_vdw.toml (S2 RVE)
#   STEPS=2000 REPEAT=3 FULL_STEPS=200 BIN_TOLERANCE=1e-3 scripts/bench-lammps.sh
#
# For each physics variant ("bonds": harmonic bonds only; "bonds+vdW": bonds and lj/cut) the
# scene is exported with `perinet export-lammps --deck run` (breakage and contact dropped: fix
# bond/break would need one fix per bond type, and harmonic bonds have no contact branch), so
# both codes step the same network from the same state: grips, initial velocity profile,
# velocity Verlet at perinet's dt. perinet runs `perinet bench` on the exported scene.toml
# (1 and 2 threads), LAMMPS runs the deck serially and under `mpirun -np 2`. Each timing is the
# median of REPEAT runs: perinet's "full step" time, LAMMPS's "Loop time". The last column is
# LAMMPS time / perinet time at equal cores; "LAMMPS core-ns/bond" is its whole step time
# (cores x time) per bond, for comparison with the ~6 ns per harmonic bond the issue quotes.
#
# The "full" row is the whole scene: breakage, contact, crosslinks, vdW with its capped core,
# exported with binned bond types (--bin-tolerance BIN_TOLERANCE, one fix bond/break per type)
# so that LAMMPS can take it; perinet runs the export's scene.toml, which reads the same binned
# bonds. It runs FULL_STEPS steps (LAMMPS needs ~0.5 s per step there). The uptime line
# before the table says how loaded the machine was.
set -euo pipefail
cd "$(dirname "$0")/.."

SCENE=${1:-scenes/s2_biaxial_vdw.toml}
STEPS=${STEPS:-2000}
REPEAT=${REPEAT:-3}
FULL_STEPS=${FULL_STEPS:-200}
BIN_TOLERANCE=${BIN_TOLERANCE:-1e-3}
TARGET=${CARGO_TARGET_DIR:-target}
WORK=${WORK:-$TARGET/bench-lammps}
MPIRUN=(mpirun --oversubscribe -np 2)
[ "$(id -u)" -eq 0 ] && MPIRUN=(mpirun --allow-run-as-root --oversubscribe -np 2)

command -v lmp >/dev/null || { echo "lmp not found (apt-get install lammps)"; exit 1; }
command -v mpirun >/dev/null || { echo "mpirun not found (apt-get install openmpi-bin)"; exit 1; }
cargo build --release -q
PERINET=$TARGET/release/perinet

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

# Seconds per step of `perinet bench` (its median "full step" over one repetition).
perinet_step() { # dir threads steps
  "$PERINET" bench "$1/scene.toml" --steps "$3" --repeat 1 --threads "$2" |
    awk '/^full step:/ {print $3 / 1000}'
}

# Seconds per step of a LAMMPS run of the deck ("Loop time of T on N procs for S steps").
lammps_step() { # dir ranks
  local cmd=(lmp)
  [ "$2" -gt 1 ] && cmd=("${MPIRUN[@]}" lmp)
  (cd "$1" && "${cmd[@]}" -in in.run -log log.bench -screen none >/dev/null)
  awk '/^Loop time of/ {print $4 / $9}' "$1/log.bench"
}

rows=()
for variant in bonds bonds+vdW full; do
  dir="$WORK/${variant/+/_}"
  steps=$STEPS
  case $variant in
    bonds) opts=(--drop breakage,contact,vdw) ;;
    bonds+vdW) opts=(--drop breakage,contact) ;;
    full) opts=(--bin-tolerance "$BIN_TOLERANCE"); steps=$FULL_STEPS ;;
  esac
  echo "== $variant: exporting $SCENE ($steps steps, ${opts[*]})" >&2
  "$PERINET" export-lammps "$SCENE" --out "$dir" --deck run --steps "$steps" \
    --thermo-every "$steps" --dump-every "$steps" "${opts[@]}" >&2
  for cores in 1 2; do
    p=(); l=()
    for _ in $(seq "$REPEAT"); do
      p+=("$(perinet_step "$dir" "$cores" "$steps")")
      l+=("$(lammps_step "$dir" "$cores")")
      echo "   $variant, $cores core(s): perinet ${p[-1]} s/step, LAMMPS ${l[-1]} s/step" >&2
    done
    pm=$(printf '%s\n' "${p[@]}" | median)
    lm=$(printf '%s\n' "${l[@]}" | median)
    rows+=("$variant $cores $pm $lm")
  done
done

nodes=$(awk '/ atoms$/ {print $1; exit}' "$WORK/bonds/data.perinet")
bonds=$(awk '/ bonds$/ {print $1; exit}' "$WORK/bonds/data.perinet")
types=$(awk '/ bond types$/ {print $1; exit}' "$WORK/full/data.perinet")
echo
echo "network: $SCENE, $nodes nodes, $bonds bonds; $STEPS steps ($FULL_STEPS for full:" \
  "$types bond types at --bin-tolerance $BIN_TOLERANCE); median of $REPEAT"
echo "machine: $(uptime)"
printf '%-10s %5s %16s %16s %22s %15s\n' physics cores "perinet ms/step" "LAMMPS ms/step" "LAMMPS core-ns/bond" "LAMMPS/perinet"
for r in "${rows[@]}"; do
  read -r v c pm lm <<<"$r"
  awk -v v="$v" -v c="$c" -v pm="$pm" -v lm="$lm" -v nb="$bonds" 'BEGIN {
    printf "%-10s %5d %16.3f %16.3f %22.2f %15.2f\n", v, c, pm*1e3, lm*1e3, lm*1e9*c/nb, lm/pm }'
done
