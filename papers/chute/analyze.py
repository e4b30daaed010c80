#!/usr/bin/env python3
"""Analysis of the chute runs (experiments/chute): bin mass fractions of the tridisperse chute with
95% t-intervals over replicates, mean-height ratios and velocity profiles of the infinite chute, and
bench scenes made from snapshots. numpy, scipy, matplotlib.

    python3 papers/chute/analyze.py bins RUN_DIR... --out papers/chute            # chute-<theta>-s<seed> dirs
    python3 papers/chute/analyze.py infinite RUN_DIR... --out papers/chute        # VTK series of infinite runs
    python3 papers/chute/analyze.py snapshot RUN_DIR/vtk/X.vtu SCENE.toml OUT_DIR # a bench scene at that state
    python3 papers/chute/analyze.py bench BENCH.json...                           # bench.csv: speedups, hashes

A run directory is named out-<theta>-s<seed> (the names run.sh gives) and holds the run's summary.json,
probe-bins.csv (chute) or vtk/ (infinite): .vtu files (read with meshio) or, from runs with
output.particle_format = "legacy" and the runs of this paper, legacy .vtk files.
"""
import argparse
import csv
import glob
import importlib.util
import json
import os
import re
import statistics
import tomllib

import numpy as np
from scipy import stats

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
GRAINS = ('small', 'medium', 'large')
FLOOR_TOP = 5e-3  # the infinite chute's floor of wall particles (centres at 2.5 mm, radius 2.5 mm)


def warm_module():
    spec = importlib.util.spec_from_file_location('warm', os.path.join(ROOT, 'experiments', 'warm.py'))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m


def run_key(path):
    """(theta, seed) from a run directory named out-<theta>-s<seed>."""
    m = re.search(r'out-(\d+)-s(\d+)$', os.path.normpath(path))
    return int(m.group(1)), int(m.group(2))


def read_snapshot(path):
    """The particles of a polydem particle file (stable-id order): a .vtu, or a legacy .vtk."""
    if not path.endswith('.vtu'):
        return read_vtk(path)
    import meshio
    m = meshio.read(path)
    return {'step': int(m.field_data['step'][0]), 'time': float(m.field_data['TimeValue'][0]), 'pos': m.points,
            **m.point_data}


def read_vtk(path):
    """The particles of a polydem legacy VTK file (binary polydata, stable-id order)."""
    data = open(path, 'rb').read()
    out, pos = {}, 0

    def line():
        nonlocal pos
        end = data.index(b'\n', pos)
        text = data[pos:end].decode()
        pos = end + 1
        return text

    def array(dtype, count):
        nonlocal pos
        a = np.frombuffer(data, dtype=dtype, count=count, offset=pos)
        pos += a.nbytes
        return a

    line()
    m = re.match(r'polydem step (\d+) time (\S+)', line())
    out['step'], out['time'] = int(m.group(1)), float(m.group(2))
    while pos < len(data):
        words = line().split()
        if not words:
            continue
        if words[0] == 'POINTS':
            n = int(words[1])
            out['pos'] = array('>f8', 3 * n).reshape(n, 3)
        elif words[0] == 'VERTICES':
            array('>i4', int(words[2]))
        elif words[0] == 'SCALARS':
            name, kind = words[1], words[2]
            line()  # LOOKUP_TABLE
            out[name] = array('>f8' if kind == 'double' else '>i4', n)
        elif words[0] == 'VECTORS':
            out[words[1]] = array('>f8', 3 * n).reshape(n, 3)
    return out


def species_names(scene):
    with open(scene, 'rb') as f:
        return [s['name'] for s in tomllib.load(f)['species']]


def t_interval(x):
    """Mean and half-width of the 95% t-interval of the samples x (nan for one sample)."""
    x = np.asarray(x, float)
    if len(x) < 2:
        return x.mean(), float('nan')
    return x.mean(), stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))


