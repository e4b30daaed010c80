#!/usr/bin/env python3
"""Writes a copy of a scene with some keys set: the variants a study runs (per-box grids forced, VTK off) made
from the committed or generated scene instead of by hand. Standard library only.

    python3 experiments/scene_set.py SCENE.toml OUT.toml neighbor.controller.grids='"per-box"' output.vtk=false

Each KEY=VALUE names a key of a top-level table (`table.sub.key`; VALUE is TOML as written); the key is replaced
where the table has it, added to the table otherwise, and the table is added when the scene has none. OUT is best
written beside SCENE, whose relative paths (an init's CSV) it keeps.
"""
import argparse
import importlib.util
import os
import re


def sections():
    spec = importlib.util.spec_from_file_location('warm', os.path.join(os.path.dirname(__file__), 'warm.py'))
    m = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(m)
    return m.sections


def set_keys(text, assignments):
    """The scene `text` with each (table, key, value) set."""
    parts = [(h, list(lines)) for h, lines in sections()(text)]
    for table, key, value in assignments:
        header = f'[{table}]'
        part = next((lines for h, lines in parts if h == header), None)
        if part is None:
            part = ['', header]
            parts.append((header, part))
        line = f'{key} = {value}'
        at = next((k for k, l in enumerate(part) if re.match(rf'\s*{re.escape(key)}\s*=', l)), None)
        if at is None:
            last = max(k for k, l in enumerate(part) if l.strip())  # after the table's last line, before blank ones
            part.insert(last + 1, line)
        else:
            part[at] = line
    return '\n'.join('\n'.join(lines) for _, lines in parts) + '\n'


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('scene')
    p.add_argument('out')
    p.add_argument('set', nargs='+', metavar='TABLE.KEY=VALUE')
    a = p.parse_args()
    assignments = []
    for item in a.set:
        path, value = item.split('=', 1)
        if '.' not in path:
            p.error(f'{item}: the key needs its table (table.key=value)')
        table, key = path.rsplit('.', 1)
        assignments.append((table, key, value))
    with open(a.scene) as f:
        text = set_keys(f.read(), assignments)
    with open(a.out, 'w') as f:
        f.write(text)
    print(a.out)


if __name__ == '__main__':
    main()
