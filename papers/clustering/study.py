"""The clustering study (papers/clustering/README.md): a freely cooling bidisperse granular gas
through Haff's homogeneous cooling into the clustering instability, over replicate gases, and
the neighbor strategies' timings on a homogeneous and a clustered state.

Run from the repository root (run.sh does): `python3 papers/clustering/study.py`. Run folders go
under out/clustering/ (ignored; a finished run is not run again); the CSVs and PNGs come here.
"""

import csv
import json
import math
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

POLYDEM = "target/release/polydem"
SCENE = Path("experiments/clustering/clustering-50k.toml")
SCENE_FULL = Path("experiments/clustering/clustering.toml")
PAPER = Path("papers/clustering")
RUNS = Path("out/clustering")
REPLICATES = 3
FULL_SEEDS = (1, 2, 3)  # the 200k gas's replicates: seed 1 in out/clustering/full (its checkpoints feed the bench)
QUICK_STEPS = 10000  # --quick: replicate 1 of the 50k gas to this step, against the first rows of rep-1.csv
E = 0.7  # the scene's restitution
CELL = 0.017  # coarse grid for the local volume fraction: cells of about 17 small diameters (m)
LOCAL_CELL = 0.0085  # cells for the temperature about the local mean velocity (m): ~8 small diameters
EARLY = (0.25, 1.0)  # the early Haff window, in units of kinetic theory's tau
SHELLS = (1, 2, 3)  # the density spectrum S(k) at |k| L / 2π = sqrt of these (13 modes in all)
ONSET_RATIO = 2.0  # onset: a density fluctuation reaches this multiple of its homogeneous level
HAFF_END = 4.0  # Haff's fit window: t in [1, HAFF_END] times kinetic theory's tau
# the spring-constant check: a 5k gas (L = 31 small diameters), kn ×1, ×4, ×16 to t = 0.2 s, and
# the same box of small spheres only (8,888: monodisperse at phi 0.15) at dt_ratio 10 and 50
KN_PARTICLES = 5000
KN_VALUES = [(400.0, False, 10), (1600.0, False, 10), (6400.0, False, 10), (400.0, True, 10), (400.0, True, 50)]
KN_END = 0.2
BENCH_NEIGHBORS = "single-grid,multi-grid,dynamic"
BENCH_REPEAT = 5
BENCH_STEPS = 500  # per repeat (the 50k gas); the 200k scene: BENCH_STEPS_FULL
BENCH_STEPS_FULL = 200
BENCH_STEPS_LATE = 2000  # the clustered gas rebuilds its lists rarely: more steps per repeat
# Student-t 97.5% quantiles by degrees of freedom
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262}


def interval(xs):
    xs = np.asarray(xs, float)
    if len(xs) < 2:
        return float(xs.mean()), float("nan")
    return float(xs.mean()), T975[len(xs) - 1] * float(xs.std(ddof=1)) / math.sqrt(len(xs))


def read_vtu(path):
    """(time, positions, radii, species, velocities) of a polydem .vtu (raw appended data,
    UInt64 block headers): read directly, so that the study needs no VTK reader."""
    raw = path.read_bytes()
    head, _, _ = raw.partition(b"<AppendedData")
    start = raw.index(b"_", len(head)) + 1
    kinds = {"Float64": "<f8", "Int32": "<i4", "UInt32": "<u4", "UInt64": "<u8"}
    arrays = {}
    for a in ET.fromstring(head.decode() + "</VTKFile>").iter("DataArray"):
        if a.get("type") not in kinds:
            continue
        off = start + int(a.get("offset"))
        nbytes = int(np.frombuffer(raw, "<u8", 1, off)[0])
        data = np.frombuffer(raw, kinds[a.get("type")], nbytes // np.dtype(kinds[a.get("type")]).itemsize, off + 8)
        ncomp = int(a.get("NumberOfComponents", "1"))
        arrays[a.get("Name")] = data.reshape(-1, ncomp) if ncomp > 1 else data
    return float(arrays["TimeValue"][0]), arrays["position"], arrays["radius"], arrays["species"], arrays["velocity"]


def scene_box(scene):
    hi = re.search(r"^hi = \[([0-9.e-]+),", scene.read_text(), flags=re.M)
    return float(hi.group(1))


def run_replicates():
    out = RUNS / "reps"
    if all((out / f"rep-{r}" / "summary.json").is_file() for r in range(1, REPLICATES + 1)):
        return out
    cmd = [POLYDEM, "run", str(SCENE), "--replicates", str(REPLICATES), "--seed", "1", "--threads", "1",
           "--checkpoint-every", "1000000000", "--out", str(out), "--overwrite"]
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return out


def full_run(seed):
    """The folder of the 200k gas with this seed."""
    return RUNS / ("full" if seed == 1 else f"full-s{seed}")


def run_full():
    """The 200k gas, one run per seed of FULL_SEEDS, one after another (seed 1 checkpoints every
    10,000 steps: the bench's clustered 200k state)."""
    for seed in FULL_SEEDS:
        out = full_run(seed)
        if (out / "summary.json").is_file():
            continue
        every = "10000" if seed == 1 else "1000000000"
        cmd = [POLYDEM, "run", str(SCENE_FULL), "--seed", str(seed), "--threads", "1", "--checkpoint-every", every,
               "--out", str(out), "--overwrite"]
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)


