#!/usr/bin/env python3
"""Tables and figures of the static vs dynamic study from results.csv and decision logs.

    target/venv/bin/python papers/dynamic-mgns/analyze.py --csv papers/dynamic-mgns/results.csv \
        --decisions rotating-drum=papers/dynamic-mgns/decisions/rotating-drum-decisions.csv ...

Writes tables.md (with the closed loop's per-box prediction errors from the decision logs), time_per_step.png and
decisions-LABEL.png beside the CSV.
"""
import argparse
import collections
import csv
import os

import matplotlib
import numpy

matplotlib.use('Agg')
import matplotlib.colors  # noqa: E402
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


def load(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def tables(rows, out):
    by_scene = collections.OrderedDict()
    for r in rows:
        by_scene.setdefault(r['scene'], []).append(r)
    lines = ['# Static vs dynamic MGNS: measured tables', '',
             'From `results.csv` (1 thread; ms per step of the timed steps: the least of the interleaved repetitions, '
             'and their median with its order-statistic interval).', '']
    summary = ['| scene | particles | single-grid | best static MGNS (strategy) | dynamic | dynamic / best static '
               '| dynamic / best of SG and per-species MG | controller overhead | one state_hash |',
               '|---|---|---|---|---|---|---|---|---|']
    for scene, rs in by_scene.items():
        lines += [f'## {scene}', '',
                  '| strategy | ms/step | median [interval] ms/step | neighbor ms | force ms | list pairs | rebuilds | '
                  'boxes | per-box builds | regrids | overhead s | types at the end | state_hash |',
                  '|---|---|---|---|---|---|---|---|---|---|---|---|---|']
        for r in rs:
            median = (f"{float(r['median_ms_per_step']):.4f} [{float(r['interval_lo_ms']):.4f}, "
                      f"{float(r['interval_hi_ms']):.4f}]")
            lines.append(
                f"| {r['strategy']} | {float(r['ms_per_step']):.4f} | {median} | {float(r['neighbor_ms']):.4f} | "
                f"{float(r['force_ms']):.4f} | {r['list_pairs']} | {r['rebuilds']} | {r['box_dims']} | "
                f"{r['boxed_builds']}{'/' + r['builds'] if r['builds'] else ''} | {r['regrids']} | "
                f"{r['overhead_s'] and float(r['overhead_s']):.4} | {r['final_types']} | {r['state_hash']} |"
                if r['overhead_s'] else
                f"| {r['strategy']} | {float(r['ms_per_step']):.4f} | {median} | {float(r['neighbor_ms']):.4f} | "
                f"{float(r['force_ms']):.4f} | {r['list_pairs']} | {r['rebuilds']} |  |  |  |  |  | {r['state_hash']} |")
        lines.append('')
        t = {r['strategy']: float(r['ms_per_step']) for r in rs}
        static = {k: v for k, v in t.items() if k.startswith('multi-grid')}
        best_static = min(static, key=static.get)
        dyn = t.get('dynamic')
        sg = t.get('single-grid')
        base = min(x for x in [sg, t.get('multi-grid')] if x is not None)
        d = next(r for r in rs if r['strategy'] == 'dynamic')
        timed = dyn * float(d['steps']) / 1e3
        hashes = {r['state_hash'] for r in rs}
        summary.append(
            f"| {scene} | {rs[0]['particles']} | {sg:.3f} | {static[best_static]:.3f} ({best_static}) | {dyn:.3f} | "
            f"{dyn / static[best_static]:.3f} | {dyn / base:.3f} | {float(d['overhead_s']) / timed * 100:.2f}% | "
            f"{'yes' if len(hashes) == 1 else 'NO: ' + ', '.join(sorted(hashes))} |")
    with open(out, 'w') as f:
        f.write('\n'.join(summary[:0] + lines[:4] + ['## Summary', ''] + summary + [''] + lines[4:]) + '\n')


def time_figure(rows, out):
    """One panel per scene on its own linear axis (the scenes' times differ 20-fold): each bar is
    the whole step, its dark part the neighbor stage."""
    scenes = list(collections.OrderedDict.fromkeys(r['scene'] for r in rows))
    strategies = list(collections.OrderedDict.fromkeys(r['strategy'] for r in rows))
    cols = 4
    nrows = -(-(len(scenes) + 1) // cols)  # a free slot for the legend
    fig, axes = plt.subplots(nrows, cols, figsize=(11, 3.6 * nrows), squeeze=False)
    flat = [a for row in axes for a in row]
    for k, (ax, scene) in enumerate(zip(flat, scenes)):
        t = {r['strategy']: (float(r['ms_per_step']), float(r['neighbor_ms'])) for r in rows if r['scene'] == scene}
        names = [s for s in strategies if s in t]
        y = range(len(names))
        ax.barh(y, [t[n][0] for n in names], color='#9ecae1', label='whole step')
        ax.barh(y, [t[n][1] for n in names], color='#3182bd', label='of which the neighbor stage')
        ax.set_yticks(y)
        ax.set_yticklabels(names if k % cols == 0 else [], fontsize=8)
        ax.invert_yaxis()
        ax.set_title(scene, fontsize=9)
        ax.set_xlabel('ms per step (1 thread)', fontsize=8)
        ax.xaxis.set_major_locator(matplotlib.ticker.MaxNLocator(4))
        ax.tick_params(axis='x', labelsize=8)
        ax.grid(axis='x', alpha=0.3)
    for ax in flat[len(scenes):]:
        ax.axis('off')
    handles, labels = flat[0].get_legend_handles_labels()
    flat[len(scenes)].legend(handles, labels, loc='center', fontsize=9, frameon=False)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


# Discrete colours for 1-4 types (the strategies' type count is at most 4).
TYPE_COLOURS = ['#fde725', '#5ec962', '#21918c', '#3b528b']


def decisions_figure(label, path, out, end_step):
    """The grids in use between decisions, box by box, and separately what the boxes proposed.

    A decision writes one row per box, then one domain row (src/controller/mod.rs,
    `Controlled::control`): a box row's `types` are in force after it (the global binning's where
    the domain row says `global`), its `proposed_types` what the strategy proposed for the box; a
    `reverted` row (a box, or the domain back to global grids) between decisions changes what is
    in force from its step on. The grids hold until the next row, the last one's to END_STEP;
    before the first decision the calibration builds use trial binnings (not logged).
    """
    # the binned-or-hierarchical choice of the global search is not a binning: not drawn here
    rows = [r for r in load(path) if r['scope'] not in ('hierarchy', 'binned')]
    steps = sorted({int(r['step']) for r in rows})
    col = {s: k for k, s in enumerate(steps)}
    n_box = max(int(r['box']) for r in rows if r['scope'] == 'box') + 1
    proposed = numpy.zeros((n_box, len(steps)))
    in_use = numpy.zeros((n_box, len(steps)))
    per_box = numpy.zeros((1, len(steps)))
    state, prop, grids = numpy.zeros(n_box), numpy.zeros(n_box), 0.0
    by_step = {}
    for r in rows:
        by_step.setdefault(int(r['step']), []).append(r)
    for s in steps:
        for r in by_step[s]:
            if r['scope'] == 'box':
                state[int(r['box'])] = int(r['types'])
                if r['why'] != 'reverted':
                    prop[int(r['box'])] = int(r['proposed_types'])
            elif r['scope'] == 'global':
                grids = 0.0
                state[:] = int(r['types'])
            else:
                grids = 1.0
        in_use[:, col[s]], proposed[:, col[s]], per_box[0, col[s]] = state, prop, grids
    edges = steps + [max(end_step, steps[-1] + 1)]
    differs = (proposed != in_use).any()
    panels = [('grids in use' if differs else 'grids in use (every box on the binning it proposed)', in_use)]
    if differs:
        panels.append(('per-box proposals (not in use where the domain ran global grids)', proposed))
    ratios = [3] * len(panels) + [0.5]
    fig, axes = plt.subplots(len(panels) + 1, 1, figsize=(7.5, 1.2 + 2.5 * len(panels)), sharex=True,
                             gridspec_kw={'height_ratios': ratios})
    cmap = matplotlib.colors.ListedColormap(TYPE_COLOURS)
    norm = matplotlib.colors.BoundaryNorm([0.5, 1.5, 2.5, 3.5, 4.5], cmap.N)
    for ax, (title, grid) in zip(axes, panels):
        ax.pcolormesh(edges, numpy.arange(n_box + 1) - 0.5, grid, cmap=cmap, norm=norm, edgecolors='white',
                      linewidth=0.2)
        ax.set_ylabel('box')
        ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True, nbins=8))
        ax.set_ylim(-0.5, n_box - 0.5)
        ax.set_title(title, fontsize=9)
        ax.axvspan(0, steps[0], color='0.85', hatch='//', ec='0.6', lw=0)
    strip = axes[-1]
    strip.pcolormesh(edges, [0, 1], per_box, cmap=matplotlib.colors.ListedColormap(['#bbbbbb', '#e6550d']),
                     vmin=0, vmax=1)
    strip.axvspan(0, steps[0], color='0.85', hatch='//', ec='0.6', lw=0)
    strip.set_yticks([])
    strip.set_ylabel('grids', rotation=0, ha='right', va='center')
    strip.set_xlabel('step')
    strip.set_xlim(0, edges[-1])
    handles = [matplotlib.patches.Patch(color=c, label=f'{n} type{"s" if n > 1 else ""}')
               for n, c in enumerate(TYPE_COLOURS, 1)]
    handles += [matplotlib.patches.Patch(color='#bbbbbb', label='global grids'),
                matplotlib.patches.Patch(color='#e6550d', label='per-box grids'),
                matplotlib.patches.Patch(fc='0.85', hatch='//', ec='0.6', label='calibration builds (trial binnings)')]
    fig.suptitle(f'{label}: types per box between decisions ({len(steps)} decision steps)', fontsize=10)
    fig.legend(handles=handles, loc='lower center', ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.08 if len(panels) > 1 else 0.12, 1, 1))
    fig.savefig(out, dpi=130)


