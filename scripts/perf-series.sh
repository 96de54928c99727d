#!/usr/bin/env bash
# Every performance figure the README, lammps/README.md and docs/physics.md quote, measured at
# the working tree's engine in one series, one command after another, each stamped with the
# load average at its start and the hypervisor's stolen share over it (scripts/load.sh):
#
#   scripts/perf-series.sh            # about 30 min on the 2-core machine; prints only
#
#   1. the default run, `perinet bench --run`, three times on 2 threads and three on 1, in
#      turns, with the medians of each phase and their ratio;
#   2. the spectral S2 run (`perinet run scenes/s2_spectral.toml`, 2 threads), and three
#      runs of S2 with the vdW forces every 3 steps (`scenes/s2_vdw_every3.toml`, 2 threads);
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
# Three runs on each thread count, taken in turns (2, 1, 2, 1, 2, 1), so that a change of the
# machine's speed falls on both and not on one side of their ratio.
for k in 1 2 3; do
  for t in 2 1; do
    stamp "default run, $t thread(s), turn $k"
    $P bench --run --repeat 1 --threads "$t" 2>&1 | tail -12 | tee "$out/run_t${t}_$k.txt"
  done
done
echo "== default run, medians of the three turns"
python3 - "$out" <<'PY'
import statistics, sys
phases, med = [], {}
for t in (2, 1):
    runs = []
    for k in (1, 2, 3):
        row = {}
        for line in open(f"{sys.argv[1]}/run_t{t}_{k}.txt"):
            if line.startswith("scene"):
                continue
            name, rest = line.split(":", 1)
            row[name] = float(rest.split()[0])
            if name not in phases:
                phases.append(name)
        runs.append(row)
    med[t] = {p: statistics.median(r[p] for r in runs) for p in phases}
    print(f"{t} thread(s): runs " + ", ".join(f"{r['run']:.1f}" for r in runs) + " s")
print(f"{'phase':14} {'2 threads':>10} {'1 thread':>10} {'1t / 2t':>8}")
for p in phases:
    a, b = med[2][p], med[1][p]
    print(f"{p:14} {a:10.3f} {b:10.3f} {b / a if a > 0 else float('nan'):8.2f}")
PY
stamp "spectral S2, 2 threads"
# It fails its checks as documented (exit status 3).
{ $P run scenes/s2_spectral.toml --out "$out/spectral" --quiet --threads 2 2>&1 || [ $? -eq 3 ]; } |
  grep -E "^(peak|checks)"
python3 -c "import json, sys; d = json.load(open(sys.argv[1])); print('wall', round(d['wall_s'], 1), 's,', d['steps'], 'steps; engine', d['engine'])" "$out/spectral/summary.json"
for k in 1 2 3; do
  stamp "S2 with the vdW forces every 3 steps, 2 threads, run $k"
  $P run scenes/s2_vdw_every3.toml --out "$out/every3" --quiet --threads 2 2>&1 | grep -E "^(peak|checks)"
  python3 -c "import json, sys; d = json.load(open(sys.argv[1])); t = d['timing']; e = {x['name']: x for x in t['effects']}
print('wall', round(d['wall_s'], 1), 's,', d['steps'], 'steps; vdW upkeep', round(e['vdw']['upkeep_s'], 1), 's, vdW forces', round(e['vdw']['forces_s'], 1), 's, bonds', round(e['bond']['forces_s'], 1), 's; residual / grip work', '%.3g' % d['checks']['residual_over_grip_work'], '; broken', d['broken_bonds'], '; bounds: bonds', d['dt_bound_ns'], 'ns, vdW', d['dt_bound_vdw_ns'], 'ns (lowest met', d['dt_bound_vdw_lowest_ns'], 'ns), outer step', d['dt_ns'], 'ns')" "$out/every3/summary.json"
done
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
