#!/usr/bin/env python3
"""The table of papers/contact-models/README.md from bench.csv: per scene and run, the median
and least time per step (whole step and contact stage), and per round the ratios new/old
(linear) and hertz/linear (both new), median and range (7 rounds: the range is a 98% interval
of the median). With --check COMMITTED (reproduce.sh --quick): exit 1 unless every run's state
hashes are the committed ones and every median ratio is within ±30% (the VM's drift band) of
the committed median.

    python3 papers/contact-models/summarize.py papers/contact-models/bench.csv [--check papers/contact-models/bench.csv]
"""
import csv
import statistics as st
import os
import sys
from collections import defaultdict

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from quick_check import Checks  # noqa: E402

RUNS = ("old-linear", "new-linear", "new-hertz")
RATIOS = (("new/old, linear", "new-linear", "old-linear"), ("hertz/linear, new", "new-hertz", "new-linear"))
COLUMNS = ("seconds_per_step", "contact_seconds_per_step")
DRIFT = 0.30


def load(path):
    """(scene, run) -> column -> {round: ms}, and (scene, run) -> state hashes."""
    by = defaultdict(lambda: defaultdict(dict))
    hashes = defaultdict(set)
    for r in csv.DictReader(open(path)):
        for col in COLUMNS:
            by[(r["scene"], r["run"])][col][int(r["round"])] = float(r[col]) * 1e3
        hashes[(r["scene"], r["run"])].add(r["state_hash"])
    return by, hashes


def ratios(by, scene, a, b, col):
    x, y = by[(scene, a)][col], by[(scene, b)][col]
    return sorted(x[k] / y[k] for k in x)


def table(by, hashes):
    scenes = sorted({s for s, _ in by})
    print("| scene | run | step ms: median / min | contact stage ms: median / min |")
    print("|---|---|---|---|")
    for scene in scenes:
        for run in RUNS:
            step, contact = (list(by[(scene, run)][c].values()) for c in COLUMNS)
            print(f"| {scene} | {run} | {st.median(step):.4f} / {min(step):.4f} | {st.median(contact):.4f} / {min(contact):.4f} |")
    print()
    print("| scene | ratio | whole step: median [range] | contact stage: median [range] |")
    print("|---|---|---|---|")
    for scene in scenes:
        for label, a, b in RATIOS:
            cells = []
            for col in COLUMNS:
                q = ratios(by, scene, a, b, col)
                cells.append(f"{st.median(q):.3f} [{q[0]:.3f}, {q[-1]:.3f}]")
            print(f"| {scene} | {label} | {cells[0]} | {cells[1]} |")
    print()
    for (scene, run), h in sorted(hashes.items()):
        print(f"state_hash {scene} {run}: {', '.join(sorted(h))}")


def check(by, hashes, ref_by, ref_hashes):
    """A quick rerun against the committed bench: hashes bit for bit, median ratios within DRIFT
    (papers/quick_check.py; exits 1 naming every miss)."""
    c = Checks("contact-models")
    for key, h in sorted(hashes.items()):
        c.equal(f"state_hash {' '.join(key)}", sorted(h), sorted(ref_hashes.get(key, [])))
    for scene in sorted({s for s, _ in by}):
        for label, a, b in RATIOS:
            for col in COLUMNS:
                m, ref = st.median(ratios(by, scene, a, b, col)), st.median(ratios(ref_by, scene, a, b, col))
                c.band(f"{scene} {label} {col} median", m, ref, DRIFT)
    c.finish()

if __name__ == "__main__":
    by, hashes = load(sys.argv[1])
    if "--check" in sys.argv:
        check(by, hashes, *load(sys.argv[sys.argv.index("--check") + 1]))
        sys.exit(0)
    table(by, hashes)
