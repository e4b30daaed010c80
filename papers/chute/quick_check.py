#!/usr/bin/env python3
"""Compares `reproduce.sh --quick` (infinite chute, 29 deg, packing 1, to 0.25 s, and its bench) with the
committed data.

    python3 papers/chute/quick_check.py out/chute/quick

Bit for bit (the runs are deterministic): the mean heights and speed of every snapshot against infinite_series.csv,
and every strategy's state_hash, list pairs and rebuilds against data/cpu-inf-29-s1-t0.250.json. Within the VMs'
±30% drift: the speedups over the single grid of the step and of one build alone, and multi-grid over the seed's
single grid (ratios of timings taken in one interleaved bench), against bench.csv; the dynamic controller's build
alone is shown, not compared (its binning is chosen from the timings it measures, so a loaded VM changes what it
times).
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from quick_check import Checks, load, read_csv, read_json  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
CASE = 'cpu-inf-29-s1-t0.250'
DRIFT = 0.3


def main():
    out = sys.argv[1]
    c = Checks('chute')
    # the committed runs wrote no snapshot at step 0; this binary does, and it is left out here
    got = [r for r in read_csv(os.path.join(out, 'infinite_series.csv')) if float(r['time']) > 0]
    want = {r['time']: r for r in read_csv(os.path.join(HERE, 'infinite_series.csv'))
            if r['theta'] == '29' and r['seed'] == '1' and float(r['time']) <= 0.2501}
    c.equal('infinite 29 deg s1: snapshot times to 0.25 s', [g['time'] for g in got], sorted(want, key=float))
    for g in got:
        w = want.get(g['time'], {})
        for key in ('y1', 'y2', 'y3', 'ux_mean'):
            c.equal(f"infinite 29 deg s1 t = {float(g['time']):.3f} s {key}", g[key], w.get(key))
    got = {r['neighbor']: r for r in read_csv(os.path.join(out, 'bench.csv')) if r['case'] == CASE}
    want = {r['neighbor']: r for r in read_csv(os.path.join(HERE, 'bench.csv')) if r['case'] == CASE}
    for name, w in want.items():
        g = got.get(name, {})
        for key in ('particles', 'state_hash', 'list_pairs', 'rebuilds'):
            c.equal(f'bench {CASE} {name} {key}', g.get(key), w[key])
        if name == 'single-grid' or name not in got:
            continue
        for key in ('cpu_speedup_over_single_grid', 'build_speedup_over_single_grid'):
            label, got_v, want_v = f'bench {CASE} {name} {key}', float(g[key]), float(w[key])
            if name == 'dynamic' and key == 'build_speedup_over_single_grid':
                # the controller picks its binning from the build times it measures, so on a loaded VM it can end
                # on another one (1 type instead of 2: 5.7x the candidate tests) and the build alone then times
                # that binning: shown, not compared
                got_t, want_t = ({s['neighbor']: (s['controller'] or {}).get('final_types')
                                  for s in read_json(os.path.join(d, f'{CASE}.json'))['strategies']}['dynamic']
                                 for d in (out, os.path.join(HERE, 'data')))
                c.info(f'{label}: {got_v:.4g} (committed {want_v:.4g}); types per box the controller chose from its '
                       f'timings: {got_t} (committed {want_t})')
                continue
            c.band(label, got_v, want_v, DRIFT, load())
    if 'multi-grid' in got:
        c.band(f'bench {CASE} multi-grid cpu_speedup_over_single_grid_paper',
               float(got['multi-grid']['cpu_speedup_over_single_grid_paper']),
               float(want['multi-grid']['cpu_speedup_over_single_grid_paper']), DRIFT, load())
    c.finish()


if __name__ == '__main__':
    main()
