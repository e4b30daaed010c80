#!/usr/bin/env bash
# papers/vibrated-bed from a clean clone: the 25 runs of the rise-time study (Γ = 2..6, five packings
# each, one thread, one after another), `polydem bench` on the Γ = 4 bed, the CSVs and rise.png
# (papers/vibrated-bed/study.py). Run folders and scene variants go to out/vibrated-bed/runs/; a rerun
# skips the runs already there.
#   papers/vibrated-bed/reproduce.sh          # rewrites rise.csv, rise-summary.csv, timings.csv, rise.png
#   papers/vibrated-bed/reproduce.sh --quick  # Γ = 2, 4, 6 with seed 1 and the bench, rerun into
#                                             # out/vibrated-bed/quick/ and checked against the committed CSVs
set -euo pipefail
source "$(dirname "$0")/../common.sh"
repro_setup vibrated-bed -- "$@"
if [ "$QUICK" = 1 ]; then
  target/venv/bin/python papers/vibrated-bed/study.py --quick
else
  target/venv/bin/python papers/vibrated-bed/study.py
fi
