//! The CSV time series of a run: energies, contacts and per-stage times at each output step.

use crate::sim::Simulation;
use crate::timers::Stage;
use std::io::{BufWriter, Write};
use std::path::Path;

/// A CSV file whose rows start with their step, appended at output steps; a restarted run
/// goes on with it.
pub struct StepCsv {
    out: BufWriter<std::fs::File>,
}

impl StepCsv {
    /// A new file holding `header`.
    pub fn create(path: &Path, header: &str) -> std::io::Result<Self> {
        let mut out = BufWriter::new(std::fs::File::create(path)?);
        writeln!(out, "{header}")?;
        Ok(Self { out })
    }

    /// Goes on with the file of a restarted run: keeps the header and the complete rows up
    /// to `step` (later ones, and a row cut short by a kill, are dropped), then appends.
    pub fn resume(path: &Path, step: u64, header: &str) -> std::io::Result<Self> {
        let text = match std::fs::read(path) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Self::create(path, header),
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
            return Self::create(path, header);
        }
        let f = std::fs::OpenOptions::new().write(true).open(path)?;
        f.set_len(keep as u64)?;
        let f = std::fs::OpenOptions::new().append(true).open(path)?;
        Ok(Self { out: BufWriter::new(f) })
    }

    /// `create` for a fresh run, `resume` from `step` for a restarted one.
    pub fn open(path: &Path, resumed: Option<u64>, header: &str) -> std::io::Result<Self> {
        match resumed {
            None => Self::create(path, header),
            Some(step) => Self::resume(path, step, header),
        }
    }

    /// Appends rows written by `rows`, flushed.
    pub fn append(
        &mut self,
        rows: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
    ) -> std::io::Result<()> {
        rows(&mut self.out)?;
        self.out.flush()
    }
}

/// The run's time series (`series.csv`).
pub struct SeriesWriter {
    csv: StepCsv,
}

impl SeriesWriter {
    fn header() -> String {
        let mut h = String::from(
            "step,time,kinetic_energy,rotational_energy,contacts,wall_contacts,neighbor_pairs,rebuilds,max_overlap_ratio",
        );
        for s in Stage::ALL {
            h.push_str(&format!(",t_{}", s.name()));
        }
        h
    }

    /// The series of a fresh run, or of a restarted one from `resumed`'s step.
    pub fn open(path: &Path, resumed: Option<u64>) -> std::io::Result<Self> {
        Ok(Self { csv: StepCsv::open(path, resumed, &Self::header())? })
    }

    pub fn row(&mut self, sim: &Simulation) -> std::io::Result<()> {
        let c = sim.contact_stats();
        self.csv.append(|out| {
            write!(
                out,
                "{},{:e},{:e},{:e},{},{},{},{},{:e}",
                sim.steps(),
                sim.time(),
                sim.particles().kinetic_energy(),
                sim.particles().rotational_energy(),
                c.contacts,
                c.wall_contacts,
                sim.neighbor_pairs(),
                sim.rebuilds(),
                c.max_overlap_ratio
            )?;
            for s in Stage::ALL {
                write!(out, ",{:e}", sim.timers().seconds(s))?;
            }
            writeln!(out)
        })
    }
}
