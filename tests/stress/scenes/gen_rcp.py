"""Writes rcp.csv: a random close packing of 500 equal spheres (r 0.5 mm) at phi = 0.62 in a
triply periodic cube, for the stress suite. Random centres at the target density are relaxed
by FIRE minimization of the harmonic overlap energy (frictionless soft spheres jam only at
phi ~ 0.64, so at 0.62 the energy reaches zero: no overlap). The result is amorphous, unlike
the jiggled lattices; it then gets Gaussian velocities of temperature 1e-4 m^2/s^2.

From the repository root (numpy in the ignored target/venv; writes next to this file):

    python3 -m venv target/venv && target/venv/bin/pip install numpy
    target/venv/bin/python tests/stress/scenes/gen_rcp.py
"""
import math
import os

import numpy as np

N, R, PHI, SEED = 500, 0.0005, 0.62, 11
L = (N * 4 / 3 * math.pi * R**3 / PHI) ** (1 / 3)
rng = np.random.default_rng(SEED)
x = rng.uniform(0, L, (N, 3))
D = 2 * R * 1.0005  # relax to a hair's gap, so the written (rounded) state has no overlap


def forces(x):
    d = x[:, None, :] - x[None, :, :]
    d -= L * np.round(d / L)
    r = np.sqrt((d**2).sum(-1))
    np.fill_diagonal(r, np.inf)
    ov = np.clip(D - r, 0, None)
    f = ((ov / r)[:, :, None] * d).sum(1)
    return f, ov.max()


# FIRE (Bitzek et al. 2006)
v = np.zeros_like(x)
dt, dtmax, alpha, npos = 0.05, 0.5, 0.1, 0  # unit mass and stiffness: period 2 pi
for it in range(200000):
    f, worst = forces(x)
    if it % 1000 == 0:
        print(it, worst / R, flush=True)
    if worst < 1e-9 * R:
        break
    p = (f * v).sum()
    fn, vn = np.linalg.norm(f), np.linalg.norm(v)
    v = (1 - alpha) * v + alpha * vn * f / max(fn, 1e-300)
    if p > 0:
        npos += 1
        if npos > 5:
            dt, alpha = min(dt * 1.1, dtmax), alpha * 0.99
    else:
        npos, dt, alpha, v = 0, dt * 0.5, 0.1, np.zeros_like(x)
    v += f * dt
    x = (x + v * dt) % L
d = x[:, None, :] - x[None, :, :]
d -= L * np.round(d / L)
r = np.sqrt((d**2).sum(-1))
np.fill_diagonal(r, np.inf)
print(f"{it} FIRE iterations; box {L:.9e} m; phi {N * 4 / 3 * math.pi * R**3 / L**3:.4f}; "
      f"smallest gap {(r.min() - 2 * R) / R:.2e} R; mean contacts within 1% R {(r < 2.02 * R).sum() / N:.2f}")
vel = rng.normal(0, math.sqrt(1e-4), (N, 3))
vel -= vel.mean(0)
with open(os.path.join(os.path.dirname(__file__) or ".", "rcp.csv"), "w") as out:
    out.write("x,y,z,vx,vy,vz\n")
    for p, u in zip(x, vel):
        out.write(",".join(f"{c:.9e}" for c in [*p, *u]) + "\n")
