//! Legacy VTK (binary) snapshots, one file per output step: the particles as polydata and
//! the gas as structured points (cell data); ParaView groups `name_000123.vtk` files of one
//! folder into a time series.

use crate::atomic_file::{self, Durability};
use crate::gas::GasStage;
use crate::particles::Particles;
use std::io::Write;
use std::path::Path;

/// Writes every particle in stable-id order: points, radius,
/// species, id, velocity and angular velocity.
pub fn write_particles(path: &Path, p: &Particles, step: u64, time: f64) -> std::io::Result<()> {
    atomic_file::write(path, Durability::Process, |w| particles(w, p, step, time))
}

fn particles(w: &mut impl Write, p: &Particles, step: u64, time: f64) -> std::io::Result<()> {
    let order = p.id_order();
    let n = order.len();
    write!(w, "# vtk DataFile Version 3.0\npolydem step {step} time {time:e}\nBINARY\nDATASET POLYDATA\n")?;
    writeln!(w, "POINTS {n} double")?;
    for &i in &order {
        for c in p.pos[i].to_array() {
            w.write_all(&c.to_be_bytes())?;
        }
    }
    writeln!(w, "\nVERTICES {n} {}", 2 * n)?;
    for k in 0..n as i32 {
        w.write_all(&1i32.to_be_bytes())?;
        w.write_all(&k.to_be_bytes())?;
    }
    writeln!(w, "\nPOINT_DATA {n}")?;
    writeln!(w, "SCALARS radius double 1\nLOOKUP_TABLE default")?;
    for &i in &order {
        w.write_all(&p.radius[i].to_be_bytes())?;
    }
    writeln!(w, "\nSCALARS species int 1\nLOOKUP_TABLE default")?;
    for &i in &order {
        w.write_all(&(p.species[i] as i32).to_be_bytes())?;
    }
    writeln!(w, "\nSCALARS id int 1\nLOOKUP_TABLE default")?;
    for &i in &order {
        w.write_all(&(p.id[i] as i32).to_be_bytes())?;
    }
    for (name, field) in [("velocity", &p.vel), ("angular_velocity", &p.omega)] {
        writeln!(w, "\nVECTORS {name} double")?;
        for &i in &order {
            for c in field[i].to_array() {
                w.write_all(&c.to_be_bytes())?;
            }
        }
    }
    writeln!(w)?;
    w.flush()
}

/// Writes the gas on its cells: void fraction, pressure (Pa) and the velocity at the cell
/// centre (the mean of the two faces of each component), x fastest.
pub fn write_gas(path: &Path, gas: &GasStage, step: u64, time: f64) -> std::io::Result<()> {
    atomic_file::write(path, Durability::Process, |w| gas_cells(w, gas, step, time))
}

fn gas_cells(w: &mut impl Write, gas: &GasStage, step: u64, time: f64) -> std::io::Result<()> {
    let g = gas.grid();
    let [nx, ny, nz] = g.n.map(|n| n as isize);
    write!(
        w,
        "# vtk DataFile Version 3.0\npolydem gas step {step} time {time:e}\nBINARY\nDATASET STRUCTURED_POINTS\n"
    )?;
    writeln!(w, "DIMENSIONS {} {} {}", nx + 1, ny + 1, nz + 1)?;
    writeln!(w, "ORIGIN {:e} {:e} {:e}", g.lo[0], g.lo[1], g.lo[2])?;
    writeln!(w, "SPACING {:e} {:e} {:e}", g.h[0], g.h[1], g.h[2])?;
    writeln!(w, "CELL_DATA {}", g.cells())?;
    let cells = || (0..nz).flat_map(move |k| (0..ny).flat_map(move |j| (0..nx).map(move |i| [i, j, k])));
    for (name, value) in [("void_fraction", 0), ("pressure", 1)] {
        writeln!(w, "SCALARS {name} double 1\nLOOKUP_TABLE default")?;
        for x in cells() {
            let v = if value == 0 { gas.void_fraction(x) } else { gas.pressure(x) };
            w.write_all(&v.to_be_bytes())?;
        }
        writeln!(w)?;
    }
    writeln!(w, "VECTORS velocity double")?;
    for x in cells() {
        for c in 0..3 {
            let mut up = x;
            up[c] += 1;
            w.write_all(&(0.5 * (gas.velocity(c, x) + gas.velocity(c, up))).to_be_bytes())?;
        }
    }
    writeln!(w)?;
    w.flush()
}
