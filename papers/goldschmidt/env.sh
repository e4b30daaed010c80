# Sourced by run.sh and bench.sh: ROOT, RUNS (absolute, made; default out/goldschmidt, a relative one taken from
# the repository root), POLYDEM, and the working directory experiments/goldschmidt, where the scenes are.
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
cd "$ROOT"
RUNS=${RUNS:-out/goldschmidt}
mkdir -p "$RUNS"
RUNS=$(cd "$RUNS" && pwd)
POLYDEM=${POLYDEM:-$ROOT/target/release/polydem}
cd experiments/goldschmidt
