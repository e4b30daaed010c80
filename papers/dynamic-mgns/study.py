#!/usr/bin/env python3
"""Static vs dynamic MGNS: every experiment benched with the single grid, the static per-species
multi-grid, every binning strategy statically, and the dynamic controller; one CSV row per run.

Each scene is run by `polydem bench` (all strategies from the same initial state, interleaved
repetitions, best kept, one untimed warm-up step), 1 thread. Standard library only.

    python3 papers/dynamic-mgns/study.py --scene segregated-column=out/dynamic-mgns/warm/segregated-column/segregated-column-warm.toml \
        --steps 2000 --repeat 6 --csv papers/dynamic-mgns/results.csv
"""
import argparse
import csv
import json
import os
import subprocess
import tempfile

STRATEGIES = [
    'single-grid',
    'multi-grid',
    'multi-grid:single',
    'multi-grid:per-species',
    'multi-grid:geometric',
    'multi-grid:equal-count',
    'multi-grid:litmus',
    'multi-grid:quantile',
    'multi-grid:optimal',
    'dynamic',
    'dynamic:litmus',
]

COLUMNS = ['scene', 'strategy', 'particles', 'steps', 'threads', 'repeats', 'ms_per_step', 'median_ms_per_step',
           'interval_lo_ms', 'interval_hi_ms', 'interval_confidence', 'load_before', 'load_after',
           'neighbor_ms', 'force_ms', 'integrate_ms', 'list_pairs', 'candidate_tests', 'rebuilds', 'contacts',
           'state_hash', 'boxes', 'box_dims', 'controls', 'regrids', 'boxed_builds', 'builds', 'trial_builds',
           'overhead_s', 'final_types', 'note']


def bench(polydem, scene, strategies, steps, repeat, threads):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, 'bench.json')
        cmd = [polydem, 'bench', scene, '--neighbor', ','.join(strategies), '--steps', str(steps), '--repeat',
               str(repeat), '--threads', str(threads), '--json', out]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            return json.load(f)


def rows(label, report, note):
    load = report['load_average_1min']
    for r in report['strategies']:
        c = r.get('controller') or {}
        st = r['stage_seconds']
        types = c.get('final_types') or []
        yield {
            'scene': label, 'strategy': r['neighbor'], 'particles': r['particles'], 'steps': r['steps'],
            'threads': r['threads'], 'repeats': r['repeats'], 'ms_per_step': r['seconds_per_step'] * 1e3,
            'median_ms_per_step': r['median_seconds_per_step'] * 1e3,
            'interval_lo_ms': r['wall_per_step']['interval'][0] * 1e3,
            'interval_hi_ms': r['wall_per_step']['interval'][1] * 1e3,
            'interval_confidence': r['wall_per_step']['interval_confidence'],
            'load_before': load['before'], 'load_after': load['after'], 'neighbor_ms': st['neighbor'] * 1e3,
            'force_ms': st['contact'] * 1e3, 'integrate_ms': st['integrate'] * 1e3,
            'list_pairs': r['neighbor_pairs'], 'candidate_tests': r['candidate_tests'], 'rebuilds': r['rebuilds'],
            'contacts': r['contacts'], 'state_hash': r['state_hash'], 'boxes': c.get('boxes', ''),
            'box_dims': 'x'.join(map(str, c.get('box_dims', []))), 'controls': c.get('controls', ''),
            'regrids': c.get('regrids', ''), 'boxed_builds': c.get('boxed_builds', ''), 'builds': c.get('builds', ''),
            'trial_builds': c.get('trial_builds', ''), 'overhead_s': c.get('overhead_s', ''),
            'final_types': ';'.join(f'{t}x{types.count(t)}' for t in sorted(set(types))), 'note': note,
        }


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--scene', action='append', required=True, help='LABEL=PATH (repeatable)')
    p.add_argument('--strategies', default=','.join(STRATEGIES))
    p.add_argument('--steps', type=int, default=2000)
    p.add_argument('--repeat', type=int, default=2)
    p.add_argument('--threads', type=int, default=1)
    p.add_argument('--polydem', default='target/release/polydem')
    p.add_argument('--csv', required=True)
    p.add_argument('--note', default='')
    a = p.parse_args()
    strategies = [s for s in a.strategies.split(',') if s]
    new = not os.path.exists(a.csv)
    with open(a.csv, 'a', newline='') as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        if new:
            w.writeheader()
        for item in a.scene:
            label, path = item.split('=', 1)
            report = bench(a.polydem, path, strategies, a.steps, a.repeat, a.threads)
            for r in rows(label, report, a.note):
                w.writerow(r)
            f.flush()
            print(f'{label}: done', flush=True)


if __name__ == '__main__':
    main()
