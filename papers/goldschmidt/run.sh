#!/bin/bash
# The runs behind papers/goldschmidt (one thread each, in the background, two to four at a time on the 2-core VM),
# each to the step the committed data reached, and the bench from a fluidized narrow bed's checkpoint. RUNS is where
# their output folders go (default out/goldschmidt, in the repository's ignored out/; a relative RUNS is taken from
# the repository root). The runs pass --overwrite, so the script can be run again into the same folders. The
# analysis is papers/goldschmidt/reproduce.sh's (it copies the runs' small files into data/ and reads them there).
set -e
source "$(dirname "$0")/env.sh"
python3 gen.py
# minimum fluidization: defluidization columns (~4 CPU-minutes each)
for s in umf-small umf-large; do
  nice -n 5 $POLYDEM run $s.toml --threads 1 --overwrite --out $RUNS/$s
done
# the narrow beds, three packings per composition (x25: ~20, x75: ~35 CPU-minutes each), to 2.5 s but x75 r2, which
# was paused at step 392 000 (1.96 s: the end of the README's common window). x25 r2 runs in two legs: the first
# ends at step 252 000 (t = 1.26 s, fluidized) and its checkpoint is kept for the bench below; the second continues
# it (a restart gives the same bits as one run).
narrow() {  # x r [polydem run options]
  local x=$1 r=$2
  shift 2
  nice -n 5 $POLYDEM run goldschmidt-$x-narrow-r$r.toml --threads 1 --overwrite --out $RUNS/goldschmidt-$x-narrow-r$r "$@"
}
{
  narrow x25 2 --steps 252000 --checkpoint-every 20000
  cp $RUNS/goldschmidt-x25-narrow-r2/checkpoint.bin $RUNS/goldschmidt-x25-narrow-r2-t1.26-checkpoint.bin
  nice -n 5 $POLYDEM run goldschmidt-x25-narrow-r2.toml --threads 1 --checkpoint-every 20000 \
      --restart $RUNS/goldschmidt-x25-narrow-r2/checkpoint.bin --steps 499847
} &
narrow x25 1 &
narrow x25 3 --checkpoint-every 20000 &
narrow x75 1 &
narrow x75 2 --checkpoint-every 20000 --steps 392000 &
narrow x75 3 &
wait
# the full-size bed, x1 = 0.25, the seed's protocol: the 12 000 steps (0.06 s of the pour) it got; it checkpoints,
# so a later session continues it with
#   $POLYDEM run goldschmidt-x25.toml --threads 1 --restart $RUNS/goldschmidt-x25/checkpoint.bin --steps N
nice -n 19 $POLYDEM run goldschmidt-x25.toml --threads 1 --overwrite --checkpoint-every 20000 --steps 12000 \
    --out $RUNS/goldschmidt-x25
# the fluidized narrow bed timed from its checkpoint at 1.26 s (bench-x25-narrow.json)
RUNS=$RUNS POLYDEM=$POLYDEM "$ROOT/papers/goldschmidt/bench.sh"
