#!/usr/bin/env bash
# state_hash of every scene under experiments/ after a few steps, with the binary $1 (default
# target/release/polydem), of the scenes in the tree $2 (default this checkout; papers/seams and
# papers/contact-models hash the scenes of the commit they measured, exported by
# papers/pinned-binary.sh): `papers/seams/hashes.sh OLD > a.csv; papers/seams/hashes.sh NEW > b.csv;
# diff a.csv b.csv` shows which scenes a change moved. SCENES="x.toml y.toml" hashes only those
# (paths relative to the tree), STEPS (default 20) sets the steps.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=$(realpath "${1:-target/release/polydem}")
tree=${2:-.}
steps=${STEPS:-20}
mkdir -p target
tmp=$(realpath "$(mktemp -d target/hashes.XXXXXX)")
trap 'rm -rf "$tmp"' EXIT
cd "$tree"
scenes=${SCENES:-$(find experiments -name '*.toml' ! -path '*/accuracy/*' | sort) experiments/accuracy/mixing-layer-scene.toml}
echo "scene,steps,state_hash"
for scene in $scenes; do
  out="$tmp/$(basename "$scene" .toml)"
  if "$bin" run "$scene" --steps "$steps" --out "$out" >/dev/null 2>"$tmp/err"; then
    h=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["state_hash"])' "$out/summary.json")
  else
    h="error:$(head -c 120 "$tmp/err" | tr ',\n' '; ')"
  fi
  echo "$scene,$steps,$h"
done
