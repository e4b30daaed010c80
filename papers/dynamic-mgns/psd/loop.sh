#!/usr/bin/env bash
# The closed loop's per-box predictions on the PSD suite (issue 18's "predicted vs measured build cost per box within
# 30% after the first correction, on every scene"): each scene of papers/dynamic-mgns/psd/run.sh with per-box grids forced on as many
# boxes as its reach allows (box_size a quarter of the box, clamped to the largest cutoff), 3000 steps of the dynamic
# controller on one thread, on its own wall-clock timings and on the committed calibration (../calibration.toml);
# loop.py reads every run's decisions.csv into loop.csv and loop.md here.
#   papers/dynamic-mgns/psd/loop.sh     (from anywhere; after papers/dynamic-mgns/psd/run.sh has written the scenes; about 1.5 min on one core)
set -euo pipefail
cd "$(dirname "$0")/../../.."
source papers/common.sh
ensure_polydem
here=papers/dynamic-mgns/psd
work=out/psd-suite
scenes="pl12-phi25 pl12-phi10 pl40-phi25 pl40-phi10 ln50-phi25 bi1.5-phi25 bi3-phi25 layers9-phi25 clusters6-phi10"
runs=()
for s in $scenes; do
  [ -f "$work/scenes/$s.toml" ] || { echo "run $here/run.sh first: $work/scenes/$s.toml is missing" >&2; exit 2; }
  side=$(python3 -c "import re,sys; t=open(sys.argv[1]).read(); print(float(re.search(r'^hi = \[([^,]+),', t, re.M).group(1)) / 4)" "$work/scenes/$s.toml")
  python3 experiments/scene_set.py "$work/scenes/$s.toml" "$work/scenes/$s-per-box.toml" \
    neighbor.controller.grids='"per-box"' neighbor.controller.box_size=$side > /dev/null
  for mode in wall calibrated; do
    cal=""; [ $mode = calibrated ] && cal="--calibration papers/dynamic-mgns/calibration.toml"
    target/release/polydem run "$work/scenes/$s-per-box.toml" --neighbor dynamic --steps 3000 --threads 1 \
      --overwrite $cal --out "$work/loop/$s-$mode" > /dev/null
    runs+=("$s:$mode=$work/loop/$s-$mode/decisions.csv")
  done
done
target/venv/bin/python $here/loop.py --out $here "${runs[@]}"
