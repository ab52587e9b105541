#!/bin/bash
# The per-call figures of docs/performance.md, measured and summarised in one run:
#   scripts/measure.sh            # all benches (≈ 10 min on 2 cores)
#   scripts/measure.sh --quick    # shorter warm-up and measurement (≈ 4 min), noisier
# Run it on an otherwise idle machine: the summary prints the load beside the figures.
# It writes target/measure/summary.md (what docs/performance.md quotes) and criterion's
# own reports under target/criterion/.
set -euo pipefail
cd "$(dirname "$0")/.."
args=(--noplot)
[ "${1:-}" = --quick ] && args+=(--warm-up-time 1 --measurement-time 2)
export MEASURE_LOAD_BEFORE="$(cut -d' ' -f1 /proc/loadavg)"
cargo bench --bench per_call --bench evaluate_call -- "${args[@]}" >&2
mkdir -p target/measure
python3 scripts/measure.py target/criterion | tee target/measure/summary.md
