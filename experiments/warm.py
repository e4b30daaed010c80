#!/usr/bin/env python3
"""Advances a scene by --steps with polydem and writes a scene that starts from where it ended.

Lattice and random starts hold almost no neighbor pairs (nothing touches yet), which flatters
every neighbor search; a bench from a warmed state sees the lists of a colliding system. Writes
OUT/NAME/state.csv (every particle, wall particles included) and OUT/NAME/NAME-warm.toml: the
scene with its [[init]] blocks replaced by that state and run.max_initial_overlap = 0.3 (the
state carries its contacts; tangential histories restart from zero). A prescribed rotation
restarts from the state's positions at time 0, so it carries on where it was (a `start` > 0 waits again). Standard library only.

    cargo build --release
    python3 experiments/warm.py experiments/segregated-column/segregated-column.toml --steps 5000 --out out/warm
    target/release/polydem bench out/warm/segregated-column/segregated-column-warm.toml \\
        --neighbor single-grid,multi-grid --steps 200 --threads 1
"""
import argparse
import os
import re
import subprocess


def sections(text):
    """(header, lines) per top-level table; the first header is '' (keys before any table)."""
    out = [('', [])]
    for line in text.splitlines():
        if line.startswith('['):
            out.append((line.split('#')[0].strip(), [line]))
        else:
            out[-1][1].append(line)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('scene')
    p.add_argument('--steps', type=int, default=5000)
    p.add_argument('--out', required=True)
    p.add_argument('--polydem', default='target/release/polydem')
    a = p.parse_args()
    text = open(a.scene).read()
    name = re.search(r'^name\s*=\s*"([^"]+)"', text, re.M)
    name = name.group(1) if name else os.path.splitext(os.path.basename(a.scene))[0]
    run_dir = os.path.join(a.out, name)
    # multi-grid: every strategy gives the same bits, so the fastest one prepares the state
    subprocess.run([a.polydem, 'run', a.scene, '--steps', str(a.steps), '--neighbor', 'multi-grid', '--out', run_dir,
                    '--overwrite', '--write-state'], check=True)
    warm = os.path.join(run_dir, f'{name}-warm.toml')
    with open(warm, 'w') as f:
        f.write(warm_scene(text, f'{name}-warm', f'{os.path.basename(a.scene)} warmed by {a.steps} steps '
                           '(experiments/warm.py)', 'state.csv'))
    print(f'{warm}: {a.scene} after {a.steps} steps')


def warm_scene(text, name, note, state_file):
    """The scene `text` named `name`, its [[init]] blocks replaced by the CSV `state_file` and
    run.max_initial_overlap = 0.3 (the state carries its contacts), with the comment `note`."""
    kept = []
    for header, lines in sections(text):
        if header == '[[init]]':
            continue
        if header == '':
            lines = [l for l in lines if not re.match(r'name\s*=', l)]
            lines = [f'# {note}', f'name = "{name}"'] + lines
        if header == '[run]':
            lines = [lines[0], 'max_initial_overlap = 0.3'] + [l for l in lines[1:] if 'max_initial_overlap' not in l]
        kept.append('\n'.join(lines))
    kept.append(f'\n[[init]]\nkind = "csv"\nfile = "{state_file}"\n')
    return '\n'.join(kept)


if __name__ == '__main__':
    main()
