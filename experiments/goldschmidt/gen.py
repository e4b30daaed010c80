#!/usr/bin/env python3
"""Scenes of the Goldschmidt bidisperse fluidized bed (seed §4.1, Table 1) and of the
defluidization columns that measure the beads' minimum fluidization velocity.

    python3 gen.py            # writes every scene next to this file

Bed (Table 1): 15 cm wide (x) x 15 mm deep (y), glass beads 1.52 / 2.49 mm, rho 2525,
e 0.97, mu_pp 0.15, mu_pw 0.10, kn 2290 N/m, air (1.2 kg/m3, 1.8e-5 Pa s), Gidaspow drag,
dt = tcoll(small-small)/20 = 5e-6 s. The seed's height 0.75 m is kept for the full bed.
Counts (as experiments/goldschmidt/README.md reads the seed's): x1 = 0.25: 28000 small + 18000
large; x1 = 0.75: 83000 small + 6000 large.

- full:   goldschmidt-x25.toml, goldschmidt-x75.toml: the seed's protocol, a random array at
          about 20% solids settling for 2 s at 0.8 m/s, the inlet raised linearly to 1.15 m/s
          over 1.8-2.0 s, then held (end_time is what the run affords, see papers/goldschmidt).
- narrow: goldschmidt-{x25,x75}-narrow-r{1,2,3}.toml: a quarter of the width (37.5 mm) with
          a quarter of each count, three packings each (random seeds), a denser random start
          (30% solids) so the bed settles in 0.4 s: 0.8 m/s to 0.4 s, raised to 1.15 m/s
          over 0.4-0.6 s, held to 2.5 s (what two cores afford in one session).
- umf:    umf-small.toml, umf-large.toml: a periodic column (1.5 x 1.5 cm of 1.52 mm beads,
          2 x 2 cm of 2.49 mm beads, about 4 cm of bed) fluidized at 1.6 (2.2) m/s, then the
          inlet lowered linearly to 0 over 2 s; a pressure probe below and above the bed gives
          the defluidization curve dp(U).
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
R_SMALL, R_LARGE = 0.76e-3, 1.245e-3
RHO = 2525.0
V_SMALL, V_LARGE = (4.0 / 3.0 * 3.141592653589793 * r**3 for r in (R_SMALL, R_LARGE))
CELL = 0.005  # gas cell edge (m): two large diameters, as in MFIX-Exa's set-up of this bed


def material(species=("small", "large")):
    out = """[contact]
model = "mfix-exa"
kn = 2290.0
restitution = 0.97
friction = 0.15
"""
    for name in species:
        out += f"""
[[species]]
name = "{name}"
radius = {dict(small=R_SMALL, large=R_LARGE)[name]}
density = {RHO}
"""
    return out


def walls(lx, ly, lz, sides=True):
    faces = [("floor", [0, 0, 0], [0, 0, 1]), ("top", [0, 0, lz], [0, 0, -1])]
    if sides:
        faces += [
            ("x_lo", [0, 0, 0], [1, 0, 0]),
            ("x_hi", [lx, 0, 0], [-1, 0, 0]),
            ("y_lo", [0, 0, 0], [0, 1, 0]),
            ("y_hi", [0, ly, 0], [0, -1, 0]),
        ]
    out = ""
    for name, p, n in faces:
        out += f"""
[[walls]]
name = "{name}"
point = [{p[0]}, {p[1]}, {p[2]}]
normal = [{n[0]}, {n[1]}, {n[2]}]
friction = 0.1
"""
    return out


def random_block(species, lx, ly, z_hi, count, seed):
    return f"""
[[init]]
kind = "random"
species = "{species}"
region = {{ lo = [0.0, 0.0, 0.0], hi = [{lx}, {ly}, {z_hi:.4f}] }}
count = {count}
velocity = {{ temperature = 0.0 }}
seed = {seed}
"""


def gas(schedule, sides, cell=CELL):
    pts = ", ".join(f"[{t}, 0.0, 0.0, {u}]" for t, u in schedule)
    side = 'x_lo = "no-slip"\nx_hi = "no-slip"\ny_lo = "no-slip"\ny_hi = "no-slip"\n' if sides else ""
    return f"""
[gas]
density = 1.2
viscosity = 1.8e-5
cell_size = {cell}
velocity = [0.0, 0.0, {schedule[0][1]}]
drag = "gidaspow"
[gas.boundary]
z_lo = {{ kind = "inlet", schedule = [{pts}] }}
z_hi = {{ kind = "outlet", pressure = 101325.0 }}
{side}"""


def header(name, comment, hi, periodic):
    """The scene's opening lines: what wrote it, its name, gravity and domain."""
    flags = ", ".join("true" if p else "false" for p in periodic)
    return f"""# {comment}
# Written by experiments/goldschmidt/gen.py: edit that, not this file.
name = "{name}"
gravity = [0.0, 0.0, -9.81]

[domain]
lo = [0.0, 0.0, 0.0]
hi = [{hi[0]}, {hi[1]}, {hi[2]}]
periodic = [{flags}]
"""


