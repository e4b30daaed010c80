#!/bin/bash
# The runs behind papers/goldschmidt, as they ran (one thread each, in the background, two
# to four at a time on the 2-core VM). RUNS is where their output folders go (default out/goldschmidt,
# in the repository's ignored out/; a relative RUNS is taken from the repository root). The runs pass
# --overwrite, so the script can be run again into the same folders.
set -e
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
cd "$ROOT"
RUNS=${RUNS:-out/goldschmidt}
mkdir -p "$RUNS"
RUNS=$(cd "$RUNS" && pwd)
POLYDEM=${POLYDEM:-$ROOT/target/release/polydem}
cd experiments/goldschmidt
python3 gen.py
# minimum fluidization: defluidization columns (~4 CPU-minutes each)
for s in umf-small umf-large; do
  nice -n 5 $POLYDEM run $s.toml --threads 1 --overwrite --out $RUNS/$s
done
# the narrow beds, three packings per composition (x25: ~20, x75: ~35 CPU-minutes each)
for x in x25 x75; do
  for r in 1 2 3; do
    nice -n 5 $POLYDEM run goldschmidt-$x-narrow-r$r.toml --threads 1 --overwrite --out $RUNS/goldschmidt-$x-narrow-r$r &
  done
done
wait
# the full-size bed, x1 = 0.25, the seed's protocol: as long as the session lasts; it
# checkpoints, so a later session continues it with
#   $POLYDEM run goldschmidt-x25.toml --threads 1 --restart $RUNS/goldschmidt-x25/checkpoint.bin
nice -n 19 $POLYDEM run goldschmidt-x25.toml --threads 1 --overwrite --checkpoint-every 20000 --out $RUNS/goldschmidt-x25
# analysis (numpy, matplotlib)
cd ../../papers/goldschmidt
python3 analyze_umf.py $RUNS/umf-small $RUNS/umf-large
python3 analyze.py $POLYDEM $RUNS 1.0
