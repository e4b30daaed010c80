//! Scenes: the TOML format ([`spec`]), validation with precise errors, initial-condition
//! generators ([`init`]) and the build of a ready-to-run [`Simulation`].

mod budget;
mod de;
pub mod gas;
mod geometry;
pub mod init;
mod materials;
mod output;
mod placement;
mod probes;
mod report;
mod search;
pub mod spec;

use crate::contact::model::Stiffness;
use crate::contact::ContactLaw;
use crate::error::SceneError;
use crate::gas::couple::GasCoupling;
use crate::gas::GasStage;
use crate::io::ParticleFormat;
use crate::neighbor::RebuildPolicy;
use crate::particles::Particles;
use crate::prescribed::Prescribed;
use crate::probe::Probe;
use crate::sim::{SimConfig, Simulation};
use crate::timestep::{self, AdaptiveDt};
use budget::Budget;
use geometry::{build_domain, build_motions, build_walls, vec3};
use materials::{build_materials, build_species};
use output::{check_output, plain_name};
use placement::{build_particles, check_particles};
use probes::build_probes;
use report::{estimated_impact_speed, estimated_particle_speed, pair_reports, species_reports, PairTimes};
use search::neighbor_search;
use spec::*;
use std::path::{Path, PathBuf};

pub use crate::codec::option_name;
pub use budget::{
    check_disk, human as human_bytes, output_volume, Limit, OutputVolume, MAX_NAME_BYTES, MAX_STEPS, MAX_STEP_SHARE,
    MAX_THREADS,
};
pub use de::parse_toml;
pub use placement::MAX_PARTICLES;
pub use report::{PairReport, Report, SpeciesReport};

/// Default Verlet skin in smallest radii. A skin changes speed, never results (rebuilds are
/// exact); a quarter radius was fastest on the 20k-particle granular gas (papers/dem-engine).
const DEFAULT_SKIN_RADII: f64 = 0.25;

/// A parsed scene and where it came from (for relative paths and output names).
#[derive(Clone, Debug)]
pub struct Scene {
    pub spec: SceneSpec,
    pub base_dir: PathBuf,
    pub name: String,
}

/// Command-line overrides of scene settings.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    pub steps: Option<u64>,
    pub neighbor: Option<String>,
    /// `--binning`: the binning strategy of `multi-grid` or `dynamic`.
    pub binning: Option<String>,
    /// `--verify-neighbors`: turn on neighbor.verify.
    pub verify_neighbors: bool,
    /// `--dt-tolerance`: the adaptive time step with this tolerance (the scene's other
    /// `run.dt` keys kept, a fixed `run.dt` dropped).
    pub dt_tolerance: Option<f64>,
    /// `--calibration`: the controller's calibration file (overrides
    /// neighbor.controller.calibration).
    pub calibration: Option<PathBuf>,
}

/// What the run driver needs beyond the simulation itself.
#[derive(Clone, Debug)]
pub struct RunPlan {
    pub name: String,
    pub steps: u64,
    pub output_interval: u64,
    /// Particle (and gas) files at every output.
    pub vtk: bool,
    pub particle_format: ParticleFormat,
    pub csv: bool,
    /// Write HDF5 snapshots and `particles.xmf` (only in a build with the feature `hdf5`).
    pub hdf5: bool,
    /// Write the final state as `state.csv` (a `kind = "csv"` init reads it back).
    pub state: bool,
    /// Steps between checkpoints; 0 = none.
    pub checkpoint_interval: u64,
    /// Species names by index (for the state file).
    pub species: Vec<String>,
    /// Write the binning controller's decisions (`decisions.csv`).
    pub decisions: bool,
    /// Measurements at every output step (`probe-<name>.csv`, and the last in the summary).
    pub probes: Vec<Probe>,
    /// The species that are not wall particles (the ones a probe collects), by index.
    pub free_species: Vec<(u16, String)>,
    /// The `seed` of every generated `[[init]]` block, in order (the run's manifest records them).
    pub seeds: Vec<u64>,
}

/// A ready simulation with its plan and report.
pub struct Built {
    pub sim: Simulation,
    pub plan: RunPlan,
    pub report: Report,
}

