#!/usr/bin/env python3
"""Compares `reproduce.sh --quick` (the rotating drum) with the committed results.csv and decision log.

    python3 papers/dynamic-mgns/quick_check.py out/dynamic-mgns/quick

Bit for bit: every strategy's state_hash, list pairs and rebuilds (deterministic), the per-box run's final
state_hash (the README's c4b016cf225be975, both drum runs) and its decision log on the committed calibration, every
column but the wall-clock measured_before_s and measured_after_s. Within the VMs' ±30% drift:
dynamic / best static and dynamic / best of single grid and per-species MG (ratios of timings taken together).
And analyze.py's tables.md from the committed results.csv, bit for bit.
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from quick_check import Checks, load, read_csv, read_json  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DRIFT = 0.3


def ratios(rows):
    t = {r['strategy']: float(r['ms_per_step']) for r in rows}
    best_static = min(v for k, v in t.items() if k.startswith('multi-grid'))
    return t['dynamic'] / best_static, t['dynamic'] / min(t['single-grid'], t['multi-grid'])


def main():
    out = sys.argv[1]
    c = Checks('dynamic-mgns')
    want = [r for r in read_csv(os.path.join(HERE, 'results.csv')) if r['scene'] == 'rotating-drum']
    got = {r['strategy']: r for r in read_csv(os.path.join(out, 'results.csv')) if r['scene'] == 'rotating-drum'}
    for w in want:
        g = got.get(w['strategy'], {})
        for key in ('state_hash', 'list_pairs', 'rebuilds', 'particles'):
            c.equal(f"rotating-drum {w['strategy']} {key}", g.get(key), w[key])
    if set(got) >= {w['strategy'] for w in want}:
        (gs, gb), (ws, wb) = ratios(list(got.values())), ratios(want)
        c.band('rotating-drum dynamic / best static binning', gs, ws, DRIFT, load())
        c.band('rotating-drum dynamic / best of SG and per-species MG', gb, wb, DRIFT, load())
    run = os.path.join(out, 'runs', 'rotating-drum-per-box')
    c.equal('rotating-drum per-box 40 000 steps state_hash', read_json(os.path.join(run, 'summary.json'))['state_hash'],
            'c4b016cf225be975')
    wall = ('measured_before_s', 'measured_after_s')
    got_d, want_d = ([{k: v for k, v in r.items() if k not in wall} for r in read_csv(path)]
                     for path in (os.path.join(run, 'decisions.csv'),
                                  os.path.join(HERE, 'decisions', 'rotating-drum-perbox.csv')))
    c.equal('rotating-drum per-box: decisions', len(got_d), len(want_d))
    c.equal('rotating-drum per-box: every decision the same but its wall-clock times', got_d == want_d, True)
    with open(os.path.join(out, 'committed', 'tables.md')) as g, open(os.path.join(HERE, 'tables.md')) as w:
        c.equal('tables.md from the committed results.csv', g.read() == w.read(), True)
    c.finish()


if __name__ == '__main__':
    main()
