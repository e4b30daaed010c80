#!/usr/bin/env python3
"""The side-by-side timing of papers/dem-engine: LAMMPS and polydem on the lattice start of the
lambda = 1, N = 20k mixing layer, 1 thread, interleaved rounds (each run a fresh process):

    LAMMPS bin_tuned, polydem resolved, LAMMPS bin_tuned_half, polydem sampled, LAMMPS multi_tuned,
    LAMMPS multi_tuned_half, LAMMPS bin (the old input: skin R_small, every 25 steps, no check)

One row per run into --csv (study.py's columns), then the table of medians with their order-statistic
interval into --table. From the repository root, after the case is made (README.md here):

    python3 experiments/lammps-l1/side_by_side.py --case out/lammps-l1 --csv experiments/lammps-l1/tuned.csv \\
        --table experiments/lammps-l1/tables.md --repeats 6
"""
import argparse
import csv
import os
import sys

sys.dont_write_bytecode = True  # the imports below leave no __pycache__ in the tree
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'experiments', 'mixing-layer'))
sys.path.insert(0, os.path.join(ROOT, 'papers', 'mgns-cpu'))
import study  # noqa: E402  (the runners and the CSV columns)
from analyze import median, median_ci  # noqa: E402  (the statistics of papers/mgns-cpu)

HERE = os.path.join(ROOT, 'experiments', 'lammps-l1')
POLYDEM = {'resolved': 'l1-N20k.toml', 'sampled': 'l1-N20k-sampled.toml'}
ORDER = ['bin_tuned', 'resolved', 'bin_tuned_half', 'sampled', 'multi_tuned', 'multi_tuned_half', 'bin']


def label(what):
    """The strategy column of a run: polydem's neighbor strategy and timing, or LAMMPS's input variant."""
    return f'single-grid {what}' if what in POLYDEM else what


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--case', required=True, help="gen.py's folder of l1_N20k (data file and inputs)")
    p.add_argument('--csv', required=True)
    p.add_argument('--table', required=True)
    p.add_argument('--repeats', type=int, default=6)
    p.add_argument('--steps', type=int, default=1000)
    p.add_argument('--polydem', default='target/release/polydem')
    p.add_argument('--lmp', default='lmp')
    a = p.parse_args()
    binary = os.path.abspath(a.polydem)
    if not os.path.exists(a.csv):
        with open(a.csv, 'w', newline='') as f:
            csv.DictWriter(f, study.FIELDS).writeheader()
    done = {(r['strategy'], r['repeat']) for r in csv.DictReader(open(a.csv))}
    for rep in range(a.repeats):
        for what in ORDER:
            if (label(what), str(rep)) in done:
                continue
            row = dict(case='l1_N20k', lam=1, N='20k', particles=20160, threads=1, repeat=rep, steps=a.steps)
            if what in POLYDEM:
                r = study.polydem(binary, os.path.join(HERE, POLYDEM[what]), ['single-grid'], a.steps, 1)['strategies'][0]
                row.update(code='polydem', strategy=label(what), ms_per_step=r['seconds_per_step'] * 1e3,
                           cpu_ms_per_step=r['cpu_seconds_per_step'] * 1e3, rebuilds=r['rebuilds'],
                           contacts=r['contacts'], state_hash=r['state_hash'], note='skin R/4')
            else:
                per, part, cpu = study.lammps(a.case, 'l1_N20k', what, a.steps, a.lmp)
                row.update(code='lammps', strategy=what, ms_per_step=per * 1e3, cpu_ms_per_step=cpu * 1e3,
                           neighbor_ms=part['Neigh'] * 1e3, force_ms=part['Pair'] * 1e3, note=study.lammps_note(what))
            row['loadavg'] = open('/proc/loadavg').read().split()[0]
            with open(a.csv, 'a', newline='') as f:
                csv.DictWriter(f, study.FIELDS).writerow(row)
            print(f"r{rep} {row['strategy']:>24} {row['ms_per_step']:8.3f} ms/step (CPU {row['cpu_ms_per_step']:.3f})",
                  flush=True)

    runs = {}
    for r in csv.DictReader(open(a.csv)):
        runs.setdefault(r['strategy'], []).append(r)
    n = min(len(v) for v in runs.values())
    cov = median_ci([0.0] * n)[2]
    loads = [float(r['loadavg']) for v in runs.values() for r in v]
    out = [f'| code | settings | repeats | ms/step, median [{cov:.1%} interval] | minimum | CPU ms/step, median | '
           'ns per particle-step (median) |', '|---|---|---|---|---|---|---|']
    for what in ORDER:
        w = [float(r['ms_per_step']) for r in runs[label(what)]]
        c = [float(r['cpu_ms_per_step']) for r in runs[label(what)]]
        lo, hi, _ = median_ci(w)
        name = f'polydem single-grid, {what} timing' if what in POLYDEM else f'LAMMPS {what}'
        settings = 'skin R/4, rebuild at half the skin' if what in POLYDEM else study.lammps_note(what)
        out.append(f'| {name} | {settings} | {len(w)} | {median(w):.3f} [{lo:.3f}, {hi:.3f}] | {min(w):.3f} | '
                   f'{median(c):.3f} | {median(w) / 20160 * 1e6:.1f} |')
    out.append(f'\n{a.steps} steps per run from the lattice start, 1 thread; 1-minute load average as the runs ended '
               f'{min(loads):.1f}-{max(loads):.1f} on the 2-core machine (other jobs shared it).')
    open(a.table, 'w').write('\n'.join(out) + '\n')
    print('\n'.join(out))


if __name__ == '__main__':
    main()
