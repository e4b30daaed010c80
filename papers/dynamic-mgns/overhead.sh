#!/usr/bin/env bash
# Issue 18's "controller overhead ≤ 2% of the step on every committed scene, small ones included": every committed
# small scene (experiments/*/*-small.toml) benched with the dynamic controller, 2000 steps x 3 repetitions, 1 thread,
# on its own timings and on the committed calibration (calibration.toml); the controller's seconds over the timed
# steps' (the bench's account covers the timed steps only) into overhead-small.csv and overhead-small.md here.
#   papers/dynamic-mgns/overhead.sh     (from anywhere; about 30 s)
set -euo pipefail
cd "$(dirname "$0")/../.."
source papers/common.sh
ensure_polydem
here=papers/dynamic-mgns
work=out/dynamic-mgns/overhead
mkdir -p $work
for s in experiments/*/*-small.toml; do
  n=$(basename $s .toml)
  [ "${n#psd-}" != "$n" ] && [ "$n" != psd-small ] && continue  # the PSD suite's other tiny scenes: tests only
  for mode in wall calibrated; do
    cal=""; [ $mode = calibrated ] && cal="--calibration $here/calibration.toml"
    target/release/polydem bench $s --neighbor dynamic --steps 2000 --threads 1 --repeat 3 $cal \
      --json $work/$n-$mode.json > /dev/null
  done
done
python3 - "$work" "$here" <<'PY'
import glob, json, os, sys
work, here = sys.argv[1:]
rows = []
for f in sorted(glob.glob(os.path.join(work, '*.json'))):
    scene, mode = os.path.basename(f)[:-5].rsplit('-', 1)
    r = json.load(open(f))['strategies'][0]
    c, run = r['controller'], r['seconds_per_step'] * r['steps']
    rows.append((scene, mode, r['particles'], r['steps'], c['builds'], c['controls'], run, c['overhead_s'], 100 * c['overhead_s'] / run))
with open(os.path.join(here, 'overhead-small.csv'), 'w') as f:
    f.write('scene,costs,particles,steps,builds,decisions,run_s,overhead_s,overhead_percent\n')
    for r in rows:
        f.write(','.join(map(str, r[:6])) + f',{r[6]:.6f},{r[7]:.6f},{r[8]:.3f}\n')
with open(os.path.join(here, 'overhead-small.md'), 'w') as f:
    f.write('| scene | costs | particles | builds | decisions | run s | overhead s | overhead % |\n|---|---|---|---|---|---|---|---|\n')
    for r in rows:
        f.write(f'| {r[0]} | {r[1]} | {r[2]} | {r[4]} | {r[5]} | {r[6]:.3f} | {r[7]:.4f} | {r[8]:.2f} |\n')
print(open(os.path.join(here, 'overhead-small.md')).read())
PY
