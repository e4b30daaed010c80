#!/bin/bash
# papers/chute from a clean clone: every run of run.sh (scenes by experiments/chute/gen.py), the bench states
# (snapshots of the runs' VTK files, and the full chute's checkpoint at 1.25 s that run.sh keeps), the benches, and
# every table and figure of the README (analyze.py bins / infinite / bench), the runs' summaries copied into data/.
#
#   papers/chute/reproduce.sh           # full: ~7 h on 2 cores (README), rewrites the CSV/PNG here and data/
#   papers/chute/reproduce.sh --quick   # infinite chute 29 deg, packing 1, to 0.25 s, and its bench, then compared
#
# Runs go to out/chute (out/chute/quick for --quick).
set -euo pipefail
source "$(dirname "$0")/../common.sh"
repro_setup chute -- "$@"
P=papers/chute
A="$PY $P/analyze.py"
# the README's bench is bench.sh's (200 steps, 6 interleaved repetitions, 1 thread); --quick benches one state with
# its functions, the least of 5
export POLYDEM PY RUNS=$OUT
REPEAT=5
source $P/bench.sh

if [ $QUICK = 1 ]; then
  # one infinite-chute run to 0.25 s (its VTK series is deterministic: compared with infinite_series.csv bit for
  # bit), and the bench of data/cpu-inf-29-s1-t0.250.json from its last snapshot (state hash bit for bit, speedups
  # within the VMs' drift)
  mkdir -p $OUT/inf
  python3 experiments/chute/gen.py infinite --theta 29 --length 0.1 --seed 1 --end-time 1.0 --interval 8065 --vtk \
      --outdir $OUT/inf --name inf-29-s1 > /dev/null
  $POLYDEM run $OUT/inf/inf-29-s1.toml --threads 1 --overwrite --steps 40325 --out $OUT/inf/out-29-s1 > $OUT/run.log
  $A infinite $OUT/inf/out-29-s1 --steady-window 0.5 --out $OUT > /dev/null 2>&1
  snapshot_bench $OUT/inf/out-29-s1 $OUT/inf/inf-29-s1.toml 40325 $OUT
  $A bench $OUT/cpu-*.json --out $OUT > /dev/null
  $PY $P/quick_check.py $OUT
  repro_done
  exit 0
fi

RUNS=$OUT BIN=$POLYDEM $P/run.sh
$A bins $OUT/mini/out-* --out $P
$A bins $OUT/full/out-* --out $P --name chute_full_bins
$A infinite $OUT/inf/out-* --steady-window 0.5 --out $P
for kind in inf mini full; do
  for d in $OUT/$kind/out-*; do
    k=${d##*/out-}
    cp $d/summary.json $P/data/$kind-$k-summary.json
  done
done
# the bench states (already made by run.sh) and the bench
$P/bench.sh
repro_done
