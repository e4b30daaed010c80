#!/usr/bin/env python3
"""The mixing-layer performance study (seed §5): polydem's four grid strategies and LAMMPS's
`neighbor bin` / `neighbor multi` on the same scenes (make_cases.py), interleaved cell by cell:

    LAMMPS bin, polydem (multi-grid, multi-grid-paper), LAMMPS multi, polydem (single-grid,
    single-grid-paper), and again for a second repetition where asked.

One CSV row per run, appended as soon as the run ends (a killed study resumes where it
stopped: rows already in the CSV are skipped).

    python3 experiments/mixing-layer/study.py --cases out/mixing-layer/warm --lam 1,2,3,4,6,8,10 \\
        --N 20k,50k,100k,200k --csv papers/mgns-cpu/results.csv [--threads 1] [--repeat-cells l1_N20k,...]

Steps per run: the same for every run of a cell, so that all cover the same stretch of the
same trajectory: --steps (300) up to lambda 3, 100 above (where single grids are slow).
single-grid-paper is skipped when its list would exceed --max-pairs entries (Eq. 3; the memory
of this machine). polydem times only the steps after one warm-up step (LAMMPS's loop time also
leaves out its setup).
"""
import argparse
import csv
import json
import os
import re
import subprocess
import tempfile

FIELDS = ['case', 'lam', 'N', 'particles', 'code', 'strategy', 'threads', 'repeat', 'steps', 'ms_per_step',
          'ns_per_particle_step', 'neighbor_ms', 'force_ms', 'integrate_ms', 'comm_ms', 'list_pairs',
          'candidate_tests', 'rebuilds', 'contacts', 'state_hash', 'eq3_predicted', 'note']


