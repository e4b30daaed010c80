#!/usr/bin/env python3
"""The CSV tables of papers/dem-engine from the committed records they summarize. Standard library only.

    python3 papers/dem-engine/tables.py restitution verification-output.txt restitution.csv
    python3 papers/dem-engine/tables.py speed DIR speed.csv   # DIR: the bench JSON files and lammps-l1-bin.txt

restitution: the worst |vn'/vn / e - 1| over 20 impact phases (both geometries) per e and dt ratio, from the lines
the verification tests print (`cargo test --release --test verification_restitution -- --include-ignored
--nocapture`): the resolved timing's sweeps at tcoll/50 and tcoll/1000, and the sampled timing at tcoll/50.
speed: one row per bench: ms per step and ns per particle-step (the best repetition), from `polydem bench --json`
files and LAMMPS's "Loop time" line.
"""
import csv
import json
import os
import re
import sys

SWEEP = re.compile(r"^sphere-(?:sphere|wall) e = (\S+), dt_ratio (\S+): vn'/vn relative error over 20 impact phases "
                   r"in \[(\S+), (\S+)\]")
TIMINGS = re.compile(r'^e = (\S+), dt = tcoll/(\S+): worst error over 20 phases resolved (\S+), sampled (\S+)')
# (case, bench JSON or LAMMPS log, code label, timing); the polydem scenes as the README's commands run them
SPEED = [
    ('granular-gas', 'bench-granular-gas-resolved-1thread.json', 'polydem', 'resolved'),
    ('granular-gas', 'bench-granular-gas-resolved-2threads.json', 'polydem', 'resolved'),
    ('granular-gas', 'bench-granular-gas-sampled-1thread.json', 'polydem', 'sampled'),
    ('granular-gas', 'bench-granular-gas-sampled-2threads.json', 'polydem', 'sampled'),
    ('lammps-l1', 'lammps-l1-bin.txt', 'LAMMPS bin', 'sampled'),
    ('lammps-l1', 'bench-lammps-l1-resolved.json', 'polydem', 'resolved'),
    ('lammps-l1', 'bench-lammps-l1-sampled.json', 'polydem', 'sampled'),
    ('mixing-layer-l8', 'bench-mixing-layer-l8.json', 'polydem', 'resolved'),
]
LAMMPS_PARTICLES = 20160  # experiments/lammps-l1: gen.py --lam 1 --N 20000


# the test harness's "test NAME ... " that a test's first printed line can follow on the same line
HARNESS = re.compile(r'^test \S+ \.\.\. ')


def restitution(text):
    """{(e, dt_ratio, timing): worst relative error} from the verification output."""
    worst = {}
    for line in text.splitlines():
        line = HARNESS.sub('', line)
        m = SWEEP.match(line)
        if m:
            key = (f'{float(m.group(1)):.1f}', f'{float(m.group(2)):g}', 'resolved')
            worst[key] = max(worst.get(key, 0.0), abs(float(m.group(3))), abs(float(m.group(4))))
        m = TIMINGS.match(line)
        if m:
            worst[(f'{float(m.group(1)):.1f}', f'{float(m.group(2)):g}', 'sampled')] = float(m.group(4))
    return worst


def write_restitution(src, dst):
    worst = restitution(open(src).read())
    rows = sorted(worst.items(), key=lambda kv: (float(kv[0][1]), float(kv[0][0]), kv[0][2] != 'resolved'))
    with open(dst, 'w', newline='') as f:
        w = csv.writer(f, lineterminator='\n')
        w.writerow(['e', 'timing', 'dt_ratio', 'worst_relative_error_over_20_phases'])
        for (e, ratio, timing), v in rows:
            w.writerow([e, timing, ratio, f'{v:.3e}'.replace('e-0', 'e-').replace('e+0', 'e+')])


def strategies(report):
    """The strategies of a `polydem bench --json` report."""
    return report['strategies']


def write_speed(folder, dst):
    rows = []
    for case, name, code, timing in SPEED:
        path = os.path.join(folder, name)
        if name.endswith('.txt'):
            loop = re.search(r'Loop time of (\S+) on \d+ procs for (\d+) steps', open(path).read())
            ms = float(loop.group(1)) / int(loop.group(2)) * 1e3
            rows.append([case, code, timing, 1, LAMMPS_PARTICLES, f'{ms:.4f}', f'{ms * 1e6 / LAMMPS_PARTICLES:.2f}',
                         name])
            continue
        with open(path) as f:
            report = strategies(json.load(f))
        for s in report:
            label = code if len(report) == 1 else f"{code} {s['neighbor']}"
            rows.append([case, label, timing, s['threads'], s['particles'], f"{s['seconds_per_step'] * 1e3:.4f}",
                         f"{s['ns_per_particle_step']:.2f}", name])
    with open(dst, 'w', newline='') as f:
        w = csv.writer(f, lineterminator='\n')
        w.writerow(['case', 'code', 'timing', 'threads', 'particles', 'ms_per_step', 'ns_per_particle_step', 'source'])
        w.writerows(rows)


def main():
    what, src, dst = sys.argv[1:4]
    {'restitution': write_restitution, 'speed': write_speed}[what](src, dst)


if __name__ == '__main__':
    main()
