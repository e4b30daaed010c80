#!/bin/bash
# papers/scaling: the pressure solve (issue 17, item 3: DILU against the multigrid V-cycle as the CG's
# preconditioner), then strong scaling over threads (items 1 and 5: threads.sh).
#
#   papers/scaling/reproduce.sh          the cube bench (cargo bench --bench pressure: 32³, 64³, 128³ beds, both
#                                        preconditioners, 1 and 2 threads, 6 interleaved rounds) into pressure.csv, and
#                                        the narrow Goldschmidt bed from its step-252000 checkpoint
#                                        (papers/goldschmidt/bench.sh makes it when missing) with each preconditioner,
#                                        1000 steps, 1 and 2 threads, 6 interleaved rounds, into pressure-bed.csv; then
#                                        threads.sh (six scenes, 1 and 2 threads, 6 interleaved rounds, into
#                                        threads.csv; BEFORE=binary also times an older build in the same rounds),
#                                        threads.sh --sizes (sizes.csv) and --memory (memory.csv; ROW_MAJOR=binary:
#                                        the row-major build), profile.sh (profile.csv; needs perf), peers.sh
#                                        (peers.csv; needs lmp and mpirun), then tables.md, pressure.png,
#                                        threads.png and sizes.png: about 2 hours on 2 cores
#   papers/scaling/reproduce.sh --quick  32³ and 64³, 1 thread, 3 rounds into out/scaling/quick.csv: exit 1 unless
#                                        every case's iteration count is the committed one
#
# Needs cargo and python3; the figure's matplotlib is installed into target/venv when missing.
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=out/scaling
mkdir -p $OUT
if [ "${1:-}" = --quick ]; then
  cargo bench --bench pressure -- --sizes 32,64 --repeats 3 --threads 1 --csv $OUT/quick.csv
  python3 papers/scaling/analyze.py --check $OUT/quick.csv
  echo QUICK DONE
  exit 0
fi
echo "load average before the cube bench: $(cut -d' ' -f1-3 /proc/loadavg)"
cargo bench --bench pressure -- --sizes 32,64,128 --repeats 6 --threads 1,2 --csv papers/scaling/pressure.csv
[ -x target/release/polydem ] || cargo build --release
ckpt=out/goldschmidt/goldschmidt-x25-narrow-r2-t1.26-checkpoint.bin
[ -f $ckpt ] || (RUNS=out/goldschmidt papers/goldschmidt/bench.sh)
scene=experiments/goldschmidt/goldschmidt-x25-narrow-r2.toml
# the same scene with the multigrid preconditioner (not part of the fingerprint: the checkpoint resumes under it)
sed 's/^\[gas\]$/[gas]\npressure_preconditioner = "multigrid"/' $scene > $OUT/bed-multigrid.toml
echo "load average before the bed bench: $(cut -d' ' -f1-3 /proc/loadavg)"
for round in 0 1 2 3 4 5; do
  for threads in 1 2; do
    for kind in dilu multigrid; do
      s=$scene; [ $kind = multigrid ] && s=$OUT/bed-multigrid.toml
      target/release/polydem bench $s --from $ckpt --neighbor multi-grid --steps 1000 --repeat 1 \
          --threads $threads --json $OUT/bed-$kind-t$threads-r$round.json > /dev/null
    done
  done
done
python3 papers/scaling/analyze.py --bed "$OUT/bed-*.json" --bed-csv papers/scaling/pressure-bed.csv
papers/scaling/threads.sh
BEFORE=${ROW_MAJOR:-} ROUNDS=5 papers/scaling/threads.sh --sizes
BEFORE=${ROW_MAJOR:-} ROUNDS=5 papers/scaling/threads.sh --memory
papers/scaling/profile.sh
papers/scaling/peers.sh
python3 papers/scaling/analyze.py papers/scaling/{pressure,pressure-bed,threads,sizes,profile,memory,peers}.csv \
    > papers/scaling/tables.md
PY=target/venv/bin/python
if [ ! -x "$PY" ]; then python3 -m venv target/venv && $PY -m pip install numpy scipy matplotlib; fi
$PY papers/scaling/analyze.py --plot papers/scaling/pressure.csv
$PY papers/scaling/analyze.py --threads-plot papers/scaling/threads.csv
$PY papers/scaling/analyze.py --sizes-plot papers/scaling/sizes.csv papers/scaling/profile.csv
echo REPRODUCE DONE
