#!/usr/bin/env python3
"""Tables and figures of the static vs dynamic study from results.csv and decision logs.

    target/venv/bin/python papers/dynamic-mgns/analyze.py --csv papers/dynamic-mgns/results.csv \
        --decisions rotating-drum=papers/dynamic-mgns/decisions/rotating-drum-decisions.csv ...

Writes tables.md, time_per_step.png and decisions-LABEL.png beside the CSV.
"""
import argparse
import collections
import csv
import os

import matplotlib

matplotlib.use('Agg')
import matplotlib.pyplot as plt  # noqa: E402


def load(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def tables(rows, out):
    by_scene = collections.OrderedDict()
    for r in rows:
        by_scene.setdefault(r['scene'], []).append(r)
    lines = ['# Static vs dynamic MGNS: measured tables', '',
             'From `results.csv` (1 thread, best of the repetitions; ms per step of the timed steps).', '']
    summary = ['| scene | particles | single-grid | best static MGNS (strategy) | dynamic | dynamic / best static '
               '| dynamic / best of SG and per-species MG | controller overhead | one state_hash |',
               '|---|---|---|---|---|---|---|---|---|']
    for scene, rs in by_scene.items():
        lines += [f'## {scene}', '',
                  '| strategy | ms/step | neighbor ms | force ms | list pairs | rebuilds | boxes | per-box builds | '
                  'regrids | overhead s | types at the end | state_hash |',
                  '|---|---|---|---|---|---|---|---|---|---|---|---|']
        for r in rs:
            lines.append(
                f"| {r['strategy']} | {float(r['ms_per_step']):.4f} | {float(r['neighbor_ms']):.4f} | "
                f"{float(r['force_ms']):.4f} | {r['list_pairs']} | {r['rebuilds']} | {r['box_dims']} | "
                f"{r['boxed_builds']}{'/' + r['builds'] if r['builds'] else ''} | {r['regrids']} | "
                f"{r['overhead_s'] and float(r['overhead_s']):.4} | {r['final_types']} | {r['state_hash']} |"
                if r['overhead_s'] else
                f"| {r['strategy']} | {float(r['ms_per_step']):.4f} | {float(r['neighbor_ms']):.4f} | "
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
    scenes = list(collections.OrderedDict.fromkeys(r['scene'] for r in rows))
    strategies = list(collections.OrderedDict.fromkeys(r['strategy'] for r in rows))
    fig, axes = plt.subplots(1, len(scenes), figsize=(3.2 * len(scenes), 4.5), sharey=False)
    for ax, scene in zip(axes if len(scenes) > 1 else [axes], scenes):
        t = {r['strategy']: (float(r['ms_per_step']), float(r['neighbor_ms'])) for r in rows if r['scene'] == scene}
        names = [s for s in strategies if s in t]
        ax.barh(range(len(names)), [t[n][0] for n in names], color='#9ecae1', label='step')
        ax.barh(range(len(names)), [t[n][1] for n in names], color='#3182bd', label='neighbor stage')
        ax.set_yticks(range(len(names)))
        ax.set_yticklabels(names if ax is axes[0] else [], fontsize=7)
        ax.set_title(scene, fontsize=9)
        ax.set_xlabel('ms per step')
        ax.set_xscale('log')
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=130)


def decisions_figure(label, path, out):
    rows = load(path)
    boxes = [r for r in rows if r['scope'] == 'box']
    steps = sorted({int(r['step']) for r in boxes})
    n_box = max(int(r['box']) for r in boxes) + 1
    grid = [[0] * len(steps) for _ in range(n_box)]
    index = {s: k for k, s in enumerate(steps)}
    for r in boxes:
        grid[int(r['box'])][index[int(r['step'])]] = int(r['types'])
    glob = [r for r in rows if r['scope'] != 'box']
    fig, (a, b) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, gridspec_kw={'height_ratios': [3, 1]})
    im = a.imshow(grid, aspect='auto', origin='lower', interpolation='nearest', cmap='viridis',
                  extent=[steps[0], steps[-1] if len(steps) > 1 else steps[0] + 1, -0.5, n_box - 0.5])
    fig.colorbar(im, ax=a, label='types in the box')
    a.set_ylabel('box')
    a.set_title(f'{label}: each box\'s binning at every decision')
    b.step([int(r['step']) for r in glob], [1 if r['scope'] == 'per-box' else 0 for r in glob], where='post')
    b.set_yticks([0, 1])
    b.set_yticklabels(['global', 'per-box'])
    b.set_xlabel('step')
    fig.tight_layout()
    fig.savefig(out, dpi=130)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--csv', required=True)
    p.add_argument('--decisions', action='append', default=[], help='LABEL=decisions.csv')
    a = p.parse_args()
    rows = load(a.csv)
    here = os.path.dirname(a.csv)
    tables(rows, os.path.join(here, 'tables.md'))
    time_figure(rows, os.path.join(here, 'time_per_step.png'))
    for item in a.decisions:
        label, path = item.split('=', 1)
        decisions_figure(label, path, os.path.join(here, f'decisions-{label}.png'))


if __name__ == '__main__':
    main()
