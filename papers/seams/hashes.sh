#!/usr/bin/env bash
# state_hash of every scene under experiments/ after a few steps, with the binary $1 (default
# target/release/polydem): `papers/seams/hashes.sh OLD > a.csv; papers/seams/hashes.sh NEW > b.csv;
# diff a.csv b.csv` shows which scenes a change moved.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-target/release/polydem}
steps=${STEPS:-20}
tmp=$(mktemp -d target/hashes.XXXXXX)
trap 'rm -rf "$tmp"' EXIT
echo "scene,steps,state_hash"
for scene in $(find experiments -name '*.toml' ! -path '*/accuracy/*' | sort) experiments/accuracy/mixing-layer-scene.toml; do
  out="$tmp/$(basename "$scene" .toml)"
  if "$bin" run "$scene" --steps "$steps" --out "$out" >/dev/null 2>"$tmp/err"; then
    h=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state_hash"])' "$out/summary.json")
  else
    h="error:$(head -c 120 "$tmp/err" | tr ',\n' '; ')"
  fi
  echo "$scene,$steps,$h"
done
