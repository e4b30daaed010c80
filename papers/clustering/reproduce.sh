#!/usr/bin/env bash
# papers/clustering from a clean clone (README.md, "Regenerating it").
#   papers/clustering/reproduce.sh          # every run (three 50k and three 200k gases, the small
#                                           # gases, the benches) into out/clustering, then every CSV
#                                           # and PNG here: about 2 hours on one core
#   papers/clustering/reproduce.sh --quick  # replicate 1 of the 50k gas to step 10,000 into
#                                           # out/clustering/quick; its rows must equal rep-1.csv's
set -euo pipefail
source "$(dirname "$0")/../common.sh"
repro_setup clustering -- "$@"
if [ "$QUICK" = 1 ]; then
  target/venv/bin/python papers/clustering/study.py --quick
else
  target/venv/bin/python papers/clustering/study.py
fi
