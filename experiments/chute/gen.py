#!/usr/bin/env python3
"""Writes the chute scenes of Bhattacharya & McCarthy's tridisperse experiment (seed section 4.2).

    python3 experiments/chute/gen.py chute --theta 30 --seed 1              # chute-30.toml (+ chute-30-walls.csv)
    python3 experiments/chute/gen.py chute --theta 45 --seed 2 --name chute-45-s2
    python3 experiments/chute/gen.py chute --theta 30 --scale 0.05 --name chute-small   # the test variant
    python3 experiments/chute/gen.py infinite --theta 25 --length 0.15 --seed 1        # infinite-25.toml

`chute`: the box 1.2 x 0.15 x 1.6 m (x along the chute, y the depth, z up) closed by planar walls (floor,
x = 0, x = 1.2, y = 0, y = 0.15); a ramp of wall particles 0.6 m long hinged at x = 0, 1.05 m above the
floor, falling towards +x at theta; the hopper x, y in [0, 0.15] whose gate (a sheet of wall particles) sits
0.1 m above the hinge and slides away at -0.3 m/s along x after 1 s of settling, for 0.15 m (open at 1.5 s);
the hopper's upright at x = 0.15 a sheet of wall particles (the other three sides are box walls); 20 bins of
60 mm on the floor, divided by 19 sheets of wall particles 60 mm high. The grains start as a random mix in
the hopper (large, then medium, then small placed; `--seed` picks the packing). `--scale` multiplies the
grain counts and shrinks nothing else (a test variant).

`infinite`: a flat floor of wall particles, periodic along x (`--length`), planar walls at y = 0 and 0.15,
gravity 9.81 (sin theta, 0, -cos theta); twice the grains of the chute per 0.6 m of length, scaled to the
length. Standard library only.
"""
import argparse
import math
import os

G = 9.81
# diameters (m), densities (kg/m3): large, medium, small; wall particles
D = {'large': 14e-3, 'medium': 7e-3, 'small': 6e-3}
RHO = {'large': 1170.0, 'medium': 1148.0, 'small': 952.0}
D_WALL, RHO_WALL = 5e-3, 1000.0
# seed: 237 of 14 mm and 15791 of 7 + 6 mm together; split so that 7 and 6 mm carry equal mass (README.md)
N_LARGE, N_MEDIUM_SMALL = 237, 15791
SPACING = 5.2e-3  # wall-particle sheets: a square lattice 0.2 mm apart (holes pass no sphere over 1.2 mm)
LX, LY, LZ = 1.2, 0.15, 1.6
HINGE_Z, RAMP_LEN, HOPPER_GAP, HOPPER_W = 1.05, 0.6, 0.1, 0.15
BIN_W, BINS = 0.06, 20
GATE_SPEED, SETTLE = 0.3, 1.0  # m/s, s


def mass(name):
    return RHO[name] * math.pi / 6.0 * D[name] ** 3


def counts(factor):
    """Grain counts per species for `factor` times the seed's chute."""
    m1, m2 = mass('small'), mass('medium')
    medium = round(N_MEDIUM_SMALL * m1 / (m1 + m2))
    n = {'large': N_LARGE, 'medium': medium, 'small': N_MEDIUM_SMALL - medium}
    return {k: max(1, round(v * factor)) for k, v in n.items()}


def sheet(origin, u, v, nu, nv):
    """Centres of an nu x nv square lattice of wall particles from `origin` along unit vectors u, v."""
    return [tuple(o + SPACING * (i * a + j * b) for o, a, b in zip(origin, u, v)) for i in range(nu) for j in range(nv)]


def across_depth(depth):
    """Wall particles across the depth y in [0, depth], clear of the side walls."""
    return int((depth - D_WALL) / SPACING) + 1


def write_csv(path, rows):
    with open(path, 'w') as f:
        f.write('x,y,z,species\n')
        for species, pts in rows:
            for x, y, z in pts:
                f.write(f'{x!r},{y!r},{z!r},{species}\n')


MATERIAL = '''[contact]
model = "mfix-exa"
kn = 35000.0
restitution = 0.7
friction = 0.4
'''


def species_block(names_fixed, motions):
    out = []
    for name, fixed in names_fixed:
        d, rho = (D_WALL, RHO_WALL) if fixed else (D[name], RHO[name])
        out.append(f'[[species]]\nname = "{name}"\nradius = {d / 2!r}\ndensity = {rho}\n')
        if fixed:
            out[-1] += 'fixed = true\n'
        if name in motions:
            out[-1] += f'motion = {motions[name]}\n'
    return '\n'.join(out)


