#!/bin/bash
set -x
cd /work/main
S=experiments/mixing-layer/study.py
W=experiments/mixing-layer/warm_cases.py
CSV=papers/mgns-cpu/results.csv
T="l1_N20k,l2_N20k,l4_N20k,l8_N20k,l1_N100k,l2_N100k,l4_N100k,l8_N100k"
python3 $W --cases /tmp/ml --out /tmp/mlw --names $T --steps 2000
python3 $S --cases /tmp/mlw --lam 1,2,4,8 --N 20k,100k --csv $CSV --repeat-cells $T --max-pairs 2.5e8
python3 $S --cases /tmp/mlw --lam 1,2,4,8 --N 20k,100k --csv $CSV --repeat-cells $T --no-lammps --strategies multi-grid,single-grid --skin-factor 0.5
R="l1_N50k,l1_N200k,l2_N50k,l2_N200k,l3_N20k,l3_N50k,l3_N100k,l3_N200k,l4_N50k,l4_N200k,l6_N20k,l6_N50k,l6_N100k,l6_N200k,l8_N50k,l8_N200k,l10_N20k,l10_N50k,l10_N100k,l10_N200k"
python3 $W --cases /tmp/ml --out /tmp/mlw --names $R --steps 2000
python3 $S --cases /tmp/mlw --lam 1,2,3,4,6,8,10 --N 20k,50k,100k,200k --csv $CSV --max-pairs 2.5e8
python3 $W --cases /tmp/ml --out /tmp/mlw --names l1_N1M,l8_N1M --steps 2000
python3 $S --cases /tmp/mlw --lam 1,8 --N 1M --csv $CSV --strategies multi-grid,multi-grid-paper
python3 $S --cases /tmp/mlw --lam 1,2,3,4,6,8,10 --N 100k --csv $CSV --threads 2 --no-lammps --strategies multi-grid
echo PIPELINE DONE
