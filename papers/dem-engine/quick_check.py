#!/usr/bin/env python3
"""Compares `reproduce.sh --quick` with the committed data of papers/dem-engine.

    python3 papers/dem-engine/quick_check.py out/dem-engine/quick

Bit for bit (deterministic): every figure the DEM01 and restitution tests print (each printed line, timings left
out, must be in the committed verification-output.txt), the restitution.csv tables.py makes from them, and the
granular gas's list pairs, rebuilds and contacts after the committed benches' 2000 steps (run here as one run: this
binary's bench adds an untimed warm-up step, so its end state is another one). The state hash is shown, not
compared: the committed benches ran on b11aed9, and the 101 commits to src/ since have changed the step's
floating-point arithmetic (the counts agree, the bits do not; src/hash.rs hashes the same fields for a scene
without gas). Within the VMs' ±30% drift: sampled / resolved ns per particle-step
(1 thread, interleaved benches), and each one's ns per particle-step when the machine is quiet (1-minute load < 2;
on a loaded VM it is shown, not compared).
"""
import glob
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from quick_check import Checks, load, read_csv, read_json  # noqa: E402
from tables import HARNESS  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DRIFT = 0.3
QUIET_LOAD = 2.0  # 1-minute load below which the 2 cores are free enough to compare absolute timings
# lines that are not figures of the physics: timings, the harness's verdicts and summaries, panics' locations
NOISE = re.compile(r'wall time|finished in|Running|Finished|Compiling|^running \d|^failures|^error|^\s*$|^ok$|'
                   r'^FAILED$|^ignored|panicked at|^note:|^\s+\S+$|rerun pass|targets? failed|^warning|^test result|'
                   r'^stack backtrace|^\s+\d+: |^\s+at ')


def strategies(report):
    """The strategies of a `polydem bench --json` report."""
    return report['strategies']


def figures(path):
    """The lines a test printed, each apart from the harness's "test NAME ... " it can follow."""
    with open(path) as f:
        lines = [HARNESS.sub('', l.rstrip('\n')) for l in f]
    return [l for l in lines if not NOISE.search(l)]


def best(pattern):
    """The strategy of the fastest repetition over the bench JSON files matching `pattern`."""
    runs = [strategies(read_json(p))[0] for p in sorted(glob.glob(pattern))]
    return min(runs, key=lambda s: s['seconds_per_step']), runs


def main():
    out = sys.argv[1]
    c = Checks('dem-engine')
    committed = set(figures(os.path.join(HERE, 'verification-output.txt')))
    got = figures(os.path.join(out, 'verification-output.txt'))
    c.equal('DEM01 and restitution tests: printed figures', len(got) > 40, True)
    c.equal('printed figures not in the committed verification-output.txt', [l for l in got if l not in committed] or
            'none', 'none')
    got, want = (read_csv(os.path.join(d, 'restitution.csv')) for d in (out, HERE))
    c.equal('restitution.csv from the tests: rows', len(got), len(want))
    c.equal('restitution.csv from the tests: rows that differ', [g for g, w in zip(got, want) if g != w] or 'none',
            'none')
    ns = {}
    for timing in ('resolved', 'sampled'):
        want = strategies(read_json(os.path.join(HERE, f'bench-granular-gas-{timing}-1thread.json')))[0]
        # the committed bench's 2000 steps from the scene's start, as one run (this binary's bench adds a warm-up step)
        run = read_json(os.path.join(out, f'run-{timing}', 'summary.json'))
        for key in ('particles', 'neighbor_pairs', 'rebuilds', 'contacts'):
            c.equal(f'granular gas {timing}, 2000 steps: {key}', run[key], want[key])
        c.info(f"granular gas {timing}, 2000 steps: state_hash {run['state_hash']} (committed bench "
               f"{want['state_hash']}: not compared, see above)")
        fastest, runs = best(os.path.join(out, f'bench-granular-gas-{timing}-1thread-*.json'))
        c.equal(f'granular gas {timing}: benches ending on one state_hash', len({r['state_hash'] for r in runs}), 1)
        ns[timing] = (fastest['ns_per_particle_step'], want['ns_per_particle_step'])
        label = f'granular gas {timing} 1 thread ns per particle-step (best of {len(runs)} x {fastest["repeats"]})'
        if float(load().split()[0]) < QUIET_LOAD:
            c.band(label, *ns[timing], DRIFT, load())
        else:
            cpu = fastest['cpu_seconds_per_step'] / fastest['particles'] * 1e9
            c.info(f'{label}: {ns[timing][0]:.4g} (committed {ns[timing][1]:.4g}); not compared at load {load()} '
                   f'(the 2 cores shared: the committed figure was taken with them free); CPU time {cpu:.4g} ns')
    c.band('granular gas sampled / resolved ns per particle-step (1 thread, taken together)',
           ns['sampled'][0] / ns['resolved'][0], ns['sampled'][1] / ns['resolved'][1], DRIFT, load())
    c.finish()


if __name__ == '__main__':
    main()
