#!/bin/bash
# The README's bench of the fluidized narrow bed (bench-x25-narrow.json): `polydem bench --from` the x1 = 0.25 r2
# bed's checkpoint at step 252 000 (t = 1.26 s), single grid and multi-grid, 4 000 steps, 6 interleaved repetitions,
# 1 thread. The checkpoint is run.sh's (RUNS/goldschmidt-x25-narrow-r2-t1.26-checkpoint.bin); when it is missing the
# first leg of that run makes it (16 CPU-minutes), so the bench can be redone without the other runs.
#   papers/goldschmidt/bench.sh     # RUNS=out/goldschmidt; writes RUNS/bench-x25-narrow.json
set -euo pipefail
source "$(dirname "$0")/env.sh"
ckpt=$RUNS/goldschmidt-x25-narrow-r2-t1.26-checkpoint.bin
if [ ! -f "$ckpt" ]; then
  $POLYDEM run goldschmidt-x25-narrow-r2.toml --threads 1 --overwrite --out $RUNS/goldschmidt-x25-narrow-r2 \
      --steps 252000 --checkpoint-every 20000 > $RUNS/bench-checkpoint.log
  cp $RUNS/goldschmidt-x25-narrow-r2/checkpoint.bin "$ckpt"
fi
echo "load average (1, 5, 15 min) before the bench: $(cut -d' ' -f1-3 /proc/loadavg)"
$POLYDEM bench goldschmidt-x25-narrow-r2.toml --from "$ckpt" \
    --neighbor single-grid,multi-grid --steps 4000 --repeat 6 --threads 1 --json $RUNS/bench-x25-narrow.json
