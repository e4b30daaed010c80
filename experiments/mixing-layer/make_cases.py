#!/usr/bin/env python3
"""Writes the mixing-layer cases for polydem and LAMMPS from one initial state.

For every (lambda, N) it runs gen.py (the layered bidisperse scene as a LAMMPS data file plus
`neighbor bin` / `neighbor multi` inputs and a JSON of every parameter), then converts the data
file into the CSV polydem reads and writes a polydem scene with the same contact law
(`lammps-granular`: hooke + linear_history + damping velocity, the same eta_n per pair, kt,
x_gammat, mu), the same time step and the same velocity-Verlet integration, so both codes start
from bit-identical positions and velocities (the CSV keeps every digit of the data file).

    target/venv/bin/python experiments/mixing-layer/make_cases.py --lam 1,4,8 --N 20000 \\
        --outdir out/mixing-layer/cases

needs numpy and scipy for gen.py (from the repository root: python3 -m venv target/venv &&
target/venv/bin/pip install numpy scipy, then run this script with target/venv/bin/python).
--outdir is made if missing.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def case_name(lam, n):
    tag = f'{n // 1000000}M' if n >= 1000000 and n % 1000000 == 0 else f'{round(n / 1000)}k'
    return f'l{lam:g}_N{tag}'


def read_data(path):
    """Returns (box edge as written, [(type, diameter, x, y, z)], {id: (vx, vy, vz, wx, wy, wz)}), all
    numbers kept as the strings of the data file so that no digit is lost."""
    atoms, vel, box, mode = {}, {}, None, None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[-2:] == ['xlo', 'xhi']:
                box = t[1]
            elif t[0] == 'Atoms':
                mode = 'atoms'
            elif t[0] == 'Velocities':
                mode = 'vel'
            elif mode == 'atoms' and len(t) >= 7:
                atoms[int(t[0])] = (int(t[1]), t[2], t[4], t[5], t[6])
            elif mode == 'vel' and len(t) >= 7:
                vel[int(t[0])] = tuple(t[1:7])
    return box, atoms, vel


def write_csv(path, atoms, vel):
    with open(path, 'w') as o:
        o.write('x,y,z,radius,species,vx,vy,vz,wx,wy,wz\n')
        for i in sorted(atoms):
            typ, diam, x, y, z = atoms[i]
            # LAMMPS stores radius = 0.5 * diameter: exact in binary, so repr keeps it
            r = repr(0.5 * float(diam))
            o.write(','.join([x, y, z, r, 'large' if typ == 1 else 'small', *vel[i]]) + '\n')


def read_input(path):
    """The contact parameters and time step exactly as the LAMMPS input gives them (strings)."""
    eta, law = {}, None
    with open(path) as f:
        for line in f:
            t = line.split()
            if t[:1] == ['pair_coeff']:
                eta[t[1] + t[2]] = t[5]
                law = dict(kn=t[4], kt=t[8], x_gammat=t[9], mu=t[10])
            elif t[:1] == ['timestep']:
                dt = t[1]
    return law, eta, dt


def write_scene(path, name, box, info, lammps_in, csv_name, method):
    law, eta, dt = read_input(lammps_in)
    text = f'''# Mixing layer lambda = {info["lam"]:g}, {info["N"]} particles: the state gen.py wrote for LAMMPS
# ({name}.data), with LAMMPS's contact law, time step and integrator. Written by make_cases.py.
name = "{name}"
[domain]
lo = [0.0, 0.0, 0.0]
hi = [{box}, {box}, {box}]
periodic = [true, true, true]
[contact]
model = "lammps-granular"
kn = {law["kn"]}
restitution = {info["e"]!r}
friction = {law["mu"]}
kt = {law["kt"]}
eta_t_ratio = {law["x_gammat"]}
[[contact.pairs]]
between = ["large", "large"]
eta_n = {eta["11"]}
[[contact.pairs]]
between = ["large", "small"]
eta_n = {eta["12"]}
[[contact.pairs]]
between = ["small", "small"]
eta_n = {eta["22"]}
[[species]]
name = "large"
radius = {info["RL"]!r}
density = 2500.0
[[species]]
name = "small"
radius = {info["Rs"]!r}
density = 2500.0
[[init]]
kind = "csv"
file = "{csv_name}"
[run]
steps = {info["steps"]}
dt = {dt}
integrator = "velocity-verlet"
[neighbor]
method = "{method}"
[output]
vtk = false
interval = {max(1, info["steps"] // 4)}
'''
    with open(path, 'w') as f:
        f.write(text)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--lam', required=True, help='comma-separated size ratios')
    p.add_argument('--N', required=True, help='comma-separated target particle counts')
    p.add_argument('--outdir', required=True)
    p.add_argument('--steps', type=int, default=1000)
    p.add_argument('--phi', type=float, default=0.35, help='volume fraction of every layer (0.2 to 0.5)')
    p.add_argument('--method', default='multi-grid', help='neighbor.method written into the polydem scene')
    p.add_argument('--gen', default=os.path.join(HERE, 'gen.py'))
    a = p.parse_args()
    if not 0.2 <= a.phi <= 0.5:
        p.error(f'--phi {a.phi}: the lattice layers are built for volume fractions 0.2 to 0.5')
    os.makedirs(a.outdir, exist_ok=True)
    for lam in (float(x) for x in a.lam.split(',')):
        for n in (int(float(x)) for x in a.N.split(',')):
            name = case_name(lam, n)
            subprocess.run([sys.executable, a.gen, '--lam', f'{lam:g}', '--N', str(n), '--steps', str(a.steps),
                            '--phi', str(a.phi), '--name', name, '--outdir', a.outdir], check=True,
                           stdout=subprocess.DEVNULL)
            info = json.load(open(os.path.join(a.outdir, name + '.json')))
            box, atoms, vel = read_data(os.path.join(a.outdir, name + '.data'))
            write_csv(os.path.join(a.outdir, name + '.csv'), atoms, vel)
            write_scene(os.path.join(a.outdir, name + '.toml'), name, box, info,
                        os.path.join(a.outdir, name + '.bin.in'), name + '.csv', a.method)
            print(f'{name}: {info["N"]} particles ({info["NL"]} large, {info["Ns"]} small), L = {info["L"]:.4e} m')


if __name__ == '__main__':
    main()