def bins(a):
    """Bin mass fractions per angle at the latest time every replicate reached (or --time)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    runs = {}
    for d in a.runs:
        with open(os.path.join(d, 'probe-bins.csv')) as f:
            rows = list(csv.DictReader(f))
        runs[run_key(d)] = rows
    rows_out = []
    angles = sorted({k[0] for k in runs})
    fig, axes = plt.subplots(len(angles), 3, figsize=(12, 3.2 * len(angles)), squeeze=False)
    for r, theta in enumerate(angles):
        reps = {k[1]: v for k, v in runs.items() if k[0] == theta}
        steps = [sorted({int(x['step']) for x in v}) for v in reps.values()]
        step = a.step or min(s[-1] for s in steps)
        picked = {seed: [x for x in v if int(x['step']) == step] for seed, v in reps.items()}
        picked = {seed: v for seed, v in picked.items() if v}
        nbins = len(next(iter(picked.values())))
        total = {seed: sum(float(x['total_mass']) for x in v) for seed, v in picked.items()}
        for c, sp in enumerate(GRAINS):
            means, halves, centres = [], [], []
            for b in range(nbins):
                fr = [float(v[b][f'fraction_{sp}']) for v in picked.values() if float(v[b]['total_mass']) > 0]
                lo, hi = float(next(iter(picked.values()))[b]['lo']), float(next(iter(picked.values()))[b]['hi'])
                mean, half = t_interval(fr) if fr else (float('nan'), float('nan'))
                means.append(mean)
                halves.append(half)
                centres.append(0.5 * (lo + hi))
                mass = [float(v[b][f'mass_{sp}']) for v in picked.values()]
                rows_out.append({'theta': theta, 'step': step, 'time': float(picked[next(iter(picked))][b]['time']),
                                 'bin': b, 'x_lo': lo, 'x_hi': hi, 'species': sp, 'replicates': len(fr),
                                 'fraction_mean': mean, 'fraction_ci95': half,
                                 'mass_mean': float(np.mean(mass))})
            ax = axes[r][c]
            ax.errorbar(centres, means, yerr=halves, fmt='o-', color='tab:red', capsize=3, ms=4)
            ax.set_title(f'theta = {theta} deg, {sp}')
            ax.set_xlabel('bin centre x (m)')
            ax.set_ylabel('mass fraction')
            ax.set_ylim(0, 1)
        print(f'theta {theta}: step {step}, {len(picked)} replicates, collected mass per replicate (kg): '
              f'{ {s: round(m, 4) for s, m in total.items()} }')
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, f'{a.name}.png'), dpi=120)
    with open(os.path.join(a.out, f'{a.name}.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows_out[0]))
        w.writeheader()
        w.writerows(rows_out)


def bagnold_shape(z, h):
    """Bagnold's profile shape 1 - (1 - z/h)^1.5 over a layer of depth h."""
    return 1.0 - np.clip(1.0 - z / h, 0.0, None) ** 1.5


def bagnold_fit(z, u, h):
    """Least squares u = u_slip + A (1 - (1 - z/h)^1.5) at the layer depth h: (u_slip, A, R^2)."""
    X = np.column_stack([np.ones_like(z), bagnold_shape(z, h)])
    coef, *_ = np.linalg.lstsq(X, u, rcond=None)
    res = u - X @ coef
    r2 = 1.0 - (res @ res) / max(((u - u.mean()) ** 2).sum(), 1e-300)
    return coef[0], coef[1], r2


def run_scene(d):
    """The scene file of the run directory out-<theta>-s<seed> (written beside it by gen.py)."""
    theta, seed = run_key(d)
    return os.path.join(os.path.dirname(os.path.normpath(d)), f'inf-{theta}-s{seed}.toml')