def bed(name, comment, lx, lz, n_small, n_large, solids, schedule, end_time, seed, interval, cell=CELL, vtk=False):
    ly = 0.015 if lx > 0.015 else lx
    volume = n_small * V_SMALL + n_large * V_LARGE
    z_fill = volume / (solids * lx * ly)
    return f"""{header(name, comment, (lx, ly, lz), (False, False, False))}
{material()}{walls(lx, ly, lz)}
# large beads placed first (random sequential addition), then the small ones around them
{random_block("large", lx, ly, z_fill, n_large, 2 * seed - 1)}{random_block("small", lx, ly, z_fill, n_small, 2 * seed)}
[[probe]]
kind = "segregation"
name = "segregation"
small = "small"
large = "large"

[[probe]]
kind = "pressure"
name = "pressure"
at = [0.0025, {lz - 0.0025}]

[run]
end_time = {end_time}
dt_ratio = 20

[neighbor]
method = "single-grid"

[output]
interval = {interval}
vtk = {str(vtk).lower()}
{gas(schedule, True, cell)}"""


def umf(name, comment, width, n, species, u_top, seed):
    lz = 0.12
    return f"""{header(name, comment, (width, width, lz), (True, True, False))}
{material((species,))}{walls(width, width, lz, sides=False)}{random_block(species, width, width, 0.09, n, seed)}
[[probe]]
kind = "pressure"
name = "pressure"
at = [0.0025, 0.1]

[run]
end_time = 2.6
dt_ratio = 20

[neighbor]
method = "single-grid"

[output]
interval = 1000
vtk = false
{gas([(0.0, u_top), (0.6, u_top), (2.6, 0.0)], False)}"""


def main():
    scenes = {}
    full = [(0.0, 0.8), (1.8, 0.8), (2.0, 1.15)]
    for tag, ns, nl in (("x25", 28000, 18000), ("x75", 83000, 6000)):
        x1 = ns * V_SMALL / (ns * V_SMALL + nl * V_LARGE)
        scenes[f"goldschmidt-{tag}.toml"] = bed(
            f"goldschmidt-{tag}",
            f"Goldschmidt bidisperse bed, full size, x1 = {x1:.3f} ({ns} small + {nl} large), the seed's protocol",
            0.15, 0.75, ns, nl, 0.20, full, 62.0, 1, 4000,
        )
        for r in (1, 2, 3):
            scenes[f"goldschmidt-{tag}-narrow-r{r}.toml"] = bed(
                f"goldschmidt-{tag}-narrow-r{r}",
                f"Goldschmidt bed, a quarter of the width and of the counts ({ns // 4} small + {nl // 4} large, "
                f"x1 = {x1:.3f}), packing {r}",
                0.0375, 0.4, ns // 4, nl // 4, 0.30, [(0.0, 0.8), (0.4, 0.8), (0.6, 1.15)], 2.5, r, 4000,
            )
    # for the tests (tests/goldschmidt.rs, the restart harness): a 15 mm square column of 460
    # beads in the x1 = 0.25 proportion, finer gas cells so that its 0.1 s holds about 50 fluid steps
    scenes["goldschmidt-tiny.toml"] = bed(
        "goldschmidt-tiny",
        "Goldschmidt bed for the tests: 280 small + 180 large beads in a 15 mm square column",
        0.015, 0.06, 280, 180, 0.30, [(0.0, 0.8), (0.02, 0.8), (0.04, 1.15)], 0.1, 1, 500, cell=0.0025, vtk=True,
    )
    # ~4 cm of bed at 0.6 solids: 1.5 cm square of 1.52 mm beads, 2 cm square of 2.49 mm beads
    scenes["umf-small.toml"] = umf(
        "umf-small", "Defluidization column of the 1.52 mm beads (measured Umf 0.80 +- 0.02 m/s)",
        0.015, 2900, "small", 1.6, 1,
    )
    scenes["umf-large.toml"] = umf(
        "umf-large", "Defluidization column of the 2.49 mm beads (measured Umf 1.25 +- 0.01 m/s)",
        0.02, 1200, "large", 2.2, 1,
    )
    for f, text in scenes.items():
        with open(os.path.join(HERE, f), "w") as out:
            out.write(text)
    print(f"wrote {len(scenes)} scenes")


if __name__ == "__main__":
    main()