impl Scene {
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::new(path.display().to_string(), format!("cannot read the scene file: {e}")))?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::parse(&text, base, &name)
    }

    /// `--seed K`: every generated `[[init]]` block (lattice, random) takes the seed `K`, so
    /// the scene is the one with `seed = K` written in each block (block k's generator is
    /// seeded with K xor k·0x9E37_79B9_7F4A_7C15, as for the blocks' own seeds, so the blocks
    /// still differ). A scene without such a block has nothing to seed: refused.
    pub fn reseed(&mut self, seed: u64) -> Result<(), SceneError> {
        let mut seeded = 0;
        for block in &mut self.spec.init {
            if let InitSpec::Lattice { seed: s, .. } | InitSpec::Random { seed: s, .. } = block {
                *s = seed;
                seeded += 1;
            }
        }
        if seeded == 0 {
            return Err(SceneError::new(
                "--seed",
                "the scene has no generated [[init]] block (kind = \"lattice\" or \"random\"), so a seed \
                 changes nothing: its replicates would be one run",
            ));
        }
        Ok(())
    }

    /// Parses TOML; errors name the dotted key path (e.g. `species[1].radius`) and, where the
    /// TOML reader knows it, the line.
    pub fn parse(text: &str, base_dir: PathBuf, default_name: &str) -> Result<Scene, SceneError> {
        let spec: SceneSpec = parse_toml(text, "<scene>")?;
        let name = match &spec.name {
            Some(n) => {
                if n.len() > MAX_NAME_BYTES {
                    return Err(SceneError::new(
                        "name",
                        format!(
                            "is {} bytes long, more than the limit of {MAX_NAME_BYTES}: it names the output \
                             folder and files, so use a short name",
                            n.len()
                        ),
                    ));
                }
                if !plain_name(n) {
                    return Err(SceneError::new(
                        "name",
                        format!(
                            "`{n}` cannot name an output folder: use a plain, non-empty name without \
                             `/` or `\\`"
                        ),
                    ));
                }
                n.clone()
            }
            None => default_name.to_string(),
        };
        Ok(Scene { spec, base_dir, name })
    }

    /// Validates everything and builds the simulation. Nothing is written anywhere.
    pub fn build(&self, ov: &Overrides) -> Result<Built, SceneError> {
        let s = &self.spec;
        check_output(&s.output)?;
        let domain = build_domain(&s.domain)?;
        let gravity = vec3(s.gravity, "gravity")?;
        let species = build_species(&s.species)?;
        let probes = build_probes(&s.probe, &domain, &species, s.gas.is_some())?;
        let motions = build_motions(&s.species)?;
        let walls = build_walls(&s.walls, &species)?;
        let gas = s.gas.as_ref().map(|g| gas::build(g, &domain, gravity)).transpose()?;
        let materials = build_materials(&s.contact, &s.species, &species, &walls)?;
        let defaults = ContactLaw::of(s.contact.model);
        let law = ContactLaw {
            model: s.contact.model,
            arms: s.contact.torque_arms.unwrap_or(defaults.arms),
            timing: s.contact.timing.unwrap_or(defaults.timing),
            rolling: s.contact.rolling_model,
        };
        // the gas grid is allocated last, but counts against the memory from the start
        let gas_bytes = gas.as_ref().zip(s.gas.as_ref()).map(|((config, _), g)| {
            let bytes = (config.grid.len() as u64).saturating_mul(budget::BYTES_PER_GAS_CELL);
            (bytes, if g.cells.is_some() { "gas.cells" } else { "gas.cell_size" })
        });
        let budget = Budget::new(budget::memory_limit()?, gas_bytes)?;
        let (inits, origins) = build_particles(s, &species, &domain, &self.base_dir, &budget)?;
        let particles = Particles::try_from_inits(&inits)
            .map_err(|e| SceneError::new("init", format!("cannot allocate the particle arrays: {e}")))?;
        let r = &s.run;
        if !(r.max_initial_overlap.is_finite()
            && r.max_initial_overlap >= 0.0
            && r.max_initial_overlap <= r.max_overlap)
        {
            return Err(SceneError::new(
                "run.max_initial_overlap",
                format!(
                    "must be between 0 and run.max_overlap = {} (a fraction of the smaller radius), got {}",
                    r.max_overlap, r.max_initial_overlap
                ),
            ));
        }
        check_particles(&particles, &inits, &origins, &species, &domain, &walls, r.max_initial_overlap)?;
        let prescribed = Prescribed::new(&motions, &particles);

        // neighbor settings
        let named = ov.neighbor.clone().unwrap_or_else(|| s.neighbor.method.clone());
        let key = if ov.neighbor.is_some() { "--neighbor" } else { "neighbor.method" };
        // `METHOD:BINNING` (as `bench` entries are written) names the binning with the method
        let (method, binning, bkey) = match named.split_once(':') {
            Some((m, b)) => (m, Some(b.to_string()), key),
            None if ov.binning.is_some() => (named.as_str(), ov.binning.clone(), "--binning"),
            None => (named.as_str(), s.neighbor.binning.clone(), "neighbor.binning"),
        };
        let calibration = match (&ov.calibration, &s.neighbor.controller.calibration) {
            (Some(path), _) => Some((path.clone(), "--calibration")),
            (None, Some(file)) => Some((self.base_dir.join(file), "neighbor.controller.calibration")),
            (None, None) => None,
        };
        let calibration = calibration.map(|(path, key)| search::load_calibration(&path, key)).transpose()?;
        let search = neighbor_search(method, key, binning.as_deref(), bkey, &s.neighbor.controller, calibration)?;
        let r_min = particles.min_radius();
        let r_max = particles.max_radius();
        let skin = match s.neighbor.skin {
            Some(k) if !(k.is_finite() && k > 0.0) => {
                return Err(SceneError::new("neighbor.skin", format!("must be a positive length, got {k}")))
            }
            Some(k) => k,
            None => DEFAULT_SKIN_RADII * r_min,
        };
        let rebuild = RebuildPolicy::new(s.neighbor.rebuild, s.neighbor.every)
            .ok_or_else(|| SceneError::new("neighbor.every", "must be at least 1 step"))?;
        let cutoff = (2.0 * r_max + skin).max(if method.ends_with("-paper") { 3.0 * r_max } else { 0.0 });
        for a in 0..3 {
            if domain.periodic[a] && domain.length()[a] < 2.0 * cutoff {
                return Err(SceneError::new(
                    format!("domain.hi[{a}]"),
                    format!(
                        "the periodic length {:.6e} m along axis {a} is shorter than twice the largest neighbor \
                         cutoff {:.6e} m (2 R_max + skin): enlarge the domain or reduce neighbor.skin",
                        domain.length()[a],
                        cutoff
                    ),
                ));
            }
        }

        // time step
        let r = &s.run;
        let dt_ratio = r.dt_ratio.unwrap_or(DEFAULT_DT_RATIO);
        if !(dt_ratio.is_finite() && dt_ratio >= 10.0) {
            return Err(SceneError::new(
                "run.dt_ratio",
                format!(
                    "must be at least 10, got {dt_ratio}: dt = tcoll / dt_ratio must resolve each collision with \
                     at least 10 steps (50 is a good default)"
                ),
            ));
        }
        let (fixed_dt, adaptive) = match (r.dt, ov.dt_tolerance) {
            (Some(DtSpec::Adaptive(a)), Some(t)) => (None, Some(AdaptiveDtSpec { tolerance: Some(t), ..a })),
            (_, Some(t)) => (
                None,
                Some(AdaptiveDtSpec { adaptive: true, tolerance: Some(t), min: None, max: None, resolution: None }),
            ),
            (Some(DtSpec::Fixed(dt)), None) => (Some(dt), None),
            (Some(DtSpec::Adaptive(a)), None) => (None, Some(a)),
            (None, None) => (None, None),
        };
        if fixed_dt.is_some() && r.dt_ratio.is_some() {
            return Err(SceneError::new("run", "both `dt` and `dt_ratio` are set: keep one of them"));
        }
        if !(r.max_overlap.is_finite() && r.max_overlap > 0.0 && r.max_overlap <= 1.0) {
            return Err(SceneError::new(
                "run.max_overlap",
                format!("must be in (0, 1] (a fraction of the smaller radius), got {}", r.max_overlap),
            ));
        }
        if r.energy_every == 0 {
            return Err(SceneError::new(
                "run.energy_every",
                format!(
                    "must be at least 1 (steps between the stability guard's energy checks; default {})",
                    crate::guard::DEFAULT_ENERGY_EVERY
                ),
            ));
        }
        let wall_speed = walls.iter().map(|w| w.wall.peak_speed()).fold(prescribed.top_speed(), f64::max);
        let speed = estimated_impact_speed(&particles, &domain, gravity, wall_speed);
        let PairTimes { pairs, tmin, limiting, tmin_walls, limiting_walls } =
            pair_reports(law.model, &particles, &species, &walls, &materials, speed);
        if !tmin.is_finite() && fixed_dt.is_none() {
            return Err(if pairs.iter().any(|p| p.sets_dt) {
                // an elastic contact's duration grows without bound as the impact speed goes to 0
                SceneError::new(
                    "run.dt",
                    format!(
                        "is needed: the collision time of contact.model = \"{}\" depends on the impact speed, and \
                         this scene has none to estimate it from (no velocities, gravity or moving walls)",
                        law.model.name()
                    ),
                )
            } else {
                SceneError::new(
                    "species",
                    "no pair of particles (or particle and wall) can ever touch: nothing sets the time step",
                )
            });
        }
        let (dt, dt_ratio) = match fixed_dt {
            None => (tmin / dt_ratio, dt_ratio),
            Some(dt) if dt.is_finite() && dt > 0.0 && dt <= tmin / 10.0 => (dt, tmin / dt),
            Some(dt) => {
                return Err(SceneError::new(
                    "run.dt",
                    format!(
                        "must be a positive time step of at most tcoll({limiting}) / 10 = {:e} s, got {dt:e}: \
                         each collision needs at least 10 steps",
                        tmin / 10.0
                    ),
                ))
            }
        };
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SceneError::new(
                "run.dt_ratio",
                format!(
                    "the time step tcoll({limiting}) / dt_ratio = {tmin:e} / {dt_ratio} = {dt:e} s is not a usable \
                     positive number: check the radii, densities and kn of that pair"
                ),
            ));
        }
        let steps = match (ov.steps, r.steps, r.end_time) {
            (Some(n), _, _) => n,
            (None, Some(_), Some(_)) => {
                return Err(SceneError::new("run", "both `steps` and `end_time` are set: keep one of them"))
            }
            (None, Some(n), None) => n,
            // an adaptive step runs until the end time (its step count is not known before)
            (None, None, Some(t)) if t.is_finite() && t > 0.0 && adaptive.is_some() => budget::MAX_STEPS,
            (None, None, Some(t)) if t.is_finite() && t > 0.0 => budget::steps_for(t, dt)?,
            (None, None, Some(t)) => {
                return Err(SceneError::new("run.end_time", format!("must be a positive time, got {t}")))
            }
            (None, None, None) => {
                return Err(SceneError::new(
                    "run",
                    "says neither how long to run nor how many steps: set `steps` (a number of time \
                     steps) or `end_time` (seconds)",
                ))
            }
        };

        budget::check_steps(steps, if ov.steps.is_some() { "--steps" } else { "run.steps" })?;
        let stiffness = if law.model.get().stiffness() == Stiffness::Elastic { "young_modulus" } else { "kn" };
        let dt_key = if r.dt.is_some() { "run.dt" } else { "run.dt_ratio" };
        let adaptive = match adaptive {
            None => None,
            Some(a) => Some(adaptive_dt(&a, dt, tmin.min(tmin_walls), speed, gas.is_some()).map_err(|e| {
                // the flag's value, named as the flag
                if ov.dt_tolerance.is_some() && e.key == "run.dt.tolerance" {
                    SceneError::new("--dt-tolerance", e.message)
                } else {
                    e
                }
            })?),
        };
        let fastest = estimated_particle_speed(&particles, &domain, gravity, wall_speed);
        budget::check_step_share(fastest, dt, r_min, dt_key, &limiting, stiffness)?;
        let gas_cells = gas.as_ref().map_or(0, |(config, _)| config.grid.cells());

        let report = Report {
            contact_model: law.model.name().to_string(),
            particles: particles.len(),
            species: species_reports(&particles, &species, &domain),
            pairs,
            dt,
            dt_ratio,
            adaptive,
            limiting_pair: limiting,
            dt_counting_wall_pairs: dt * tmin_walls / tmin,
            limiting_pair_counting_wall_pairs: limiting_walls,
            steps,
            sim_time: match (&adaptive, r.end_time) {
                (Some(_), Some(t)) if steps == budget::MAX_STEPS => t,
                _ => steps as f64 * dt,
            },
            skin,
            neighbor: match &binning {
                Some(b) => format!("{method} (binning {b})"),
                None => method.to_string(),
            },
            rebuild: match rebuild {
                RebuildPolicy::Displacement => "when a particle has moved half the skin".into(),
                RebuildPolicy::Every(k) => format!("every {k} steps"),
            },
            estimated_impact_speed: speed,
            max_overlap: r.max_overlap,
            gas_cells,
            memory_bytes: budget.bytes(particles.len()),
            memory_limit: budget.limit().cloned(),
            output: OutputVolume::default(),
        };
        let config = SimConfig {
            dt,
            adaptive,
            end_time: if adaptive.is_some() && ov.steps.is_none() && r.steps.is_none() { r.end_time } else { None },
            gravity,
            integrator: r.integrator,
            law,
            skin,
            rebuild,
            max_overlap_ratio: r.max_overlap,
            energy_every: r.energy_every,
            verify_neighbors: s.neighbor.verify || ov.verify_neighbors,
            species: species.iter().map(|d| d.name.clone()).collect(),
        };
        let plan = RunPlan {
            name: self.name.clone(),
            steps,
            output_interval: s.output.interval,
            vtk: s.output.vtk,
            particle_format: s.output.particle_format,
            csv: s.output.csv,
            hdf5: s.output.hdf5,
            state: s.output.state,
            checkpoint_interval: s.output.checkpoint_interval,
            decisions: s.neighbor.controller.log.unwrap_or(true),
            species: species.iter().map(|d| d.name.clone()).collect(),
            probes,
            free_species: species.iter().filter(|d| !d.fixed).map(|d| (d.index, d.name.clone())).collect(),
            seeds: s
                .init
                .iter()
                .filter_map(|b| match b {
                    InitSpec::Lattice { seed, .. } | InitSpec::Random { seed, .. } => Some(*seed),
                    InitSpec::Csv { .. } | InitSpec::Particles { .. } => None,
                })
                .collect(),
        };
        // an adaptive run to an end time: its outputs estimated at the fixed step's count
        let expected = if steps == budget::MAX_STEPS && adaptive.is_some() {
            RunPlan { steps: budget::steps_for(report.sim_time, dt).unwrap_or(budget::MAX_STEPS), ..plan.clone() }
        } else {
            plan.clone()
        };
        let report = Report { output: output_volume(&expected, report.particles, gas_cells), ..report };
        let wall_list = walls.into_iter().map(|w| w.wall).collect();
        let mut sim = Simulation::new(particles, domain, wall_list, materials, config, search, prescribed);
        // built only when the scene has a [gas] table
        if let Some((config, law)) = gas {
            sim.set_gas(GasCoupling::new(GasStage::new(config), law));
        }
        Ok(Built { sim, plan, report })
    }
}

