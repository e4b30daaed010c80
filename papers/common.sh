# Sourced by papers/*/reproduce.sh: the pieces every paper's one command shares (issue 22), so that
# each sets up the same way and builds or installs only what is missing. Either call the pieces
# after `cd` to the repository root, or `repro_setup NAME -- "$@"`, which does all of it.

# `--quick` or nothing; anything else is a usage error.
parse_mode() {
  QUICK=0
  case "${1:-}" in
    "") ;;
    --quick) QUICK=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "usage: $0 [--quick]" >&2; exit 2 ;;
  esac
}

# target/release/polydem of this checkout, built when missing (a stale one is kept: rebuild it
# yourself after changing the code).
ensure_polydem() {
  [ -x target/release/polydem ] || cargo build --release
}

# target/venv with numpy, scipy and matplotlib, made when missing or incomplete.
ensure_venv() {
  if ! target/venv/bin/python -c 'import numpy, scipy, matplotlib' 2>/dev/null; then
    python3 -m venv target/venv
    target/venv/bin/pip install -q numpy scipy matplotlib
  fi
}

# The machine's load, for the record of a timing run.
note_load() {
  echo "load average (1, 5, 15 min) on $(nproc) cores: $(cut -d' ' -f1-3 /proc/loadavg)"
}

# Every line of the CSV $1 past its header must be a line of the committed CSV $2, bit for bit
# (state hashes); prints the ones that are not and returns 1.
lines_in() {
  local miss
  if miss=$(tail -n +2 "$1" | grep -vxF -f "$2"); then
    echo "MISMATCH: these lines of $1 are not in $2:"$'\n'"$miss"
    return 1
  fi
}

# hashes_agree QUICK_DIR PAPER_DIR: the quick run's hashes-before.csv and hashes-after.csv line for
# line in the paper's (papers comparing two builds); returns 1 if either differs.
hashes_agree() {
  local which fail=0
  for which in before after; do
    lines_in "$1/hashes-$which.csv" "$2/hashes-$which.csv" || fail=1
  done
  return $fail
}

# repro_setup NAME -- "$@": into the repository root, the mode from the script's arguments,
# polydem and the venv, and QUICK (0 or 1), OUT (out/NAME, or out/NAME/quick with --quick: never
# the committed data), PY (the venv's python) and POLYDEM.
repro_setup() {
  local name=$1
  shift
  [ "${1:-}" = -- ] && shift
  parse_mode "$@"
  cd "$(dirname "${BASH_SOURCE[0]}")/.."
  ensure_polydem
  ensure_venv
  POLYDEM=target/release/polydem
  PY=target/venv/bin/python
  OUT=out/$name
  [ "$QUICK" = 1 ] && OUT=out/$name/quick
  mkdir -p "$OUT"
  START_SECONDS=$SECONDS
  echo "$name: $([ "$QUICK" = 1 ] && echo quick || echo full) mode into $OUT"
  note_load
}

# repro_done: the time taken, and the load at the end (the machine is shared; timings are read
# against it).
repro_done() {
  echo "$(basename "$(dirname "$0")"): done in $((SECONDS - START_SECONDS)) s (load $(cut -d' ' -f1-3 /proc/loadavg))"
}
