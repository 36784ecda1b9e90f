#!/usr/bin/env bash
# Run the bundled thesis studies (rigs/studies/fig-*.toml and the phase map) one after the
# other, each into out/studies/<stem>/ (table, JSON, figures, <stem>-thesis.csv with the
# thesis's values beside ours). Finished points are kept, so a rerun after a change to a
# scene or to bed preparation recomputes only what changed (the study fingerprint covers the
# scene text; remove out/studies to start over).
# Usage: scripts/run-thesis-studies.sh [GRAINRIG_BINARY] [extra sweep args, e.g. --threads 2]
# (GRAINRIG_BINARY: `grainrig` on the PATH, or a path; default target/release/grainrig)
# The Monte Carlo study (rigs/studies/sensitivity-table-8-1.toml, 600 runs) is not run here:
#   grainrig sweep rigs/studies/sensitivity-table-8-1.toml --out-dir out/studies/sensitivity
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-target/release/grainrig}"
shift || true
failed=0
for s in rigs/studies/fig-*.toml rigs/studies/phase-map-gamma-zeta.toml; do
    stem="$(basename "$s" .toml)"
    echo "== $stem"
    start=$(date +%s)
    if "$bin" sweep "$s" --out-dir "out/studies/$stem" --quiet "$@"; then
        echo "   wall time $(( $(date +%s) - start )) s"
    else
        echo "   FAILED after $(( $(date +%s) - start )) s"
        failed=$((failed + 1))
    fi
done
if [ "$failed" -gt 0 ]; then
    echo "$failed studies failed"
    exit 1
fi
