#!/usr/bin/env bash
# Every performance figure the README, lammps/README.md and docs/physics.md quote, measured at
# the working tree's engine in one series, one command after another, each stamped with the
# load average at its start and the hypervisor's stolen share over it (scripts/load.sh):
#
#   scripts/perf-series.sh            # about 30 min on the 2-core machine; prints only
#
#   1. the default run, `perinet bench --run --repeat 3`, on 2 threads then on 1;
#   2. the spectral S2 run (`perinet run scenes/s2_spectral.toml`, 2 threads);
#   3. `STEPS=2000 REPEAT=3 FULL_STEPS=100 scripts/bench-lammps.sh` (perinet beside LAMMPS);
#   4. `perinet bench scenes/rve_1m.toml --threads 2 --repeat 5` four times, interleaved with
#      five `perinet bench --threads 2 --repeat 5` on the built-in S2 (ns per node-step and
#      the list rebuild, 10⁶ nodes against the RVE);
#   5. the peak RSS of the 10⁶-node run, three runs without frames and three with
#      (`/usr/bin/time -v`), with each run's checks;
#   6. what the heap holds at the 10⁶-node run's peak, `TOP=12 scripts/memory.sh`
#      (needs heaptrack);
#   7. `FOCUS=perinet::effects::vdw::Vdw::rebuild scripts/profile.sh` (needs linux-perf).
# Nothing is written into the repository; scratch output goes under target/perf-series/.
# Read the figures with the machine in mind: quote medians and the stamps beside them.
set -uo pipefail
cd "$(dirname "$0")/.." || exit 1
# shellcheck source=scripts/load.sh
source scripts/load.sh
cargo build --release -q
P=target/release/perinet
out=target/perf-series
mkdir -p "$out"
echo "commit $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- src Cargo.toml Cargo.lock || echo ', with the working tree'\''s changes'); the engine's name follows the spectral run"
stamp() {
  [ -n "${CPU_START:-}" ] && echo "   (stolen over it: $(stolen) %)"
  load_start
  echo "== $1  $(date +%T)  load $LOAD"
}
stamp "default run, 2 threads"
$P bench --run --repeat 3 --threads 2 2>&1 | tail -13
stamp "default run, 1 thread"
$P bench --run --repeat 3 --threads 1 2>&1 | tail -13
stamp "spectral S2, 2 threads"
$P run scenes/s2_spectral.toml --out "$out/spectral" --quiet --threads 2 2>&1 | grep -E "^(peak|checks)"
python3 -c "import json, sys; d = json.load(open(sys.argv[1])); print('wall', round(d['wall_s'], 1), 's,', d['steps'], 'steps; engine', d['engine'])" "$out/spectral/summary.json"
stamp "bench-lammps"
STEPS=2000 REPEAT=3 FULL_STEPS=100 scripts/bench-lammps.sh 2>&1 | tail -9
stamp "10^6 nodes against S2, interleaved"
for k in 1 2 3 4 5; do
  $P bench --threads 2 --repeat 5 2>&1 | grep -E "full step|vdw rebuild" | sed "s/^/S2 $k: /"
  [ "$k" = 5 ] && break
  $P bench scenes/rve_1m.toml --threads 2 --repeat 5 2>&1 | grep -E "full step|vdw rebuild" | sed "s/^/1M $k: /"
done
stamp "10^6 nodes, peak RSS (kB; 1,014,235 nodes)"
for scene in rve_1m rve_1m_frames; do
  for k in 1 2 3; do
    /usr/bin/time -v "$P" run "scenes/$scene.toml" --threads 2 --out "$out/$scene" --quiet 2>&1 |
      awk -v s="$scene" -v k="$k" '/^checks/ {c = $0} /Maximum resident/ {r = $NF} /Elapsed/ {w = $NF}
        END {printf "%s %d: %s kB, %.3f KiB per node, %s, %s\n", s, k, r, r / 1014235, w, c}'
  done
done
stamp "10^6 nodes, the heap at its peak"
TOP=12 scripts/memory.sh scenes/rve_1m.toml 2>"$out/memory.err" ||
  { cat "$out/memory.err" >&2; exit 1; }
stamp "profile of the default run"
# (the build's and perf's own messages go to profile.err, shown when the profile fails)
FOCUS=perinet::effects::vdw::Vdw::rebuild TOP=12 scripts/profile.sh 2>"$out/profile.err" ||
  { cat "$out/profile.err" >&2; exit 1; }
stamp "done"
