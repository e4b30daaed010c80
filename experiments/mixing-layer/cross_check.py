#!/usr/bin/env python3
"""Runs cases written by make_cases.py in LAMMPS (`neighbor bin`) and polydem and compares the
thermo output digit by digit: kinetic energy and rotational kinetic energy at every thermo step,
contacts at the end (LAMMPS's contact/atom sum counts each contact twice).

    python3 experiments/mixing-layer/cross_check.py --cases out/mixing-layer/cases --names l1_N20k,l4_N20k,l8_N20k
        [--polydem target/release/polydem]
        [--fixture tests/fixtures/lammps]

With --fixture it also copies each case's scene and CSV there and writes the LAMMPS numbers as
`NAME.lammps.toml`, which `tests/cross_code_lammps.rs` checks polydem against.
"""
import argparse
import csv
import os
import shutil
import subprocess


def lammps_thermo(log):
    """{step: (ke, erot)} as printed, and the contact count of the post-run line."""
    rows, contacts, mode = {}, None, None
    for line in open(log):
        t = line.split()
        if t[:2] == ['Step', 'Time']:
            mode = 'run'
        elif t[:2] == ['Step', 'KinEng']:
            mode = 'post'
        elif t and t[0] == 'Loop':
            mode = None
        elif mode == 'run' and len(t) == 4:
            rows[int(t[0])] = (t[2], t[3])
        elif mode == 'post' and len(t) == 4:
            contacts = int(t[3]) // 2
    return rows, contacts


def same_digits(printed, value):
    """Whether `value` rounds to LAMMPS's printed number (%.8g)."""
    return float(f'{value:.8g}') == float(printed)


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--cases', required=True)
    p.add_argument('--names', required=True)
    p.add_argument('--polydem', default='target/release/polydem')
    p.add_argument('--lmp', default='lmp')
    p.add_argument('--fixture')
    a = p.parse_args()
    polydem = os.path.abspath(a.polydem)
    ok = True
    print('| case | particles | step | LAMMPS KE | polydem KE | LAMMPS KE_rot | polydem KE_rot | contacts (LAMMPS / polydem) |')
    print('|---|---|---|---|---|---|---|---|')
    for name in a.names.split(','):
        d = os.path.abspath(a.cases)
        subprocess.run([a.lmp, '-in', f'{name}.bin.in', '-log', f'{name}.bin.log', '-screen', 'none'], cwd=d,
                       check=True)
        out = os.path.join(d, f'out-{name}')
        subprocess.run([polydem, 'run', f'{name}.toml', '--out', out, '--overwrite', '--threads', '1'], cwd=d,
                       check=True, stderr=subprocess.DEVNULL)
        thermo, contacts = lammps_thermo(os.path.join(d, f'{name}.bin.log'))
        series = {int(r['step']): r for r in csv.DictReader(open(os.path.join(out, 'series.csv')))}
        n = sum(1 for _ in open(os.path.join(d, f'{name}.csv'))) - 1
        last = max(series)
        for step, (ke, erot) in sorted(thermo.items()):
            if step not in series:
                continue
            r = series[step]
            good = same_digits(ke, float(r['kinetic_energy'])) and same_digits(erot, float(r['rotational_energy']))
            c = f'{contacts} / {r["contacts"]}' if step == last else ''
            if step == last:
                good &= contacts == int(r['contacts'])
            ok &= good
            print(f'| {name} | {n} | {step} | {ke} | {float(r["kinetic_energy"]):.8g} | {erot} | '
                  f'{float(r["rotational_energy"]):.8g} | {c} |{"" if good else " **differs**"}')
        if a.fixture:
            os.makedirs(a.fixture, exist_ok=True)
            shutil.copy(os.path.join(d, f'{name}.toml'), a.fixture)
            shutil.copy(os.path.join(d, f'{name}.csv'), a.fixture)
            with open(os.path.join(a.fixture, f'{name}.lammps.toml'), 'w') as f:
                f.write(f'# LAMMPS 29 Sep 2021, {name}.bin.in (make_cases.py / gen.py), thermo as printed\n')
                f.write(f'contacts = {contacts}\n')
                for step, (ke, erot) in sorted(thermo.items()):
                    if step > 0:
                        f.write(f'[[thermo]]\nstep = {step}\nke = {ke}\nerot = {erot}\n')
    raise SystemExit(0 if ok else 1)


if __name__ == '__main__':
    main()
