#!/bin/bash
# Regenerates papers/vibrated-bed from a clean clone; run from the repository root:
#   bash papers/vibrated-bed/run.sh
# 25 runs (Γ = 2..6, five packings each) one after another on one thread, then `polydem
# bench` on one of them: about 20 minutes on one core. Run folders and scene variants go
# to out/vibrated-bed-study/ (rerunning skips the runs already there).
set -euo pipefail
cd "$(dirname "$0")/../.."
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} cargo build --release
if [ ! -x target/venv/bin/python ]; then
  python3 -m venv target/venv
  target/venv/bin/pip install matplotlib
fi
target/venv/bin/python papers/vibrated-bed/study.py
