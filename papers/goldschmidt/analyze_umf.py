#!/usr/bin/env python3
"""Minimum fluidization velocity from a defluidization curve (experiments/goldschmidt/umf-*.toml).

    python3 analyze_umf.py OUT_SMALL OUT_LARGE      # the runs' output folders

Each run fluidizes a periodic column at u_top, then lowers the inlet linearly to 0 (the
schedule in the scene); the pressure probe gives dp across the bed. Umf is where the packed
branch, a least-squares fit dp = a U + b U^2 (Ergun's form) to the end of the descending branch
(from U = 0 up to where dp first reaches 80% of the bed's weight per area W/A, buoyancy taken
off), reaches W/A: a fluidized bed carries its weight, and the measured plateau (the mean dp over the fluidized part of the
descending branch, 1.15-1.5 times that Umf) is reported beside it as a check. Writes
umf.csv (U, dp per run), umf-summary.csv and umf.png here.
Written to $PAPER_OUT instead when it is set.
"""
import csv
import os
import sys

import numpy as np

# where the outputs go: this folder, or $PAPER_OUT (reproduce.sh --quick, never over the committed files)
HERE = os.environ.get("PAPER_OUT") or os.path.dirname(os.path.abspath(__file__))
# the scenes' schedules: (u_top, t_hold_end, t_zero) and the measured Umf (Goldschmidt)
RUNS = {
    "umf-small": dict(label="1.52 mm", u_top=1.6, t1=0.6, t2=2.6, measured=(0.80, 0.02), n=2900, r=0.76e-3,
                      width=0.015),
    "umf-large": dict(label="2.49 mm", u_top=2.2, t1=0.6, t2=2.6, measured=(1.25, 0.01), n=1200, r=1.245e-3,
                      width=0.02),
}


def inlet(t, r):
    if t <= r["t1"]:
        return r["u_top"]
    return max(0.0, r["u_top"] * (r["t2"] - t) / (r["t2"] - r["t1"]))


def packed_fit(t, u, dp, weight, t1, share):
    """Ergun-form fit to the packed branch below `share` of W/A and the U where it reaches W/A."""
    # back from the end of the run (U rising from 0) until dp first reaches share W/A
    # (earlier points of a slugging bed can read low too)
    packed = np.zeros(len(t), dtype=bool)
    for k in range(len(t) - 1, -1, -1):
        if dp[k] >= share * weight or t[k] <= t1:
            break
        packed[k] = u[k] > 0.02
    A = np.vstack([u[packed], u[packed] ** 2]).T
    (a, b), *_ = np.linalg.lstsq(A, dp[packed], rcond=None)
    umf = (-a + np.sqrt(a * a + 4 * b * weight)) / (2 * b) if b > 0 else weight / a
    return a, b, umf, int(packed.sum())


def analyze(folder):
    name = os.path.basename(os.path.normpath(folder))
    r = RUNS[name]
    with open(os.path.join(folder, "probe-pressure.csv")) as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(x["time"]) for x in rows])
    dp = np.array([float(x["dp_0_1"]) for x in rows])
    u = np.array([inlet(x, r) for x in t])
    weight = r["n"] * 4.0 / 3.0 * np.pi * r["r"] ** 3 * (2525.0 - 1.2) * 9.81 / r["width"] ** 2
    plateau = weight
    a, b, umf, npacked = packed_fit(t, u, dp, weight, r["t1"], 0.8)
    spread = [packed_fit(t, u, dp, weight, r["t1"], share)[2] for share in (0.7, 0.9)]
    m, e = r["measured"]
    fluid = (t > r["t1"]) & (u > 1.15 * umf) & (u < 1.5 * umf)
    measured_plateau = dp[fluid].mean()
    return dict(name=name, label=r["label"], t=t, u=u, dp=dp, plateau=plateau, a=a, b=b, umf=umf,
                measured_plateau=measured_plateau,
                measured=m, measured_err=e, error=(umf - m) / m, npacked=npacked, spread=spread)


def main():
    res = [analyze(f) for f in sys.argv[1:]]
    with open(os.path.join(HERE, "umf-summary.csv"), "w") as f:
        f.write("run,beads,weight_per_area_pa,fluidized_dp_pa,fit_a,fit_b,packed_points,umf,measured,relative_error\n")
        for r in res:
            f.write(f"{r['name']},{r['label']},{r['plateau']:.2f},{r['measured_plateau']:.2f},{r['a']:.3f},{r['b']:.3f},"
                    f"{r['npacked']},"
                    f"{r['umf']:.4f},{r['measured']},{r['error']:.4f}\n")
            print(f"{r['label']}: Umf = {r['umf']:.3f} m/s (measured {r['measured']} ± {r['measured_err']}; "
                  f"{100 * r['error']:+.1f}%), W/A {r['plateau']:.1f} Pa, fluidized dp {r['measured_plateau']:.1f} Pa, packed fit {r['a']:.1f} U + "
                  f"{r['b']:.1f} U² on {r['npacked']} points; fitting below 70% / 90% of W/A instead: "
                  f"{r['spread'][0]:.3f} / {r['spread'][1]:.3f} m/s")
    with open(os.path.join(HERE, "umf.csv"), "w") as f:
        f.write("run,time,inlet_velocity,dp\n")
        for r in res:
            for t, u, p in zip(r["t"], r["u"], r["dp"]):
                f.write(f"{r['name']},{t:.5f},{u:.5f},{p:.3f}\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    fig, axes = plt.subplots(1, len(res), figsize=(5 * len(res), 4))
    for ax, r in zip(np.atleast_1d(axes), res):
        down = r["t"] > 0.6
        ax.plot(r["u"][down], r["dp"][down], ".", ms=2, label="defluidization (simulated)")
        uu = np.linspace(0, r["umf"], 50)
        ax.plot(uu, r["a"] * uu + r["b"] * uu**2, "k--", lw=1, label="packed-branch fit")
        ax.axhline(r["plateau"], color="k", lw=0.8, ls=":", label="bed weight / area")
        ax.axvline(r["umf"], color="C3", lw=1, label=f"Umf = {r['umf']:.3f} m/s")
        ax.axvspan(r["measured"] - r["measured_err"], r["measured"] + r["measured_err"], color="C2", alpha=0.3,
                   label=f"measured {r['measured']} m/s")
        ax.set_xlabel("superficial velocity U (m/s)")
        ax.set_ylabel("dp across the bed (Pa)")
        ax.set_title(f"{r['label']} glass beads")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, "umf.png"), dpi=120)


if __name__ == "__main__":
    main()