def snapshots(rep):
    pvd = ET.parse(rep / "particles.pvd")
    return [rep / d.get("file") for d in pvd.iter("DataSet")]


def grid_of(box):
    """Cells per edge of the coarse grid: the nearest to CELL."""
    return max(2, round(box / CELL))


def modes(shell):
    """One wave vector (in units of 2π/L) of each ± pair with |n|² = shell."""
    r = range(-2, 3)
    ns = [(a, b, c) for a in r for b in r for c in r if a * a + b * b + c * c == shell]
    return [n for n in ns if n > tuple(-x for x in n)]


def measure(rep, box):
    """Per snapshot: time, each species' energy temperature m <v²>/3 (J) and the mixture's
    (number-weighted, = 2 KE / 3N), the coarse-grid variance of the local volume fraction, the
    solids-volume density spectrum S(k) = |sum v_j exp(i k.x_j)|² / sum v_j² at the lowest
    shells (1 for an uncorrelated gas), and the variance over cells of the large spheres'
    share of the solids volume."""
    grid = grid_of(box)
    local = max(2, round(box / LOCAL_CELL))
    waves = {sh: 2 * math.pi / box * np.array(modes(sh), float) for sh in SHELLS}
    rows = []
    for f in snapshots(rep):
        t, x, r, s, v = read_vtu(f)
        m = 2500.0 * 4.0 / 3.0 * math.pi * r**3
        vol = m / 2500.0
        p = (m[:, None] * v).sum(0) / m.sum()  # the mixture's mean velocity (~0: momentum is conserved)
        energy = 0.5 * m * ((v - p) ** 2).sum(1)
        cell = np.floor(np.mod(x, box) / box * grid).astype(int).clip(0, grid - 1)
        flat = (cell[:, 0] * grid + cell[:, 1]) * grid + cell[:, 2]
        vcell = box**3 / grid**3
        phi = np.bincount(flat, vol, grid**3) / vcell
        phi_l = np.bincount(flat, vol * (s == 1), grid**3) / vcell
        share = np.divide(phi_l, phi, out=np.zeros_like(phi), where=phi > 0)
        t_sp = [2.0 / 3.0 * energy[s == k].mean() for k in (0, 1)]
        row = dict(time=t, T_small=t_sp[0], T_large=t_sp[1], T=2.0 / 3.0 * energy.mean(), T_local=local_temperature(x, m, v, box, local),
                   phi_var=float(phi.var()), phi_max=float(phi.max()), phi_min=float(phi.min()),
                   large_share_var=float(share.var()))
        for sh, k in waves.items():
            row[f"S_shell{sh}"] = float(np.mean(np.abs(np.exp(1j * (x @ k.T)).T @ vol) ** 2) / (vol**2).sum())
        rows.append(row)
    return rows


def local_temperature(x, m, v, box, grid):
    """The mixture's temperature about the local mean velocity of grid³ cells: sum m (v - V_cell)² over
    3 (N - occupied cells). Subtracting each cell's mass-weighted mean removes one particle's
    worth of thermal energy per occupied cell (exactly, for equal species temperatures), hence the
    count; the flow a growing instability sets up is then left out of T."""
    cell = np.floor(np.mod(x, box) / box * grid).astype(int).clip(0, grid - 1)
    flat = (cell[:, 0] * grid + cell[:, 1]) * grid + cell[:, 2]
    mass = np.bincount(flat, m, grid**3)
    mom = np.stack([np.bincount(flat, m * v[:, k], grid**3) for k in range(3)], 1)
    mean = np.divide(mom, mass[:, None], out=np.zeros_like(mom), where=mass[:, None] > 0)
    occupied = int((np.bincount(flat, minlength=grid**3) > 0).sum())
    return float((m * ((v - mean[flat]) ** 2).sum(1)).sum() / (3 * (len(m) - occupied)))


