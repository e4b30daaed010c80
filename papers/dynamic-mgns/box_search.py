#!/usr/bin/env python3
"""Where a box's hierarchy pays: the list builds `polydem calibrate` timed (calibration-builds.csv), per gas, on global
grids and on per-box grids of 8, 27 and 64 boxes, binned (the fastest of the binnings timed) against searched top-down
on the gas's hierarchy levels. A per-box figure is the sum of its boxes' seconds (binning and search of every box,
without the halo gathering and list assembly a per-box build adds once). Writes box-search.md.

    python3 papers/dynamic-mgns/box_search.py [--csv calibration-builds.csv] [--out box-search.md]
"""
import argparse
import csv
import itertools
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def builds(path):
    """{(gas, boxes): {'binned': [seconds of each binning], 'hierarchy': [seconds]}} from consecutive rows."""
    out = {}
    with open(path) as f:
        rows = list(csv.DictReader(f))
    key = lambda r: (r['gas'], r['search'], r['grids'], r['boxes'])
    for (gas, search, _, boxes), group in itertools.groupby(rows, key=key):
        kind = 'hierarchy' if 'hierarchy' in search else 'binned'
        out.setdefault((gas, int(boxes)), {'binned': [], 'hierarchy': []})[kind].append(
            sum(float(r['measured_s']) for r in group))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--csv', default=os.path.join(HERE, 'calibration-builds.csv'))
    ap.add_argument('--out', default=os.path.join(HERE, 'box-search.md'))
    a = ap.parse_args()
    b = builds(a.csv)
    lines = ['| gas | boxes | binned (fastest) ms | hierarchy ms | hierarchy / binned | hierarchy / global hierarchy |',
             '|---|---|---|---|---|---|']
    for (gas, boxes), t in sorted(b.items(), key=lambda kv: (kv[0][0], kv[0][1])):
        if not t['hierarchy'] or not t['binned']:
            continue
        binned, hier = min(t['binned']), t['hierarchy'][0]
        where = 'global' if boxes == 0 else str(boxes)
        whole = b[(gas, 0)]['hierarchy'][0]
        lines.append(f'| {gas} | {where} | {binned * 1e3:.3f} | {hier * 1e3:.3f} | {hier / binned:.2f} | '
                     f'{hier / whole:.2f} |')
    with open(a.out, 'w') as f:
        f.write('\n'.join(lines) + '\n')
    print('\n'.join(lines))


if __name__ == '__main__':
    main()
