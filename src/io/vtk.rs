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

#[cfg(test)]
mod tests {
    use crate::gas::boundary::Face;
    use crate::gas::tests::config;
    use crate::gas::GasStage;

    /// The gas VTK file: a structured grid of the cells with the void fraction, pressure and the
    /// cell-centre velocity, x fastest, big-endian doubles, as the legacy format wants.
    #[test]
    fn gas_vtk_holds_every_cell_in_x_fastest_order() {
        let cfg = config(
            [0.0; 3],
            [0.03, 0.02, 0.01],
            [3, 2, 1],
            [[Face::Periodic, Face::Periodic], [Face::Periodic, Face::Periodic], [Face::Periodic, Face::Periodic]],
        );
        let mut gas = GasStage::new(cfg);
        gas.set_void_fraction(|x| 0.5 + 10.0 * x[0]);
        let dir = std::env::temp_dir().join(format!("polydem-gas-vtk-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("g.vtk");
        super::write_gas(&path, &gas, 7, 0.5).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        let text = String::from_utf8_lossy(&bytes);
        for line in ["DATASET STRUCTURED_POINTS", "DIMENSIONS 4 3 2", "SPACING 1e-2 1e-2 1e-2", "CELL_DATA 6"] {
            assert!(text.contains(line), "missing `{line}`");
        }
        let head = "SCALARS void_fraction double 1\nLOOKUP_TABLE default\n";
        let at = text.find(head).unwrap() + head.len();
        let eps: Vec<f64> =
            (0..6).map(|k| f64::from_be_bytes(bytes[at + 8 * k..at + 8 * k + 8].try_into().unwrap())).collect();
        // cell centres x = 0.005, 0.015, 0.025 repeated over the two rows in y
        for (k, e) in eps.iter().enumerate() {
            let want = 0.5 + 10.0 * (0.005 + 0.01 * (k % 3) as f64);
            assert!((e - want).abs() < 1e-12, "cell {k}: {e} vs {want}");
        }
        let head = b"VECTORS velocity double\n";
        let tail = bytes.windows(head.len()).rposition(|w| w == head).unwrap() + head.len();
        assert_eq!(bytes.len(), tail + 6 * 3 * 8 + 1, "the velocity block holds 3 doubles per cell");
    }
}