def theory(rows, box, n_counts, radii):
    """Enskog kinetic theory for the bidisperse gas (Maxwellian species at their own
    temperatures, contact values of the pair correlation from Boublík–Mansoori–Carnahan–Starling):
    the species' cooling rates zeta_i(T_small, T_large), integrated from the measured t = 0
    temperatures. Returns the mixture's and the species' temperatures on the snapshots' times,
    the HCS temperature ratio T_large/T_small, the HCS tau at the initial mixture temperature,
    and phi."""
    rho = 2500.0
    m = rho * 4.0 / 3.0 * math.pi * np.asarray(radii) ** 3
    n = np.asarray(n_counts, float) / box**3
    sig = 2.0 * np.asarray(radii)
    phi = float((n * math.pi / 6.0 * sig**3).sum())
    xi2 = float(math.pi / 6.0 * (n * sig**2).sum())

    def chi(i, j):
        a = sig[i] * sig[j] / (sig[i] + sig[j])
        return 1 / (1 - phi) + 3 * a * xi2 / (1 - phi) ** 2 + 2 * a**2 * xi2**2 / (1 - phi) ** 3

    def zeta(T):
        z = np.zeros(2)
        for i in range(2):
            for j in range(2):
                sij = 0.5 * (sig[i] + sig[j])
                mu = m[j] / (m[i] + m[j])
                s2 = T[i] / m[i] + T[j] / m[j]
                c = (T[i] - T[j]) / ((m[i] + m[j]) * s2)  # <V.n | g.n> / g.n: the species' temperature difference
                z[i] += (4 * math.sqrt(math.pi) / (3 * T[i]) * n[j] * chi(i, j) * sij**2 * (2 * s2) ** 1.5
                         * m[i] * mu * (1 + E) * (c + mu * (1 - E) / 2))
        return z

    x = n / n.sum()
    t = np.array([r["time"] for r in rows])
    T0 = np.array([rows[0]["T_small"], rows[0]["T_large"]])
    temps = rk4(lambda T: -zeta(T) * T, T0, t)
    mix = (x[:, None] * temps).sum(0)
    # the HCS: the temperature ratio at which both species cool at one rate (bisection)
    lo, hi = 0.2, 5.0
    for _ in range(100):
        q = 0.5 * (lo + hi)
        z = zeta(np.array([1.0, q]))
        lo, hi = (lo, q) if z[1] > z[0] else (q, hi)
    Tm = rows[0]["T"]
    Ts = Tm / (x[0] + x[1] * q)
    zs = zeta(np.array([Ts, q * Ts]))
    tau_hcs = 2.0 / float((x * zs * np.array([Ts, q * Ts])).sum() / Tm)
    return mix, temps, q, tau_hcs, phi


def rk4(f, y0, t, sub=200):
    """y(t) of dy/dt = f(y) at the times t (t[0] = 0), by classical Runge–Kutta with `sub`
    steps between consecutive times (the cooling ODE is smooth: far below its error here)."""
    ys, y = [np.array(y0, float)], np.array(y0, float)
    for a, b in zip(t[:-1], t[1:]):
        h = (b - a) / sub
        for _ in range(sub):
            k1 = f(y)
            k2 = f(y + h / 2 * k1)
            k3 = f(y + h / 2 * k2)
            k4 = f(y + h * k3)
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        ys.append(y)
    return np.array(ys).T


def haff_fit(t, T):
    """Haff's law T = T0 / (1 + t/tau)² is T^(-1/2) linear in t: the least-squares line gives
    (T0, tau)."""
    slope, icpt = np.polyfit(t, T**-0.5, 1)
    return icpt**-2, icpt / slope


def exponent_fit(t, T, tau):
    """(a, tau) of the free fit T = T0 / (1 + t/tau)^a: least squares in ln T, linear in (ln T0,
    a) at each tau of a grid from 0.3 to 3 times the given one."""
    best = None
    for tt in tau * np.geomspace(0.3, 3.0, 600):
        x = np.log1p(t / tt)
        coef, res, *_ = np.linalg.lstsq(np.stack([np.ones_like(x), x], 1), np.log(T), rcond=None)
        if best is None or res[0] < best[0]:
            best = (res[0], -coef[1], tt)
    return best[1], best[2]


def onset_time(t, ratio):
    """First time the variance ratio reaches ONSET_RATIO, interpolated in log ratio between the
    snapshots around it; None if it never does."""
    k = np.nonzero(ratio >= ONSET_RATIO)[0]
    if len(k) == 0 or k[0] == 0:
        return None
    a, b = k[0] - 1, k[0]
    la, lb, lt = math.log(ratio[a]), math.log(ratio[b]), math.log(ONSET_RATIO)
    return float(t[a] + (t[b] - t[a]) * (lt - la) / (lb - la))


