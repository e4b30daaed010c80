#!/usr/bin/env python3
"""Minimum fluidization velocity from a defluidization curve (experiments/goldschmidt/umf-*.toml).

    python3 analyze_umf.py OUT_SMALL OUT_LARGE      # the runs' output folders

Each run fluidizes a periodic column at u_top, then lowers the inlet linearly to 0 (the
schedule in the scene); the pressure probe gives dp across the bed. Umf is where the packed
branch, a least-squares fit dp = a U + b U^2 (Ergun's form) to the points below 70% of the
plateau, reaches the plateau, the mean dp over the last 0.3 s at u_top (a fluidized bed
carries its weight). Writes umf.csv (U, dp per run), umf-summary.csv and umf.png here.
"""
import csv
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
# the scenes' schedules: (u_top, t_hold_end, t_zero) and the measured Umf (Goldschmidt)
RUNS = {
    "umf-small": dict(label="1.52 mm", u_top=1.6, t1=0.6, t2=2.6, measured=(0.80, 0.02)),
    "umf-large": dict(label="2.49 mm", u_top=2.2, t1=0.6, t2=2.6, measured=(1.25, 0.01)),
}


def inlet(t, r):
    if t <= r["t1"]:
        return r["u_top"]
    return max(0.0, r["u_top"] * (r["t2"] - t) / (r["t2"] - r["t1"]))


def analyze(folder):
    name = os.path.basename(os.path.normpath(folder))
    r = RUNS[name]
    with open(os.path.join(folder, "probe-pressure.csv")) as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(x["time"]) for x in rows])
    dp = np.array([float(x["dp_0_1"]) for x in rows])
    u = np.array([inlet(x, r) for x in t])
    hold = (t > r["t1"] - 0.3) & (t <= r["t1"])
    plateau = dp[hold].mean()
    packed = (t > r["t1"]) & (dp < 0.7 * plateau) & (u > 0.02)
    A = np.vstack([u[packed], u[packed] ** 2]).T
    (a, b), *_ = np.linalg.lstsq(A, dp[packed], rcond=None)
    umf = (-a + np.sqrt(a * a + 4 * b * plateau)) / (2 * b) if b > 0 else plateau / a
    m, e = r["measured"]
    return dict(name=name, label=r["label"], t=t, u=u, dp=dp, plateau=plateau, a=a, b=b, umf=umf,
                measured=m, measured_err=e, error=(umf - m) / m, npacked=int(packed.sum()))


def main():
    res = [analyze(f) for f in sys.argv[1:]]
    with open(os.path.join(HERE, "umf-summary.csv"), "w") as f:
        f.write("run,beads,plateau_pa,fit_a,fit_b,packed_points,umf,measured,relative_error\n")
        for r in res:
            f.write(f"{r['name']},{r['label']},{r['plateau']:.2f},{r['a']:.3f},{r['b']:.3f},{r['npacked']},"
                    f"{r['umf']:.4f},{r['measured']},{r['error']:.4f}\n")
            print(f"{r['label']}: Umf = {r['umf']:.3f} m/s (measured {r['measured']} ± {r['measured_err']}; "
                  f"{100 * r['error']:+.1f}%), plateau {r['plateau']:.1f} Pa, packed fit {r['a']:.1f} U + "
                  f"{r['b']:.1f} U² on {r['npacked']} points")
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
        ax.axhline(r["plateau"], color="k", lw=0.8, ls=":", label="fluidized plateau")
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
