#!/usr/bin/env python3
"""Plots speed.csv and restitution.csv (this folder) to speed.png and restitution.png."""
import csv
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

here = os.path.dirname(os.path.abspath(__file__))
rows = list(csv.DictReader(open(os.path.join(here, "speed.csv"))))
# one bar per row on a linear axis from zero (a bar's length is its time), grouped by case
vals = [float(r["ns_per_particle_step"]) for r in rows]
fig, ax = plt.subplots(figsize=(8, 5))
y, ticks, case, groups = 0, [], None, []
for r, v in zip(rows, vals):
    if r["case"] != case:
        y += 0.6 if case else 0
        case = r["case"]
        groups.append((case, y))
    lammps = "LAMMPS" in r["code"]
    ax.barh(y, v, color="#c44" if lammps else "#48c", height=0.8)
    ax.text(v + 2, y, f"{v:.1f}", va="center", fontsize=8)
    ticks.append((y, f"{r['code']} ({r['timing']}, {r['threads']} thread{'s' if r['threads'] != '1' else ''})"))
    y += 1
ax.set_yticks([t[0] for t in ticks], [t[1] for t in ticks], fontsize=8)
for name, y0 in groups:  # the case's name above its bars
    ax.text(-0.01, y0 - 0.75, f"{name} ({rows[[r['case'] for r in rows].index(name)]['particles']} particles)",
            transform=ax.get_yaxis_transform(), ha="right", va="center", fontsize=8, fontweight="bold")
ax.axvline(35, ls="--", c="k", lw=0.8)
ax.set_xlim(0, max(vals) * 1.12)
ax.set_ylim(y - 0.4, -1.3)
ax.set_xlabel("ns per particle-step (lower is faster)")
ax.grid(axis="x", alpha=0.3)
ax.legend(handles=[Patch(color="#48c", label="polydem"), Patch(color="#c44", label="LAMMPS"),
                   Line2D([], [], ls="--", c="k", lw=0.8, label="target 35 ns")], fontsize=8, loc="upper right")
fig.tight_layout()
fig.savefig(os.path.join(here, "speed.png"), dpi=130)

rows = list(csv.DictReader(open(os.path.join(here, "restitution.csv"))))
fig, ax = plt.subplots(figsize=(5.5, 4))
for timing, ratio, mark in [("resolved", "50", "o-"), ("sampled", "50", "s--"), ("resolved", "1000", "^-")]:
    sel = [r for r in rows if r["timing"] == timing and r["dt_ratio"] == ratio]
    ax.plot([float(r["e"]) for r in sel], [float(r["worst_relative_error_over_20_phases"]) for r in sel], mark,
            label=f"{timing}, dt = tcoll/{ratio}")
ax.axhline(5e-3, ls=":", c="k", lw=0.8, label="target 0.5%")
ax.set_yscale("log")
ax.set_xlabel("restitution coefficient e")
ax.set_ylabel("worst |vn'/vn / e - 1| over impact phases")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(os.path.join(here, "restitution.png"), dpi=130)
