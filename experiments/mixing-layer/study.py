#!/usr/bin/env python3
"""The mixing-layer performance study (seed §5): polydem's grid strategies and LAMMPS's
`neighbor bin` / `neighbor multi` on the same scenes (make_cases.py), interleaved cell by cell.

LAMMPS runs at its tuned settings first (gen.py's `*_tuned`: skin R_small/4, `*_tuned_half`:
R_small/2, both `neigh_modify every 1 delay 0 check yes`), then with the old inputs (`bin`,
`multi`: skin R_small, `every 25 delay 0 check no`), kept as a second, labelled column; the
`note` column of every row states the skin and rebuild rule of the run. polydem's multi-grid runs
at each --skin-factor (skin = factor x R_small; rebuild when a particle has moved half the skin).

Every repetition is a round over all runs of the cell (each a fresh process), so that the
machine's drift spreads over all of them alike:

    for each cell: for rep in 0..R-1: LAMMPS style 1, polydem run 1, LAMMPS style 2, ...

One CSV row per run, appended as soon as the run ends (a killed study resumes where it
stopped: rows already in the CSV are skipped).

    python3 experiments/mixing-layer/study.py --cases out/mixing-layer/warm --lam 1,2,4,8 \\
        --N 20k --csv papers/mgns-cpu/tuned.csv --repeats 5 --steps 1000 --skin-factor default,0.5

Steps per run: --steps for LAMMPS and multi-grid, the same for every such run of a cell so that
all cover the same stretch of the same trajectory (default 300 up to lambda 3, --cap-steps above);
--slow-steps / --paper-steps for single-grid / single-grid-paper where those would be too slow.
single-grid-paper is skipped when its list would exceed --max-pairs entries (Eq. 3; the memory
of this machine). polydem times only the steps after one warm-up step (LAMMPS's loop time also
leaves out its setup).
"""
import argparse
import csv
import json
import math
import os
import re
import subprocess
import tempfile

FIELDS = ['case', 'lam', 'N', 'particles', 'code', 'strategy', 'threads', 'repeat', 'steps', 'ms_per_step',
          'cpu_ms_per_step',
          'ns_per_particle_step', 'neighbor_ms', 'force_ms', 'integrate_ms', 'comm_ms', 'list_pairs',
          'candidate_tests', 'rebuilds', 'contacts', 'state_hash', 'eq3_predicted', 'note', 'loadavg']


def lammps(cases, name, style, steps, lmp, ranks=1):
    """Runs NAME.STYLE.in for `steps` steps on `ranks` MPI ranks; returns (wall seconds per step, breakdown per
    step, CPU seconds per step of all ranks: the loop time times LAMMPS's mean "% CPU use" times the ranks, the
    steadier measure on a shared machine)."""
    text = open(os.path.join(cases, f'{name}.{style}.in')).read()
    text = re.sub(r'^run\s+\d+\s*$', f'run             {steps}', text, count=1, flags=re.M)
    with tempfile.NamedTemporaryFile('w', dir=cases, suffix='.in', delete=False) as f:
        f.write(text)
        path = f.name
    log = path[:-3] + '.log'
    try:
        mpi = ['mpirun', '--allow-run-as-root', '-np', str(ranks)] if ranks > 1 else []
        subprocess.run(mpi + [lmp, '-in', os.path.basename(path), '-log', os.path.basename(log), '-screen', 'none'],
                       cwd=cases, check=True)
        out = open(log).read()
    finally:
        for q in (path, log):
            if os.path.exists(q):
                os.remove(q)
    loop = float(re.search(r'Loop time of ([0-9.e+-]+) on \d+ procs for (\d+) steps', out).group(1))
    cpu = float(re.search(r'([0-9.]+)% CPU use', out).group(1)) / 100 * loop / steps * ranks
    part = {}
    for sec in ('Pair', 'Neigh', 'Comm', 'Modify'):
        m = re.search(rf'^{sec}\s*\|\s*[0-9.e+-]+\s*\|\s*([0-9.e+-]+)', out, flags=re.M)
        part[sec] = float(m.group(1)) / steps if m else float('nan')
    return loop / steps, part, cpu


