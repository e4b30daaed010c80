#!/bin/bash
# papers/scaling, where the cost per particle-step goes between 100k and 1M particles (issue 17, item 2): a
# sampling profile (`perf record -e cpu-clock`, DWARF call graphs; this VM has no hardware counters) of
# `polydem bench` on the warmed mixing layer at lambda 1 and 8, 100k and 1M particles, 1 thread, multi-grid search,
# then profile.csv: each stage's share of the step's samples times the bench's own time per step, per particle
# (analyze.py --profile). The cases are threads.sh --sizes's (it makes them when missing).
#
#   papers/scaling/profile.sh            the committed profile.csv (one run per case: a profile, not a timing)
#
# Needs perf (Debian linux-perf) and the kernel's permission to sample (perf_event_paranoid <= 2 for one's own
# process). Each perf.data of 1M particles is about 100 MB: they stay in out/scaling/profile/.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=out/scaling/profile
mkdir -p $OUT
[ -x target/release/polydem ] || cargo build --release
MLW=out/mixing-layer/warm
for c in l1_N100k l1_N1M l8_N100k l8_N1M; do
  [ -f $MLW/$c.toml ] || { echo "$MLW/$c.toml is missing: run papers/scaling/threads.sh --sizes first"; exit 2; }
done
for c in l1_N100k:1000 l1_N1M:100 l8_N100k:1000 l8_N1M:100; do
  name=${c%:*}
  steps=${c#*:}
  perf record -q -e cpu-clock -F 499 --call-graph dwarf,16384 -o $OUT/$name.data \
      target/release/polydem bench $MLW/$name.toml --neighbor multi-grid --steps "$steps" --repeat 1 --threads 1 \
      --json $OUT/$name.json > /dev/null
  perf script -i $OUT/$name.data 2> /dev/null | python3 papers/scaling/analyze.py --profile-stacks $OUT/$name.json \
      > $OUT/$name.csv
done
python3 papers/scaling/analyze.py --profile-csv "$OUT/l*_N*.csv" > papers/scaling/profile.csv
python3 papers/scaling/analyze.py --profile-table papers/scaling/profile.csv
