#!/usr/bin/env bash
# Regenerates docs/accuracy.md (and its figure and table in docs/accuracy/) from the
# accuracy-versus-cost study: `perinet study accuracy`.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
./target/release/perinet study accuracy --out docs/accuracy "$@"
sed -e 's#(pareto\.svg)#(accuracy/pareto.svg)#' docs/accuracy/README.md > docs/accuracy.md
echo "wrote docs/accuracy.md"
