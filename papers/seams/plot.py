#!/usr/bin/env python3
"""bench.png: time per step of each round, before and after, per scene (matplotlib).

    python3 -m venv target/venv && target/venv/bin/pip install matplotlib
    target/venv/bin/python papers/seams/plot.py papers/seams/bench.csv papers/seams/bench.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = list(csv.DictReader(open(sys.argv[1])))
scenes = sorted({r["scene"] for r in rows})
fig, axes = plt.subplots(1, len(scenes), figsize=(5 * len(scenes), 3.6))
for ax, scene in zip(axes, scenes):
    for which, marker in (("old", "o"), ("new", "s")):
        pts = [(int(r["round"]), 1e3 * float(r["seconds_per_step"])) for r in rows if r["scene"] == scene and r["binary"] == which]
        ax.plot(*zip(*pts), marker=marker, label="before (117c176)" if which == "old" else "after")
    ax.set_title(scene.split("/")[-1].removesuffix(".toml"))
    ax.set_xlabel("round (interleaved)")
    ax.set_ylabel("ms per step (least of 3)")
    ax.legend()
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
