#!/bin/bash
# Regenerates papers/clustering from a clean clone; run from the repository root:
#   bash papers/clustering/run.sh
# Three replicate gases of experiments/clustering/clustering-50k.toml and one of the 200k
# clustering.toml, one after another on one thread; five 5k gases (spring constant, time step,
# monodisperse); then `polydem bench` of single-grid, multi-grid and dynamic on four states; then
# the analysis. About 55 minutes on one core of the shared VM (README.md). Run folders go to
# out/clustering/ (rerunning skips what is there).
set -euo pipefail
cd "$(dirname "$0")/../.."
CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} cargo build --release
if [ ! -x target/venv/bin/python ]; then
  python3 -m venv target/venv
  target/venv/bin/pip install numpy matplotlib
fi
target/venv/bin/python papers/clustering/study.py
