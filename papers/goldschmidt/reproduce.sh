#!/bin/bash
# papers/goldschmidt from a clean clone: every run of run.sh (Umf columns, the narrow beds, the full bed's 0.06 s,
# the bench from a fluidized checkpoint), their small files copied into data/, and the README's tables and figures
# (analyze_umf.py, analyze.py) read from there.
#
#   papers/goldschmidt/reproduce.sh           # full: ~8 h of single-thread runs, about 4 h on 2 cores (README)
#   papers/goldschmidt/reproduce.sh --quick   # the 2.49 mm Umf column, the first 0.1 s of a narrow bed, the analysis
#
# Runs go to out/goldschmidt (out/goldschmidt/quick for --quick).
set -euo pipefail
source "$(dirname "$0")/../common.sh"
repro_setup goldschmidt -- "$@"
P=papers/goldschmidt
S=experiments/goldschmidt
# the files of a run that data/ keeps (the rest, VTK and checkpoints, stays in out/)
keep() {  # run_dir data_dir
  mkdir -p $2
  for f in summary.json series.csv probe-pressure.csv probe-segregation.csv; do
    if [ -f $1/$f ]; then cp $1/$f $2/; fi
  done
}

if [ $QUICK = 1 ]; then
  # the 2.49 mm defluidization column, whole (deterministic: its output rows and Umf bit for bit); the narrow x1 = 0.25
  # bed r1 to 0.1 s in two legs through a checkpoint (the probes bit for bit against data/, which one run wrote);
  # the segregation analysis of the committed data/ (its tables bit for bit)
  $POLYDEM run $S/umf-large.toml --threads 1 --overwrite --out $OUT/umf-large > $OUT/umf-large.log
  PAPER_OUT=$OUT $PY $P/analyze_umf.py $OUT/umf-large > /dev/null
  r1=$OUT/goldschmidt-x25-narrow-r1
  $POLYDEM run $S/goldschmidt-x25-narrow-r1.toml --threads 1 --overwrite --steps 10000 --checkpoint-every 10000 \
      --out $r1 > $OUT/narrow.log
  $POLYDEM run $S/goldschmidt-x25-narrow-r1.toml --threads 1 --restart $r1/checkpoint.bin --steps 20000 >> $OUT/narrow.log
  mkdir -p $OUT/analysis
  PAPER_OUT=$OUT/analysis $PY $P/analyze.py $POLYDEM $P/data 1.0 > /dev/null
  $PY $P/quick_check.py $OUT
  repro_done
  exit 0
fi

RUNS=$OUT POLYDEM=$POLYDEM $P/run.sh
for d in $OUT/umf-* $OUT/goldschmidt-*; do
  if [ -d $d ]; then keep $d $P/data/$(basename $d); fi
done
cp $OUT/bench-x25-narrow.json $P/
$PY $P/analyze_umf.py $P/data/umf-small $P/data/umf-large
$PY $P/analyze.py $POLYDEM $P/data 1.0
repro_done