/// The adaptive step's settings from `run.dt = { adaptive = true, ... }`, with the scene's
/// fixed step `dt` (the first step), its shortest collision time `tmin` over the pairs and walls
/// that can touch, and its estimated impact speed (the error norm's velocity floor).
fn adaptive_dt(a: &AdaptiveDtSpec, dt: f64, tmin: f64, speed: f64, gas: bool) -> Result<AdaptiveDt, SceneError> {
    if !a.adaptive {
        return Err(SceneError::new(
            "run.dt.adaptive",
            "is false: give run.dt as a number of seconds (or run.dt_ratio) for a fixed step, or set adaptive = true",
        ));
    }
    if gas {
        return Err(SceneError::new(
            "run.dt.adaptive",
            "is not available with a [gas] table yet: the fluid step and the particle forces it holds span a whole \
             number of equal DEM steps. Use a fixed step (run.dt_ratio or run.dt)",
        ));
    }
    let positive = |key: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(SceneError::new(&format!("run.dt.{key}"), format!("must be a positive number, got {v}")))
        }
    };
    let tolerance = positive("tolerance", a.tolerance.unwrap_or(timestep::DEFAULT_TOLERANCE))?;
    if tolerance > 0.5 {
        return Err(SceneError::new(
            "run.dt.tolerance",
            format!(
                "must be at most 0.5, got {tolerance}: it is the local error per step relative to the speed (the \
                 default {} is as accurate as dt = tcoll / 50)",
                timestep::DEFAULT_TOLERANCE
            ),
        ));
    }
    let resolution = a.resolution.unwrap_or(timestep::resolution_for(tolerance));
    if !(resolution.is_finite() && resolution >= 5.0) {
        return Err(SceneError::new(
            "run.dt.resolution",
            format!(
                "must be at least 5 steps per collision, got {resolution} (default: the steps the tolerance needs, \
                 pi / sqrt(2 tolerance), at least {})",
                timestep::MIN_RESOLUTION
            ),
        ));
    }
    // by default down to a hundredth of the fixed step, up to ten collision times
    let min = positive("min", a.min.unwrap_or(dt / 100.0))?;
    let max = positive("max", a.max.unwrap_or(10.0 * tmin))?;
    if min > max {
        return Err(SceneError::new("run.dt.min", format!("{min:e} s is above run.dt.max = {max:e} s")));
    }
    Ok(AdaptiveDt { tolerance, min, max, resolution, v_ref: speed.max(1e-12), unseen: tmin / resolution })
}
