#!/usr/bin/env bash
# papers/seams from a clean clone: the code before the restructuring of issue 14 (117c176) and
# after it (d7593e5, this paper's commit) built side by side (papers/pinned-binary.sh), every
# experiment scene's state_hash after 20 steps with both, and `polydem bench` of both interleaved.
#   papers/seams/reproduce.sh          # rewrites hashes-*.csv, bench.csv, bench.png (7 rounds)
#   papers/seams/reproduce.sh --quick  # 8 small scenes' hashes and 3 bench rounds into
#                                      # out/seams/quick/, checked against the committed files
# The scenes hashed are those of d7593e5's tree (the ones the paper lists), the bench scenes have not
# changed since.
set -euo pipefail
cd "$(dirname "$0")/../.."
. papers/common.sh
parse_mode "$@"
old=$(papers/pinned-binary.sh 117c176)
new=$(papers/pinned-binary.sh d7593e5)
tree=target/src/d7593e5
here=papers/seams
note_load
if [ "$QUICK" = 0 ]; then
  papers/seams/hashes.sh "$old" "$tree" > $here/hashes-before.csv
  papers/seams/hashes.sh "$new" "$tree" > $here/hashes-after.csv
  diff $here/hashes-before.csv $here/hashes-after.csv && echo "hashes: before and after identical"
  papers/seams/bench.sh "$old" "$new" 7 > $here/bench.csv
  python3 papers/seams/summarize.py $here/bench.csv
  ensure_venv
  target/venv/bin/python papers/seams/plot.py $here/bench.csv $here/bench.png
  exit 0
fi
q=out/seams/quick
rm -rf $q && mkdir -p $q
export SCENES="experiments/chute/chute-small.toml experiments/goldschmidt/goldschmidt-tiny.toml
  experiments/granular-gas/granular-gas.toml experiments/lognormal/lognormal-small.toml
  experiments/rotating-drum/rotating-drum-small.toml experiments/segregated-column/segregated-column-small.toml
  experiments/accuracy/mixing-layer-scene.toml experiments/lammps-l1/l1-N20k.toml"
papers/seams/hashes.sh "$old" "$tree" > $q/hashes-before.csv
papers/seams/hashes.sh "$new" "$tree" > $q/hashes-after.csv
fail=0
hashes_agree $q $here || fail=1   # the state hashes, bit for bit
papers/seams/bench.sh "$old" "$new" 3 > $q/bench.csv
python3 papers/seams/summarize.py $q/bench.csv
python3 papers/seams/summarize.py $q/bench.csv --check $here/bench.csv || fail=1
ensure_venv
target/venv/bin/python papers/seams/plot.py $q/bench.csv $q/bench.png
[ "$fail" = 0 ] && echo "quick: hashes and bench agree with the committed papers/seams data" || exit 1
