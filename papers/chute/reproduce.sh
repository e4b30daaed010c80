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
STRATEGIES=single-grid,multi-grid,dynamic,multi-grid:litmus,single-grid-paper

# the README's bench: 200 steps, 3 interleaved repetitions, 1 thread; --quick takes the least of 5, as the timings of
# one loaded VM scatter more (the state hashes do not depend on it)
REPEAT=3
[ $QUICK = 1 ] && REPEAT=5
bench() {  # scene json [--from checkpoint]
  local scene=$1 json=$2
  shift 2
  $POLYDEM bench $scene "$@" --neighbor $STRATEGIES --steps 200 --repeat $REPEAT --threads 1 --json $json > /dev/null
}
snapshot_bench() {  # run_dir scene step json_dir: a bench scene at that output step of a run, and its bench
  local name
  name=$(basename $2 .toml)
  local scene
  scene=$($A snapshot $1/vtk/${name}_$(printf %09d $3).vtk $2 $OUT/bench)
  bench $scene $4/cpu-$(basename $scene .toml).json
}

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
# the bench states: the infinite chute's snapshots (theta seed step), the reduced chute at 1.2 s, the full chute's
# checkpoint at 1.25 s
for s in "21 1 241933" "24 1 645152" "25 1 32260" "29 1 40325" "29 1 161289" "33 1 48390" "33 1 161289"; do
  set -- $s
  snapshot_bench $OUT/inf/out-$1-s$2 $OUT/inf/inf-$1-s$2.toml $3 $P/data
done
scene=$($A snapshot $OUT/minivtk/out-30-s1/vtk/minivtk-30-s1_000096780.vtk $OUT/mini/mini-30-s1.toml $OUT/bench)
bench $scene $P/data/cpu-$(basename $scene .toml).json
bench $OUT/full/full-30-s1.toml $P/data/cpu-full-30-s1-t1.250.json --from $OUT/full/full-30-s1-t1.250-checkpoint.bin
$A bench $P/data/cpu-*.json --out $P
repro_done
