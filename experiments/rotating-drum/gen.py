#!/usr/bin/env python3
"""Writes the rotating drum: NAME-shell.csv (the cylinder of wall particles) and NAME.toml.

The shell is made ring by ring: rings of touching-but-not-overlapping wall particles on a circle
about the y axis, --rows of them along the periodic y axis at the spacing of hexagonal rows, odd
rings turned by half a spacing, so the holes pass no sphere wider than a sixth of a wall particle.
The scene fills the square inscribed in the drum's cross-section with a random mix of large and
small grains (large ones placed first), which settles into the bottom of the drum while it turns
at the Froude number --froude (omega² R / g, R the inner radius). Standard library only.

    python3 experiments/rotating-drum/gen.py                                        # rotating-drum
    python3 experiments/rotating-drum/gen.py --r-in 3.5e-3 --name rotating-drum-small
"""
import argparse
import math
import os

G = 9.81


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--r-in', type=float, default=12.5e-3, help='inner radius of the drum (m)')
    p.add_argument('--r-wall', type=float, default=200e-6, help='radius of the wall particles (m)')
    p.add_argument('--rows', type=int, default=10, help='rings along y (even)')
    p.add_argument('--r-small', type=float, default=100e-6)
    p.add_argument('--r-large', type=float, default=350e-6)
    p.add_argument('--phi', type=float, default=0.19, help='volume fraction of each size in the initial square')
    p.add_argument('--froude', type=float, default=3e-3)
    p.add_argument('--name', default='rotating-drum')
    p.add_argument('--outdir', default=os.path.dirname(os.path.abspath(__file__)))
    a = p.parse_args()
    if a.rows % 2:
        raise SystemExit('--rows must be even (odd rings are turned: the pattern repeats every two)')
    rw = a.r_wall
    r_shell = a.r_in + rw  # the wall particles' centres
    per_ring = int(math.pi / math.asin(rw / r_shell))  # chord 2 r_shell sin(pi / n) >= 2 rw
    dy = math.sqrt(3.0) * rw * 1.001  # hexagonal rows, a hair apart
    ly = a.rows * dy
    c = round(r_shell + rw + 0.1e-3, 9)  # the axis, at the centre of the x-z square
    shell = os.path.join(a.outdir, a.name + '-shell.csv')
    with open(shell, 'w') as f:
        f.write('x,y,z\n')
        for row in range(a.rows):
            for k in range(per_ring):
                t = 2.0 * math.pi * (k + 0.5 * (row % 2)) / per_ring
                f.write(f'{c + r_shell * math.cos(t)!r},{(row + 0.5) * dy!r},{c + r_shell * math.sin(t)!r}\n')
    omega = math.sqrt(a.froude * G / a.r_in)
    half = (a.r_in - 0.1e-3) / math.sqrt(2.0)  # the inscribed square, 0.1 mm clear of the shell
    with open(os.path.join(a.outdir, a.name + '.toml'), 'w') as f:
        f.write(SCENE.format(name=a.name, r_in=a.r_in, rw=rw, rows=a.rows, per_ring=per_ring, side=2 * c, ly=ly, c=c,
                             rs=a.r_small, rl=a.r_large, phi=a.phi, lo=c - half, hi=c + half, omega=omega,
                             froude=a.froude, period=2 * math.pi / omega, shell=os.path.basename(shell)))
    print(f'{a.name}: shell of {a.rows} x {per_ring} wall particles, L_y {ly:.6e} m, omega {omega:.4f} rad/s '
          f'(a turn in {2 * math.pi / omega:.3f} s)')


SCENE = '''# Rotating drum, written by gen.py: a bidisperse mix (radii {rs:g} and {rl:g} m) in a drum of inner
# radius {r_in:g} m whose shell is {rows} rings of {per_ring} wall particles (radius {rw:g} m), periodic along
# its axis (y), turning at omega = {omega:.4f} rad/s (Froude number {froude}; a turn in {period:.3f} s) under
# gravity -z. The grains start as a loose random mix in the square inscribed in the cross-section and
# settle into the bottom while the drum turns. See README.md.
name = "{name}"
gravity = [0.0, 0.0, -9.81]

[domain]
lo = [0.0, 0.0, 0.0]
hi = [{side!r}, {ly!r}, {side!r}]
periodic = [false, true, false]

[contact]
model = "spring-history"
kn = 1000.0
restitution = 0.9
friction = 0.3

[[species]]
name = "shell"
radius = {rw!r}
density = 2500.0
fixed = true
motion = {{ kind = "rotate", axis = [0.0, 1.0, 0.0], center = [{c!r}, 0.0, {c!r}], omega = {omega!r} }}

[[species]]
name = "large"
radius = {rl!r}
density = 2500.0

[[species]]
name = "small"
radius = {rs!r}
density = 2500.0

[[init]]
kind = "csv"
file = "{shell}"
species = "shell"

[[init]]
kind = "random"
species = "large"
region = {{ lo = [{lo!r}, 0.0, {lo!r}], hi = [{hi!r}, {ly!r}, {hi!r}] }}
volume_fraction = {phi}
velocity = {{ temperature = 0.01 }}
seed = 1

[[init]]
kind = "random"
species = "small"
region = {{ lo = [{lo!r}, 0.0, {lo!r}], hi = [{hi!r}, {ly!r}, {hi!r}] }}
volume_fraction = {phi}
velocity = {{ temperature = 0.01 }}
seed = 2

[run]
steps = 2000
dt_ratio = 50

[neighbor]
method = "multi-grid"

[output]
interval = 500
'''

if __name__ == '__main__':
    main()
