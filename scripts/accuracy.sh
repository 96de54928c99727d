#!/usr/bin/env bash
# Regenerates docs/accuracy.md (and its figure, table and the estimate the study pages carry,
# docs/accuracy/default_error.json) from the accuracy-versus-cost study:
# `perinet study accuracy`. Extra arguments go to it, e.g. --quick. ACCURACY=DIR writes the
# study folder elsewhere (and DIR.md beside it) instead of docs/accuracy.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${ACCURACY:-docs/accuracy}
cargo run --release -q -- study accuracy --out "$out" "$@"
sed -e "s#(pareto\.png)#($(basename "$out")/pareto.png)#" "$out/README.md" > "$out.md"
echo "wrote $out.md"
