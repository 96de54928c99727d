#!/usr/bin/env bash
# Where a whole run's time goes, by function: `perf record` of `perinet run SCENE` with an
# engine built with frame pointers, so that the samples of the thread that steps the run
# carry their callers and each of the engine's functions gets its inclusive share.
#
#   scripts/profile.sh [SCENE]                 # default: the built-in S2 scene
#   THREADS=1 FREQ=999 TOP=40 scripts/profile.sh scenes/s5_uniaxial_vdw.toml
#   FOCUS=perinet::effects::vdw::Vdw::rebuild scripts/profile.sh
#
# The engine is built from the working tree in target/profile/ (RUSTFLAGS: the x86-64-v3 of
# .cargo/config.toml plus -C force-frame-pointers=yes; the same source, so the same engine
# name, but its timings are not the release build's: read the shares, not the seconds).
# Printed: the load average at the start and the share of the CPU time the hypervisor stole
# over the run (/proc/stat); each thread's share of the samples (perf samples a thread only
# while it runs: a thread that sleeps has fewer); for the thread that steps the run (rayon's
# first worker, which also does its share of every parallel loop), the inclusive share of
# each `perinet::` function among its samples, largest first; and the largest self shares
# over all threads, where the other workers' samples land (rayon's generic loop bodies, under
# names such as `ForEachConsumer::consume_iter`), with `sched_yield` (idle workers spinning).
# With FOCUS (a function's name as perf prints it, matched from its start): of the stepping
# thread's samples under that function, the share under each function it calls, and the
# share of each leaf (where the samples were taken).
# Needs perf (Debian: apt-get install linux-perf). perf.data and the run stay in
# target/profile/ for `perf report -i target/profile/perf.data`.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/load.sh
SCENE=${1:-}
THREADS=${THREADS:-2}
FREQ=${FREQ:-499}
TOP=${TOP:-25}
FOCUS=${FOCUS:-}
if ! command -v perf >/dev/null; then
  echo "profile.sh: perf not found (Debian: apt-get install linux-perf)" >&2
  exit 1
fi
WORK=$(realpath -m "${CARGO_TARGET_DIR:-target}")/profile
mkdir -p "$WORK"
RUSTFLAGS="-C target-cpu=x86-64-v3 -C force-frame-pointers=yes" CARGO_TARGET_DIR="$WORK" \
  cargo build --release -q --bin perinet
BIN=$WORK/release/perinet

rm -rf "$WORK/run"
load_start
# shellcheck disable=SC2086 # SCENE is one path or nothing
perf record -q -F "$FREQ" --call-graph fp -o "$WORK/perf.data" \
  "$BIN" run $SCENE --out "$WORK/run" --quiet --threads "$THREADS" >/dev/null
echo "${SCENE:-the built-in S2}, $THREADS threads, $FREQ samples/s; load $LOAD at the start, $(stolen) % stolen"
python3 -c 'import json, sys; s = json.load(open(sys.argv[1]))
print("engine %s, wall %.1f s (frame-pointer build), checks %s" % (s["engine"], s["wall_s"],
      "passed" if s["checks"]["valid"] else "FAILED"))' "$WORK/run/summary.json"

# (no sample lines, as for a run too short to be sampled, is not an error: the summary says so)
report() { perf report -i "$WORK/perf.data" --stdio -g none "$@" 2>/dev/null | grep -E '^ +[0-9.]+%' || true; }
report --no-children --sort pid >"$WORK/threads.txt"
report --children --sort pid,sym >"$WORK/inclusive.txt"
report --no-children --sort sym >"$WORK/self.txt"
if [ -n "$FOCUS" ]; then
  perf script -i "$WORK/perf.data" -F tid,ip,sym 2>/dev/null >"$WORK/script.txt"
fi
python3 - "$WORK" "$TOP" "$FOCUS" <<'PY'
import collections, re, sys
work, top, focus = sys.argv[1], int(sys.argv[2]), sys.argv[3]
threads = []
for line in open(f"{work}/threads.txt"):
    share, pid = line.split()[:2]
    threads.append((pid, float(share.rstrip("%"))))
if not threads:
    print("no samples: the run was too short for perf to sample (raise FREQ or run longer)")
    sys.exit(0)
print("samples by thread: " + ", ".join(f"{p} {s:.1f} %" for p, s in threads))
# The stepping thread: the one whose samples reach the step loop.
row = re.compile(r"^\s*([0-9.]+)%\s+([0-9.]+)%\s+(\S+)\s+\[.\]\s+(.*)$")
incl = {}
for line in open(f"{work}/inclusive.txt"):
    m = row.match(line)
    if m:
        incl.setdefault(m.group(3), []).append((float(m.group(1)), m.group(4).strip()))
stepping = next((p for p, fs in incl.items()
                 if any(f.startswith("perinet::integrate::driver::step_loop") for _, f in fs)), None)
if stepping is None:
    print("no samples reach perinet::integrate::driver::step_loop")
    sys.exit(0)
share = dict(threads)[stepping]
print(f"\ninclusive shares on the stepping thread {stepping} (of its samples):")
fs = [(s, f) for s, f in incl[stepping] if f.startswith(("perinet::", "<perinet::"))]
for s, f in fs[:top]:
    print(f"  {100 * s / share:6.2f} %  {f}")
print("\nlargest self shares, all threads (of all samples):")
for line in list(open(f"{work}/self.txt"))[:top]:
    s, rest = line.split(None, 1)
    print(f"  {s:>7}  {rest.split(']', 1)[-1].strip()}")
yield_share = sum(float(l.split()[0].rstrip("%")) for l in open(f"{work}/self.txt")
                  if "sched_yield" in l)
print(f"\nsched_yield (self, all threads): {yield_share:.2f} % of all samples")
if not focus:
    sys.exit(0)
# perf script: a line "tid" per sample (padded with spaces to perf's width), then its frames
# (a tab, ip and symbol), the leaf first.
tid = int(stepping.split(":")[0])
samples, chain, this = [], None, None
for line in open(f"{work}/script.txt"):
    if not line.startswith("\t"):
        if line.strip():
            this = int(line.split()[0]) == tid
            chain = []
            if this:
                samples.append(chain)
    elif this:
        parts = line.split(None, 1)
        if len(parts) == 2:
            chain.append(parts[1].strip())
child, leaf, n = collections.Counter(), collections.Counter(), 0
for c in samples:
    k = next((k for k, f in enumerate(c) if f.startswith(focus)), None)
    if k is None:
        continue
    n += 1
    child[c[k - 1] if k > 0 else "(its own code)"] += 1
    leaf[c[0]] += 1
print(f"\n{n} samples of the stepping thread under {focus} ({100 * n / max(len(samples), 1):.2f} % of its samples)")
if n:
    print("  by the function it calls:")
    for f, c in child.most_common(top):
        print(f"    {100 * c / n:6.2f} %  {f}")
    print("  by leaf:")
    for f, c in leaf.most_common(top):
        print(f"    {100 * c / n:6.2f} %  {f}")
PY
