#!/usr/bin/env bash
# The release binary of polydem at a past commit, for the papers that compare the code before and
# after a change (papers/seams, papers/contact-models). The commit's tree is exported into
# target/src/COMMIT (git archive: the checkout is untouched) and built there into one shared
# target dir (target/pinned), so the dependencies compile once; the binary is kept as
# target/bins/polydem-COMMIT and reused. Prints the binary's path on stdout (the build's output
# goes to stderr); the tree stays for the scenes of that commit.
#   papers/pinned-binary.sh COMMIT
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
commit=$1
src=target/src/$commit
bin=target/bins/polydem-$commit
if ! git cat-file -e "$commit^{commit}" 2>/dev/null; then
  echo "papers/pinned-binary.sh: commit $commit is not in this clone (a shallow clone? git fetch --unshallow)" >&2
  exit 1
fi
if [ ! -f "$src/Cargo.toml" ]; then
  rm -rf "$src"
  mkdir -p "$src"
  git archive "$commit" | tar -x -C "$src"
fi
if [ ! -x "$bin" ]; then
  mkdir -p target/bins
  # every commit's tree builds the same package ids into the shared dir, and git archive dates the
  # files at their commit: without its fingerprints cargo could take another commit's polydem as fresh
  rm -rf target/pinned/release/.fingerprint/polydem-*
  (cd "$src" && CARGO_TARGET_DIR="$root/target/pinned" \
    cargo build --release --locked --bin polydem >&2)
  cp target/pinned/release/polydem "$bin.part"
  mv "$bin.part" "$bin"
fi
echo "$bin"