def decisions(rep):
    """Per decision step of a run's decisions.csv: its boxes on one size class and on two, the
    regrids, and the global decision (types; predicted build of one global binning and of per-box
    grids)."""
    by = {}
    for r in csv.DictReader(open(rep / "decisions.csv")):
        d = by.setdefault(int(r["step"]), dict(one=0, two=0, regrids=0, grids="", types=0, global_s=0.0, per_box_s=0.0))
        if r["scope"] == "box":
            d["one" if r["types"] == "1" else "two"] += 1
            d["regrids"] += r["regrid"] == "true"
        else:
            d.update(grids=r["scope"], types=int(r["types"] or 0), global_s=float(r["predicted_before_s"]),
                     per_box_s=float(r["predicted_after_s"]))
    return by


def one_run(name, rows, box, counts):
    """Haff's fit and the onset of clustering of one run: its summary row and its curves."""
    t = np.array([r["time"] for r in rows])
    T = np.array([r["T"] for r in rows])
    var = np.array([r["phi_var"] for r in rows])
    mix, temps, q, tau_hcs, phi = theory(rows, box, counts, [0.5e-3, 1.0e-3])
    # the homogeneous level of the coarse-grid variance: its median over [tau, 3 tau], once the
    # random-sequential-addition structure has relaxed (the variance rises ~40% in the first tau)
    homogeneous = (t >= tau_hcs) & (t <= 3 * tau_hcs)
    ratio = var / float(np.median(var[homogeneous]))
    # the spectrum's onset on the shells |n|² = 2, 3 (10 modes): the axis modes |n|² = 1 start at
    # S ≈ 6 (the random placement keeps centres a radius inside the box's faces: a depleted layer
    # at each face) and fall for the first ~4 tau
    spec = np.array([(6 * r["S_shell2"] + 4 * r["S_shell3"]) / 10 for r in rows])
    spec_ratio = spec / float(np.median(spec[homogeneous]))
    t_on = onset_time(t, ratio)
    t_spec = onset_time(t, spec_ratio)
    # Haff's window: [tau, HAFF_END tau] (kinetic theory's tau): the species' temperature ratio
    # near its HCS value, well before the onset
    win = (t >= tau_hcs) & (t <= HAFF_END * tau_hcs)
    _, tau_fit = haff_fit(t[win], T[win])
    slope = np.polyfit(t[win], T[win] ** -0.5, 1)[0]
    slope_ode = np.polyfit(t[win], mix[win] ** -0.5, 1)[0]
    tau_meas = 1 / (slope * math.sqrt(T[0]))  # the HCS tau at the initial mixture temperature
    tau_ode = 1 / (slope_ode * math.sqrt(T[0]))
    a, tau_a = exponent_fit(t[win], T[win], tau_fit)
    # the same cooling rate with T about the local mean velocity, and over the early window
    T_local = np.array([r["T_local"] for r in rows])
    rate_local = np.polyfit(t[win], T_local[win] ** -0.5, 1)[0] / slope_ode
    early = (t >= EARLY[0] * tau_hcs) & (t <= EARLY[1] * tau_hcs)
    rate_early = np.polyfit(t[early], T[early] ** -0.5, 1)[0] / np.polyfit(t[early], mix[early] ** -0.5, 1)[0]
    last = np.nonzero(win)[0][-1]
    nan = float("nan")
    row = dict(run=name, particles=sum(counts), phi=phi, tau_hcs_theory_s=tau_hcs, tau_theory_window_s=tau_ode,
               tau_measured_s=tau_meas, rel_error_vs_theory=tau_meas / tau_ode - 1,
               rel_error_local_T=1 / rate_local - 1, rel_error_early_window=1 / rate_early - 1,
               haff_exponent=a, haff_exponent_tau_s=tau_a, window_start_s=t[win][0], window_end_s=t[last],
               hcs_temperature_ratio=q, theory_ratio_window_end=temps[1][last] / temps[0][last],
               measured_ratio_window_end=rows[last]["T_large"] / rows[last]["T_small"],
               grid=grid_of(box), onset_s=nan if t_on is None else t_on,
               onset_over_tau=nan if t_on is None else t_on / tau_meas,
               spectrum_onset_s=nan if t_spec is None else t_spec,
               spectrum_onset_over_tau=nan if t_spec is None else t_spec / tau_meas,
               variance_ratio_end=ratio[-1], end_s=t[-1])
    curves = dict(t=t, T=T, mix=mix, temps=temps, ratio=ratio, spec_ratio=spec_ratio, rows=rows, tau=tau_meas, win=win)
    return row, curves


