#!/usr/bin/env python3
"""The closed loop's per-box prediction errors of loop.sh's runs: loop.csv (one row per run) and loop.md.

    python3 papers/dynamic-mgns/psd/loop.py --out DIR SCENE:MODE=decisions.csv ...

An error is the prediction of a box's binning in force after a decision (the proposal's where it regridded)
over the least of the builds the loop measured after it, minus 1, for every decision after the box's first
(whose prediction had no measurement of the box to correct it): analyze.loop_rows.
"""
import argparse
import csv
import os
import sys

import numpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from analyze import load, loop_rows  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--out', required=True)
    p.add_argument('runs', nargs='+', help='SCENE:MODE=decisions.csv')
    a = p.parse_args()
    rows = []
    for item in a.runs:
        label, path = item.split('=', 1)
        scene, mode = label.split(':')
        loop = loop_rows(path)
        boxes = {int(r['box']) for r in load(path) if r['scope'] == 'box'}
        wall = numpy.abs([q / m - 1 for _, _, q, m, _ in loop]) if loop else numpy.array([numpy.nan])
        counted = numpy.abs([q / c - 1 for _, _, q, _, c in loop]) if loop else numpy.array([numpy.nan])
        reverts = sum(r['why'] == 'reverted' for r in load(path))
        # the search of each box at the end (the last row of the box)
        last = {int(r['box']): r['search'] for r in load(path) if r['scope'] == 'box'}
        rows.append(dict(scene=scene, mode=mode, boxes=len(boxes),
                         hierarchy_boxes=sum(s == 'hierarchy' for s in last.values()), box_decisions=len(loop),
                         wall_median=numpy.median(wall), wall_p95=numpy.percentile(wall, 95), wall_max=wall.max(),
                         within_30=numpy.mean(wall <= 0.3), counted_median=numpy.median(counted),
                         counted_max=counted.max(), reverts=reverts))
    with open(os.path.join(a.out, 'loop.csv'), 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        for r in rows:
            w.writerow({k: f'{v:.4f}' if isinstance(v, float) else v for k, v in r.items()})
    lines = ['| scene | costs | boxes | searched as hierarchies at the end | box decisions | predicted / wall-clock − 1: '
             'median, 95th pct, max | within 30% | predicted / counted − 1: median, max | reverts |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in rows:
        lines.append(f"| {r['scene']} | {r['mode']} | {r['boxes']} | {r['hierarchy_boxes']} | {r['box_decisions']} | "
                     f"{r['wall_median']:.3f}, "
                     f"{r['wall_p95']:.3f}, {r['wall_max']:.3f} | {r['within_30'] * 100:.1f}% | "
                     f"{r['counted_median']:.3f}, {r['counted_max']:.3f} | {r['reverts']} |")
    with open(os.path.join(a.out, 'loop.md'), 'w') as f:
        f.write('\n'.join(lines) + '\n')
    print('\n'.join(lines))


if __name__ == '__main__':
    main()
