#!/bin/bash
# papers/dynamic-mgns from a clean clone: the calibration (calibration.toml), the warmed scenes, the static-vs-dynamic
# study (study.py -> results.csv), the decisions over time (40 000 steps of the drum and the column on that
# calibration, the controller's choice and per-box grids forced), the per-box bench of the Targets section, the tables and figures (analyze.py), and the PSD suite (psd/run.sh).
#
#   papers/dynamic-mgns/reproduce.sh           # full: rewrites calibration.toml, box-search.md, results.csv, decisions/,
#                                              # perbox-*.json,
#                                              # tables.md, *.png
#   papers/dynamic-mgns/reproduce.sh --quick   # the rotating drum's study and per-box run (on the committed
#                                              # calibration), the committed tables, compared
#
# Scenes and runs go to out/dynamic-mgns (out/mixing-layer for the mixing layers, as papers/mgns-cpu). The variants
# of a warmed scene (VTK off; per-box grids forced) are written by experiments/scene_set.py, not by hand.
set -euo pipefail
source "$(dirname "$0")/../common.sh"
repro_setup dynamic-mgns -- "$@"
P=papers/dynamic-mgns
W=$OUT/warm

warm() {  # experiment: its scene warmed 5000 steps, then the variants the decision runs use
  python3 experiments/warm.py experiments/$1/$1.toml --steps 5000 --out $W --polydem $POLYDEM > /dev/null
  python3 experiments/scene_set.py $W/$1/$1-warm.toml $W/$1/$1-warm-novtk.toml output.vtk=false > /dev/null
  python3 experiments/scene_set.py $W/$1/$1-warm.toml $W/$1/$1-warm-per-box.toml output.vtk=false \
      neighbor.controller.grids='"per-box"' > /dev/null
}
decisions() {  # experiment label variant [wall]: 40 000 steps with the dynamic controller on the committed
  # calibration (calibration.toml: the decisions follow from it and the counts, the same on any machine), or with
  # `wall` on its own wall-clock timings; decisions.csv kept
  local cal="--calibration $P/calibration.toml"
  [ "${4:-}" = wall ] && cal=""
  $POLYDEM run $W/$1/$1-warm-$3.toml --neighbor dynamic --steps 40000 --threads 1 --overwrite \
      $cal --out $OUT/runs/$2 > $OUT/runs/$2.log
}
analyze() {  # results.csv: analyze.py writes tables.md and the figures beside it, from the decision logs in decisions/
  $PY $P/analyze.py --csv $1 \
    --decisions rotating-drum=$P/decisions/rotating-drum-decisions.csv \
    --decisions rotating-drum-per-box=$P/decisions/rotating-drum-perbox.csv \
    --decisions segregated-column=$P/decisions/segregated-column-decisions.csv \
    --decisions segregated-column-per-box=$P/decisions/segregated-column-perbox.csv \
    --decisions rotating-drum-per-box-wall=$P/decisions/rotating-drum-perbox-wall.csv \
    --decisions segregated-column-per-box-wall=$P/decisions/segregated-column-perbox-wall.csv
}

mkdir -p $OUT/runs
if [ $QUICK = 1 ]; then
  # the drum: warmed, all 11 strategies benched (2000 steps, 2 repetitions: the study has 6), and its per-box forced
  # decision run; every strategy's state_hash and the per-box run's are deterministic and compared bit for bit
  warm rotating-drum
  rm -f $OUT/results.csv
  $PY $P/study.py --steps 2000 --repeat 2 --csv $OUT/results.csv \
      --scene rotating-drum=$W/rotating-drum/rotating-drum-warm.toml
  decisions rotating-drum rotating-drum-per-box per-box
  # the tables and figures from the committed results.csv and decisions/ (tables.md compared bit for bit)
  mkdir -p $OUT/committed
  cp $P/results.csv $OUT/committed/
  analyze $OUT/committed/results.csv
  $PY $P/quick_check.py $OUT
  # the PSD suite's two phi 0.25 scenes (ratio 1 and 40), 2 repetitions: every strategy to the same state
  bash $P/psd/run.sh --quick
  repro_done
  exit 0
fi

# this machine's costs per counted operation, which the decision runs below load
$POLYDEM calibrate --threads 1 --out $P/calibration.toml --csv $P/calibration-builds.csv > $OUT/calibrate.log
# where a box's hierarchy pays against its binning, and against the global hierarchy (box-search.md)
$PY $P/box_search.py > /dev/null
for e in segregated-column lognormal rotating-drum; do warm $e; done
ML=out/mixing-layer
for c in "8 20000" "4 100000" "1.5 20000"; do
  set -- $c
  $PY experiments/mixing-layer/make_cases.py --lam $1 --N $2 --outdir $ML/cases
done
python3 experiments/mixing-layer/warm_cases.py --cases $ML/cases --out $ML/warm --names l8_N20k,l4_N100k,l1.5_N20k \
    --steps 2000 --polydem $POLYDEM
rm -f $P/results.csv
$PY $P/study.py --steps 2000 --repeat 6 --csv $P/results.csv \
  --scene segregated-column=$W/segregated-column/segregated-column-warm.toml \
  --scene lognormal=$W/lognormal/lognormal-warm.toml \
  --scene rotating-drum=$W/rotating-drum/rotating-drum-warm.toml \
  --scene mixing-layer-l8-N20k=$ML/warm/l8_N20k.toml --scene mixing-layer-l4-N100k=$ML/warm/l4_N100k.toml \
  --scene mixing-layer-l1.5-N20k=$ML/warm/l1.5_N20k.toml --scene granular-gas-mono=experiments/granular-gas/granular-gas.toml
# the decisions over time, two runs at a time (their wall times are not reported; their decisions and hashes are)
for e in rotating-drum segregated-column; do
  decisions $e $e novtk & decisions $e $e-per-box per-box
  wait
  cp $OUT/runs/$e/decisions.csv $P/decisions/$e-decisions.csv
  cp $OUT/runs/$e-per-box/decisions.csv $P/decisions/$e-perbox.csv
done
# per-box grids forced on the run's own timings: the closed loop on wall-clock measurements
decisions rotating-drum rotating-drum-per-box-wall per-box wall & \
  decisions segregated-column segregated-column-per-box-wall per-box wall
wait
for e in rotating-drum segregated-column; do cp $OUT/runs/$e-per-box-wall/decisions.csv $P/decisions/$e-perbox-wall.csv; done
# the Targets section's forced per-box grids against the global per-species grids: 600 steps x 6 interleaved
for e in rotating-drum segregated-column; do
  $POLYDEM bench $W/$e/$e-warm-per-box.toml --neighbor multi-grid,dynamic --steps 600 --repeat 6 --threads 1 \
      --json $P/perbox-bench-$e.json
done
analyze $P/results.csv
# the continuous size distributions against monodisperse gases (psd/builds.csv, psd/table.md), and the closed loop on
# their scenes with per-box grids forced (psd/loop.csv, psd/loop.md)
bash $P/psd/run.sh
bash $P/psd/loop.sh
# the controller's overhead on every committed small scene (overhead-small.csv, overhead-small.md)
bash $P/overhead.sh
repro_done
