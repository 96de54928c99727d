#!/usr/bin/env bash
# Regenerates every study of docs/results.md: runs `perinet study all` into docs/results
# (one folder per study; finished identical runs are reused, delete a folder to rerun it)
# and writes the collecting page docs/results.md. Full size: hours on 2 cores.
# Extra arguments go to `perinet study`, e.g. --threads 2 or --quick.
set -euo pipefail
cd "$(dirname "$0")/.."
exec nice cargo run --release -q -- study all --out docs/results --index docs/results.md "$@"
