#!/bin/bash
# papers/scaling, strong scaling over threads (issue 17, items 1 and 5): `polydem bench` of six scenes with 1 and 2
# threads (THREADS, default "1 2"), ROUNDS interleaved rounds (default 6), one JSON per run in out/scaling/threads/,
# then threads.csv (analyze.py --threads).
#
#   papers/scaling/threads.sh                  the committed threads.csv
#   papers/scaling/threads.sh --sizes          the cost per particle-step against N instead: the mixing layer at
#                                              lambda 1 and 8, 20k, 100k, 200k and 1M particles, 1 and 2 threads,
#                                              ROUNDS rounds (committed: 5), into out/scaling/sizes/ and sizes.csv
#   BEFORE=path/to/polydem papers/scaling/threads.sh --memory
#                                              the memory trials at 100k and 1M particles (lambda 1 and 8, 1
#                                              thread, ROUNDS rounds, committed: 5), into out/scaling/memory/ and
#                                              memory.csv: this build (Morton storage order) against BEFORE (the
#                                              committed rows: the build of aef0943, row-major cell order) and, where
#                                              /sys/kernel/mm/transparent_hugepage/enabled is writable (root), this
#                                              build with transparent huge pages `always` (code "hugepages"; the
#                                              others run under `madvise`, where polydem gets none); the setting is
#                                              put back to what it was
#   BEFORE=path/to/polydem papers/scaling/threads.sh
#                                              also times a second binary in the same rounds (code "before": the
#                                              committed rows used the build of commit 4de2cff, the last before the
#                                              team, made with `git worktree add` and CARGO_TARGET_DIR)
#
# The scenes: the default granular gas (experiments/granular-gas, its single grid, from its lattice start); the
# mixing layer at lambda 1 and 8, 20k and 100k particles, warmed cases as papers/mgns-cpu makes them (multi-grid at
# the warmed cases' skin); the narrow Goldschmidt bed with gas from its step-252000 checkpoint
# (papers/goldschmidt/bench.sh makes it when missing).
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=out/scaling/threads
CSV=papers/scaling/threads.csv
SIZES=
MEMORY=
if [ "${1:-}" = --sizes ]; then
  SIZES=1
  OUT=out/scaling/sizes
  CSV=papers/scaling/sizes.csv
fi
if [ "${1:-}" = --memory ]; then
  SIZES=1
  MEMORY=1
  OUT=out/scaling/memory
  CSV=papers/scaling/memory.csv
  THREADS=${THREADS:-1}
fi
ROUNDS=${ROUNDS:-6}
THREADS=${THREADS:-"1 2"}
mkdir -p $OUT
[ -x target/release/polydem ] || cargo build --release
ML=out/mixing-layer/cases
MLW=out/mixing-layer/warm
PY=target/venv/bin/python
if [ ! -x "$PY" ]; then python3 -m venv target/venv && $PY -m pip install numpy scipy matplotlib; fi
mkdir -p $ML $MLW
for c in l1_N20k l1_N100k l8_N20k l8_N100k l1_N200k l8_N200k l1_N1M l8_N1M; do
  case $c in *200k|*1M) [ -n "$SIZES" ] || continue ;; esac
  if [ ! -f $MLW/$c.toml ]; then
    n=${c#*_N}
    n=${n/k/000}
    n=${n/1M/1000000}
    $PY experiments/mixing-layer/make_cases.py --lam "${c:1:1}" --N "$n" --outdir $ML
    python3 experiments/mixing-layer/warm_cases.py --cases $ML --out $MLW --names "$c" --steps 2000
  fi
done
ckpt=out/goldschmidt/goldschmidt-x25-narrow-r2-t1.26-checkpoint.bin
[ -f $ckpt ] || (RUNS=out/goldschmidt papers/goldschmidt/bench.sh)
bed=experiments/goldschmidt/goldschmidt-x25-narrow-r2.toml
# name | scene and its options | steps
CASES="gas|experiments/granular-gas/granular-gas.toml --neighbor single-grid|1000
l1_N20k|$MLW/l1_N20k.toml --neighbor multi-grid|1000
l1_N100k|$MLW/l1_N100k.toml --neighbor multi-grid|400
l8_N20k|$MLW/l8_N20k.toml --neighbor multi-grid|1000
l8_N100k|$MLW/l8_N100k.toml --neighbor multi-grid|400
bed|$bed --from $ckpt --neighbor multi-grid|1000"
if [ -n "$SIZES" ]; then
  CASES=""
  for lam in 1 8; do
    CASES="$CASES
l${lam}_N20k|$MLW/l${lam}_N20k.toml --neighbor multi-grid|1000
l${lam}_N100k|$MLW/l${lam}_N100k.toml --neighbor multi-grid|300
l${lam}_N200k|$MLW/l${lam}_N200k.toml --neighbor multi-grid|150
l${lam}_N1M|$MLW/l${lam}_N1M.toml --neighbor multi-grid|60"
  done
  CASES=${CASES#$'\n'}
fi
if [ -n "$MEMORY" ]; then
  CASES=$(grep -E '_N(100k|1M)\|' <<< "$CASES")
fi
codes="polydem=target/release/polydem"
[ -n "${BEFORE:-}" ] && codes="$codes before=$BEFORE"
THP=/sys/kernel/mm/transparent_hugepage/enabled
thp_was=
if [ -n "$MEMORY" ] && [ -w $THP ]; then
  thp_was=$(sed 's/.*\[\(.*\)\].*/\1/' $THP)
  trap 'echo $thp_was > $THP' EXIT
  codes="$codes hugepages=target/release/polydem"
fi
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
for round in $(seq 0 $((ROUNDS - 1))); do
  while IFS='|' read -r name args steps; do
    for threads in $THREADS; do
      for code in $codes; do
        label=${code%%=*}
        bin=${code#*=}
        if [ -n "$thp_was" ]; then
          if [ "$label" = hugepages ]; then echo always > $THP; else echo madvise > $THP; fi
        fi
        # shellcheck disable=SC2086
        $bin bench $args --steps "$steps" --repeat 1 --threads "$threads" \
            --json $OUT/$name-$label-t$threads-r$round.json > /dev/null
      done
    done
  done <<< "$CASES"
  echo "round $round done, load $(cut -d' ' -f1 /proc/loadavg)"
done
python3 papers/scaling/analyze.py --threads "$OUT/*.json" --threads-csv $CSV
