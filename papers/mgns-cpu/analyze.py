#!/usr/bin/env python3
"""Figures and tables of the mixing-layer study from results.csv (experiments/mixing-layer/study.py).

    target/venv/bin/python papers/mgns-cpu/analyze.py [--cases out/mixing-layer/warm]
    target/venv/bin/python papers/mgns-cpu/analyze.py --only fig6   # from results.csv alone

(--cases: the folder of make_cases.py's or warm_cases.py's cases, for each case's JSON; the default is
out/mixing-layer/cases of the repository, where pipeline.sh writes them.)

Writes fig5_sg_slowdown.png, fig6_force_vs_neighbor.png, fig7_speedup.png, fig9_speedup_vs_ratio.png,
scaling.png and tables.md (markdown tables quoted in README.md). Where a cell was run twice, the
faster repetition of each run counts (machine noise only ever slows a run down).
"""
import argparse
import csv
import json
import math
import os
from collections import defaultdict

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
LAMS = [1, 2, 3, 4, 6, 8, 10]
NS = ['20k', '50k', '100k', '200k']


def finish(fig, ax, name, xlabel, ylabel, logx=False, legend=7):
    """Axis labels, log scales, grid and legend, then saves the figure as NAME.png here."""
    if logx:
        ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=legend)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, name + '.png'), dpi=130)


def load(path):
    best = {}
    for r in csv.DictReader(open(path)):
        if r['ms_per_step'] in ('', 'nan'):
            best.setdefault((r['case'], r['code'], r['strategy'], r['threads']), r)
            continue
        key = (r['case'], r['code'], r['strategy'], r['threads'])
        old = best.get(key)
        if old is None or old['ms_per_step'] in ('', 'nan') or float(r['ms_per_step']) < float(old['ms_per_step']):
            best[key] = r
    return best


def ms(best, case, code, strategy, threads='1'):
    r = best.get((case, code, strategy, threads))
    if r is None or r['ms_per_step'] in ('', 'nan'):
        return math.nan
    return float(r['ms_per_step'])


def eq3(cases, case):
    """The seed's Eq. (3) for the case's two classes spread over the whole box."""
    info = json.load(open(os.path.join(cases, case + '.json')))
    L3 = info['L'] ** 3
    vol = lambda r: 4.0 / 3.0 * math.pi * r ** 3
    nl, ns, lam = info['NL'], info['Ns'], info['lam']
    pl, ps = nl * vol(info['RL']) / L3, ns * vol(info['Rs']) / L3
    n_sg = 13.5 * (nl + ns) * (pl + ps * lam ** 3)
    n_mg = 13.5 * (nl * pl + ns * ps + 2 * ns * pl * ((lam + 1) / (2 * lam)) ** 3)
    return n_sg / n_mg


