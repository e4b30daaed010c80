#!/bin/bash
# papers/scaling, polydem against LAMMPS at its best settings (issue 17's peer target) with the persistent team:
# the warmed mixing layer at lambda 1, 2, 4, 8 and 20k, 100k particles; polydem's multi-grid (skins R_small/4 and
# R_small/2) and size-aware single grid against LAMMPS's four tuned inputs (bin and multi neighbor styles, skin
# R_small/4 and R_small/2, `neigh_modify every 1 delay 0 check yes`), first 1 thread against 1 rank, then 2 threads
# against 2 MPI ranks; ROUNDS interleaved rounds per cell (default 3: the target is a best of 3), each run a fresh
# process, into peers.csv (the columns of papers/mgns-cpu/tuned.csv).
#
#   papers/scaling/peers.sh          the committed peers.csv (then analyze.py --peers-table peers.csv)
#   THREADS=2 APPEND=1 papers/scaling/peers.sh
#                                    only the 2-thread cells, appended (the committed CSV ran 1, then 2 so)
#
# Needs LAMMPS (`lmp`, Debian lammps) and mpirun (Debian openmpi-bin); the cases are papers/mgns-cpu's (warm
# cases made when missing, as there).
set -euo pipefail
cd "$(dirname "$0")/../.."
ML=out/mixing-layer/cases
MLW=out/mixing-layer/warm
CSV=papers/scaling/peers.csv
PY=target/venv/bin/python
ROUNDS=${ROUNDS:-3}
THREADS=${THREADS:-"1 2"}
if [ ! -x "$PY" ]; then python3 -m venv target/venv && $PY -m pip install numpy scipy matplotlib; fi
[ -x target/release/polydem ] || cargo build --release
command -v lmp > /dev/null
mkdir -p $ML $MLW
for c in l1_N20k l2_N20k l4_N20k l8_N20k l1_N100k l2_N100k l4_N100k l8_N100k; do
  if [ ! -f $MLW/$c.toml ]; then
    n=${c#*_N}
    n=${n/k/000}
    $PY experiments/mixing-layer/make_cases.py --lam "${c:1:1}" --N "$n" --outdir $ML
    python3 experiments/mixing-layer/warm_cases.py --cases $ML --out $MLW --names "$c" --steps 2000
  fi
done
[ -n "${APPEND:-}" ] || rm -f $CSV
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for threads in $THREADS; do
  while read -r lam n steps; do
    python3 experiments/mixing-layer/study.py --cases $MLW --lam "$lam" --N "$n" --csv $CSV --threads "$threads" \
        --repeats "$ROUNDS" --skin-factor default,0.5 --max-pairs 2.5e8 --steps "$steps" --cap-steps "$steps" \
        --strategies multi-grid,single-grid --lammps-styles bin_tuned,bin_tuned_half,multi_tuned,multi_tuned_half \
        < /dev/null  # (mpirun would read the cells below from stdin)
  done <<'CELLS'
1 20k 500
2 20k 500
4 20k 500
8 20k 500
1 100k 150
2 100k 150
4 100k 150
8 100k 150
CELLS
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
