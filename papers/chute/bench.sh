#!/bin/bash
# The README's bench (data/cpu-*.json, bench.csv): `polydem bench` of the five searches, 200 steps, 6 interleaved
# repetitions, 1 thread, from nine states: seven snapshots of infinite-chute runs (theta seed step), the reduced
# chute at 1.2 s and the full chute's checkpoint at 1.25 s. A state missing from RUNS is made first by one run of
# run.sh's scene to that step (run.sh's longer runs and restarts pass through the same bits; the state hashes in
# bench.csv show it), about 26 CPU-minutes for all nine, so the bench can be redone without run.sh's 7 h.
#   papers/chute/bench.sh                  # RUNS=out/chute; rewrites papers/chute/data/cpu-*.json and bench.csv
# Sourced (reproduce.sh --quick), it only defines bench and snapshot_bench.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
POLYDEM=${POLYDEM:-target/release/polydem}
PY=${PY:-target/venv/bin/python}
RUNS=${RUNS:-out/chute}
REPEAT=${REPEAT:-6}
GEN=experiments/chute/gen.py
A="$PY papers/chute/analyze.py"
STRATEGIES=single-grid,multi-grid,dynamic,multi-grid:litmus,single-grid-paper

bench() {  # scene json [--from checkpoint]
  local scene=$1 json=$2
  shift 2
  $POLYDEM bench $scene "$@" --neighbor $STRATEGIES --steps 200 --repeat $REPEAT --threads 1 --json $json > /dev/null
}
snapshot_bench() {  # run_dir scene step json_dir: a bench scene at that output step of a run, and its bench
  local name scene
  name=$(basename $2 .toml)
  scene=$($A snapshot $1/vtk/${name}_$(printf %09d $3).vtk $2 $RUNS/bench)
  bench $scene $4/cpu-$(basename $scene .toml).json
}
[ "${BASH_SOURCE[0]}" = "$0" ] || return 0

# the infinite chutes (theta end-time last-step: the snapshots below), VTK every 8 065 steps as in run.sh
mkdir -p $RUNS/inf $RUNS/mini $RUNS/minivtk $RUNS/full $RUNS/bench
for s in "21 1.5 241933" "24 2.5 645152" "25 1.0 32260" "29 1.0 161289" "33 1.0 161289"; do
  set -- $s
  out=$RUNS/inf/out-$1-s1
  [ -f $out/vtk/inf-$1-s1_$(printf %09d $3).vtk ] && continue
  python3 $GEN infinite --theta $1 --length 0.1 --seed 1 --end-time $2 --interval 8065 --vtk --outdir $RUNS/inf \
      --name inf-$1-s1 > /dev/null
  $POLYDEM run $RUNS/inf/inf-$1-s1.toml --threads 1 --overwrite --steps $3 --out $out > $RUNS/inf/log-$1-s1.txt
done
# the reduced chute with VTK every 8 065 steps to 1.2 s; the full chute's first leg to the gate opening at 1.25 s
if [ ! -f $RUNS/minivtk/out-30-s1/vtk/minivtk-30-s1_000096780.vtk ]; then
  python3 $GEN chute --theta 30 --seed 1 --scale 0.125 --depth 0.0375 --settle 0.5 --fill-top 1.37 --dt-ratio 10 \
      --end-time 2.5 --interval 8065 --vtk --outdir $RUNS/minivtk --name minivtk-30-s1 > /dev/null
  $POLYDEM run $RUNS/minivtk/minivtk-30-s1.toml --threads 1 --overwrite --steps 96780 --out $RUNS/minivtk/out-30-s1 \
      > $RUNS/minivtk/log-30-s1.txt
fi
ckpt=$RUNS/full/full-30-s1-t1.250-checkpoint.bin
if [ ! -f $ckpt ]; then
  python3 $GEN chute --theta 30 --seed 1 --dt-ratio 10 --interval 4032 --outdir $RUNS/full --name full-30-s1 > /dev/null
  $POLYDEM run $RUNS/full/full-30-s1.toml --threads 1 --overwrite --steps 100805 --checkpoint-every 20161 \
      --out $RUNS/full/out-30-s1 > $RUNS/full/log-30-s1.txt
  cp $RUNS/full/out-30-s1/checkpoint.bin $ckpt
fi

echo "load average (1, 5, 15 min) before the bench: $(cut -d' ' -f1-3 /proc/loadavg)"
D=papers/chute/data
for s in "21 1 241933" "24 1 645152" "25 1 32260" "29 1 40325" "29 1 161289" "33 1 48390" "33 1 161289"; do
  set -- $s
  snapshot_bench $RUNS/inf/out-$1-s$2 $RUNS/inf/inf-$1-s$2.toml $3 $D
done
# the reduced chute's snapshot on the scene of its run in run.sh (the same but for the output interval), as named
[ -f $RUNS/mini/mini-30-s1.toml ] || python3 $GEN chute --theta 30 --seed 1 --scale 0.125 --depth 0.0375 --settle 0.5 \
    --fill-top 1.37 --dt-ratio 10 --end-time 2.5 --interval 4032 --outdir $RUNS/mini --name mini-30-s1 > /dev/null
scene=$($A snapshot $RUNS/minivtk/out-30-s1/vtk/minivtk-30-s1_000096780.vtk $RUNS/mini/mini-30-s1.toml $RUNS/bench)
bench $scene $D/cpu-$(basename $scene .toml).json
bench $RUNS/full/full-30-s1.toml $D/cpu-full-30-s1-t1.250.json --from $ckpt
$A bench $D/cpu-*.json --out papers/chute
echo "load average (1, 5, 15 min) after the bench: $(cut -d' ' -f1-3 /proc/loadavg)"
