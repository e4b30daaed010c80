#!/bin/bash
# papers/dem-engine from a clean clone: the verification tests' output (verification-output.txt) and its table
# (restitution.csv), the speed benches (bench-*.json, the LAMMPS side-by-side, speed.csv), the criterion benches
# (criterion-output.txt), and the figures (plot.py).
#
#   papers/dem-engine/reproduce.sh           # full: ~15 min on an idle VM plus the test and bench builds
#   papers/dem-engine/reproduce.sh --quick   # DEM01 and restitution tests, the 1-thread granular-gas benches, compared
#
# Intermediate files go to out/dem-engine (out/dem-engine/quick for --quick) and out/lammps-l1.
set -euo pipefail
source "$(dirname "$0")/../common.sh"
repro_setup dem-engine -- "$@"
P=papers/dem-engine
GAS=experiments/granular-gas/granular-gas.toml
SAMPLED=$OUT/granular-gas-sampled.toml  # the same scene with MFIX-Exa's contact timing
python3 experiments/scene_set.py $GAS $SAMPLED contact.timing='"sampled"' > /dev/null

verification() {  # output file, test names: the tests' printed figures (two targets are not met by design: the
  # README's "not met" rows fail their tests, so a failing status is reported, not fatal)
  local out=$1
  shift
  RUST_BACKTRACE=0 cargo test --release --no-fail-fast "$@" -- --include-ignored --nocapture --test-threads 1 > $out 2>&1 ||
    echo "verification: some tests fail (the README's 'not met at tcoll/50' rows); their figures are in $out"
}
gas_bench() {  # scene threads json: 2000 steps, best of the repetitions
  $POLYDEM bench $1 --threads $2 --steps 2000 --repeat 6 --json $3 > /dev/null
}

if [ $QUICK = 1 ]; then
  verification $OUT/verification-output.txt --test verification_dem01 --test verification_restitution
  $PY $P/tables.py restitution $OUT/verification-output.txt $OUT/restitution.csv
  # the committed benches' 2000 steps as runs (their end state: list pairs, rebuilds, contacts)
  for timing in resolved sampled; do
    scene=$GAS
    [ $timing = sampled ] && scene=$SAMPLED
    $POLYDEM run $scene --steps 2000 --threads 1 --overwrite --out $OUT/run-$timing > /dev/null
  done
  # interleaved: resolved, sampled, resolved, sampled (each bench keeps its best repetition)
  for k in 1 2; do
    gas_bench $GAS 1 $OUT/bench-granular-gas-resolved-1thread-$k.json
    gas_bench $SAMPLED 1 $OUT/bench-granular-gas-sampled-1thread-$k.json
  done
  $PY $P/quick_check.py $OUT
  repro_done
  exit 0
fi

verification $P/verification-output.txt --test 'verification_*'
$PY $P/tables.py restitution $P/verification-output.txt $P/restitution.csv
for t in 1 2; do
  s=$([ $t = 1 ] && echo thread || echo threads)
  gas_bench $GAS $t $P/bench-granular-gas-resolved-$t$s.json
  gas_bench $SAMPLED $t $P/bench-granular-gas-sampled-$t$s.json
done
# LAMMPS side by side (experiments/lammps-l1/README.md): the same particles, read from the CSV to_csv.py writes
L=out/lammps-l1
$PY experiments/mixing-layer/gen.py --lam 1 --N 20000 --name l1_N20k --outdir $L > /dev/null
python3 experiments/lammps-l1/to_csv.py $L/l1_N20k.data $L/l1.csv
for timing in resolved sampled; do
  scene=experiments/lammps-l1/l1-N20k.toml
  [ $timing = sampled ] && scene=experiments/lammps-l1/l1-N20k-sampled.toml
  $POLYDEM bench $scene --threads 1 --steps 1000 --repeat 6 --json $P/bench-lammps-l1-$timing.json > /dev/null
done
(cd $L && lmp -in l1_N20k.bin.in -log l1_bin.log -screen none)
cp $L/l1_bin.log $P/lammps-l1-bin.txt
$POLYDEM bench experiments/mixing-layer/lambda8-N97k.toml --neighbor single-grid,multi-grid --threads 1 --steps 200 \
    --repeat 6 --json $P/bench-mixing-layer-l8.json > /dev/null
$PY $P/tables.py speed $P $P/speed.csv
cargo bench --bench neighbor --bench contact > $P/criterion-output.txt 2>&1
$PY $P/plot.py
repro_done