def polydem(binary, scene, strategies, steps, threads):
    with tempfile.NamedTemporaryFile(suffix='.json', delete=False) as f:
        path = f.name
    try:
        subprocess.run([binary, 'bench', scene, '--neighbor', ','.join(strategies), '--steps', str(steps),
                        '--repeat', '1', '--threads', str(threads), '--json', path], check=True,
                       stdout=subprocess.DEVNULL)
        return json.load(open(path))
    finally:
        os.remove(path)


def predicted_pairs_sg_paper(info):
    """Eq. (3)'s N_SG for the whole domain (homogeneous estimate), to decide what fits."""
    L3 = info['L'] ** 3
    vol = lambda r: 4.0 / 3.0 * 3.141592653589793 * r ** 3
    phi_l, phi_s = info['NL'] * vol(info['RL']) / L3, info['Ns'] * vol(info['Rs']) / L3
    return 13.5 * info['N'] * (phi_l + phi_s * info['lam'] ** 3)


LAMMPS_SETTINGS = {'': 'skin R_small, every 25 steps, check no',
                   '_tuned': 'skin R_small/4, every 1 step, check yes',
                   '_tuned_half': 'skin R_small/2, every 1 step, check yes'}


def lammps_note(style):
    """The skin and rebuild rule of a gen.py input variant (bin, bin_tuned, multi_tuned_half, ...)."""
    return LAMMPS_SETTINGS[style[style.index('_'):] if '_' in style else '']


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--cases', required=True)
    p.add_argument('--lam', required=True)
    p.add_argument('--N', required=True, help='case suffixes, e.g. 20k,100k,1M')
    p.add_argument('--csv', required=True)
    p.add_argument('--polydem', default='target/release/polydem')
    p.add_argument('--lmp', default='lmp')
    p.add_argument('--threads', type=int, default=1, help="polydem's threads and LAMMPS's MPI ranks (mpirun -np)")
    p.add_argument('--strategies', default='all', help='all, or a comma list of polydem strategies')
    p.add_argument('--lammps-styles', default='bin_tuned,bin_tuned_half,multi_tuned,multi_tuned_half,bin,multi',
                   help="gen.py's input variants, tuned first, the old ones (bin, multi) as the second column")
    p.add_argument('--no-lammps', action='store_true')
    p.add_argument('--steps', type=int, default=300)
    p.add_argument('--slow-steps', type=int, help='steps of the single-grid runs (default: the cell\'s steps)')
    p.add_argument('--paper-steps', type=int, help='steps of the single-grid-paper runs (default: the cell\'s)')
    p.add_argument('--repeats', type=int, default=1, help='rounds over the runs of every cell')
    p.add_argument('--repeat-cells', default='', help='cases run at least twice (both repetitions recorded)')
    p.add_argument('--max-pairs', type=float, default=4e8)
    p.add_argument('--cap-steps', type=int, default=100, help='steps of the cells above lambda 3')
    p.add_argument('--skin-factor', default='', help='comma list: polydem skin = factor x the small radius, one '
                   "multi-grid run each; `default`: the scene's own (R_small/4, no label); the other strategies run "
                   'at the first; recorded in the strategy name')
    a = p.parse_args()
    binary = os.path.abspath(a.polydem)
    done, fields = set(), FIELDS
    if os.path.exists(a.csv):
        rows = csv.DictReader(open(a.csv))
        done = {(r['case'], r['code'], r['strategy'], r['threads'], r['repeat']) for r in rows}
        fields = rows.fieldnames  # an older CSV without the loadavg column keeps its own
    else:
        os.makedirs(os.path.dirname(a.csv) or '.', exist_ok=True)
        with open(a.csv, 'w', newline='') as f:
            csv.DictWriter(f, FIELDS).writeheader()

    def emit(row):
        # the 1-minute load average as the run ends: other jobs share this machine
        row['loadavg'] = open('/proc/loadavg').read().split()[0]
        with open(a.csv, 'a', newline='') as f:
            csv.DictWriter(f, fields, extrasaction='ignore').writerow(row)
        print(f"{row['case']:>10} {row['code']:>7} {row['strategy']:>24} x{row['threads']} r{row['repeat']} "
              f"{float(row['ms_per_step']):10.4f} ms/step {row.get('note', '')}", flush=True)

    repeat_cells = set(x for x in a.repeat_cells.split(',') if x)
    styles = [] if a.no_lammps else [s for s in a.lammps_styles.split(',') if s]
    factors = [None if x == 'default' else float(x) for x in a.skin_factor.split(',') if x] or [None]
    for lam in a.lam.split(','):
        for n in a.N.split(','):
            name = f'l{lam}_N{n}'
            info = json.load(open(os.path.join(a.cases, name + '.json')))
            lamf = float(lam)
            base = dict(case=name, lam=lam, N=n, particles=info['N'], threads=a.threads)
            cell_steps = a.steps if lamf <= 3 else min(a.steps, a.cap_steps)

            def scene_at(factor):
                """The case's scene at skin factor x R_small, and the label its strategies carry."""
                scene = os.path.join(a.cases, name + '.toml')
                if factor is None:
                    return scene, ''
                text = open(scene).read().replace('[neighbor]\n', f'[neighbor]\nskin = {factor * info["Rs"]!r}\n')
                scene = os.path.join(a.cases, f'{name}.skin{factor:g}.toml')
                open(scene, 'w').write(text)
                return scene, f' skin {factor:g} r_min'

            # (strategy, scene, label, steps): multi-grid at every skin, the rest at the first one
            runs = []
            keep = None if a.strategies == 'all' else a.strategies.split(',')
            for k, factor in enumerate(factors):
                scene, label = scene_at(factor)
                for s, steps in [('multi-grid', cell_steps), ('multi-grid-paper', cell_steps),
                                 ('single-grid', a.slow_steps or cell_steps),
                                 ('single-grid-paper', a.paper_steps or cell_steps)]:
                    if (keep is None or s in keep) and (k == 0 or s == 'multi-grid'):
                        runs.append((s, scene, label, steps))

            def run_lammps(style, rep):
                if (name, 'lammps', style, str(a.threads), str(rep)) in done:
                    return
                per, part, cpu = lammps(a.cases, name, style, cell_steps, a.lmp, a.threads)
                emit(dict(base, code='lammps', strategy=style, repeat=rep, steps=cell_steps, ms_per_step=per * 1e3,
                          cpu_ms_per_step=cpu * 1e3,
                          ns_per_particle_step=per / info['N'] * 1e9, neighbor_ms=part['Neigh'] * 1e3,
                          force_ms=part['Pair'] * 1e3, integrate_ms=part['Modify'] * 1e3,
                          comm_ms=part['Comm'] * 1e3, note=lammps_note(style)))

            def run_polydem(s, scene, label, steps, rep):
                if (name, 'polydem', s + label, str(a.threads), str(rep)) in done:
                    return
                if s == 'single-grid-paper' and predicted_pairs_sg_paper(info) > a.max_pairs:
                    emit(dict(base, code='polydem', strategy=s + label, repeat=rep, steps=0, ms_per_step='nan',
                              note=f'not run: ~{predicted_pairs_sg_paper(info):.2g} list entries (Eq. 3) '
                                   f'exceed {a.max_pairs:.2g}'))
                    return
                rep_json = polydem(binary, scene, [s], steps, a.threads)
                eq3 = next((q['eq3_predicted'] for q in rep_json['list_ratios'] if q['eq3_predicted']), '')
                for r in rep_json['strategies']:
                    st = r['stage_seconds']
                    emit(dict(base, code='polydem', strategy=r['neighbor'] + label, repeat=rep, steps=steps,
                              ms_per_step=r['seconds_per_step'] * 1e3,
                              cpu_ms_per_step=(r.get('cpu_seconds_per_step') or math.nan) * 1e3,
                              ns_per_particle_step=r['ns_per_particle_step'], neighbor_ms=st['neighbor'] * 1e3,
                              force_ms=st['contact'] * 1e3, integrate_ms=st['integrate'] * 1e3, comm_ms=0,
                              list_pairs=r['neighbor_pairs'], candidate_tests=r['candidate_tests'],
                              rebuilds=r['rebuilds'], contacts=r['contacts'], state_hash=r['state_hash'],
                              eq3_predicted=eq3))

            # one round: LAMMPS and polydem runs alternate, so neither code gets the quiet minutes
            order = []
            for k in range(max(len(styles), len(runs))):
                order += [('lammps', styles[k])] if k < len(styles) else []
                order += [('polydem', runs[k])] if k < len(runs) else []
            for rep in range(max(a.repeats, 2 if name in repeat_cells else 1)):
                for code, what in order:
                    if code == 'lammps':
                        run_lammps(what, rep)
                    else:
                        run_polydem(*what, rep)


if __name__ == '__main__':
    main()
