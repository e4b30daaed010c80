# Shared by papers/<name>/reproduce.sh (sourced, after `set -euo pipefail`): the conventions of issue 22 in one
# place, so that every paper's script sets up the same way.
#
#   repro_setup NAME [PIP_PACKAGE...] -- "$@"
#
# changes into the repository root, reads --quick from the script's arguments, builds target/release/polydem when it
# is missing, makes target/venv (numpy, scipy, matplotlib and the extra packages) when it is missing or lacks one,
# and sets QUICK (0 or 1), OUT (out/NAME, or out/NAME/quick with --quick: never the committed data), PY (the venv's
# python) and POLYDEM.

repro_setup() {
  local name=$1 pkgs=(numpy scipy matplotlib)
  shift
  while [ $# -gt 0 ] && [ "$1" != -- ]; do pkgs+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  QUICK=0
  for arg in "$@"; do
    case $arg in
      --quick) QUICK=1 ;;
      -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
      *) echo "$0: unknown argument $arg (only --quick)" >&2; exit 2 ;;
    esac
  done
  cd "$(dirname "${BASH_SOURCE[0]}")/.."
  POLYDEM=target/release/polydem
  [ -x $POLYDEM ] || cargo build --release
  PY=target/venv/bin/python
  [ -x $PY ] || python3 -m venv target/venv
  local mods=() p
  for p in "${pkgs[@]}"; do mods+=("$p"); done
  if ! $PY -c "import $(IFS=,; echo "${mods[*]}")" 2>/dev/null; then
    target/venv/bin/pip install -q "${pkgs[@]}"
  fi
  OUT=out/$name
  [ $QUICK = 1 ] && OUT=out/$name/quick
  mkdir -p "$OUT"
  START_SECONDS=$SECONDS
  echo "$name: $([ $QUICK = 1 ] && echo quick || echo full) mode into $OUT (load $(cut -d' ' -f1-3 /proc/loadavg))"
}

# repro_done: the time taken, and the load at the end (the machine is shared; timings are read against it).
repro_done() {
  echo "$(basename "$(dirname "$0")"): done in $((SECONDS - START_SECONDS)) s (load $(cut -d' ' -f1-3 /proc/loadavg))"
}