def infinite(a):
    """Per run: mean heights per species (above the floor) over time, their ratios averaged over the
    last --window seconds, the mean streamwise speed and its growth over the last --steady-window
    seconds, the velocity profile at the end with Bagnold and linear fits. Per angle: the mean and
    95% t-interval of each run's figures over the packings (replicates)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    rows, series, profiles = [], [], []
    for d in sorted(a.runs, key=run_key):
        theta, seed = run_key(d)
        names = species_names(run_scene(d))
        files = glob.glob(os.path.join(d, 'vtk', '*.vtk')) + glob.glob(os.path.join(d, 'vtk', '*.vtu'))
        snaps = sorted((read_snapshot(p) for p in files), key=lambda s: s['step'])
        ratios = []
        for s in snaps:
            free = np.array([names[k] in GRAINS for k in s['species']])
            h = {sp: s['pos'][np.array([names[k] == sp for k in s['species']]), 2].mean() - FLOOR_TOP for sp in GRAINS}
            ux = s['velocity'][free, 0].mean()
            series.append({'theta': theta, 'seed': seed, 'time': s['time'], 'y1': h['small'], 'y2': h['medium'],
                           'y3': h['large'], 'ux_mean': ux})
            ratios.append((s['time'], h['large'] / h['medium'], h['medium'] / h['small'], ux))
        ratios = np.array(ratios)
        end = ratios[:, 0][-1]
        late = ratios[ratios[:, 0] >= end - a.window - 1e-9]
        steady = ratios[ratios[:, 0] >= end - a.steady_window - 1e-9]
        # the same window ending at the time every run reached: angles compared at equal times
        at = ratios[(ratios[:, 0] >= a.common_time - a.window - 1e-9) & (ratios[:, 0] <= a.common_time + 1e-9)]
        # steadiness: the mean speed's growth over the steady window (m/s per s)
        slope = np.polyfit(steady[:, 0], steady[:, 3], 1)[0] if len(steady) > 1 else float('nan')
        last = snaps[-1]
        free = np.array([names[k] in GRAINS for k in last['species']])
        z = last['pos'][free, 2] - FLOOR_TOP
        u = last['velocity'][free, 0]
        edges = np.arange(0.0, z.max() + 0.007, 0.007)
        idx = np.digitize(z, edges) - 1
        prof = [(0.5 * (edges[k] + edges[k + 1]), u[idx == k].mean(), int((idx == k).sum()))
                for k in range(len(edges) - 1) if (idx == k).sum() >= 10]
        pz, pu = np.array([p[0] for p in prof]), np.array([p[1] for p in prof])
        # the layer's depth: where the grains end (their 99th height percentile)
        depth = float(np.percentile(z, 99))
        slip, amp, r2 = bagnold_fit(pz, pu, depth)
        lin = np.polyfit(pz, pu, 1)
        r2_lin = 1.0 - ((pu - np.polyval(lin, pz)) ** 2).sum() / max(((pu - pu.mean()) ** 2).sum(), 1e-300)
        for (zc, uc, n) in prof:
            profiles.append({'theta': theta, 'seed': seed, 'time': last['time'], 'z': zc, 'ux': uc, 'count': n,
                             'bagnold_fit': float(slip + amp * bagnold_shape(zc, depth))})
        rows.append({'theta': theta, 'seed': seed, 'time': end, 'window_s': a.window, 'snapshots': len(late),
                     'y3_over_y2': late[:, 1].mean(), 'y2_over_y1': late[:, 2].mean(),
                     'common_time': a.common_time, 'y3_over_y2_at_common': at[:, 1].mean(),
                     'y2_over_y1_at_common': at[:, 2].mean(),
                     'ux_mean': ratios[-1, 3], 'ux_growth_per_s': slope, 'steady_window_s': a.steady_window,
                     'depth': depth, 'bagnold_slip': slip, 'bagnold_amplitude': amp, 'bagnold_r2': r2,
                     'linear_r2': r2_lin})
        r = rows[-1]
        print(f"theta {theta} seed {seed}: t = {end:.3f} s, y3/y2 = {r['y3_over_y2']:.4f}, y2/y1 = "
              f"{r['y2_over_y1']:.4f}, <ux> = {r['ux_mean']:.4f} m/s growing {slope:.4f} m/s per s; depth "
              f"{depth:.4f} m, Bagnold R2 {r2:.4f} (linear profile: R2 {r2_lin:.4f})")
    # replicates: one figure per run, mean and t-interval over the runs of an angle
    reps = []
    for theta in sorted({r['theta'] for r in rows}):
        rs = [r for r in rows if r['theta'] == theta]
        rep = {'theta': theta, 'runs': len(rs), 'seeds': ' '.join(str(r['seed']) for r in rs),
               'time': min(r['time'] for r in rs)}
        for key in ('y3_over_y2', 'y2_over_y1', 'y3_over_y2_at_common', 'y2_over_y1_at_common', 'ux_mean',
                    'ux_growth_per_s', 'bagnold_r2', 'linear_r2'):
            m, c = t_interval([r[key] for r in rs])
            rep[key], rep[key + '_ci95'] = m, c
        reps.append(rep)
        print(f"theta {theta} ({len(rs)} runs, t = {rep['time']:.2f} s): y3/y2 = {rep['y3_over_y2']:.4f} +- "
              f"{rep['y3_over_y2_ci95']:.4f}, y2/y1 = {rep['y2_over_y1']:.4f} +- {rep['y2_over_y1_ci95']:.4f}, "
              f"<ux> = {rep['ux_mean']:.3f} +- {rep['ux_mean_ci95']:.3f} m/s, growth {rep['ux_growth_per_s']:.3f} "
              f"+- {rep['ux_growth_per_s_ci95']:.3f} m/s^2, Bagnold R2 {rep['bagnold_r2']:.3f}, linear R2 "
              f"{rep['linear_r2']:.3f}; at t = {a.common_time} s: y3/y2 = {rep['y3_over_y2_at_common']:.4f} +- "
              f"{rep['y3_over_y2_at_common_ci95']:.4f}, y2/y1 = {rep['y2_over_y1_at_common']:.4f} +- "
              f"{rep['y2_over_y1_at_common_ci95']:.4f}")
    os.makedirs(a.out, exist_ok=True)
    for name, table in (('infinite_runs.csv', rows), ('infinite_ratios.csv', reps), ('infinite_series.csv', series),
                        ('infinite_profiles.csv', profiles)):
        with open(os.path.join(a.out, name), 'w', newline='') as f:
            w = csv.DictWriter(f, fieldnames=list(table[0]))
            w.writeheader()
            w.writerows(table)
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.5))
    th = [r['theta'] for r in reps]
    for key, fmt, label in (('y3_over_y2', 'o', 'y3/y2 (large/medium)'), ('y2_over_y1', 's', 'y2/y1 (medium/small)')):
        line = ax[0].errorbar(th, [r[key + '_at_common'] for r in reps], yerr=[r[key + '_at_common_ci95'] for r in reps],
                              fmt=fmt + '-', capsize=3, label=f'{label} at t = {a.common_time:g} s')
        ax[0].errorbar(th, [r[key] for r in reps], yerr=[r[key + '_ci95'] for r in reps], fmt=fmt, mfc='none',
                       capsize=2, color=line[0].get_color(), alpha=0.6, label=f'{label} at the end of each run')
    ax[0].axhline(1.0, color='gray', lw=0.5)
    ax[0].set_xlabel('theta (deg)')
    ax[0].set_ylabel('mean-height ratio (mean, 95% t over packings)')
    ax[0].legend(fontsize=7)
    colors = plt.rcParams['axes.prop_cycle'].by_key()['color']
    for k, r in enumerate(reps):
        col = colors[k % len(colors)]
        for seed in sorted({x['seed'] for x in series if x['theta'] == r['theta']}):
            s = [x for x in series if x['theta'] == r['theta'] and x['seed'] == seed]
            ax[1].plot([x['time'] for x in s], [x['ux_mean'] for x in s], color=col, lw=1,
                       label=f"{r['theta']} deg" if seed == min(x['seed'] for x in series if x['theta'] == r['theta'])
                       else None)
        first = min(x['seed'] for x in profiles if x['theta'] == r['theta'])
        p = [x for x in profiles if x['theta'] == r['theta'] and x['seed'] == first]
        ax[2].plot([x['ux'] for x in p], [x['z'] for x in p], 'o', ms=3, color=col, label=f"{r['theta']} deg")
        ax[2].plot([x['bagnold_fit'] for x in p], [x['z'] for x in p], '-', color=col, lw=1)
    ax[1].set_xlabel('t (s)')
    ax[1].set_ylabel('mean streamwise speed (m/s)')
    ax[1].set_yscale('symlog', linthresh=0.01)
    ax[1].legend(fontsize=7)
    ax[2].set_xlabel('u_x (m/s)')
    ax[2].set_ylabel('height above the floor (m)')
    ax[2].set_title('profiles at the end (first packing); lines: Bagnold fits')
    ax[2].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, 'infinite_chute.png'), dpi=120)


def snapshot(a):
    """A scene that starts from the particle file (every particle, wall particles included)."""
    s = read_snapshot(a.vtk)
    names = species_names(a.scene)
    os.makedirs(a.out, exist_ok=True)
    base = os.path.splitext(os.path.basename(a.scene))[0]
    state = f'{base}-t{s["time"]:.3f}.csv'
    with open(os.path.join(a.out, state), 'w') as f:
        f.write('x,y,z,radius,species,vx,vy,vz,wx,wy,wz\n')
        for k in range(len(s['radius'])):
            if names[s['species'][k]] in a.drop:
                continue
            x, v, w = s['pos'][k], s['velocity'][k], s['angular_velocity'][k]
            f.write(','.join(repr(float(c)) for c in (*x, s['radius'][k])) + f',{names[s["species"][k]]},' +
                    ','.join(repr(float(c)) for c in (*v, *w)) + '\n')
    warm = warm_module()
    text = open(a.scene).read()
    # the dropped species' own tables go too (a species without particles is refused)
    dropped = [f'name = "{n}"' for n in a.drop]
    text = '\n'.join('\n'.join(lines) for header, lines in warm.sections(text)
                     if not (header == '[[species]]' and any(d in lines for d in dropped)))
    note = f'{os.path.basename(a.scene)} at t = {s["time"]:.4f} s (step {s["step"]}), from {os.path.basename(a.vtk)}'
    out = os.path.join(a.out, f'{base}-t{s["time"]:.3f}.toml')
    with open(out, 'w') as f:
        f.write(warm.warm_scene(text, f'{base}-t{s["time"]:.3f}', note, state))
    print(out)


def per_round_speedup(base, s):
    """The median over the rounds of the single grid's CPU time / this strategy's, and the range of
    those ratios (with 6 rounds the median's 96.9% order-statistic interval)."""
    q = [b / t for b, t in zip(base['cpu_per_step']['samples'], s['cpu_per_step']['samples'])]
    return {'round_speedup_median': statistics.median(q), 'round_speedup_lo': min(q), 'round_speedup_hi': max(q)}


def bench_table(a):
    """CPU (and wall) time per step per strategy from `polydem bench --json` files (the least and the
    median of the repeats, the median's order-statistic interval, the load), with the CPU-time
    speedups over the size-aware single grid and the seed's single grid, the CPU time of one list build
    alone and its speedup, and whether every strategy ended on the same state_hash."""
    rows = []
    for path in a.files:
        with open(path) as f:
            report = json.load(f)
        r = {s['neighbor']: s for s in report['strategies']}
        load = report['load_average_1min']
        cpu = {n: s.get('cpu_seconds_per_step') or float('nan') for n, s in r.items()}
        base, paper = cpu['single-grid'], cpu.get('single-grid-paper', float('nan'))
        for name, s in r.items():
            rows.append({'case': os.path.splitext(os.path.basename(path))[0], 'neighbor': name,
                         'particles': s['particles'], 'steps': s['steps'], 'repeats': s['repeats'],
                         'cpu_ms_per_step_best': 1e3 * cpu[name],
                         'wall_ms_per_step_best': 1e3 * s['seconds_per_step'],
                         'wall_ms_per_step_median': 1e3 * s['median_seconds_per_step'],
                         'cpu_ms_per_step_median': 1e3 * s['cpu_per_step']['median'],
                         'cpu_ms_interval_lo': 1e3 * s['cpu_per_step']['interval'][0],
                         'cpu_ms_interval_hi': 1e3 * s['cpu_per_step']['interval'][1],
                         'interval_confidence': s['cpu_per_step']['interval_confidence'],
                         'load_before': load['before'], 'load_after': load['after'],
                         'neighbor_wall_ms_per_step': 1e3 * s['stage_seconds'].get('neighbor', 0.0),
                         'list_pairs': s['neighbor_pairs'], 'rebuilds': s['rebuilds'], 'contacts': s['contacts'],
                         'cpu_speedup_over_single_grid': base / cpu[name],
                         # the same speedup round by round (the repetitions are interleaved: round k of every
                         # strategy ran before round k + 1 of any), robust to the VM's drift between rounds
                         **per_round_speedup(r['single-grid'], s),
                         'cpu_speedup_over_single_grid_paper': paper / cpu[name],
                         'build_cpu_ms': 1e3 * (s.get('build_cpu_seconds') or float('nan')),
                         'build_candidate_tests': s.get('build_candidate_tests', 0),
                         'build_speedup_over_single_grid': (r['single-grid'].get('build_cpu_seconds') or float('nan'))
                         / (s.get('build_cpu_seconds') or float('nan')),
                         'state_hash': s['state_hash'],
                         'same_state_as_single_grid': s['state_hash'] == r['single-grid']['state_hash']})
    with open(os.path.join(a.out, 'bench.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"{r['case']:<24} {r['neighbor']:<18} cpu {r['cpu_ms_per_step_best']:7.3f} ms (wall "
              f"{r['wall_ms_per_step_best']:7.3f})  pairs {r['list_pairs']:>7}  rebuilds {r['rebuilds']:>3}  "
              f"x{r['cpu_speedup_over_single_grid']:.2f} vs SG  x{r['cpu_speedup_over_single_grid_paper']:.2f} vs "
              f"SG-paper  build {r['build_cpu_ms']:.3f} ms x{r['build_speedup_over_single_grid']:.2f}  "
              f"same={r['same_state_as_single_grid']}")


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    sub = p.add_subparsers(dest='what', required=True)
    b = sub.add_parser('bins')
    b.add_argument('runs', nargs='+')
    b.add_argument('--step', type=int, help='the output step to read (default: the latest all replicates reached)')
    b.add_argument('--out', default=HERE)
    b.add_argument('--name', default='chute_bins', help='the files written: NAME.csv, NAME.png')
    i = sub.add_parser('infinite')
    i.add_argument('runs', nargs='+')
    i.add_argument('--window', type=float, default=0.2, help='seconds before the end the ratios are averaged over')
    i.add_argument('--common-time', type=float, default=1.0,
                   help='the ratios are also averaged over the window ending at this time (every run reached it)')
    i.add_argument('--steady-window', type=float, default=0.2,
                   help='seconds before the end over which the mean speed growth is fitted')
    i.add_argument('--out', default=HERE)
    s = sub.add_parser('snapshot')
    s.add_argument('vtk')
    s.add_argument('scene')
    s.add_argument('out')
    s.add_argument('--drop', nargs='*', default=[], help='species left out (an opened gate behind the back wall)')
    t = sub.add_parser('bench')
    t.add_argument('files', nargs='+', help='polydem bench --json files')
    t.add_argument('--out', default=HERE)
    a = p.parse_args()
    {'bins': bins, 'infinite': infinite, 'snapshot': snapshot, 'bench': bench_table}[a.what](a)


if __name__ == '__main__':
    main()
