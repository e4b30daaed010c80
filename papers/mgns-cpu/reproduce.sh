#!/bin/bash
# The mixing-layer study behind papers/mgns-cpu, from a clean clone: the cases (make_cases.py, into
# out/mixing-layer/cases), warmed 2000 steps (warm_cases.py, into out/mixing-layer/warm), the study runs
# appending to results.csv (the steps between "study" and "analysis" are the ones that ran), the figures.
# Needs target/release/polydem (cargo build --release), LAMMPS's `lmp` on PATH, and a Python with numpy, scipy
# and matplotlib for make_cases.py and analyze.py (PY, default target/venv/bin/python: made below if missing).
set -ex
cd "$(dirname "$0")/../.."
S=experiments/mixing-layer/study.py
W=experiments/mixing-layer/warm_cases.py
CSV=papers/mgns-cpu/results.csv
ML=out/mixing-layer/cases
MLW=out/mixing-layer/warm
PY=${PY:-target/venv/bin/python}
if [ ! -x "$PY" ]; then python3 -m venv target/venv && target/venv/bin/pip install numpy scipy matplotlib; PY=target/venv/bin/python; fi
mkdir -p $ML $MLW
# cases
$PY experiments/mixing-layer/make_cases.py --lam 1,2,3,4,6,8,10 --N 20000,50000,100000,200000 --outdir $ML
$PY experiments/mixing-layer/make_cases.py --lam 1,8 --N 1000000 --outdir $ML
# study
T="l1_N20k,l2_N20k,l4_N20k,l8_N20k,l1_N100k,l2_N100k,l4_N100k,l8_N100k"
python3 $W --cases $ML --out $MLW --names $T --steps 2000
python3 $S --cases $MLW --lam 1,2,4,8 --N 20k,100k --csv $CSV --repeat-cells $T --max-pairs 2.5e8
python3 $S --cases $MLW --lam 1,2,4,8 --N 20k,100k --csv $CSV --repeat-cells $T --no-lammps --strategies multi-grid,single-grid --skin-factor 0.5
R="l1_N50k,l1_N200k,l2_N50k,l2_N200k,l3_N20k,l3_N50k,l3_N100k,l3_N200k,l4_N50k,l4_N200k,l6_N20k,l6_N50k,l6_N100k,l6_N200k,l8_N50k,l8_N200k,l10_N20k,l10_N50k,l10_N100k,l10_N200k"
python3 $W --cases $ML --out $MLW --names $R --steps 2000
python3 $S --cases $MLW --lam 1,2,3,4,6,8,10 --N 20k,50k,100k,200k --csv $CSV --max-pairs 2.5e8
python3 $W --cases $ML --out $MLW --names l1_N1M,l8_N1M --steps 2000
python3 $S --cases $MLW --lam 1,8 --N 1M --csv $CSV --strategies multi-grid,multi-grid-paper
python3 $S --cases $MLW --lam 1,2,3,4,6,8,10 --N 100k --csv $CSV --threads 2 --no-lammps --strategies multi-grid
# analysis
$PY papers/mgns-cpu/analyze.py --cases $MLW
echo PIPELINE DONE