def lammps(cases, name, style, steps, lmp):
    """Runs NAME.STYLE.in for `steps` steps; returns (seconds per step, breakdown per step)."""
    text = open(os.path.join(cases, f'{name}.{style}.in')).read()
    text = re.sub(r'^run\s+\d+\s*$', f'run             {steps}', text, count=1, flags=re.M)
    with tempfile.NamedTemporaryFile('w', dir=cases, suffix='.in', delete=False) as f:
        f.write(text)
        path = f.name
    log = path[:-3] + '.log'
    try:
        subprocess.run([lmp, '-in', os.path.basename(path), '-log', os.path.basename(log), '-screen', 'none'],
                       cwd=cases, check=True)
        out = open(log).read()
    finally:
        for q in (path, log):
            if os.path.exists(q):
                os.remove(q)
    loop = float(re.search(r'Loop time of ([0-9.e+-]+) on \d+ procs for (\d+) steps', out).group(1))
    part = {}
    for sec in ('Pair', 'Neigh', 'Comm', 'Modify'):
        m = re.search(rf'^{sec}\s*\|\s*[0-9.e+-]+\s*\|\s*([0-9.e+-]+)', out, flags=re.M)
        part[sec] = float(m.group(1)) / steps if m else float('nan')
    return loop / steps, part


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


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--cases', required=True)
    p.add_argument('--lam', required=True)
    p.add_argument('--N', required=True, help='case suffixes, e.g. 20k,100k,1M')
    p.add_argument('--csv', required=True)
    p.add_argument('--polydem', default='target/release/polydem')
    p.add_argument('--lmp', default='lmp')
    p.add_argument('--threads', type=int, default=1)
    p.add_argument('--strategies', default='all', help='all, or a comma list of polydem strategies')
    p.add_argument('--no-lammps', action='store_true')
    p.add_argument('--steps', type=int, default=300)
    p.add_argument('--repeat-cells', default='', help='cases run twice (both repetitions recorded)')
    p.add_argument('--max-pairs', type=float, default=4e8)
    p.add_argument('--cap-steps', type=int, default=100, help='steps of the cells above lambda 3')
    p.add_argument('--skin-factor', type=float, help='polydem skin = this times the small radius (default: the '
                   "scene's default); recorded in the strategy name")
    a = p.parse_args()
    binary = os.path.abspath(a.polydem)
    done = set()
    if os.path.exists(a.csv):
        done = {(r['case'], r['code'], r['strategy'], r['threads'], r['repeat']) for r in csv.DictReader(open(a.csv))}
    else:
        os.makedirs(os.path.dirname(a.csv) or '.', exist_ok=True)
        with open(a.csv, 'w', newline='') as f:
            csv.DictWriter(f, FIELDS).writeheader()

    def emit(row):
        with open(a.csv, 'a', newline='') as f:
            csv.DictWriter(f, FIELDS).writerow(row)
        print(f"{row['case']:>10} {row['code']:>7} {row['strategy']:>18} x{row['threads']} "
              f"{float(row['ms_per_step']):10.4f} ms/step {row.get('note', '')}", flush=True)

    repeat_cells = set(x for x in a.repeat_cells.split(',') if x)
    for lam in a.lam.split(','):
        for n in a.N.split(','):
            name = f'l{lam}_N{n}'
            info = json.load(open(os.path.join(a.cases, name + '.json')))
            scene = os.path.join(a.cases, name + '.toml')
            lamf = float(lam)
            base = dict(case=name, lam=lam, N=n, particles=info['N'], threads=a.threads)
            cell_steps = a.steps if lamf <= 3 else min(a.steps, a.cap_steps)
            label = ''
            if a.skin_factor:
                label = f' skin {a.skin_factor:g} r_min'
                text = open(scene).read().replace('[neighbor]\n', f'[neighbor]\nskin = {a.skin_factor * info["Rs"]!r}\n')
                scene = os.path.join(a.cases, f'{name}.skin{a.skin_factor:g}.toml')
                open(scene, 'w').write(text)
            fast = ['multi-grid', 'multi-grid-paper']
            slow = [('single-grid', cell_steps), ('single-grid-paper', cell_steps)]
            if a.strategies != 'all':
                keep = a.strategies.split(',')
                fast = [s for s in fast if s in keep]
                slow = [s for s in slow if s[0] in keep]
            for rep in range(2 if name in repeat_cells else 1):
                def run_lammps(style):
                    if a.no_lammps or (name, 'lammps', style, str(a.threads), str(rep)) in done:
                        return
                    steps = cell_steps
                    per, part = lammps(a.cases, name, style, steps, a.lmp)
                    emit(dict(base, code='lammps', strategy=style, repeat=rep, steps=steps, ms_per_step=per * 1e3,
                              ns_per_particle_step=per / info['N'] * 1e9, neighbor_ms=part['Neigh'] * 1e3,
                              force_ms=part['Pair'] * 1e3, integrate_ms=part['Modify'] * 1e3,
                              comm_ms=part['Comm'] * 1e3, note='every 25 steps, skin R_small'))

                def run_polydem(strategies, steps, note=''):
                    todo = [s for s in strategies if (name, 'polydem', s + label, str(a.threads), str(rep)) not in done]
                    if not todo:
                        return
                    rep_json = polydem(binary, scene, todo, steps, a.threads)
                    eq3 = next((q['eq3_predicted'] for q in rep_json['list_ratios'] if q['eq3_predicted']), '')
                    for r in rep_json['strategies']:
                        st = r['stage_seconds']
                        emit(dict(base, code='polydem', strategy=r['neighbor'] + label, repeat=rep, steps=steps,
                                  ms_per_step=r['seconds_per_step'] * 1e3,
                                  ns_per_particle_step=r['ns_per_particle_step'], neighbor_ms=st['neighbor'] * 1e3,
                                  force_ms=st['contact'] * 1e3, integrate_ms=st['integrate'] * 1e3, comm_ms=0,
                                  list_pairs=r['neighbor_pairs'], candidate_tests=r['candidate_tests'],
                                  rebuilds=r['rebuilds'], contacts=r['contacts'], state_hash=r['state_hash'],
                                  eq3_predicted=eq3, note=note))

                run_lammps('bin')
                run_polydem(fast, cell_steps)
                run_lammps('multi')
                for s, steps in slow:
                    if s == 'single-grid-paper' and predicted_pairs_sg_paper(info) > a.max_pairs:
                        if (name, 'polydem', s, str(a.threads), str(rep)) not in done:
                            emit(dict(base, code='polydem', strategy=s, repeat=rep, steps=0, ms_per_step='nan',
                                      note=f'not run: ~{predicted_pairs_sg_paper(info):.2g} list entries (Eq. 3) '
                                           f'exceed {a.max_pairs:.2g}'))
                        continue
                    run_polydem([s], steps)


if __name__ == '__main__':
    main()
