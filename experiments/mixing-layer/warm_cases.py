#!/usr/bin/env python3
"""Advances cases written by make_cases.py by --steps with polydem (multi-grid: every strategy
gives the same bits, so the fastest one prepares the state) and writes them as new cases of the
same names: the polydem scene reading the state CSV, and the LAMMPS data file and inputs, so both
codes start the study from a colliding state instead of the initial lattice, where nothing
touches yet. Tangential histories restart from zero in both codes.

    python3 experiments/mixing-layer/warm_cases.py --cases out/mixing-layer/cases --out out/mixing-layer/warm \\
        --names l1_N20k,l8_N100k --steps 2000

The warming runs go to OUT/warm-NAME and replace what an earlier call left there (--overwrite).
"""
import argparse
import csv
import glob
import os
import shutil
import subprocess


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--cases', required=True)
    p.add_argument('--out', required=True)
    p.add_argument('--names', required=True)
    p.add_argument('--steps', type=int, default=2000)
    p.add_argument('--polydem', default='target/release/polydem')
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    binary = os.path.abspath(a.polydem)
    for name in a.names.split(','):
        src = os.path.join(a.cases, name)
        run_dir = os.path.join(a.out, f'warm-{name}')
        subprocess.run([binary, 'run', src + '.toml', '--steps', str(a.steps), '--neighbor', 'multi-grid',
                        '--out', run_dir, '--overwrite', '--write-state'], check=True,
                       stderr=subprocess.DEVNULL)
        dst = os.path.join(a.out, name)
        shutil.copy(os.path.join(run_dir, 'state.csv'), dst + '.csv')
        # every LAMMPS input gen.py wrote (bin, multi and their tuned variants) reads NAME.data
        for path in [src + '.json'] + glob.glob(glob.escape(src) + '.*.in'):
            shutil.copy(path, dst + path[len(src):])
        scene = open(src + '.toml').read().replace('[run]\n', '[run]\nmax_initial_overlap = 0.3\n')
        scene = scene.replace('# Mixing layer', f'# Warmed by {a.steps} polydem steps (warm_cases.py). Mixing layer', 1)
        open(dst + '.toml', 'w').write(scene)
        box = next(l.split()[1] for l in open(src + '.data') if l.rstrip().endswith('xlo xhi'))
        rows = list(csv.DictReader(open(dst + '.csv')))
        with open(dst + '.data', 'w') as f:
            f.write(f'LAMMPS data: {name} after {a.steps} polydem steps\n\n{len(rows)} atoms\n2 atom types\n\n')
            f.write(f'0 {box} xlo xhi\n0 {box} ylo yhi\n0 {box} zlo zhi\n\nAtoms # sphere\n\n')
            for k, r in enumerate(rows):
                t = 1 if r['species'] == 'large' else 2
                f.write(f"{k + 1} {t} {repr(2 * float(r['radius']))} 2500 {r['x']} {r['y']} {r['z']}\n")
            f.write('\nVelocities\n\n')
            for k, r in enumerate(rows):
                f.write(f"{k + 1} {r['vx']} {r['vy']} {r['vz']} {r['wx']} {r['wy']} {r['wz']}\n")
        print(f'{name}: warmed by {a.steps} steps', flush=True)


if __name__ == '__main__':
    main()
