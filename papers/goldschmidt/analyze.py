#!/usr/bin/env python3
"""Segregation index s(t) of the Goldschmidt beds: replicates, mean and 95% t-interval.

    python3 analyze.py POLYDEM RUNS_DIR [FROM]

RUNS_DIR holds the runs' output folders goldschmidt-{x25,x75}-narrow-r{1,2,3} (and, if it
ran, goldschmidt-x25). The intervals come from `polydem replicates` (statrs' Student t):
per output step (s-<tag>.csv) and of each run's time average over FROM <= t <= the last time
every run of both compositions reached (FROM default 1.0 s, 0.4 s after the inlet reached
1.15 m/s), written to segregation-summary.csv. Plots s(t) of
every replicate (grey, as far as each ran), the mean and its interval over the steps all
reached (every 0.1 s) to segregation.png, and the full-size run's s(t), mean heights of both
sizes and bed pressure drop to full-size.png when it is there. Written to $PAPER_OUT instead when
it is set. From the committed copies:

    target/venv/bin/python papers/goldschmidt/analyze.py target/release/polydem papers/goldschmidt/data
"""
import csv
import os
import subprocess
import sys

# where the outputs go: this folder, or $PAPER_OUT (reproduce.sh --quick, never over the committed files)
HERE = os.environ.get("PAPER_OUT") or os.path.dirname(os.path.abspath(__file__))
TAGS = {"x25": "x1 = 0.25 (28000 small : 18000 large, / 4)", "x75": "x1 = 0.75 (83000 small : 6000 large, / 4)"}


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    polydem, runs = sys.argv[1], sys.argv[2]
    start = float(sys.argv[3]) if len(sys.argv) > 3 else 1.0
    summary = []
    curves = {}
    found = {}
    for tag in TAGS:
        files = [os.path.join(runs, f"goldschmidt-{tag}-narrow-r{r}", "probe-segregation.csv") for r in (1, 2, 3)]
        found[tag] = [f for f in files if os.path.exists(f)]
    # one window for both compositions: up to the last time every run reached
    end = min(float(rows(f)[-1]["time"]) for fs in found.values() for f in fs)
    for tag, files in found.items():
        if len(files) < 2:
            print(f"{tag}: {len(files)} replicate(s), no interval")
            continue
        out = os.path.join(HERE, f"s-{tag}.csv")
        cmd = [polydem, "replicates", *files, "--column", "s", "--out", out]
        res = subprocess.run(cmd + ["--from", str(start), "--to", str(end)], capture_output=True, text=True)
        line = res.stderr.strip()
        print(f"{tag}: {line}")
        if res.returncode != 0:  # the runs have not all reached the window yet: the curves only
            subprocess.run(cmd, check=True)
        table = rows(out)
        curves[tag] = (table, [rows(f) for f in files])
        if res.returncode == 0:
            mean, half = line.split(": ")[1].split(" (")[0].split(" ± ")
            summary.append((tag, len(files), end, start, float(mean), float(half), line))
    with open(os.path.join(HERE, "segregation-summary.csv"), "w") as f:
        f.write("composition,replicates,window_to_s,window_from_s,mean_s,half_width_95\n")
        for tag, n, t_end, t0, m, h, _ in summary:
            f.write(f"{tag},{n},{t_end:.3f},{t0},{m:.4f},{h:.4f}\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    if curves:
        fig, axes = plt.subplots(1, len(curves), figsize=(5.5 * len(curves), 4), sharey=True)
        for ax, (tag, (table, each)) in zip(list(axes) if len(curves) > 1 else [axes], curves.items()):
            t = [float(r["time"]) for r in table]
            for k, run in enumerate(each):  # every replicate as far as it ran
                ax.plot([float(r["time"]) for r in run], [float(r["s"]) for r in run], color="0.7", lw=0.8,
                        label="each packing" if k == 0 else None)
            m = [float(r["mean"]) for r in table]
            ax.plot(t, m, "k", lw=1.5, label=f"mean of {len(each)} packings (shared steps)")
            every = max(1, int(round(0.1 / (t[1] - t[0]))))
            sel = list(range(0, len(t), every))
            ax.errorbar([t[i] for i in sel], [m[i] for i in sel],
                        yerr=[float(table[i]["half_width_95"]) for i in sel], fmt="none", ecolor="C3", capsize=2,
                        label="95% t-interval")
            ax.axvspan(0.4, 0.6, color="C0", alpha=0.15, label="inlet 0.8 → 1.15 m/s")
            ax.axhline(0, color="k", lw=0.5)
            ax.set_title(TAGS[tag], fontsize=9)
            ax.set_xlabel("t (s)")
            ax.legend(fontsize=7)
        (axes[0] if len(curves) > 1 else axes).set_ylabel("segregation index s")
        fig.tight_layout()
        fig.savefig(os.path.join(HERE, "segregation.png"), dpi=120)
    full = os.path.join(runs, "goldschmidt-x25", "probe-segregation.csv")
    if os.path.exists(full):
        # the run's own extent: its few probe rows would be lost on the protocol's 0-2 s axis
        seg = rows(full)
        dp = rows(os.path.join(runs, "goldschmidt-x25", "probe-pressure.csv"))
        t = [float(r["time"]) for r in seg]
        fig, ax = plt.subplots(1, 3, figsize=(10, 3.8))
        ax[0].plot(t, [float(r["s"]) for r in seg], "ko-")
        ax[0].axhline(0, color="k", lw=0.5)
        ax[0].set_ylabel("segregation index s")
        ax[1].plot(t, [float(r["mean_small"]) for r in seg], "o-", color="C0", label="small beads")
        ax[1].plot(t, [float(r["mean_large"]) for r in seg], "s--", color="C3", label="large beads")
        ax[1].set_ylabel("mean height of each size (m)")
        ax[1].legend(fontsize=8)
        ax[2].plot([float(r["time"]) for r in dp], [float(r["dp_0_1"]) for r in dp], "ko-")
        ax[2].set_ylabel("pressure drop across the bed (Pa)")
        for a in ax:
            a.set_xlabel("t (s)")
            a.set_xlim(0, 1.15 * max(t))
            a.grid(alpha=0.3)
        fig.suptitle(f"full-size bed, x1 = 0.25 (46 000 beads): the pour to t = {max(t):.2f} s, where the run "
                     "stopped\n(the protocol settles to 2 s, then fluidizes)", fontsize=10)
        fig.tight_layout()
        fig.savefig(os.path.join(HERE, "full-size.png"), dpi=120)


if __name__ == "__main__":
    main()