def fig6(best):
    """Seed Fig. 6 at N = 100k: the force + integration and the neighbor-build time per step, side by
    side on one log axis (a stacked bar on a log axis would misstate the parts)."""
    codes = [('polydem', 'multi-grid'), ('polydem', 'single-grid'), ('lammps', 'multi'), ('lammps', 'bin')]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    width = 0.2
    parts = [('force + integrate', lambda r: float(r['force_ms']) + float(r['integrate_ms'] or 0)),
             ('neighbor build', lambda r: float(r['neighbor_ms']))]
    for ax, (title, part) in zip(axes, parts):
        for k, (code, strat) in enumerate(codes):
            rs = [best.get((f'l{lam}_N100k', code, strat, '1')) for lam in LAMS]
            ys = [part(r) if r is not None and r['ms_per_step'] not in ('', 'nan') else math.nan for r in rs]
            ax.bar([i + (k - 1.5) * width for i in range(len(LAMS))], ys, width, label=f'{code} {strat}', color=f'C{k}')
        ax.set_xticks(range(len(LAMS)), [str(l) for l in LAMS])
        ax.set_yscale('log')
        ax.set_title(title, fontsize=10)
        ax.set_xlabel('size ratio lambda (N = 100k)')
        ax.grid(axis='y', which='both', alpha=0.3)
    axes[0].set_ylabel('ms per step (1 thread)')
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, 'fig6_force_vs_neighbor.png'), dpi=130)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--csv', default=os.path.join(HERE, 'results.csv'))
    p.add_argument('--cases', default=os.path.join(ROOT, 'out', 'mixing-layer', 'cases'))
    p.add_argument('--only', choices=['fig6'], help='write this figure only (it needs results.csv only, no cases)')
    a = p.parse_args()
    best = load(a.csv)
    if a.only == 'fig6':
        return fig6(best)
    case = lambda lam, n: f'l{lam}_N{n}'
    out = []

    # Fig. 5: single-grid slowdown vs lambda (time per particle-step relative to lambda = 1)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, strat, title in [(axes[0], 'single-grid-paper', 'SG, paper rule (D = 3 R_max)'),
                             (axes[1], 'single-grid', 'SG, size-aware rule')]:
        for n in NS:
            ref = ms(best, case(1, n), 'polydem', strat)
            parts = lambda lam: float(best.get((case(lam, n), 'polydem', strat, '1'), {}).get('particles') or 'nan')
            p1 = parts(1)
            ys = [ms(best, case(l, n), 'polydem', strat) / parts(l) / (ref / p1) for l in LAMS]
            ax.plot(LAMS, ys, 'o-', label=f'N {n}')
        ax.set_yscale('log')
        ax.set_xlabel('size ratio lambda')
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel('time per particle-step / that at lambda = 1')
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, 'fig5_sg_slowdown.png'), dpi=130)

    fig6(best)

    # Fig. 7: MG speedup over SG, both rules
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, (sg, mg, title) in zip(axes, [('single-grid-paper', 'multi-grid-paper', 'paper rule'),
                                          ('single-grid', 'multi-grid', 'size-aware rule')]):
        for n in NS:
            ys = [ms(best, case(l, n), 'polydem', sg) / ms(best, case(l, n), 'polydem', mg) for l in LAMS]
            ax.plot(LAMS, ys, 'o-', label=f'N {n}')
        ax.set_yscale('log')
        ax.axhline(15, ls='--', c='k', lw=0.8)
        ax.text(1, 16, 'seed best 15x', fontsize=7)
        ax.set_xlabel('size ratio lambda')
        ax.set_ylabel('speedup MG over SG (time per step)')
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(HERE, 'fig7_speedup.png'), dpi=130)

    # Fig. 9: speedup vs N_SG/N_MG (paper rule), measured and Eq. (3)
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    for n in NS:
        xm, xp, ys = [], [], []
        for l in LAMS:
            c = case(l, n)
            sg, mg = best.get((c, 'polydem', 'single-grid-paper', '1')), best.get((c, 'polydem', 'multi-grid-paper', '1'))
            if not sg or not mg or sg['ms_per_step'] in ('', 'nan'):
                continue
            xm.append(float(sg['list_pairs']) / float(mg['list_pairs']))
            xp.append(eq3(a.cases, c))
            ys.append(float(sg['ms_per_step']) / float(mg['ms_per_step']))
        ax.plot(xm, ys, 'o', label=f'N {n}, measured ratio')
        ax.plot(xp, ys, 'x', c=ax.lines[-1].get_color(), label=f'N {n}, Eq. (3)')
    finish(fig, ax, 'fig9_speedup_vs_ratio', 'N_SG / N_MG (paper rule)', 'speedup MG over SG', logx=True, legend=6)

    # tables
    out.append('### Time per step (ms, 1 thread, best of the repetitions) and speedups\n')
    out.append('| lambda | N | particles | polydem MG | MG-paper | SG | SG-paper | LAMMPS bin | LAMMPS multi '
               '| MG / SG-paper | best polydem / best LAMMPS | N_SG/N_MG measured (paper) | Eq. (3) |')
    out.append('|---|---|---|---|---|---|---|---|---|---|---|---|---|')
    f = lambda x: 'not run' if math.isnan(x) else f'{x:.3f}'
    for lam in LAMS:
        for n in NS:
            c = case(lam, n)
            r = best.get((c, 'polydem', 'multi-grid', '1'))
            if r is None:
                continue
            v = {s: ms(best, c, 'polydem', s) for s in ('multi-grid', 'multi-grid-paper', 'single-grid',
                                                        'single-grid-paper')}
            lb, lm = ms(best, c, 'lammps', 'bin'), ms(best, c, 'lammps', 'multi')
            bp = min(x for x in v.values() if not math.isnan(x))
            bl = min(x for x in (lb, lm) if not math.isnan(x)) if not (math.isnan(lb) and math.isnan(lm)) else math.nan
            sgp, mgp = best.get((c, 'polydem', 'single-grid-paper', '1')), best.get((c, 'polydem', 'multi-grid-paper', '1'))
            ratio = (float(sgp['list_pairs']) / float(mgp['list_pairs'])
                     if sgp and mgp and sgp['list_pairs'] not in ('', None) else math.nan)
            out.append(f"| {lam} | {n} | {r['particles']} | {f(v['multi-grid'])} | {f(v['multi-grid-paper'])} | "
                       f"{f(v['single-grid'])} | {f(v['single-grid-paper'])} | {f(lb)} | {f(lm)} | "
                       f"{v['single-grid-paper'] / v['multi-grid']:.1f} | {bp / bl:.3f} | "
                       f"{'' if math.isnan(ratio) else f'{ratio:.1f}'} | {eq3(a.cases, c):.1f} |")

    # the targets: best polydem strategy (any, skin variants included) vs LAMMPS's better style
    out.append('\n### Target: best polydem / better LAMMPS style <= 0.33 (1 thread)\n')
    out.append('| lambda | N | best polydem strategy | ms/step | LAMMPS bin | LAMMPS multi | ratio | met |')
    out.append('|---|---|---|---|---|---|---|---|')
    for lam in (1, 2, 4, 8):
        for n in ('20k', '100k'):
            c = case(lam, n)
            cands = [(float(r['ms_per_step']), k[2]) for k, r in best.items()
                     if k[0] == c and k[1] == 'polydem' and k[3] == '1' and r['ms_per_step'] not in ('', 'nan')]
            if not cands:
                continue
            t, strat = min(cands)
            lb, lm = ms(best, c, 'lammps', 'bin'), ms(best, c, 'lammps', 'multi')
            ratio = t / min(lb, lm)
            out.append(f'| {lam} | {n} | {strat} | {t:.3f} | {lb:.3f} | {lm:.3f} | {ratio:.3f} | '
                       f'{"yes" if ratio <= 0.33 else "no"} |')

    # threads and scaling rows, if present
    thr = [(k, r) for k, r in best.items() if k[3] == '2']
    if thr:
        out.append('\n### Two threads (polydem multi-grid)\n')
        out.append('| case | 1 thread ms | 2 threads ms | speedup |')
        out.append('|---|---|---|---|')
        for (c, code, s, _), r in sorted(thr):
            one = ms(best, c, code, s)
            out.append(f"| {c} {s} | {one:.3f} | {float(r['ms_per_step']):.3f} | {one / float(r['ms_per_step']):.2f} |")
    for lam in (1, 8):
        pts = []
        for n in NS + ['1M']:
            r = best.get((case(lam, n), 'polydem', 'multi-grid', '1'))
            if r and r['ms_per_step'] not in ('', 'nan'):
                pts.append((float(r['particles']), float(r['ms_per_step'])))
        if len(pts) >= 3:
            xs, ys = [math.log(x) for x, _ in pts], [math.log(y) for _, y in pts]
            mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
            slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
            out.append(f'\nScaling, multi-grid, lambda {lam}: time per step ~ N^{slope:.3f} over '
                       f'{int(pts[0][0])}..{int(pts[-1][0])} particles ({len(pts)} points)')
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for lam in (1, 8):
        pts = [(float(r['particles']), float(r['ns_per_particle_step'])) for n in NS + ['1M']
               for r in [best.get((case(lam, n), 'polydem', 'multi-grid', '1'))] if r and r['ms_per_step'] not in ('', 'nan')]
        if pts:
            ax.plot(*zip(*pts), 'o-', label=f'polydem multi-grid, lambda {lam}')
        pts = [(float(r['particles']), float(r['ns_per_particle_step'])) for n in NS + ['1M']
               for r in [best.get((case(lam, n), 'lammps', 'multi', '1'))] if r and r['ms_per_step'] not in ('', 'nan')]
        if pts:
            ax.plot(*zip(*pts), 's--', label=f'LAMMPS multi, lambda {lam}')
    finish(fig, ax, 'scaling', 'particles', 'ns per particle-step (1 thread)', logx=True)
    open(os.path.join(HERE, 'tables.md'), 'w').write('\n'.join(out) + '\n')
    print('\n'.join(out))


if __name__ == '__main__':
    main()
