//! The final particle state as a CSV that a scene's `kind = "csv"` init reads back (every
//! digit kept: Rust prints the shortest decimal that parses to the same f64), in stable-id
//! order. Starts a new run from where one ended, or hands the state to another code. Species
//! names are quoted where CSV needs it (`"sand, coarse"`).

use crate::atomic_file::{self, Durability};
use crate::csv;
use crate::particles::Particles;
use std::io::Write;
use std::path::Path;

/// Writes `path` (atomically); `species` names species by index.
pub fn write(path: &Path, p: &Particles, species: &[String]) -> std::io::Result<()> {
    atomic_file::write(path, Durability::Process, |w| rows(w, p, species))
}

fn rows(w: &mut impl Write, p: &Particles, species: &[String]) -> std::io::Result<()> {
    writeln!(w, "x,y,z,radius,species,vx,vy,vz,wx,wy,wz")?;
    for i in p.id_order() {
        let (x, v, o) = (p.pos[i], p.vel[i], p.omega[i]);
        writeln!(
            w,
            "{:?},{:?},{:?},{:?},{},{:?},{:?},{:?},{:?},{:?},{:?}",
            x.x,
            x.y,
            x.z,
            p.radius[i],
            csv::field(&species[p.species[i] as usize]),
            v.x,
            v.y,
            v.z,
            o.x,
            o.y,
            o.z
        )?;
    }
    Ok(())
}