def grains_block(n, lo, hi, seed, temperature=0.0):
    velocity = f'velocity = {{ temperature = {temperature} }}\n' if temperature > 0 else ''
    return '\n'.join(f'''[[init]]
kind = "random"
species = "{s}"
region = {{ lo = [{lo[0]!r}, {lo[1]!r}, {lo[2]!r}], hi = [{hi[0]!r}, {hi[1]!r}, {hi[2]!r}] }}
count = {n[s]}
{velocity}seed = {seed * 10 + k}
''' for k, s in enumerate(('large', 'medium', 'small')))


def walls_block(walls):
    return '\n'.join(f'[[walls]]\nname = "{n}"\npoint = {list(p)}\nnormal = {list(q)}\n' for n, p, q in walls)


def chute(a):
    t = math.radians(a.theta)
    r = D_WALL / 2
    ly = a.depth
    ny = across_depth(ly)
    gate_z = HINGE_Z + HOPPER_GAP
    n_hop = int((HOPPER_W - D_WALL) / SPACING) + 1
    gate = sheet((r, r, gate_z), (1, 0, 0), (0, 1, 0), n_hop, ny)
    upright_x = HOPPER_W + r + 0.5 * (SPACING - D_WALL)
    upright = sheet((upright_x, r, gate_z), (0, 0, 1), (0, 1, 0), int((LZ - gate_z - r) / SPACING) + 1, ny)
    # the ramp's centres lie a radius below its surface, the surface through the hinge
    ramp = sheet((r * math.sin(t), r, HINGE_Z - r * math.cos(t)), (math.cos(t), 0, -math.sin(t)), (0, 1, 0),
                 int(RAMP_LEN / SPACING), ny)
    dividers = [p for k in range(1, BINS) for p in
                sheet((k * BIN_W, r, r), (0, 0, 1), (0, 1, 0), int((BIN_W - D_WALL) / SPACING) + 1, ny)]
    walls_csv = a.name + '-walls.csv'
    write_csv(os.path.join(a.outdir, walls_csv), [('gate', gate), ('upright', upright), ('ramp', ramp),
                                                  ('divider', dividers)])
    n = counts(a.scale)
    gap = 0.5e-3
    lo = (gap, gap, gate_z + r + gap)
    hi = (HOPPER_W - gap, ly - gap, a.fill_top)
    motions = {'gate': f'{{ kind = "translate", velocity = [{-GATE_SPEED}, 0.0, 0.0], start = {a.settle}, '
                       f'distance = {HOPPER_W} }}'}
    edges = [round(k * BIN_W, 10) for k in range(BINS + 1)]
    walls = [('floor', (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)), ('back', (0.0, 0.0, 0.0), (1.0, 0.0, 0.0)),
             ('front', (LX, 0.0, 0.0), (-1.0, 0.0, 0.0)), ('side-lo', (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
             ('side-hi', (0.0, ly, 0.0), (0.0, -1.0, 0.0))]
    overlap_line = f'max_overlap = {a.max_overlap}\n'
    text = f'''# Tridisperse chute (Bhattacharya & McCarthy; seed section 4.2), written by gen.py: theta = {a.theta} deg,
# depth {ly} m, gate opening at {a.settle} s, packing seed {a.seed}, grains {n['large']} / {n['medium']} / {n['small']} (14 / 7 / 6 mm), wall particles
# {len(gate)} gate + {len(upright)} upright + {len(ramp)} ramp + {len(dividers)} dividers. See README.md.
name = "{a.name}"
gravity = [0.0, 0.0, -9.81]

[domain]
lo = [{-HOPPER_W - D_WALL}, 0.0, 0.0]
hi = [{LX}, {ly}, {LZ}]
periodic = [false, false, false]

{MATERIAL}
{species_block([('gate', True), ('upright', True), ('ramp', True), ('divider', True), ('large', False),
                ('medium', False), ('small', False)], motions)}
{walls_block(walls)}
[[init]]
kind = "csv"
file = "{walls_csv}"

{grains_block(n, lo, hi, a.seed, a.temperature)}
[[probe]]
name = "bins"
kind = "bins"
axis = "x"
edges = {edges}
region = {{ lo = [0.0, 0.0, 0.0], hi = [{LX}, {ly}, {HINGE_Z - RAMP_LEN * math.sin(t) - 0.1:.4f}] }}

{run_tables(a, overlap_line)}'''
    with open(os.path.join(a.outdir, a.name + '.toml'), 'w') as f:
        f.write(text)
    print(f'{a.name}: {sum(n.values())} grains {n}, {len(gate) + len(upright) + len(ramp) + len(dividers)} wall '
          f'particles')


def run_tables(a, extra=''):
    """The [run], [neighbor] and [output] tables every scene here ends with."""
    return f'''[run]
end_time = {a.end_time}
dt_ratio = {a.dt_ratio}
{extra}
[neighbor]
method = "multi-grid"

[output]
interval = {a.interval}
vtk = {str(a.vtk).lower()}
state = true
{'particle_format = "legacy"' if a.vtk else ''}
'''


def infinite(a):
    t = math.radians(a.theta)
    r = D_WALL / 2
    ny = across_depth(LY)
    nx = round(a.length / SPACING)
    lx = nx * SPACING
    floor = sheet((0.5 * SPACING, r, r), (1, 0, 0), (0, 1, 0), nx, ny)
    write_csv(os.path.join(a.outdir, a.name + '-floor.csv'), [('floor', floor)])
    n = counts(2.0 * lx / RAMP_LEN)
    vol = sum(n[s] * math.pi / 6 * D[s] ** 3 for s in n)
    top = D_WALL + 0.5e-3 + vol / (lx * LY * a.phi)
    lo, hi = (0.0, 0.5e-3, D_WALL + 0.5e-3), (lx, LY - 0.5e-3, top)
    g = (G * math.sin(t), 0.0, -G * math.cos(t))
    walls = [('side-lo', (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)), ('side-hi', (0.0, LY, 0.0), (0.0, -1.0, 0.0))]
    text = f'''# Infinite chute (seed section 4.2), written by gen.py: theta = {a.theta} deg, a flat floor of {len(floor)}
# wall particles periodic along x (length {lx:.5f} m), side walls at y = 0 and {LY}, gravity rotated; grains
# {n['large']} / {n['medium']} / {n['small']} (14 / 7 / 6 mm: twice the chute's per 0.6 m), packing seed {a.seed}.
name = "{a.name}"
gravity = [{g[0]!r}, 0.0, {g[2]!r}]

[domain]
lo = [0.0, 0.0, 0.0]
hi = [{lx!r}, {LY}, {a.height}]
periodic = [true, false, false]

{MATERIAL}
{species_block([('floor', True), ('large', False), ('medium', False), ('small', False)], {})}
{walls_block(walls)}
[[init]]
kind = "csv"
file = "{a.name}-floor.csv"

{grains_block(n, lo, hi, a.seed)}
{run_tables(a)}'''
    with open(os.path.join(a.outdir, a.name + '.toml'), 'w') as f:
        f.write(text)
    print(f'{a.name}: {sum(n.values())} grains {n}, floor {len(floor)}, fill to z = {top:.4f} m')


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    sub = p.add_subparsers(dest='what', required=True)
    for what in ('chute', 'infinite'):
        s = sub.add_parser(what)
        s.add_argument('--theta', type=float, required=True, help='inclination (deg)')
        s.add_argument('--seed', type=int, default=1, help='packing seed (a replicate)')
        s.add_argument('--name')
        s.add_argument('--dt-ratio', type=float, default=20.0)
        s.add_argument('--interval', type=int, default=20000, help='steps between outputs')
        s.add_argument('--vtk', action='store_true', help='legacy VTK files at every output (vtk/*.vtk: papers/chute/analyze.py reads them without meshio)')
        s.add_argument('--outdir', default=os.path.dirname(os.path.abspath(__file__)))
    c = sub.choices['chute']
    c.add_argument('--scale', type=float, default=1.0, help='grain counts times this')
    c.add_argument('--fill-top', type=float, default=LZ - 0.5e-3, help='top of the hopper fill region (m)')
    c.add_argument('--end-time', type=float, default=4.0)
    c.add_argument('--depth', type=float, default=LY, help='depth of the box along y (m)')
    c.add_argument('--settle', type=float, default=SETTLE, help='time the gate starts opening (s)')
    c.add_argument('--temperature', type=float, default=0.0,
                   help='initial granular temperature of the grains (m2/s2; a test variant shakes them)')
    c.add_argument('--max-overlap', type=float, default=0.7,
                   help='run.max_overlap: grains hit the dividers at ~4.5 m/s (large on a wall particle: ~0.4)')
    i = sub.choices['infinite']
    i.add_argument('--length', type=float, default=RAMP_LEN, help='periodic length (m)')
    i.add_argument('--phi', type=float, default=0.3, help='volume fraction of the initial random fill')
    i.add_argument('--height', type=float, default=0.5, help='domain height (m)')
    i.add_argument('--end-time', type=float, default=20.0)
    a = p.parse_args()
    if a.name is None:
        a.name = f'{a.what if a.what == "chute" else "infinite"}-{a.theta:g}'
    chute(a) if a.what == 'chute' else infinite(a)


if __name__ == '__main__':
    main()