def loop_rows(path):
    """(step, box, predicted, measured wall, counted) of every box decision after the box's first
    correction (its first measured build): the prediction of the binning in force after the decision (of the
    proposal where it regridded), against the build the closed loop compared (the second after it)."""
    seen, out = set(), []
    for r in load(path):
        if r['scope'] != 'box' or not r['counted_after_s'] or r['why'] == 'reverted':
            continue
        b = int(r['box'])
        if b not in seen:
            seen.add(b)  # predicted before any measurement of the box: its correction is still 1
            continue
        predicted = float(r['predicted_after_s'] if r['why'] == 'regrid' else r['predicted_before_s'])
        out.append((int(r['step']), b, predicted, float(r['measured_after_s']), float(r['counted_after_s'])))
    return out


def loop_table(logs):
    """Markdown: per decision log, how far the per-box predictions after the first correction were from the
    measured builds (issue 18's target: within 30%), wall clock and counted work."""
    lines = ['| decision log | box decisions | predicted / wall-clock − 1: median, 95th pct, max | within 30% | '
             'predicted / counted − 1: median, max | reverts |', '|---|---|---|---|---|---|']
    for label, path in logs:
        rows = loop_rows(path)
        if not rows:
            continue
        wall = numpy.abs([p / m - 1 for _, _, p, m, _ in rows])
        counted = numpy.abs([p / c - 1 for _, _, p, _, c in rows])
        reverts = sum(r['why'] == 'reverted' for r in load(path))
        lines.append(f'| {label} | {len(rows)} | {numpy.median(wall):.3f}, {numpy.percentile(wall, 95):.3f}, '
                     f'{wall.max():.3f} | {numpy.mean(wall <= 0.3) * 100:.1f}% | {numpy.median(counted):.3f}, '
                     f'{counted.max():.3f} | {reverts} |')
    return '\n'.join(lines) + '\n'


