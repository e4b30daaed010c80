#!/usr/bin/env python3
"""Median and minimum time per step of each binary in bench.csv, and the new/old ratio per
round with its range (with 7 rounds, the range of the ratios is a 98% interval of their median).
With --check COMMITTED (reproduce.sh --quick): exit 1 unless every scene's state hashes are the
committed ones and its median new/old ratio is within ±30% (the VM's drift band) of the committed
median.

    python3 papers/seams/summarize.py papers/seams/bench.csv [--check papers/seams/bench.csv]
"""
import csv
import statistics as st
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from quick_check import Checks  # noqa: E402

DRIFT = 0.30


def summary(path):
    """scene -> (neighbor, old ms per round, new ms per round, sorted new/old ratios, state hashes)."""
    rows = list(csv.DictReader(open(path)))
    out = {}
    for scene in sorted({r["scene"] for r in rows}):
        of = [r for r in rows if r["scene"] == scene]
        old = {r["round"]: float(r["seconds_per_step"]) * 1e3 for r in of if r["binary"] == "old"}
        new = {r["round"]: float(r["seconds_per_step"]) * 1e3 for r in of if r["binary"] == "new"}
        ratio = sorted(new[k] / old[k] for k in old)
        out[scene] = (of[0]["neighbor"], old, new, ratio, {r["state_hash"] for r in of})
    return out


def table(s):
    print("| scene | search | before: median / min (ms/step) | after: median / min (ms/step) | after/before per round: median [range] | state_hash |")
    print("|---|---|---|---|---|---|")
    for scene, (neighbor, old, new, ratio, hashes) in s.items():
        print(
            f"| {scene} | {neighbor} | {st.median(old.values()):.4f} / {min(old.values()):.4f} "
            f"| {st.median(new.values()):.4f} / {min(new.values()):.4f} "
            f"| {st.median(ratio):.3f} [{ratio[0]:.3f}, {ratio[-1]:.3f}] | {', '.join(sorted(hashes))} |"
        )


def check(s, committed):
    """A quick rerun against the committed bench: hashes bit for bit, the after/before median within
    DRIFT (papers/quick_check.py; exits 1 naming every miss)."""
    c = Checks("seams")
    for scene, (_, _, _, ratio, hashes) in s.items():
        if scene not in committed:
            c.equal(f"{scene} in the committed bench", False, True)
            continue
        ref_ratio, ref_hashes = committed[scene][3], committed[scene][4]
        c.equal(f"{scene} state_hash", sorted(hashes), sorted(ref_hashes))
        c.band(f"{scene} after/before median", st.median(ratio), st.median(ref_ratio), DRIFT)
    c.finish()

if __name__ == "__main__":
    s = summary(sys.argv[1] if len(sys.argv) > 1 else "papers/seams/bench.csv")
    if "--check" in sys.argv:
        check(s, summary(sys.argv[sys.argv.index("--check") + 1]))
        sys.exit(0)
    table(s)