def analyse(results, box, counts, reps):
    """Haff's law, the onset of clustering and the controller's decisions over the replicates
    (and the 200k runs that are there): haff-onset.csv, replicate-means.csv,
    decisions-over-time.csv, the figures."""
    summary = []
    for k, rows in enumerate(results, 1):
        row, results[k - 1] = one_run(f"rep-{k}", rows, box, counts)
        summary.append(row)
    fbox = scene_box(SCENE_FULL)
    fcounts = [int(c) for c in re.findall(r"^count = (\d+)$", SCENE_FULL.read_text(), flags=re.M)][::-1]
    for seed in FULL_SEEDS:
        full = full_run(seed)
        if not (full / "summary.json").is_file():
            continue
        frows = measure(full, fbox)
        write_rows(PAPER / f"{full.name}.csv", frows)
        row, fcurves = one_run(f"200k-s{seed}", frows, fbox, fcounts)
        summary.append(row)
        results.append(fcurves)
    write_table(PAPER / "haff-onset.csv", summary)
    for d in summary:
        print(f"{d['run']}: tau measured {d['tau_measured_s']:.5f} s, HCS theory {d['tau_hcs_theory_s']:.5f} s, "
              f"kinetic theory over the window {d['tau_theory_window_s']:.5f} s "
              f"({100 * d['rel_error_vs_theory']:+.2f}%), exponent {d['haff_exponent']:.3f}, window "
              f"[{d['window_start_s']:.3f}, {d['window_end_s']:.3f}] s, T_l/T_s {d['measured_ratio_window_end']:.3f} "
              f"(theory {d['theory_ratio_window_end']:.3f}, HCS {d['hcs_temperature_ratio']:.3f}); onset "
              f"{d['onset_s']:.4f} s = {d['onset_over_tau']:.2f} tau (spectrum: {d['spectrum_onset_over_tau']:.2f} tau)")
    means = []  # per gas size: each quantity's mean and 95% t-interval over its replicates
    for group, prefix in (("50k", "rep-"), ("200k", "200k-")):
        reps_rows = [d for d in summary if d["run"].startswith(prefix)]
        keys = ("tau_measured_s", "rel_error_vs_theory", "rel_error_local_T", "rel_error_early_window", "onset_s",
                "onset_over_tau", "spectrum_onset_s", "spectrum_onset_over_tau")
        for key in keys:
            vals = [d[key] for d in reps_rows if not math.isnan(d[key])]
            if vals:
                m, h = interval(vals)
                means.append(dict(gas=group, quantity=key, runs=len(vals), of=len(reps_rows), mean=m, ci95=h))
                print(f"{group} {key}: {m:.5g} ± {h:.3g} over {len(vals)} of {len(reps_rows)} runs (mean, 95% t-interval)")
    write_table(PAPER / "replicate-means.csv", means)
    dec = decisions_over_time(reps)
    plot(results, summary, dec)


def decisions_over_time(reps):
    """Every run's decisions, grouped by decision step: decisions-over-time.csv."""
    runs = [(f"rep-{k}", reps / f"rep-{k}") for k in range(1, REPLICATES + 1)]
    runs += [(f"200k-s{seed}", full_run(seed)) for seed in FULL_SEEDS]
    out = []
    for name, run in runs:
        if not (run / "decisions.csv").is_file():
            continue
        dt = float(json.load(open(run / "summary.json"))["dt"])
        for step, d in sorted(decisions(run).items()):
            out.append(dict(run=name, step=step, time=step * dt, boxes=d["one"] + d["two"], one_type=d["one"],
                            two_types=d["two"], regrids=d["regrids"], decision=d["grids"], global_types=d["types"],
                            global_s=d["global_s"], per_box_s=d["per_box_s"]))
    if out:
        write_table(PAPER / "decisions-over-time.csv", out)
    return out


