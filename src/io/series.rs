//! The CSV time series of a run: energies, contacts and per-stage times at each output step.

use crate::sim::Simulation;
use crate::timers::Stage;
use std::io::{BufWriter, Write};
use std::path::Path;

pub struct SeriesWriter {
    out: BufWriter<std::fs::File>,
}

impl SeriesWriter {
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let mut out = BufWriter::new(std::fs::File::create(path)?);
        write!(out, "step,time,kinetic_energy,rotational_energy,contacts,wall_contacts,neighbor_pairs,rebuilds,max_overlap_ratio")?;
        for s in Stage::ALL {
            write!(out, ",t_{}", s.name())?;
        }
        writeln!(out)?;
        Ok(Self { out })
    }

    /// Goes on with the series of a restarted run: keeps the header and the complete rows up
    /// to `step` (later ones, and a row cut short by a kill, are dropped), then appends.
    pub fn resume(path: &Path, step: u64) -> std::io::Result<Self> {
        let text = match std::fs::read(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Self::create(path),
            r => r?,
        };
        let mut keep = 0;
        for (k, line) in text.split_inclusive(|&b| b == b'\n').enumerate() {
            let row_step = || std::str::from_utf8(line).ok()?.split(',').next()?.parse::<u64>().ok();
            if !line.ends_with(b"\n") || (k > 0 && row_step().is_none_or(|s| s > step)) {
                break;
            }
            keep += line.len();
        }
        if keep == 0 {
            return Self::create(path);
        }
        let f = std::fs::OpenOptions::new().write(true).open(path)?;
        f.set_len(keep as u64)?;
        let f = std::fs::OpenOptions::new().append(true).open(path)?;
        Ok(Self { out: BufWriter::new(f) })
    }

    pub fn row(&mut self, sim: &Simulation) -> std::io::Result<()> {
        let c = sim.contact_stats();
        write!(
            self.out,
            "{},{:e},{:e},{:e},{},{},{},{},{:e}",
            sim.steps,
            sim.time,
            sim.particles.kinetic_energy(),
            sim.particles.rotational_energy(),
            c.contacts,
            c.wall_contacts,
            sim.neighbor_pairs(),
            sim.rebuilds(),
            c.max_overlap_ratio
        )?;
        for s in Stage::ALL {
            write!(self.out, ",{:e}", sim.timers.seconds(s))?;
        }
        writeln!(self.out)?;
        self.out.flush()
    }
}
