#!/usr/bin/env bash
# papers/contact-models from a clean clone: the code before issue 15 (a4921ea) and after it (fc6971d,
# this paper's commit) built side by side (papers/pinned-binary.sh), `polydem bench` of the three runs
# interleaved (before linear, after linear, after Hertz–Mindlin), and every experiment scene's
# state_hash after 20 steps with both binaries (papers/seams/hashes.sh, on fc6971d's scenes).
#   papers/contact-models/reproduce.sh          # rewrites bench.csv, hashes-*.csv, bench.png (7 rounds)
#   papers/contact-models/reproduce.sh --quick  # 9 small scenes' hashes and 3 bench rounds into
#                                               # out/contact-models/quick/, checked against the committed files
set -euo pipefail
cd "$(dirname "$0")/../.."
. papers/common.sh
parse_mode "$@"
old=$(papers/pinned-binary.sh a4921ea)
new=$(papers/pinned-binary.sh fc6971d)
tree=target/src/fc6971d
here=papers/contact-models
note_load
if [ "$QUICK" = 0 ]; then
  papers/contact-models/bench.sh "$old" "$new" 7 > $here/bench.csv
  python3 papers/contact-models/summarize.py $here/bench.csv
  papers/seams/hashes.sh "$old" "$tree" > $here/hashes-before.csv
  papers/seams/hashes.sh "$new" "$tree" > $here/hashes-after.csv
  diff $here/hashes-before.csv $here/hashes-after.csv || true   # the two Hertz scenes differ
  ensure_venv
  target/venv/bin/python papers/contact-models/plot.py $here/bench.csv $here/bench.png
  exit 0
fi
q=out/contact-models/quick
rm -rf $q && mkdir -p $q
export SCENES="experiments/chute/chute-small.toml experiments/goldschmidt/goldschmidt-tiny.toml
  experiments/granular-gas/granular-gas.toml experiments/granular-gas/granular-gas-hertz.toml
  experiments/lognormal/lognormal-small.toml experiments/rotating-drum/rotating-drum-small.toml
  experiments/segregated-column/segregated-column-small.toml experiments/accuracy/mixing-layer-scene.toml
  experiments/lammps-l1/l1-N20k.toml"
papers/seams/hashes.sh "$old" "$tree" > $q/hashes-before.csv
papers/seams/hashes.sh "$new" "$tree" > $q/hashes-after.csv
fail=0
hashes_agree $q $here || fail=1   # the state hashes, bit for bit
papers/contact-models/bench.sh "$old" "$new" 3 > $q/bench.csv
python3 papers/contact-models/summarize.py $q/bench.csv
python3 papers/contact-models/summarize.py $q/bench.csv --check $here/bench.csv || fail=1
ensure_venv
target/venv/bin/python papers/contact-models/plot.py $q/bench.csv $q/bench.png
[ "$fail" = 0 ] && echo "quick: hashes and bench agree with the committed papers/contact-models data" || exit 1
