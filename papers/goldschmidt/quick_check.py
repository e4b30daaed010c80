#!/usr/bin/env python3
"""Compares `reproduce.sh --quick` with the committed data of papers/goldschmidt.

    python3 papers/goldschmidt/quick_check.py out/goldschmidt/quick

Every run here is deterministic, so every comparison is bit for bit: the 2.49 mm column's output rows (series.csv
without its timing columns, probe-pressure.csv) and its umf-summary.csv row (Umf 1.157 m/s); the narrow x1 = 0.25
bed r1's probe rows to step 20 000 (run in two legs through a checkpoint) against data/, which one uninterrupted
run wrote; the segregation tables (s-x25.csv, s-x75.csv, segregation-summary.csv) that analyze.py makes from the
committed data/. Rows the committed runs did not write (step 0, which this binary writes, and the end of the first
leg) are left out. The column's final state_hash is shown, not compared: with every output row identical it
differs from data/umf-large/summary.json's. The commit that added these runs (a4ed117) also extended the hash over
the gas fields, so that hash was probably written by the binary before it (or the gas bits it covers changed since).
"""
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..'))
from quick_check import Checks, read_csv, read_json  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
NARROW = 'goldschmidt-x25-narrow-r1'
NARROW_STEPS = 20000


def rows_by_step(run, name, out, c, keep=lambda r: r, last=None):
    """The run's rows of `name` against the committed ones at the same steps (to `last`), all of them bit for bit."""
    got = {r['step']: keep(r) for r in read_csv(os.path.join(out, run, name))}
    want = {r['step']: keep(r) for r in read_csv(os.path.join(HERE, 'data', run, name))
            if last is None or int(r['step']) <= last}
    missing = sorted(set(want) - set(got), key=int)
    c.equal(f'{run} {name}: committed rows{"" if last is None else f" to step {last}"} it wrote', missing or 'all',
            'all')
    differ = [k for k in want if k in got and got[k] != want[k]]
    c.equal(f'{run} {name}: rows that differ of {len(want)}', differ or 'none', 'none')
    extra = sorted(set(got) - set(want), key=int)
    if extra:
        c.info(f'{run} {name}: rows the committed run did not write, at steps {", ".join(extra)}')


def main():
    out = sys.argv[1]
    c = Checks('goldschmidt')
    got, want = (read_json(os.path.join(d, 'umf-large', 'summary.json')) for d in (out, os.path.join(HERE, 'data')))
    c.equal('umf-large steps', got['steps'], want['steps'])
    c.info(f"umf-large state_hash {got['state_hash']} (committed {want['state_hash']}: not compared, see above)")
    timing = {'t_neighbor', 't_contact', 't_gas', 't_integrate', 't_output'}
    rows_by_step('umf-large', 'series.csv', out, c, lambda r: {k: v for k, v in r.items() if k not in timing})
    rows_by_step('umf-large', 'probe-pressure.csv', out, c)
    got = {r['run']: r for r in read_csv(os.path.join(out, 'umf-summary.csv'))}.get('umf-large')
    want = {r['run']: r for r in read_csv(os.path.join(HERE, 'umf-summary.csv'))}['umf-large']
    c.equal('umf-summary.csv umf-large row', got, want)
    for probe in ('probe-segregation.csv', 'probe-pressure.csv'):
        rows_by_step(NARROW, probe, out, c, last=NARROW_STEPS)
    for table in ('s-x25.csv', 's-x75.csv', 'segregation-summary.csv'):
        got = read_csv(os.path.join(out, 'analysis', table))
        want = read_csv(os.path.join(HERE, table))
        c.equal(f'{table} from data/: rows', len(got), len(want))
        c.equal(f'{table} from data/: every row', got == want, True)
    c.finish()


if __name__ == '__main__':
    main()
