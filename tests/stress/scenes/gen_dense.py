"""Writes the dense packings of the stress suite: spheres (r 0.5 mm) on an HCP lattice that
tiles the periodic box exactly, spaced for phi = 0.6, each moved by a random offset of up to
1.5% of the spacing per axis (the gaps are 6.8% of it, so nothing overlaps).

dense-gas.csv: 8 x 8 x 8 sites filling a triply periodic box, Gaussian velocities of
  temperature 4e-4 m^2/s^2 (per component), momentum removed.
dense-bed.csv: 8 x 8 x 6 sites, periodic in x and y, above a floor at z = 0, at rest.

python3 gen_dense.py  (writes both next to this file)
"""
import math
import os
import random

R = 0.0005
PHI = 0.6
A = 2 * R * (math.pi / (3 * math.sqrt(2)) / PHI) ** (1 / 3)  # site spacing
ROW = A * math.sqrt(3) / 2
LAYER = A * math.sqrt(2 / 3)


def sites(nx, ny, nz, z0):
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                x = (i + 0.5 * (j % 2) + 0.5 * (k % 2)) * A
                y = (j + (k % 2) / 3) * ROW
                yield (x % (nx * A), y % (ny * ROW), z0 + k * LAYER)


def write(name, nx, ny, nz, z0, temperature, seed):
    rng = random.Random(seed)
    rows = []
    for x, y, z in sites(nx, ny, nz, z0):
        d = [rng.uniform(-0.015, 0.015) * A for _ in range(3)]
        v = [rng.gauss(0.0, math.sqrt(temperature)) for _ in range(3)]
        lx, ly = nx * A, ny * ROW
        rows.append([(x + d[0]) % lx, (y + d[1]) % ly, z + d[2], *v])
    n = len(rows)
    mean = [sum(r[3 + a] for r in rows) / n for a in range(3)]
    with open(os.path.join(os.path.dirname(__file__) or ".", name), "w") as f:
        f.write("x,y,z,vx,vy,vz\n")
        for r in rows:
            vel = [r[3 + a] - mean[a] for a in range(3)]
            f.write(",".join(f"{c:.9e}" for c in r[:3] + vel) + "\n")
    print(f"{name}: {n} spheres, box {nx * A:.9e} x {ny * ROW:.9e} (x {nz * LAYER:.9e} m of lattice)")


write("dense-gas.csv", 8, 8, 8, 0.5 * LAYER, 4e-4, 9)
write("dense-bed.csv", 8, 8, 6, R + 0.04 * A, 0.0, 4)
