#!/bin/bash
# The chute runs of papers/chute/README.md, as they were run (1 thread each, nice 10, in parallel on a shared
# 2-core VM). Scenes are written by experiments/chute/gen.py into the run folders; outputs go to $RUNS.
set -e
RUNS=${RUNS:-/tmp/chute-runs}
GEN=experiments/chute/gen.py
BIN=${BIN:-target/release/polydem}
mkdir -p $RUNS/inf $RUNS/mini
# infinite chute: 0.0988 m periodic length (5 279 grains + 532 floor particles), dt = tcoll/20, VTK every 0.05 s
for t in 21 25 29 33; do
  end=1.0; [ $t = 21 ] && end=1.5
  python3 $GEN infinite --theta $t --length 0.1 --seed 1 --end-time $end --interval 8065 --vtk --outdir $RUNS/inf --name inf-$t-s1
  nohup nice -n 10 $BIN run $RUNS/inf/inf-$t-s1.toml --threads 1 --out $RUNS/inf/out-$t-s1 > $RUNS/inf/log-$t-s1.txt 2>&1 &
done
# tridisperse chute, reduced: depth 0.0375 m, an eighth of the grains (2 004), the fill up to z = 1.37 m, the gate
# opening at 0.5 s, dt = tcoll/10, 2.5 s; packing seeds 1-3 at both angles
for s in 1 2 3; do for t in 30 45; do
  python3 $GEN chute --theta $t --seed $s --scale 0.125 --depth 0.0375 --settle 0.5 --fill-top 1.37 --dt-ratio 10 \
      --end-time 2.5 --interval 4032 --outdir $RUNS/mini --name mini-$t-s$s
  nohup nice -n 10 $BIN run $RUNS/mini/mini-$t-s$s.toml --threads 1 --out $RUNS/mini/out-$t-s$s > $RUNS/mini/log-$t-s$s.txt 2>&1 &
done; done
wait
