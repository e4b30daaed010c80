#!/usr/bin/env python3
"""Median and minimum time per step of each binary in bench.csv, and the new/old ratio per
round with its range (with 7 rounds, the range of the ratios is a 98% interval of their median).

    python3 papers/seams/summarize.py papers/seams/bench.csv
"""
import csv
import statistics as st
import sys

rows = list(csv.DictReader(open(sys.argv[1] if len(sys.argv) > 1 else "papers/seams/bench.csv")))
print("| scene | search | before: median / min (ms/step) | after: median / min (ms/step) | after/before per round: median [range] | state_hash |")
print("|---|---|---|---|---|---|")
for scene in sorted({r["scene"] for r in rows}):
    of = [r for r in rows if r["scene"] == scene]
    old = {r["round"]: float(r["seconds_per_step"]) * 1e3 for r in of if r["binary"] == "old"}
    new = {r["round"]: float(r["seconds_per_step"]) * 1e3 for r in of if r["binary"] == "new"}
    ratio = sorted(new[k] / old[k] for k in old)
    hashes = {r["state_hash"] for r in of}
    print(
        f"| {scene} | {of[0]['neighbor']} | {st.median(old.values()):.4f} / {min(old.values()):.4f} "
        f"| {st.median(new.values()):.4f} / {min(new.values()):.4f} "
        f"| {st.median(ratio):.3f} [{ratio[0]:.3f}, {ratio[-1]:.3f}] | {', '.join(sorted(hashes))} |"
    )
