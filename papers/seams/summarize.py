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
import sys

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
    bad = []
    for scene, (_, _, _, ratio, hashes) in s.items():
        if scene not in committed:
            bad.append(f"{scene}: not in the committed bench")
            continue
        ref_ratio, ref_hashes = committed[scene][3], committed[scene][4]
        if hashes != ref_hashes:
            bad.append(f"{scene}: state_hash {sorted(hashes)}, committed {sorted(ref_hashes)}")
        m, ref = st.median(ratio), st.median(ref_ratio)
        if abs(m / ref - 1) > DRIFT:
            bad.append(f"{scene}: after/before median {m:.3f}, committed {ref:.3f} (beyond ±{DRIFT:.0%})")
        else:
            print(f"{scene}: after/before median {m:.3f} against the committed {ref:.3f}: within ±{DRIFT:.0%}")
    for b in bad:
        print("MISMATCH " + b)
    return 1 if bad else 0


if __name__ == "__main__":
    s = summary(sys.argv[1] if len(sys.argv) > 1 else "papers/seams/bench.csv")
    if "--check" in sys.argv:
        sys.exit(check(s, summary(sys.argv[sys.argv.index("--check") + 1])))
    table(s)