def plot(results, summary, dec):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(2, 2, figsize=(11, 8.4))
    a, b, c, d = ax.ravel()
    for k, (r, s) in enumerate(zip(results, summary)):
        col, name, tau = f"C{k}", s["run"], r["tau"]
        a.loglog(1 + r["t"] / tau, r["T"] / r["T"][0], "o", ms=2.5, color=col, label=name)
        b.semilogy(r["t"] / tau, r["ratio"], "-", color=col, lw=1.2, label=f"{name}: var(φ) on {s['grid']}³ cells")
        b.semilogy(r["t"] / tau, r["spec_ratio"], ":", color=col, lw=1.2, label=f"{name}: S(k), |k|L/2π = √2, √3")
        if not math.isnan(s["onset_over_tau"]):
            b.axvline(s["onset_over_tau"], color=col, ls="--", lw=0.6)
        ts = np.array([x["T_small"] for x in r["rows"]])
        tl = np.array([x["T_large"] for x in r["rows"]])
        c.plot(r["t"] / tau, tl / ts, "-", color=col, lw=1, label=name)
        sh = np.array([x["large_share_var"] for x in r["rows"]])
        d.plot(r["t"] / tau, sh / sh[0], "-", color=col, lw=1, label=name)
    r = results[0]
    x = 1 + r["t"] / r["tau"]
    a.loglog(x, x**-2.0, "k--", lw=1, label="Haff: (1 + t/τ)⁻²")
    a.loglog(x, r["mix"] / r["mix"][0], "k:", lw=1.4, label="kinetic theory (rep-1's start)")
    w = r["win"]
    a.axvspan(x[w][0], x[w][-1], color="0.9", zorder=0, label="fit window (rep-1)")
    a.set_xlabel("1 + t/τ  (τ: each run's measured Haff time)")
    a.set_ylabel("T / T(0)  (mixture: 2 KE / 3N)")
    a.legend(fontsize=7)
    b.axhline(ONSET_RATIO, color="k", ls="--", lw=0.8, label=f"onset threshold ({ONSET_RATIO:g}×)")
    b.set_xlabel("t / τ")
    b.set_ylabel("density fluctuation / its homogeneous level")
    b.legend(fontsize=6, ncol=2)
    c.plot(r["t"] / r["tau"], r["temps"][1] / r["temps"][0], "k:", lw=1.4, label="kinetic theory (rep-1)")
    c.set_xlabel("t / τ")
    c.set_ylabel("T_large / T_small (energy per particle)")
    c.legend(fontsize=7)
    d.set_xlabel("t / τ")
    d.set_ylabel("var over cells of the large spheres' volume share\n/ its t = 0 value")
    d.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(PAPER / "cooling.png", dpi=110)
    plt.close(fig)
    if not dec:
        return
    fig, (e, g) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True)
    for k, name in enumerate([s["run"] for s in summary]):
        xs = [x for x in dec if x["run"] == name]
        tau = summary[k]["tau_measured_s"]
        tt = [x["time"] / tau for x in xs]
        e.step(tt, [x["two_types"] / x["boxes"] for x in xs], where="post", color=f"C{k}",
               label=f"{name} ({xs[0]['boxes']} boxes)")
        g.plot(tt, [1e3 * x["global_s"] for x in xs], "-", color=f"C{k}", lw=1, label=f"{name}: one global binning")
        g.plot(tt, [1e3 * x["per_box_s"] for x in xs], "--", color=f"C{k}", lw=1, label=f"{name}: per-box grids")
    e.set_ylabel("share of boxes on two size classes\n(the rest on one)")
    e.set_ylim(-0.05, 1.05)
    e.legend(fontsize=7)
    g.set_xlabel("t / τ")
    g.set_ylabel("predicted list build (ms)")
    g.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(PAPER / "decisions.png", dpi=110)
    plt.close(fig)


def write_table(path, rows, fmt=".6g"):
    """Dicts as CSV rows, floats formatted with `fmt`, anything else as it is."""
    with open(path, "w") as f:
        w = csv.DictWriter(f, list(rows[0]))
        w.writeheader()
        w.writerows({c: (format(v, fmt) if isinstance(v, float) else v) for c, v in d.items()} for d in rows)


def write_rows(path, rows):
    """A run's measured rows (every value a float) at 7 significant digits."""
    write_table(path, rows, ".6e")


def kn_variant(kn, mono=False, ratio=10):
    """The 50k scene shrunk to KN_PARTICLES (the same phi and composition, a box too small to
    cluster) at the spring constant kn, to KN_END: the soft-sphere model's share of the
    difference between the measured cooling and kinetic theory. `mono`: the large spheres made
    small ones (at phi 0.15 too: a monodisperse gas, Haff's own case); `ratio`: run.dt_ratio.
    Written under RUNS/kn."""
    text = SCENE.read_text()
    if mono:
        text = text.replace("radius = 1.0e-3", "radius = 0.5e-3").replace("temperature = 0.00125", "temperature = 0.01")
        text = text.replace("count = 5556", "count = 44444")
    scale = (KN_PARTICLES / 50000) ** (1 / 3)
    box = scene_box(SCENE) * scale
    text = text.replace(f"{scene_box(SCENE):.8f}", f"{box:.8f}")
    text = re.sub(r"^count = (\d+)$", lambda m: f"count = {round(int(m.group(1)) * KN_PARTICLES / 50000)}", text,
                  flags=re.M)
    text, n = re.subn(r"^kn = [0-9.e]+$", f"kn = {kn:.1f}", text, flags=re.M)
    text = re.sub(r"^steps = \d+$", f"end_time = {KN_END}", text, flags=re.M)
    text = re.sub(r"^interval = \d+$", f"interval = {round(100 * ratio * math.sqrt(kn / 400))}", text, flags=re.M)
    text, n_r = re.subn(r"^dt_ratio = 10$", f"dt_ratio = {ratio}", text, flags=re.M)
    assert n_r == 1, "the scene's dt_ratio moved"
    tag = f"kn{kn:g}" + ("-mono" if mono else "") + (f"-dt{ratio}" if ratio != 10 else "")
    text = text.replace('name = "clustering-50k"', f'name = "clustering-{tag}"')
    assert n == 1 and f"{box:.8f}" in text, "the scene's kn or box moved"
    path = RUNS / "kn" / f"{tag}.toml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path, box


