"""The vibrated-bed study (papers/vibrated-bed/README.md): the intruder's rise time against
Γ = A ω² / g over replicate packings, and the neighbor strategies' timings on one shaken bed.

Run from the repository root (reproduce.sh does): `python3 papers/vibrated-bed/study.py`. Scene
variants and run folders go under out/vibrated-bed/runs/ (ignored); the CSVs and the PNG
come here. A run whose summary.json exists is not run again. With --quick: three of the runs
(QUICK_CELLS, always rerun) and the bench into out/vibrated-bed/quick/, then exit 1 unless their
rise times and bed heights are the committed rise.csv's (the runs are deterministic), the bench's
state hashes the committed timings.csv's, and its multi-grid/single-grid and dynamic/single-grid
ratios within ±30% (the VM's drift band) of the committed ones.
"""

import csv
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

POLYDEM = "target/release/polydem"
SCENE = Path("experiments/vibrated-bed/vibrated-bed.toml")
PAPER = Path("papers/vibrated-bed")
GAMMAS = [2.0, 3.0, 4.0, 5.0, 6.0]
REPLICATES = [1, 2, 3, 4, 5]
QUICK = "--quick" in sys.argv[1:]
# the quick subset: both ends of Γ and the timed bed
QUICK_CELLS = [(2.0, 1), (4.0, 1), (6.0, 1)]
CELLS = QUICK_CELLS if QUICK else [(g, r) for r in REPLICATES for g in GAMMAS]
OUT = Path("out/vibrated-bed/quick") if QUICK else PAPER
RUNS = OUT / "runs" if QUICK else Path("out/vibrated-bed/runs")
DRIFT = 0.30
FREQUENCY = 15.0  # Hz, the scene's
G = 9.81
START = 0.5  # s: the shaking starts after the pour
R_INTRUDER = 6e-3
# the timed bed: Γ, replicate; and the strategies, steps and interleaved repeats of `polydem bench`
BENCH_RUN = (4.0, 1)
BENCH_NEIGHBORS = "single-grid,multi-grid,dynamic"
BENCH_STEPS = 10000
BENCH_REPEAT = 6  # the fewest whose [min, max] is a >= 95% interval of the median
# Student-t 97.5% quantiles by degrees of freedom
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def amplitude(gamma):
    return gamma * G / (2 * math.pi * FREQUENCY) ** 2


def variant(gamma, rep):
    """The scene at Γ with the grains' seed `rep`, written under RUNS/scenes."""
    text = SCENE.read_text()
    text, n_a = re.subn(r"amplitude = [0-9.e-]+", f"amplitude = {amplitude(gamma):.6e}", text)
    text, n_s = re.subn(r"^seed = \d+$", f"seed = {rep}", text, flags=re.M)
    assert n_a == 1 and n_s == 1, "the scene's amplitude or seed key moved"
    path = RUNS / "scenes" / f"g{gamma:g}-r{rep}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


def name(gamma, rep):
    return f"g{gamma:g}-r{rep}"


def run(gamma, rep):
    out = RUNS / name(gamma, rep)
    if (out / "summary.json").is_file():
        return out
    scene = variant(gamma, rep)
    # the timed bed also leaves its final state as a checkpoint for `bench --from`
    extra = ["--checkpoint-every", "1000000000"] if (gamma, rep) == BENCH_RUN else []
    # a folder without a summary holds a run that did not finish: replace it
    extra += ["--overwrite"] if out.exists() else []
    cmd = [POLYDEM, "run", str(scene), "--threads", "1", "--out", str(out)] + extra
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return out


def rise(out):
    """(rise time after the start of the shaking (s), the settled bed height (m), the run's wall
    seconds): the intruder has risen once its centre stands H0/2 − R above the grains' mean
    height, H0 = 2 × that mean height at the start (its top at the surface of a bed of the
    poured height, moving with the bed); None if it never did."""
    rows = list(csv.DictReader(open(out / "probe-rise.csv")))
    t = [float(r["time"]) for r in rows]
    small = [float(r["mean_small"]) for r in rows]
    large = [float(r["mean_large"]) for r in rows]
    before = [k for k in range(len(t)) if t[k] <= START]
    h0 = 2 * small[before[-1]]
    up = [t[k] - START for k in range(len(t)) if t[k] > START and large[k] - small[k] >= h0 / 2 - R_INTRUDER]
    wall = json.load(open(out / "summary.json"))["wall_seconds"]
    return (up[0] if up else None), h0, wall


