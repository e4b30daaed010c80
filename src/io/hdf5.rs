//! HDF5 particle snapshots (cargo feature `hdf5`) with their XDMF time series
//! `particles.xmf`, which ParaView opens.
//!
//! One file per output step, `hdf5/step_<step>.h5`, not one group per step in one file:
//! HDF5 1.10 has no journal, so a run killed while it adds a step to an open file can leave
//! every step in that file unreadable. Each file is written under a temporary name and
//! renamed once closed (all its data flushed), then `particles.xmf` is rewritten to name it:
//! whatever a killed run leaves behind, every `.h5` under its final name is complete and the
//! `.xmf` points at those only.
//!
//! A file holds root attributes `step` and `time` and the group `/particles`, in stable-id
//! order: `position`, `velocity`, `angular_velocity` (N×3 f64), `radius` (f64), `species`
//! (i32), `id` (u32) and `type` (i32): the particle's size class, its type in the binning
//! controller's current global binning (whose radius edges are the dataset's attribute
//! `binning_edges`) or, without a controller, its species. The gas fields go to VTK
//! (`out/gas/`, [`crate::io::vtk::write_gas`]).

use crate::atomic_file::{self, Durability};
use crate::error::RunError;
use crate::io::xdmf::{Field, Step, TimeSeries};
use crate::sim::Simulation;
use glam::DVec3;
use polydem_strategies::Binning;
use std::path::{Path, PathBuf};

/// The group of every step file that holds the particle datasets.
const GROUP: &str = "particles";

/// The datasets besides `position`, as the `.xmf` describes them.
const FIELDS: &[Field] = &[
    Field { name: "velocity", components: 3, number_type: "Float", precision: 8 },
    Field { name: "angular_velocity", components: 3, number_type: "Float", precision: 8 },
    Field { name: "radius", components: 1, number_type: "Float", precision: 8 },
    Field { name: "species", components: 1, number_type: "Int", precision: 4 },
    Field { name: "id", components: 1, number_type: "UInt", precision: 4 },
    Field { name: "type", components: 1, number_type: "Int", precision: 4 },
];

/// Writes `out/hdf5/step_*.h5` and `out/particles.xmf`.
pub struct Hdf5Series {
    out: PathBuf,
    xdmf: TimeSeries,
}

impl Hdf5Series {
    /// The series of a run, or with `resumed_at` the series of the run continued from its
    /// checkpoint at that step: its files up to that step stay and the `.xmf` goes on naming
    /// them; files after it (written after the checkpoint, before the run stopped) go, as the
    /// VTK files do.
    pub fn create(out: &Path, resumed_at: Option<u64>) -> Result<Self, RunError> {
        let dir = out.join("hdf5");
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |e| RunError::io(path, e)
        };
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
        let mut earlier = Vec::new();
        if let Some(at) = resumed_at {
            for entry in std::fs::read_dir(&dir).map_err(io(&dir))? {
                let path = entry.map_err(io(&dir))?.path();
                let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
                let Some(step) = name.strip_prefix("step_").and_then(|n| n.strip_suffix(".h5")?.parse::<u64>().ok())
                else {
                    continue;
                };
                if step > at {
                    std::fs::remove_file(&path).map_err(io(&path))?;
                } else {
                    let (time, particles) = read_step(&path).map_err(|e| io(&path)(std::io::Error::other(e)))?;
                    earlier.push(Step { step, file: format!("hdf5/{name}"), time, particles });
                }
            }
        }
        earlier.sort_by_key(|s| s.step);
        let xdmf = TimeSeries::new(out.join("particles.xmf"), GROUP, "position", FIELDS).with_steps(earlier);
        Ok(Self { out: out.to_path_buf(), xdmf })
    }

    /// The file of `step`, relative to the output folder.
    pub fn step_file(step: u64) -> String {
        format!("hdf5/step_{step:09}.h5")
    }

    /// Writes the current step's file, then names it in the `.xmf`.
    pub fn write(&mut self, sim: &Simulation) -> Result<(), RunError> {
        let file = Self::step_file(sim.steps());
        let path = self.out.join(&file);
        let tmp = atomic_file::temp_path(&path);
        let io = |e| RunError::io(path.display().to_string(), e);
        if let Err(e) = write_step(&tmp, sim) {
            let _ = std::fs::remove_file(&tmp);
            return Err(io(std::io::Error::other(e)));
        }
        atomic_file::commit(&tmp, &path, Durability::Process).map_err(io)?;
        let step = Step { step: sim.steps(), file, time: sim.time(), particles: sim.particles().len() };
        self.xdmf.push(step).map_err(|e| RunError::io(self.xdmf.path().display().to_string(), e))
    }
}

/// The time and particle count of a step file written earlier.
fn read_step(path: &Path) -> ::hdf5::Result<(f64, usize)> {
    let file = ::hdf5::File::open(path)?;
    let time = file.attr("time")?.read_scalar::<f64>()?;
    let particles = file.dataset(&format!("{GROUP}/radius"))?.size();
    Ok((time, particles))
}

/// One step's file, flushed and closed when this returns (errors included: the handles inside
/// are closed first, so the close is not deferred to a drop that cannot report).
fn write_step(path: &Path, sim: &Simulation) -> ::hdf5::Result<()> {
    let file = ::hdf5::File::create(path)?;
    file.new_attr::<u64>().create("step")?.write_scalar(&sim.steps())?;
    file.new_attr::<f64>().create("time")?.write_scalar(&sim.time())?;
    write_particles(&file.create_group(GROUP)?, sim)?;
    file.close()
}

fn write_particles(g: &::hdf5::Group, sim: &Simulation) -> ::hdf5::Result<()> {
    let p = sim.particles();
    let order = p.id_order();
    let vectors = |name: &str, v: &[DVec3]| -> ::hdf5::Result<()> {
        let flat: Vec<f64> = order.iter().flat_map(|&i| v[i].to_array()).collect();
        g.new_dataset::<f64>().shape((order.len(), 3)).create(name)?.write_raw(&flat)
    };
    vectors("position", &p.pos)?;
    vectors("velocity", &p.vel)?;
    vectors("angular_velocity", &p.omega)?;
    let radius: Vec<f64> = order.iter().map(|&i| p.radius[i]).collect();
    g.new_dataset_builder().with_data(&radius).create("radius")?;
    let species: Vec<i32> = order.iter().map(|&i| i32::from(p.species[i])).collect();
    g.new_dataset_builder().with_data(&species).create("species")?;
    let id: Vec<u32> = order.iter().map(|&i| p.id[i]).collect();
    g.new_dataset_builder().with_data(&id).create("id")?;
    match sim.search_report().and_then(|r| r.global_binning) {
        Some(edges) => {
            let b = Binning { edges: edges.to_vec() };
            let types: Vec<i32> = radius.iter().map(|&r| b.type_of(r) as i32).collect();
            let ds = g.new_dataset_builder().with_data(&types).create("type")?;
            ds.new_attr_builder().with_data(edges).create("binning_edges")?;
        }
        None => {
            g.new_dataset_builder().with_data(&species).create("type")?;
        }
    }
    Ok(())
}