def kn_study():
    """Haff's tau of the small gas at each spring constant against kinetic theory: kn.csv."""
    out = []
    for kn, mono, ratio in KN_VALUES:
        scene, box = kn_variant(kn, mono, ratio)
        run = RUNS / "kn" / scene.stem
        if not (run / "summary.json").is_file():
            cmd = [POLYDEM, "run", str(scene), "--threads", "1", "--out", str(run), "--overwrite"]
            print(" ".join(cmd), flush=True)
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        rows = measure(run, box)
        counts = [int(c) for c in re.findall(r"^count = (\d+)$", scene.read_text(), flags=re.M)][::-1]
        mix, temps, q, tau_hcs, _ = theory(rows, box, counts, [0.5e-3, 0.5e-3 if mono else 1.0e-3])
        t = np.array([r["time"] for r in rows])
        T = np.array([r["T"] for r in rows])
        win = t >= tau_hcs
        tau = 1 / (np.polyfit(t[win], T[win] ** -0.5, 1)[0] * math.sqrt(T[0]))
        tau_ode = 1 / (np.polyfit(t[win], mix[win] ** -0.5, 1)[0] * math.sqrt(T[0]))
        T_local = np.array([r["T_local"] for r in rows])
        tau_local = 1 / (np.polyfit(t[win], T_local[win] ** -0.5, 1)[0] * math.sqrt(T[0]))
        last = rows[-1]
        out.append(dict(kn=kn, dt_ratio=ratio, gas="monodisperse" if mono else "bidisperse", particles=sum(counts), tau_measured_s=tau, tau_ode_s=tau_ode, rel_error=tau / tau_ode - 1,
                        rel_error_local_T=tau_local / tau_ode - 1,
                        T_small_over_theory=last["T_small"] / temps[0][-1],
                        T_large_over_theory=last["T_large"] / temps[1][-1],
                        ratio_measured=last["T_large"] / last["T_small"], ratio_theory=temps[1][-1] / temps[0][-1]))
        print(f"kn {kn:g}{' monodisperse' if mono else ''}, dt_ratio {ratio}: tau {tau:.5f} s against kinetic theory {tau_ode:.5f} s ({100 * (tau / tau_ode - 1):+.2f}%), "
              f"T_large/T_small at {t[-1]:.3f} s {out[-1]['ratio_measured']:.3f} (theory {out[-1]['ratio_theory']:.3f})")
    write_table(PAPER / "kn.csv", out)
    return out


def bench_cells(reps):
    """(name, scene, checkpoint or None, steps per repeat): the homogeneous initial states and
    the clustered final state of replicate 1."""
    cells = [("50k-initial", SCENE, None, BENCH_STEPS),
             ("50k-clustered", SCENE, reps / "rep-1" / "checkpoint.bin", BENCH_STEPS_LATE),
             ("200k-initial", SCENE_FULL, None, BENCH_STEPS_FULL)]
    full = RUNS / "full" / "checkpoint.bin"
    if full.is_file():
        cells.append(("200k-final", SCENE_FULL, full, BENCH_STEPS_FULL))
    return cells