def decisions_table(logs):
    """Markdown: per decision log, its decision steps, the grids the domain used, the regrids that took effect
    (a box's binning on per-box grids, the global binning, or a switch of grids; reverts apart), the rows held and
    reverted, the hierarchy's choice (of the global grids, and how many boxes search as their own hierarchy at the
    end), and the types per box at the end."""
    lines = ['| decision log | decision steps | grids | regrids that took effect (first steps) | reverted | held | '
             'hierarchy | boxes searched as hierarchies at the end | types per box at the end |',
             '|---|---|---|---|---|---|---|---|---|']
    for label, path in logs:
        rows = load(path)
        steps = sorted({int(r['step']) for r in rows})
        scopes = sorted({r['scope'] for r in rows if r['scope'] in ('global', 'per-box')})
        took = [r for r in rows if r['regrid'] == 'true' and r['why'] == 'regrid' and r['scope'] in ('box', 'global')
                and int(r['step']) > steps[0]]
        first = sorted({int(r['step']) for r in took})[:4]
        hier = [r for r in rows if r['scope'] in ('hierarchy', 'binned')]
        hier_text = ', '.join(f"{r['scope']} at {r['step']}" for r in hier[:3]) or 'never'
        last, searched = {}, {}
        for r in rows:
            if r['scope'] == 'box':
                last[int(r['box'])] = int(r['types'])
                searched[int(r['box'])] = r['search']
        types = sorted(set(last.values()))
        lines.append(f"| {label} | {len(steps)} | {' and '.join(scopes)} | {len(took)}"
                     f"{' (' + ', '.join(map(str, first)) + (', …' if len(took) > len(first) else '') + ')' if took else ''} | "
                     f"{sum(r['why'] == 'reverted' for r in rows)} | {sum(r['why'] == 'held' for r in rows)} | "
                     f"{hier_text} | {sum(s == 'hierarchy' for s in searched.values())} of {len(searched)} | "
                     f"{'–'.join(map(str, (types[0], types[-1]))) if len(types) > 1 else types[0]} |")
    return '\n'.join(lines) + '\n'


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--csv', required=True)
    p.add_argument('--decisions', action='append', default=[], help='LABEL=decisions.csv')
    p.add_argument('--decision-steps', type=int, default=40000,
                   help='the steps of the decision runs: the last decision holds to here')
    a = p.parse_args()
    rows = load(a.csv)
    here = os.path.dirname(a.csv)
    tables(rows, os.path.join(here, 'tables.md'))
    time_figure(rows, os.path.join(here, 'time_per_step.png'))
    logs = [item.split('=', 1) for item in a.decisions]
    for label, path in logs:
        decisions_figure(label, path, os.path.join(here, f'decisions-{label}.png'), a.decision_steps)
    # the closed loop's per-box predictions (per-box grids: the logs that have per-box builds)
    with open(os.path.join(here, 'tables.md'), 'a') as f:
        f.write('\n## The decisions over time\n\n')
        f.write(decisions_table(logs))
        f.write('\n## The closed loop: per-box predictions against measured builds, after the first correction\n\n')
        f.write(loop_table(logs))


if __name__ == '__main__':
    main()
