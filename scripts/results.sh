#!/usr/bin/env bash
# Regenerates every committed study page and figure with the engine at HEAD:
#   1. the accuracy study (docs/accuracy.md, docs/accuracy/), whose estimate of the default
#      settings' discretisation error every study table carries;
#   2. `perinet study all` into docs/results (S1–S6 and the map, one folder per study);
#   3. the reduced S3 with 10 seeds (docs/results/s3_l80);
#   4. the collecting page docs/results.md.
# A run folder is reused only when its scene is the same and its summary names this engine;
# every run of another engine (or of none) is rerun from a clean folder, and an interrupted
# regeneration resumes with the runs this engine has already done. Full size: hours on 2
# cores. Extra arguments go to every `perinet study` call, e.g. --threads 2 or --quick.
# RESULTS=DIR and ACCURACY=DIR write elsewhere than docs/results and docs/accuracy (the
# collecting page is then DIR.md).
set -euo pipefail
cd "$(dirname "$0")/.."
results=${RESULTS:-docs/results}
accuracy=${ACCURACY:-docs/accuracy}
cargo build --release -q
ACCURACY="$accuracy" ./scripts/accuracy.sh "$@"
quick=--quick
for a in "$@"; do [ "$a" = --quick ] && quick=""; done
run() { nice cargo run --release -q -- study "$@"; }
run all --out "$results" --index "$results.md" --accuracy "$accuracy" "$@"
run s3 $quick --seeds 10 --out "$results/s3_l80" --accuracy "$accuracy" "$@"
run all --collect --out "$results" --index "$results.md" --accuracy "$accuracy" "$@"
