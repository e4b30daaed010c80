#!/usr/bin/env python3
"""Pareto plots of `polydem accuracy` results: wall time against error, one point per setting.

    target/venv/bin/python papers/accuracy/plot.py   # reads papers/accuracy/*/accuracy.csv, writes *.png
    target/venv/bin/python papers/accuracy/plot.py out/accuracy/quick   # the same for another folder

Colours: integrator + contact timing; filled markers: dt_ratio grid at the default speed knobs;
open markers: speed-knob variants (neighbor strategy, skin, rebuild policy), which sit at
exactly the error of their default-point row; the line joins the Pareto front; the dashed line is
the noise-floor row's error (the reference at dt_ratio x 1.001).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402

HERE = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
# study folder -> (error column, axis label, title)
STUDIES = {
    'restitution': ('error_analytic', 'mean |e_measured / e - 1| over 16 impact phases',
                    'binary-collision restitution (e = 0.9)'),
    'haff': ('error_ref', 'relative L2 of T(t) vs the reference run', 'Haff cooling (2000 spheres)'),
    'haff-analytic': ('error_analytic', "relative L2 of T(t) vs Haff's law", 'Haff cooling vs analytic'),
    'mixing-layer': ('error_ref', 'relative L2 of T_s(t) vs the reference run',
                     'mixing layer granular temperature (7004 particles)'),
}
COLORS = {('symplectic-euler', 'resolved'): 'C0', ('symplectic-euler', 'sampled'): 'C1',
          ('velocity-verlet', 'resolved'): 'C2', ('velocity-verlet', 'sampled'): 'C3'}


def rows(folder):
    with open(os.path.join(HERE, folder, 'accuracy.csv')) as f:
        return list(csv.DictReader(f))


def plot(study, column, label, title):
    folder = 'haff' if study == 'haff-analytic' else study
    data = [r for r in rows(folder) if r['status'] == 'ok']
    default = next(r for r in data if r['kind'] == 'sweep')
    fig, ax = plt.subplots(figsize=(7, 5))
    seen = set()
    for r in data:
        e, w = float(r[column] or 'nan'), float(r['wall_s'])
        if not e > 0:
            continue  # the reference against itself (0) cannot sit on a log axis
        key = (r['integrator'], r['timing'])
        speed_variant = (r['neighbor'], r['skin'], r['rebuild']) != (default['neighbor'], default['skin'],
                                                                   default['rebuild'])
        kind = r['kind']
        marker = {'reference': '*', 'floor': 'x'}.get(kind, 'o')
        name = f'{key[0]} + {key[1]}' if key not in seen and kind == 'sweep' else None
        if name:
            seen.add(key)
        ax.scatter(w, e, c=COLORS[key] if not speed_variant else 'none', edgecolors=None if marker == 'x' else COLORS[key],
                   marker=marker, s=90 if kind == 'reference' else 40, label=name, zorder=3)
        if kind == 'sweep' and not speed_variant:
            ax.annotate(f"{float(r['dt_ratio']):g}", (w, e), textcoords='offset points', xytext=(4, 3), fontsize=7)
        if speed_variant:
            ax.annotate(f"{r['neighbor'] if r['neighbor'] != default['neighbor'] else ''}"
                        f"{'skin ' + r['skin'] if r['skin'] != default['skin'] else ''}"
                        f"{r['rebuild'] if r['rebuild'] != default['rebuild'] else ''}",
                        (w, e), textcoords='offset points', xytext=(4, -9), fontsize=6, color='gray')
    pareto = column == ('error_analytic' if study == 'restitution' else 'error_ref')
    if pareto:
        front = sorted((float(r['wall_s']), float(r[column])) for r in data if r['pareto'] == 'true'
                       and float(r[column]) > 0)
        ax.plot([f[0] for f in front], [f[1] for f in front], 'k-', lw=1, zorder=2, label='Pareto front')
    floor = [float(r[column]) for r in data if r['kind'] == 'floor' and r[column]]
    if floor and floor[0] > 0 and column == 'error_ref':
        ax.axhline(floor[0], ls='--', c='gray', lw=1, label='noise floor (reference, dt x 1.001)')
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('wall time (s, best of repeats, 1 thread)')
    ax.set_ylabel(label)
    ax.set_title(title + '\nnumbers: dt_ratio; open: speed-knob variants at the default point')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    out = os.path.join(HERE, f'pareto-{study}.png')
    fig.savefig(out, dpi=120)
    print('wrote', out)


def haff_history():
    with open(os.path.join(HERE, 'haff', 'samples.csv')) as f:
        s = list(csv.DictReader(f))
    fig, ax = plt.subplots(figsize=(6, 4))
    ref = [r for r in s if r['kind'] == 'reference']
    t0 = float(ref[0]['value'])
    ax.plot([float(r['time']) for r in ref], [float(r['analytic']) / t0 for r in ref], 'k--', label="Haff's law")
    ax.plot([float(r['time']) for r in ref], [float(r['value']) / t0 for r in ref], 'k-',
            label=f"reference (dt_ratio {float(ref[0]['dt_ratio']):g})")
    for ratio, c in [('10', 'C1'), ('50', 'C0')]:
        rr = [r for r in s if r['kind'] == 'sweep' and r['dt_ratio'] == ratio and r['integrator'] == 'symplectic-euler']
        first = rr[0]['row']
        rr = [r for r in rr if r['row'] == first]
        ax.plot([float(r['time']) for r in rr], [float(r['value']) / t0 for r in rr], c=c, lw=1,
                label=f'dt_ratio {ratio}, symplectic Euler')
    ax.set_xlabel('t (s)')
    ax.set_ylabel('T / T0')
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out = os.path.join(HERE, 'haff-history.png')
    fig.savefig(out, dpi=120)
    print('wrote', out)


def restitution_models():
    """Error against dt_ratio, per contact model and timing (restitution-models/)."""
    data = [r for r in rows('restitution-models') if r['status'] == 'ok' and r['kind'] == 'sweep']
    fig, ax = plt.subplots(figsize=(6, 4.2))
    for (model, timing), c in [(('mfix-exa', 'resolved'), 'C0'), (('mfix-exa', 'sampled'), 'C1'),
                               (('hertz-mindlin', 'resolved'), 'C2'), (('hertz-mindlin', 'sampled'), 'C3')]:
        pts = sorted((float(r['dt_ratio']), float(r['error_analytic'])) for r in data
                     if r['contact'] == model and r['timing'] == timing)
        ax.plot(*zip(*pts), marker='o', c=c, label=f'{model}, {timing}')
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('dt_ratio (tcoll / dt at the estimated impact speed)')
    ax.set_ylabel('mean |e_measured / e - 1| over 16 impact phases')
    ax.set_title('binary-collision restitution (e = 0.9), symplectic Euler')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    out = os.path.join(HERE, 'restitution-models.png')
    fig.savefig(out, dpi=120)
    print('wrote', out)


if __name__ == '__main__':
    for study, (column, label, title) in STUDIES.items():
        folder = 'haff' if study == 'haff-analytic' else study
        if os.path.exists(os.path.join(HERE, folder, 'accuracy.csv')):
            plot(study, column, label, title)
    if os.path.exists(os.path.join(HERE, 'haff', 'samples.csv')):
        haff_history()
    if os.path.exists(os.path.join(HERE, 'restitution-models', 'accuracy.csv')):
        restitution_models()
