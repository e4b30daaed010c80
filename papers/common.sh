# Sourced by papers/*/reproduce.sh (after `cd` to the repository root): the pieces every paper's
# one command shares, so that each builds and installs only what is missing.

# `--quick` or nothing; anything else is a usage error.
parse_mode() {
  QUICK=0
  case "${1:-}" in
    "") ;;
    --quick) QUICK=1 ;;
    *) echo "usage: $0 [--quick]" >&2; exit 2 ;;
  esac
}

# target/release/polydem of this checkout, built when missing (a stale one is kept: rebuild it
# yourself after changing the code).
ensure_polydem() {
  [ -x target/release/polydem ] || CARGO_BUILD_JOBS=${CARGO_BUILD_JOBS:-1} cargo build --release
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
