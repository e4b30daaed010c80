#!/bin/bash
# The study's absolute times against the code's: the binary of ac2c1e4 (the commit results.csv was first measured
# with, 2026-12-13) and this checkout's, interleaved, 6 rounds, one thread, `polydem bench --repeat 1` of the
# default granular gas (single grid, 2000 steps) and of the warmed segregated column (multi-grid, 500 steps; run
# reproduce.sh first, it warms it). Equal times say that a change of the study's absolute times is the machine's.
#   papers/dynamic-mgns/then-and-now.sh > papers/dynamic-mgns/then-and-now.csv
set -euo pipefail
cd "$(dirname "$0")/../.."
old=$(papers/pinned-binary.sh ac2c1e4)
new=target/release/polydem
[ -x $new ] || cargo build --release
tmp=$(mktemp -d target/then-and-now.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
echo "scene,binary,round,seconds_per_step,contact_seconds_per_step,neighbor_seconds_per_step,state_hash,load_1min"
for round in 1 2 3 4 5 6; do
  for spec in "target/src/ac2c1e4/experiments/granular-gas/granular-gas.toml:single-grid:2000" \
              "out/dynamic-mgns/warm/segregated-column/segregated-column-warm.toml:multi-grid:500"; do
    IFS=: read -r scene neighbor steps <<<"$spec"
    for which in old new; do
      bin=$old; [ $which = new ] && bin=$new
      "$bin" bench "$scene" --neighbor "$neighbor" --steps "$steps" --repeat 1 --threads 1 --json "$tmp/b.json" > /dev/null
      python3 - "$tmp/b.json" "$(basename "$scene" .toml)" "$which" "$round" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
s = (r['strategies'] if isinstance(r, dict) else r)[0]
st = s['stage_seconds']
print(','.join(sys.argv[2:5] + [repr(s['seconds_per_step']), repr(st['contact']), repr(st['neighbor']), s['state_hash'],
                                open('/proc/loadavg').read().split()[0]]))
PY
    done
  done
done
