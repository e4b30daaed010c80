#!/usr/bin/env bash
# The speed of two polydem binaries side by side: `polydem bench` on the default scene (granular
# gas) and on the lambda 8 mixing layer, runs of OLD and NEW interleaved, R rounds (default 5),
# one thread; each run is its own `--repeat 3` (least CPU time per step of the three).
#   papers/seams/bench.sh OLD NEW [R] > papers/seams/bench.csv
set -euo pipefail
cd "$(dirname "$0")/../.."
old=$1 new=$2 rounds=${3:-5}
tmp=$(mktemp -d target/bench.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
echo "scene,neighbor,binary,round,seconds_per_step,cpu_seconds_per_step,state_hash"
for round in $(seq 1 "$rounds"); do
  for spec in "experiments/granular-gas/granular-gas.toml:single-grid:2000" \
              "experiments/mixing-layer/lambda8-N97k.toml:multi-grid:500"; do
    IFS=: read -r scene neighbor steps <<<"$spec"
    for which in old new; do
      bin=$old; [ "$which" = new ] && bin=$new
      "$bin" bench "$scene" --neighbor "$neighbor" --steps "$steps" --repeat 3 --threads 1 --json "$tmp/b.json" >/dev/null
      python3 - "$tmp/b.json" "$scene" "$neighbor" "$which" "$round" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))["strategies"][0]
print(",".join(sys.argv[2:6] + [repr(r["seconds_per_step"]), repr(r.get("cpu_seconds_per_step")), r["state_hash"]]))
PY
    done
  done
done