def bench(reps):
    """`polydem bench` of every strategy on each cell, BENCH_REPEAT calls of one repeat each (its
    JSON keeps no per-repeat times): the strategies interleaved within each call."""
    rows = []
    for name, scene, ckpt, steps in bench_cells(reps):
        for k in range(1, BENCH_REPEAT + 1):
            js = RUNS / "bench" / f"{name}-{k}.json"
            if not js.is_file():
                js.parent.mkdir(parents=True, exist_ok=True)
                cmd = [POLYDEM, "bench", str(scene), "--neighbor", BENCH_NEIGHBORS, "--steps", str(steps),
                       "--repeat", "1", "--threads", "1", "--json", str(js)] + (["--from", str(ckpt)] if ckpt else [])
                print(" ".join(cmd), flush=True)
                subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            for st in json.load(open(js))["strategies"]:
                rows.append(dict(cell=name, repeat=k, neighbor=st["neighbor"], particles=st["particles"], steps=steps,
                                 seconds_per_step=st["seconds_per_step"], cpu_seconds_per_step=st["cpu_seconds_per_step"],
                                 neighbor_seconds_per_step=st["stage_seconds"]["neighbor"], rebuilds=st["rebuilds"],
                                 build_cpu_seconds=st["build_cpu_seconds"], state_hash=st["state_hash"]))
    write_table(PAPER / "timings.csv", rows, "")
    summary = []
    for name, *_ in bench_cells(reps):
        for nb in BENCH_NEIGHBORS.split(","):
            r = [x for x in rows if x["cell"] == name and x["neighbor"] == nb]
            wall = np.array([x["seconds_per_step"] for x in r])
            cpu = np.array([x["cpu_seconds_per_step"] for x in r])
            mc, hc = interval(cpu)
            summary.append(dict(cell=name, neighbor=nb, particles=r[0]["particles"], repeats=len(r),
                                wall_median_ms=1e3 * np.median(wall), wall_min_ms=1e3 * wall.min(),
                                cpu_median_ms=1e3 * np.median(cpu), cpu_min_ms=1e3 * cpu.min(), cpu_mean_ms=1e3 * mc,
                                cpu_ci95_ms=1e3 * hc, build_cpu_ms=1e3 * np.median([x["build_cpu_seconds"] for x in r]),
                                hashes=len({x["state_hash"] for x in r})))
    write_table(PAPER / "timings-summary.csv", summary, ".4f")
    for d in summary:
        print(f"{d['cell']:14s} {d['neighbor']:12s} wall median {d['wall_median_ms']:.3f} min {d['wall_min_ms']:.3f} ms; "
              f"cpu median {d['cpu_median_ms']:.3f} min {d['cpu_min_ms']:.3f} mean {d['cpu_mean_ms']:.3f} ± "
              f"{d['cpu_ci95_ms']:.3f} ms/step; one build {d['build_cpu_ms']:.2f} ms cpu")
    for name, *_ in bench_cells(reps):
        cell = {d["neighbor"]: d for d in summary if d["cell"] == name}
        for key in ("cpu_median_ms", "cpu_min_ms", "wall_median_ms"):
            best = min(cell["single-grid"][key], cell["multi-grid"][key])
            print(f"{name} {key}: dynamic / best static {cell['dynamic'][key] / best:.3f}, "
                  f"multi-grid / dynamic {cell['multi-grid'][key] / cell['dynamic'][key]:.3f}")
    return summary


def quick():
    """Replicate 1 of the 50k gas to QUICK_STEPS, into out/clustering/quick: every measured row to
    that step must equal rep-1.csv's as written (the run is deterministic, whatever the thread
    count); exit 1 naming the first row that differs."""
    out = RUNS / "quick" / "rep-1"
    cmd = [POLYDEM, "run", str(SCENE), "--seed", "1", "--steps", str(QUICK_STEPS), "--checkpoint-every", "0",
           "--out", str(out), "--overwrite"]
    print(" ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    rows = measure(out, scene_box(SCENE))
    write_rows(out / "rep-1.csv", rows)
    mine = (out / "rep-1.csv").read_text().splitlines()
    committed = (PAPER / "rep-1.csv").read_text().splitlines()
    for k, (x, y) in enumerate(zip(mine, committed)):
        if x != y:
            print(f"quick: rep-1.csv row {k} differs from the committed one:\n  ran       {x}\n  committed {y}")
            return 1
    print(f"quick: the {len(mine) - 1} rows to step {QUICK_STEPS} (t = {rows[-1]['time']:.4f} s) equal rep-1.csv's")
    return 0


def main():
    if sys.argv[1:] == ["--quick"]:
        return quick()
    reps = run_replicates()
    run_full()
    box = scene_box(SCENE)
    counts = [int(c) for c in re.findall(r"^count = (\d+)$", SCENE.read_text(), flags=re.M)][::-1]  # small, large
    results = []
    for k in range(1, REPLICATES + 1):
        rep = reps / f"rep-{k}"
        rows = measure(rep, box)
        write_rows(PAPER / f"rep-{k}.csv", rows)
        results.append(rows)
    analyse(results, box, counts, reps)
    kn_study()
    bench(reps)


if __name__ == "__main__":
    sys.exit(main())
