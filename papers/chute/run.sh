#!/bin/bash
# The chute runs of papers/chute/README.md, as they were run (1 thread each, nice 10, in parallel on a shared
# 2-core VM). Scenes are written by experiments/chute/gen.py into the run folders; outputs go to $RUNS
# (default out/chute, in the repository's ignored out/; a relative RUNS is taken from the repository root).
# Runs that start afresh pass --overwrite, so the script can be run again into the same folders.
set -e
cd "$(dirname "$0")/../.."
RUNS=${RUNS:-out/chute}
GEN=experiments/chute/gen.py
BIN=${BIN:-target/release/polydem}
mkdir -p $RUNS/inf $RUNS/mini
# infinite chute: 0.0988 m periodic length (5 279 grains + 532 floor particles), dt = tcoll/20, VTK every 0.05 s
for t in 21 25 29 33; do
  end=1.0; [ $t = 21 ] && end=1.5
  python3 $GEN infinite --theta $t --length 0.1 --seed 1 --end-time $end --interval 8065 --vtk --outdir $RUNS/inf --name inf-$t-s1
  nohup nice -n 10 $BIN run $RUNS/inf/inf-$t-s1.toml --threads 1 --overwrite --out $RUNS/inf/out-$t-s1 > $RUNS/inf/log-$t-s1.txt 2>&1 &
done
# tridisperse chute, reduced: depth 0.0375 m, an eighth of the grains (2 004), the fill up to z = 1.37 m, the gate
# opening at 0.5 s, dt = tcoll/10, 2.5 s; packing seeds 1-3 at both angles
for s in 1 2 3; do for t in 30 45; do
  python3 $GEN chute --theta $t --seed $s --scale 0.125 --depth 0.0375 --settle 0.5 --fill-top 1.37 --dt-ratio 10 \
      --end-time 2.5 --interval 4032 --outdir $RUNS/mini --name mini-$t-s$s
  nohup nice -n 10 $BIN run $RUNS/mini/mini-$t-s$s.toml --threads 1 --overwrite --out $RUNS/mini/out-$t-s$s > $RUNS/mini/log-$t-s$s.txt 2>&1 &
done; done
wait
# second series (stop 13, an otherwise idle VM, 2-7 runs at a time), VTK every 0.05 s and checkpoints every 0.5 s:
# packings 2 and 3 at the angles above (1 s; 21 deg: 1.5 s), the band around the onset of steady flow (22 deg:
# packings 1-2, 23 and 24 deg: packings 1-3, 2.5 s; 24 deg then continued from its checkpoints to 4.0 s), 35 deg
# (packing 1, 1 s); the reduced chute, packings 4 and 5; the full-size chute at 30 and 45 deg (packing 1)
inf_run() {  # theta seed end
  python3 $GEN infinite --theta $1 --length 0.1 --seed $2 --end-time $3 --interval 8065 --vtk --outdir $RUNS/inf --name inf-$1-s$2
  nice -n 10 $BIN run $RUNS/inf/inf-$1-s$2.toml --threads 1 --overwrite --checkpoint-every 80650 --out $RUNS/inf/out-$1-s$2 \
      > $RUNS/inf/log-$1-s$2.txt 2>&1
}
mini_run() {  # theta seed
  python3 $GEN chute --theta $1 --seed $2 --scale 0.125 --depth 0.0375 --settle 0.5 --fill-top 1.37 --dt-ratio 10 \
      --end-time 2.5 --interval 4032 --outdir $RUNS/mini --name mini-$1-s$2
  nice -n 10 $BIN run $RUNS/mini/mini-$1-s$2.toml --threads 1 --overwrite --out $RUNS/mini/out-$1-s$2 > $RUNS/mini/log-$1-s$2.txt 2>&1
}
export -f inf_run mini_run; export RUNS GEN BIN
{
  for t in 21 25 29 33; do end=1.0; [ $t = 21 ] && end=1.5; echo "inf_run $t 2 $end"; echo "inf_run $t 3 $end"; done
  for s in 1 2 3; do for t in 22 23 24; do [ $t$s = 223 ] || echo "inf_run $t $s 2.5"; done; done
  echo "inf_run 35 1 1.0"
  for s in 4 5; do for t in 30 45; do echo "mini_run $t $s"; done; done
} | xargs -P 2 -I{} bash -c '{}'
# 24 deg: from 2.5 s (403 222 steps) on to 4.0 s (645 152 steps), appending to the same outputs
for s in 1 2 3; do
  nice -n 10 $BIN run $RUNS/inf/inf-24-s$s.toml --threads 1 --restart $RUNS/inf/out-24-s$s/checkpoint.bin \
      --steps 645152 --checkpoint-every 80650 > $RUNS/inf/log-24-s$s-ext.txt 2>&1 &
done
# the full-size chute (28 320 particles), dt = tcoll/10, checkpoints every 0.25 s. 30 deg to the end (4.0 s), in two
# legs: the first stops at step 100 805 (t = 1.25 s, the gate opening) and its checkpoint is kept for the bench of
# the README, the second continues it (a restart gives the same bits as one run). 45 deg to step 254 016 (3.15 s),
# where that run was stopped for CPU.
mkdir -p $RUNS/full
full_run() {  # theta
  python3 $GEN chute --theta $1 --seed 1 --dt-ratio 10 --interval 4032 --outdir $RUNS/full --name full-$1-s1
  local out=$RUNS/full/out-$1-s1 log=$RUNS/full/log-$1-s1.txt
  if [ $1 = 30 ]; then
    nice -n 10 $BIN run $RUNS/full/full-30-s1.toml --threads 1 --overwrite --steps 100805 --checkpoint-every 20161 \
        --out $out > $log 2>&1
    cp $out/checkpoint.bin $RUNS/full/full-30-s1-t1.250-checkpoint.bin
    nice -n 10 $BIN run $RUNS/full/full-30-s1.toml --threads 1 --restart $out/checkpoint.bin --steps 322577 \
        --checkpoint-every 20161 >> $log 2>&1
  else
    nice -n 10 $BIN run $RUNS/full/full-$1-s1.toml --threads 1 --overwrite --steps 254016 --checkpoint-every 20161 \
        --out $out > $log 2>&1
  fi
}
# the reduced chute's bench state at 1.2 s: mini-30-s1 again with VTK every 8 065 steps (0.1 s), to 1.5 s
mkdir -p $RUNS/minivtk
minivtk_run() {
  python3 $GEN chute --theta 30 --seed 1 --scale 0.125 --depth 0.0375 --settle 0.5 --fill-top 1.37 --dt-ratio 10 \
      --end-time 2.5 --interval 8065 --vtk --outdir $RUNS/minivtk --name minivtk-30-s1
  nice -n 10 $BIN run $RUNS/minivtk/minivtk-30-s1.toml --threads 1 --overwrite --steps 120968 \
      --out $RUNS/minivtk/out-30-s1 > $RUNS/minivtk/log-30-s1.txt 2>&1
}
full_run 30 &
full_run 45 &
minivtk_run &
wait