def interval(xs):
    n = len(xs)
    mean = sum(xs) / n
    if n < 2:
        return mean, float("nan")
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (n - 1))
    return mean, T975[n - 1] * sd / math.sqrt(n)


def main():
    if QUICK and RUNS.exists():
        shutil.rmtree(RUNS)
    rows = []
    for gamma, rep in CELLS:
        out = run(gamma, rep)
        t, h0, wall = rise(out)
        rows.append((gamma, rep, t, h0, wall))
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / "rise.csv", "w") as f:
        f.write("gamma,replicate,amplitude_m,frequency_hz,rise_time_s,rise_cycles,bed_height_m,wall_seconds\n")
        for gamma, rep, t, h0, wall in sorted(rows):
            rt = "" if t is None else f"{t:.4f}"
            cyc = "" if t is None else f"{t * FREQUENCY:.2f}"
            f.write(f"{gamma:g},{rep},{amplitude(gamma):.6e},{FREQUENCY:g},{rt},{cyc},{h0:.5f},{wall:.1f}\n")
    summary = []
    for gamma in sorted({g for g, _ in CELLS}):
        ts = [t for g, _, t, _, _ in rows if g == gamma and t is not None]
        never = sum(1 for g, _, t, _, _ in rows if g == gamma and t is None)
        mean, half = interval(ts) if ts else (float("nan"), float("nan"))
        summary.append((gamma, len(ts), never, mean, half))
    with open(OUT / "rise-summary.csv", "w") as f:
        f.write("gamma,risen,not_risen,mean_rise_time_s,ci95_half_width_s,mean_rise_cycles,ci95_half_width_cycles\n")
        for gamma, n, never, mean, half in summary:
            f.write(f"{gamma:g},{n},{never},{mean:.4f},{half:.4f},{mean * FREQUENCY:.2f},{half * FREQUENCY:.2f}\n")
    # the trend: the least-squares slope of ln(rise time) against ln Γ over every risen run
    pts = [(math.log(g), math.log(t)) for g, _, t, _, _ in rows if t is not None]
    if len(pts) > 2:
        mx = sum(x for x, _ in pts) / len(pts)
        my = sum(y for _, y in pts) / len(pts)
        sxx = sum((x - mx) ** 2 for x, _ in pts)
        slope = sum((x - mx) * (y - my) for x, y in pts) / sxx
        resid = sum((y - my - slope * (x - mx)) ** 2 for x, y in pts) / (len(pts) - 2)
        se = math.sqrt(resid / sxx)
        print(f"ln(rise time) ~ {slope:.3f} ± {se:.3f} (s.e.) × ln Γ over {len(pts)} runs")
    for gamma, n, never, mean, half in summary:
        print(f"Γ = {gamma:g}: rise time {mean:.3f} ± {half:.3f} s ({mean * FREQUENCY:.1f} cycles), {n} risen, {never} not")
    bench()
    plot(rows, summary)
    return check() if QUICK else 0


def check():
    """--quick: the rerun cells and the bench against the committed CSVs (see the docstring)."""
    bad = []
    ref = {(r["gamma"], r["replicate"]): r for r in csv.DictReader(open(PAPER / "rise.csv"))}
    for r in csv.DictReader(open(OUT / "rise.csv")):
        c = ref[(r["gamma"], r["replicate"])]
        for col in ("amplitude_m", "rise_time_s", "rise_cycles", "bed_height_m"):
            ok = r[col] == c[col]
            print(f"Γ = {r['gamma']}, seed {r['replicate']}: {col} {r[col]}, committed {c[col]}{'' if ok else '  MISMATCH'}")
            bad += [] if ok else [f"Γ = {r['gamma']} seed {r['replicate']} {col}"]
    new = {r["neighbor"]: r for r in csv.DictReader(open(OUT / "timings.csv"))}
    old = {r["neighbor"]: r for r in csv.DictReader(open(PAPER / "timings.csv"))}
    for n in old:
        if new[n]["state_hash"] != old[n]["state_hash"]:
            bad.append(f"bench {n} state_hash {new[n]['state_hash']}, committed {old[n]['state_hash']}")
        ratio = float(new[n]["min_seconds_per_step"]) / float(new["single-grid"]["min_seconds_per_step"])
        committed = float(old[n]["min_seconds_per_step"]) / float(old["single-grid"]["min_seconds_per_step"])
        ok = abs(ratio / committed - 1) <= DRIFT
        print(f"bench {n}/single-grid (min): {ratio:.3f}, committed {committed:.3f}{'' if ok else '  MISMATCH (beyond ±30%)'}")
        bad += [] if ok else [f"bench {n}/single-grid ratio"]
    for b in bad:
        print("MISMATCH " + b)
    return 1 if bad else 0


