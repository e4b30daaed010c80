//! The run driver: steps a built scene to its end, writing outputs at their interval (and the
//! final state when asked).

use crate::error::RunError;
use crate::io::series::SeriesWriter;
use crate::io::summary::Summary;
use crate::io::vtk;
use crate::scene::{Built, RunPlan};
use crate::sim::Simulation;
use crate::timers::Stage;
use std::path::Path;
use std::time::Instant;

/// Runs `built` and writes `out/summary.json`, `out/series.csv`, `out/vtk/*.vtk` and, with
/// `output.state`, `out/state.csv`; with `output.hdf5`, `out/hdf5/*.h5` and
/// `out/particles.xmf`; with a binning controller, `out/decisions.csv`.
/// On a failing run the summary records the diagnosis and the error is returned.
pub fn run(built: Built, out: &Path) -> Result<Summary, RunError> {
    let Built { mut sim, plan, .. } = built;
    std::fs::create_dir_all(out).map_err(|e| RunError::io(out.display().to_string(), e))?;
    let vtk_dir = out.join("vtk");
    if plan.vtk {
        std::fs::create_dir_all(&vtk_dir).map_err(|e| RunError::io(vtk_dir.display().to_string(), e))?;
    }
    let series_path = out.join("series.csv");
    let mut series = if plan.csv {
        Some(SeriesWriter::create(&series_path).map_err(|e| RunError::io(series_path.display().to_string(), e))?)
    } else {
        None
    };
    #[cfg(feature = "hdf5")]
    let mut hdf5 = if plan.hdf5 { Some(crate::io::hdf5::Hdf5Series::create(out)?) } else { None };
    let start = Instant::now();
    let mut write_output = |sim: &mut Simulation| -> Result<(), RunError> {
        let t = Instant::now();
        if plan.vtk {
            let path = vtk_dir.join(format!("{}_{:09}.vtk", plan.name, sim.steps));
            vtk::write_particles(&path, &sim.particles, sim.steps, sim.time)
                .map_err(|e| RunError::io(path.display().to_string(), e))?;
        }
        #[cfg(feature = "hdf5")]
        if let Some(h) = hdf5.as_mut() {
            h.write(sim)?;
        }
        if let Some(s) = series.as_mut() {
            s.row(sim).map_err(|e| RunError::io(series_path.display().to_string(), e))?;
        }
        sim.timers.add(Stage::Output, t.elapsed());
        Ok(())
    };
    let mut result = Ok(());
    while sim.steps < plan.steps {
        // advance in one go up to the next output (the state is a full step's there)
        let next = if plan.output_interval > 0 {
            (sim.steps / plan.output_interval + 1) * plan.output_interval
        } else {
            plan.steps
        };
        if let Err(e) = sim.advance(next.min(plan.steps) - sim.steps) {
            result = Err(e);
            break;
        }
        write_output(&mut sim)?;
    }
    if plan.steps == 0 {
        write_output(&mut sim)?;
    }
    if result.is_err() {
        // the state where the run stopped, for diagnosis; the run's own error is what matters,
        // so a failure to write this is not reported over it
        let _ = write_output(&mut sim);
    }
    if plan.state {
        let path = out.join("state.csv");
        crate::io::state::write(&path, &sim.particles, &plan.species)
            .map_err(|e| RunError::io(path.display().to_string(), e))?;
    }
    if let Some(c) = sim.controller().filter(|_| plan.decisions) {
        let path = out.join("decisions.csv");
        let write = |path: &Path| -> std::io::Result<()> {
            let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
            crate::controller::write_decisions(&mut f, c.decisions())?;
            std::io::Write::flush(&mut f)
        };
        write(&path).map_err(|e| RunError::io(path.display().to_string(), e))?;
    }
    let summary = summarize(&sim, &plan, start.elapsed().as_secs_f64(), result.as_ref().err().map(|e| e.to_string()));
    let path = out.join("summary.json");
    let json = serde_json::to_string_pretty(&summary).expect("summary serializes");
    std::fs::write(&path, json + "\n").map_err(|e| RunError::io(path.display().to_string(), e))?;
    result.map(|_| summary)
}

/// The run summary at the current state.
pub fn summarize(sim: &Simulation, plan: &RunPlan, wall_seconds: f64, error: Option<String>) -> Summary {
    let c = sim.contact_stats();
    Summary {
        scene: plan.name.clone(),
        status: if error.is_some() { "failed".into() } else { "ok".into() },
        error,
        neighbor: sim.neighbor_name().into(),
        threads: rayon::current_num_threads(),
        steps: sim.steps,
        dt: sim.config.dt,
        sim_time: sim.time,
        wall_seconds,
        stage_seconds: sim.timers.report().into_iter().map(|(k, v)| (k.to_string(), v)).collect(),
        particles: sim.particles.len(),
        neighbor_pairs: sim.neighbor_pairs(),
        candidate_tests: sim.counters.candidate_tests,
        contacts: c.contacts,
        wall_contacts: c.wall_contacts,
        rebuilds: sim.rebuilds(),
        kinetic_energy: sim.particles.kinetic_energy(),
        rotational_energy: sim.particles.rotational_energy(),
        state_hash: sim.state_hash(),
        controller: sim.controller().map(|c| c.report()),
    }
}