def bench():
    gamma, rep = BENCH_RUN
    out = RUNS / name(gamma, rep)
    js = RUNS / "bench.json"
    if not js.is_file():
        cmd = [POLYDEM, "bench", str(variant(gamma, rep)), "--neighbor", BENCH_NEIGHBORS, "--steps", str(BENCH_STEPS),
               "--repeat", str(BENCH_REPEAT), "--threads", "1", "--from", str(out / "checkpoint.bin"), "--json", str(js)]
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    b = json.load(open(js))
    with open(OUT / "timings.csv", "w") as f:
        f.write("neighbor,particles,steps,threads,repeats,min_seconds_per_step,median_seconds_per_step,"
                "interval_lo_seconds_per_step,interval_hi_seconds_per_step,interval_confidence,load_before,load_after,"
                "ns_per_particle_step_min,neighbor_seconds_per_step,rebuilds,state_hash\n")
        load = b["load_average_1min"]
        for s in b["strategies"]:
            w = s["wall_per_step"]
            f.write(f"{s['neighbor']},{s['particles']},{s['steps']},{s['threads']},{s['repeats']},"
                    f"{s['seconds_per_step']:.6e},{s['median_seconds_per_step']:.6e},"
                    f"{w['interval'][0]:.6e},{w['interval'][1]:.6e},{w['interval_confidence']:.4f},"
                    f"{load['before']},{load['after']},{s['ns_per_particle_step']:.1f},"
                    f"{s['stage_seconds']['neighbor']:.6e},{s['rebuilds']},{s['state_hash']}\n")
            print(f"{s['neighbor']}: min {s['seconds_per_step'] * 1e3:.4f} ms/step, "
                  f"median {s['median_seconds_per_step'] * 1e3:.4f} ms/step, state_hash {s['state_hash']}")


def plot(rows, summary):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(11, 4.2))
    for gamma, rep in CELLS:
        r = list(csv.DictReader(open(RUNS / name(gamma, rep) / "probe-rise.csv")))
        t = [float(x["time"]) - START for x in r]
        d = [(float(x["mean_large"]) - float(x["mean_small"])) * 1e3 for x in r]
        a.plot(t, d, color=plt.cm.viridis((gamma - 2) / 4.5), lw=0.8, label=f"Γ = {gamma:g}" if rep == 1 else None)
    h0 = sum(h for *_, h, _ in rows) / len(rows)
    a.axhline((h0 / 2 - R_INTRUDER) * 1e3, color="k", ls="--", lw=0.8, label="risen (top at the surface)")
    a.set_xlabel("time since the shaking started (s)")
    a.set_ylabel("intruder height − grains' mean height (mm)")
    a.set_xlim(-START, None)
    a.legend(fontsize=8)
    for gamma, rep, t, *_ in rows:
        if t is not None:
            b.plot(gamma, t * FREQUENCY, "o", color="0.6", ms=4)
    ok = [(g, m, h) for g, n, _, m, h in summary if n > 0]
    b.errorbar([g for g, _, _ in ok], [m * FREQUENCY for _, m, _ in ok], yerr=[h * FREQUENCY for *_, h in ok],
               fmt="s-", color="C3", capsize=4, label="mean, 95% t-interval")
    b.set_xlabel("Γ = A ω² / g")
    b.set_ylabel("rise time (cycles of the floor)")
    per = len(CELLS) // len({g for g, _ in CELLS})
    b.set_title(f"intruder R/r = 3, f = {FREQUENCY:g} Hz, {per} packing{'s' if per > 1 else ''} per Γ", fontsize=9)
    b.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(OUT / "rise.png", dpi=130)


if __name__ == "__main__":
    sys.exit(main())
