//! Scenes: the TOML format ([`spec`]), validation with precise errors, initial-condition
//! generators ([`init`]) and the build of a ready-to-run [`Simulation`].

pub mod gas;
pub mod init;
pub mod spec;

use crate::contact::{ContactLaw, ContactTiming, Tangential, TorqueArms};
use crate::controller::{Controlled, ControllerConfig};
use crate::domain::Domain;
use crate::error::SceneError;
use crate::gas::couple::GasCoupling;
use crate::gas::GasStage;
use crate::integrate::Integrator;
use crate::material::{effective_mass, MaterialTable, PairMaterial};
use crate::neighbor::{self, MultiGrid, NeighborList, NeighborSearch, RebuildPolicy, TypeMap};
use crate::particles::{ParticleInit, Particles};
use crate::prescribed::{Prescribed, RigidMotion, Rotation, Translation};
use crate::probe::{BinsProbe, PressureProbe, Probe, SegregationProbe};
use crate::sim::{SimConfig, Simulation};
use crate::wall::Wall;
use glam::DVec3;
use init::{RadiusLaw, SpeciesDef};
use spec::*;
use std::collections::{BTreeSet, HashMap};
use std::path::{Path, PathBuf};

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
}

/// What the run driver needs beyond the simulation itself.
#[derive(Clone, Debug)]
pub struct RunPlan {
    pub name: String,
    pub steps: u64,
    pub output_interval: u64,
    pub vtk: bool,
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
}

/// Derived quantities, printed by `polydem check`.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    pub particles: usize,
    pub species: Vec<SpeciesReport>,
    pub pairs: Vec<PairReport>,
    pub dt: f64,
    pub dt_ratio: f64,
    pub limiting_pair: String,
    /// The time step a rule that also counted pairs of wall particles (which never touch each
    /// other) would give at the same ratio, and the pair that would set it: the seed's rule.
    pub dt_counting_wall_pairs: f64,
    pub limiting_pair_counting_wall_pairs: String,
    pub steps: u64,
    pub sim_time: f64,
    pub skin: f64,
    pub neighbor: String,
    /// The rebuild policy in words.
    pub rebuild: String,
    pub estimated_impact_speed: f64,
    /// `run.max_overlap`: the overlap (fraction of the smaller radius) that stops a run.
    pub max_overlap: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct SpeciesReport {
    pub name: String,
    pub count: usize,
    pub volume_fraction: f64,
    pub radius_min: f64,
    pub radius_max: f64,
    pub fixed: bool,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct PairReport {
    pub between: [String; 2],
    pub kn: f64,
    pub restitution: f64,
    pub friction: f64,
    pub tcoll: f64,
    /// Peak overlap at the estimated impact speed, as a fraction of the smaller radius.
    pub peak_overlap_ratio: f64,
    pub sets_dt: bool,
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

    /// Parses TOML; errors name the dotted key path (e.g. `species[1].radius`) and, where the
    /// TOML reader knows it, the line.
    pub fn parse(text: &str, base_dir: PathBuf, default_name: &str) -> Result<Scene, SceneError> {
        let spec: SceneSpec = parse_toml(text, "<scene>")?;
        let name = match &spec.name {
            Some(n) => {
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
        let materials = build_materials(&s.contact, &species, &walls)?;
        let lammps = s.contact.model == ContactModelName::LammpsGranular;
        let law = ContactLaw {
            tangential: match s.contact.model {
                ContactModelName::MfixExa => Tangential::Coulomb,
                ContactModelName::SpringHistory => Tangential::SpringHistory,
                ContactModelName::LammpsGranular => Tangential::LinearHistory,
            },
            arms: match s.contact.torque_arms {
                None if lammps => TorqueArms::Lammps,
                None | Some(TorqueArmsName::Contact) => TorqueArms::Contact,
                Some(TorqueArmsName::MfixExaSwapped) => TorqueArms::MfixExaSwapped,
                Some(TorqueArmsName::Lammps) => TorqueArms::Lammps,
            },
            timing: match s.contact.timing {
                None if lammps => ContactTiming::Sampled,
                None | Some(ContactTimingName::Resolved) => ContactTiming::Resolved,
                Some(ContactTimingName::Sampled) => ContactTiming::Sampled,
            },
        };
        let (inits, origins) = build_particles(s, &species, &domain, &self.base_dir)?;
        let mut particles = Particles::default();
        for p in &inits {
            particles.push(p);
        }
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
        let search = neighbor_search(method, key, binning.as_deref(), bkey, &s.neighbor.controller)?;
        let r_min = particles.min_radius();
        let r_max = particles.max_radius();
        let skin = match s.neighbor.skin {
            Some(k) if !(k.is_finite() && k > 0.0) => {
                return Err(SceneError::new("neighbor.skin", format!("must be a positive length, got {k}")))
            }
            Some(k) => k,
            None => DEFAULT_SKIN_RADII * r_min,
        };
        let rebuild = match s.neighbor.rebuild {
            RebuildName::Displacement => RebuildPolicy::Displacement,
            RebuildName::Every if s.neighbor.every == 0 => {
                return Err(SceneError::new("neighbor.every", "must be at least 1 step"))
            }
            RebuildName::Every => RebuildPolicy::Every(s.neighbor.every),
        };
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
        if r.dt.is_some() && r.dt_ratio.is_some() {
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
        let speed = estimated_impact_speed(&particles, &domain, gravity, prescribed.top_speed());
        let PairTimes { pairs, tmin, limiting, tmin_walls, limiting_walls } =
            pair_reports(&particles, &species, &walls, &materials, speed);
        if !tmin.is_finite() {
            return Err(SceneError::new(
                "species",
                "no pair of particles (or particle and wall) can ever touch: nothing sets the time step",
            ));
        }
        let (dt, dt_ratio) = match r.dt {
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
            (None, None, Some(t)) if t.is_finite() && t > 0.0 => (t / dt).ceil() as u64,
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

        let report = Report {
            particles: particles.len(),
            species: species_reports(&particles, &species, &domain),
            pairs,
            dt,
            dt_ratio,
            limiting_pair: limiting,
            dt_counting_wall_pairs: dt * tmin_walls / tmin,
            limiting_pair_counting_wall_pairs: limiting_walls,
            steps,
            sim_time: steps as f64 * dt,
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
        };
        let config = SimConfig {
            dt,
            gravity,
            integrator: match r.integrator {
                IntegratorName::SymplecticEuler => Integrator::SymplecticEuler,
                IntegratorName::VelocityVerlet => Integrator::VelocityVerlet,
            },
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
            csv: s.output.csv,
            hdf5: s.output.hdf5,
            state: s.output.state,
            checkpoint_interval: s.output.checkpoint_interval,
            decisions: s.neighbor.controller.log.unwrap_or(true),
            species: species.iter().map(|d| d.name.clone()).collect(),
            probes,
            free_species: species.iter().filter(|d| !d.fixed).map(|d| (d.index, d.name.clone())).collect(),
        };
        let wall_list = walls.into_iter().map(|w| w.wall).collect();
        let mut sim = Simulation::new(particles, domain, wall_list, materials, config, search, prescribed);
        // built only when the scene has a [gas] table
        if let Some((config, law)) = gas {
            sim.set_gas(GasCoupling::new(GasStage::new(config), law));
        }
        Ok(Built { sim, plan, report })
    }
}

/// Parses a TOML file into `T`; errors name the dotted key path (`root` for the file as a
/// whole) and, where the TOML reader knows it, the line. Shared by scenes and the other TOML
/// inputs (`polydem accuracy` specs).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, root: &str) -> Result<T, SceneError> {
    let de =
        toml::de::Deserializer::parse(text).map_err(|e| SceneError::new("<toml>", e.to_string().trim().to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let outer = e.path().to_string();
        let inner = e.into_inner();
        let (nested, msg) = spec::split_path(inner.message());
        let mut key = spec::join_path(&outer, nested.unwrap_or(""));
        if key.is_empty() || key == "." {
            key = root.to_string();
        }
        let mut message = friendly_serde_message(msg.trim());
        let located = !message.starts_with("missing field");
        if let (Some(span), true) = (inner.span(), located) {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            message.push_str(&format!(" (line {line})"));
        }
        SceneError::new(key, message)
    })
}

/// Whether `n` can name a file or folder: not empty, no path separators or control characters.
fn plain_name(n: &str) -> bool {
    !(n.trim().is_empty() || n == "." || n == ".." || n.contains(['/', '\\']) || n.chars().any(char::is_control))
}

/// The `[[probe]]` tables, checked: plain unique names; bins with ascending edges and a region
/// inside the domain; segregation between two free species; pressure planes inside the
/// domain of a scene with gas.
fn build_probes(
    list: &[ProbeSpec],
    domain: &Domain,
    species: &[SpeciesDef],
    gas: bool,
) -> Result<Vec<Probe>, SceneError> {
    let mut out: Vec<Probe> = Vec::new();
    let axis_index = |a: &AxisName| match a {
        AxisName::X => 0,
        AxisName::Y => 1,
        AxisName::Z => 2,
    };
    for (k, spec) in list.iter().enumerate() {
        let key = format!("probe[{k}]");
        let name = match spec {
            ProbeSpec::Bins { name, .. } | ProbeSpec::Segregation { name, .. } | ProbeSpec::Pressure { name, .. } => {
                name
            }
        };
        if !plain_name(name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("`{name}` cannot name the probe's file probe-<name>.csv: use a plain, non-empty name"),
            ));
        }
        if out.iter().any(|p| p.name() == name) {
            return Err(SceneError::new(format!("{key}.name"), format!("`{name}` is already the name of a probe")));
        }
        out.push(match spec {
            ProbeSpec::Bins { name, axis, edges, region } => {
                Probe::Bins(bins_probe(name, axis_index(axis), edges, region, domain, &key)?)
            }
            ProbeSpec::Segregation { name, small, large, axis, datum, s_max } => {
                let a = axis_index(axis);
                let free = |n: &str, field: &str| match species.iter().find(|d| d.name == n) {
                    Some(d) if !d.fixed => Ok(d.index),
                    Some(_) => Err(SceneError::new(
                        format!("{key}.{field}"),
                        format!("`{n}` is a species of wall particles: name a free species"),
                    )),
                    None => Err(SceneError::new(
                        format!("{key}.{field}"),
                        format!(
                            "no species is named `{n}` (the scene has {})",
                            species.iter().map(|d| format!("`{}`", d.name)).collect::<Vec<_>>().join(", ")
                        ),
                    )),
                };
                let (small, large) = (free(small, "small")?, free(large, "large")?);
                if small == large {
                    return Err(SceneError::new(format!("{key}.large"), "must be another species than `small`"));
                }
                let datum = datum.unwrap_or(domain.lo[a]);
                if !datum.is_finite() {
                    return Err(SceneError::new(format!("{key}.datum"), "must be a finite position (m)"));
                }
                if let Some(m) = s_max.filter(|m| !(m.is_finite() && *m > 1.0)) {
                    return Err(SceneError::new(
                        format!("{key}.s_max"),
                        format!("must be above 1 (s = (S − 1)/(S_max − 1)), got {m}"),
                    ));
                }
                Probe::Segregation(SegregationProbe { name: name.clone(), small, large, axis: a, datum, s_max: *s_max })
            }
            ProbeSpec::Pressure { name, axis, at } => {
                let a = axis_index(axis);
                if !gas {
                    return Err(SceneError::new(
                        format!("{key}.kind"),
                        "a pressure probe reads the gas: the scene has no [gas] table",
                    ));
                }
                if at.is_empty() {
                    return Err(SceneError::new(format!("{key}.at"), "give at least one plane position (m)"));
                }
                if let Some(i) = at.iter().position(|z| !(z.is_finite() && *z >= domain.lo[a] && *z <= domain.hi[a])) {
                    return Err(SceneError::new(
                        format!("{key}.at[{i}]"),
                        format!(
                            "{} is outside the domain along {} ({} .. {} m)",
                            at[i],
                            ["x", "y", "z"][a],
                            domain.lo[a],
                            domain.hi[a]
                        ),
                    ));
                }
                Probe::Pressure(PressureProbe { name: name.clone(), axis: a, at: at.clone() })
            }
        });
    }
    Ok(out)
}

/// A `bins` probe, checked: ascending edges, a region inside the domain.
fn bins_probe(
    name: &str,
    axis: usize,
    edges: &[f64],
    region: &Option<RegionSpec>,
    domain: &Domain,
    key: &str,
) -> Result<BinsProbe, SceneError> {
    if edges.len() < 2 {
        return Err(SceneError::new(
            format!("{key}.edges"),
            format!("needs at least two edges (one bin), got {}", edges.len()),
        ));
    }
    if let Some(i) =
        (1..edges.len()).find(|&i| !(edges[i].is_finite() && edges[i - 1].is_finite() && edges[i] > edges[i - 1]))
    {
        return Err(SceneError::new(
            format!("{key}.edges[{i}]"),
            format!("edges must be finite and strictly ascending: {} follows {}", edges[i], edges[i - 1]),
        ));
    }
    let (lo, hi) = match region {
        Some(r) => {
            check_region(r, domain, key)?;
            (DVec3::from(r.lo), DVec3::from(r.hi))
        }
        None => (domain.lo, domain.hi),
    };
    Ok(BinsProbe { name: name.to_string(), axis, edges: edges.to_vec(), lo, hi })
}

/// HDF5 output needs a system library, so it is an optional cargo feature: a build without
/// it refuses the key rather than silently writing less.
fn check_output(o: &OutputSpec) -> Result<(), SceneError> {
    if o.hdf5 && !cfg!(feature = "hdf5") {
        return Err(SceneError::new(
            "output.hdf5",
            "this polydem was built without HDF5 output: rebuild it with the cargo feature `hdf5` \
             (`cargo build --release --features hdf5`, needs the system package libhdf5-dev), or set \
             output.hdf5 = false (VTK output needs nothing)",
        ));
    }
    Ok(())
}

/// serde's type names in plain words.
fn friendly_serde_message(msg: &str) -> String {
    let mut m = msg.to_string();
    for (from, to) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected usize", "expected a whole number ≥ 0"),
        ("expected a boolean", "expected true or false"),
        ("expected a string", "expected a string in quotes"),
    ] {
        m = m.replace(from, to);
    }
    if m.starts_with("invalid type: sequence") || m.starts_with("invalid length") {
        m.push_str(" (vectors are written [x, y, z])");
    }
    m
}

fn vec3(v: [f64; 3], key: &str) -> Result<DVec3, SceneError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(DVec3::from(v))
    } else {
        Err(SceneError::new(key, "every component must be a finite number"))
    }
}

fn build_domain(d: &DomainSpec) -> Result<Domain, SceneError> {
    let lo = vec3(d.lo, "domain.lo")?;
    let hi = vec3(d.hi, "domain.hi")?;
    for a in 0..3 {
        if hi[a] <= lo[a] {
            return Err(SceneError::new(
                format!("domain.hi[{a}]"),
                format!(
                    "domain.hi[{a}] = {} must exceed domain.lo[{a}] = {}: the box needs a positive \
                     length on every axis",
                    hi[a], lo[a]
                ),
            ));
        }
        if !(hi[a] - lo[a]).is_finite() {
            return Err(SceneError::new(
                format!("domain.hi[{a}]"),
                "the domain length along this axis overflows: use a box of a sensible size",
            ));
        }
    }
    Ok(Domain::new(lo, hi, d.periodic))
}

fn build_species(list: &[SpeciesSpec]) -> Result<Vec<SpeciesDef>, SceneError> {
    if list.is_empty() {
        return Err(SceneError::new("species", "define at least one [[species]]"));
    }
    if list.len() > u16::MAX as usize {
        return Err(SceneError::new("species", "too many species"));
    }
    let mut out: Vec<SpeciesDef> = Vec::new();
    for (k, s) in list.iter().enumerate() {
        let key = format!("species[{k}]");
        if s.name.trim().is_empty() {
            return Err(SceneError::new(format!("{key}.name"), "must not be empty"));
        }
        if let Some(o) = out.iter().find(|o| o.name == s.name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("`{}` is already the name of species[{}]: species names must be unique", s.name, o.index),
            ));
        }
        if !(s.density.is_finite() && s.density > 0.0) {
            return Err(SceneError::new(
                format!("{key}.density"),
                format!("must be positive (kg/m³), got {}", s.density),
            ));
        }
        let radius = RadiusLaw::from_spec(s.radius, &s.distribution, &key)?;
        out.push(SpeciesDef { index: k as u16, name: s.name.clone(), radius, density: s.density, fixed: s.fixed });
    }
    Ok(out)
}

/// The prescribed motions of wall species, by species index.
fn build_motions(list: &[SpeciesSpec]) -> Result<Vec<(u16, RigidMotion)>, SceneError> {
    let mut out = Vec::new();
    for (k, s) in list.iter().enumerate() {
        let Some(motion) = &s.motion else { continue };
        let key = format!("species[{k}].motion");
        if !s.fixed {
            return Err(SceneError::new(
                &key,
                format!(
                    "species `{}` is not fixed: only wall particles (`fixed = true`) follow a prescribed \
                     motion; free particles move by the forces on them",
                    s.name
                ),
            ));
        }
        let start_at = |start: f64| {
            if start.is_finite() && start >= 0.0 {
                Ok(start)
            } else {
                Err(SceneError::new(
                    format!("{key}.start"),
                    format!("must be a time ≥ 0 (s) at which the motion starts, got {start}"),
                ))
            }
        };
        let motion = match *motion {
            MotionSpec::Rotate { axis, center, omega, start } => {
                let axis = vec3(axis, &format!("{key}.axis"))?;
                if !(axis.length() > 0.0 && axis.length().is_finite()) {
                    return Err(SceneError::new(
                        format!("{key}.axis"),
                        "must not be the zero vector: give the direction of the rotation axis, e.g. [0, 1, 0]",
                    ));
                }
                let center = vec3(center, &format!("{key}.center"))?;
                if !omega.is_finite() {
                    return Err(SceneError::new(
                        format!("{key}.omega"),
                        format!("must be a finite angular speed (rad/s, right-handed about the axis), got {omega}"),
                    ));
                }
                RigidMotion::Rotate(Rotation { axis: axis.normalize(), center, omega, start: start_at(start)? })
            }
            MotionSpec::Translate { velocity, start, end, distance } => {
                let velocity = vec3(velocity, &format!("{key}.velocity"))?;
                let start = start_at(start)?;
                let stop = match (end, distance) {
                    (Some(_), Some(_)) => {
                        return Err(SceneError::new(
                            &key,
                            "both `end` and `distance` are set: the motion stops at one of them, keep one",
                        ))
                    }
                    (None, None) => f64::INFINITY,
                    (Some(end), None) if end.is_finite() && end > start => end,
                    (Some(end), None) => {
                        return Err(SceneError::new(
                            format!("{key}.end"),
                            format!("must be a time (s) after the start {start}, got {end}"),
                        ))
                    }
                    (None, Some(d)) if d.is_finite() && d > 0.0 && velocity.length() > 0.0 => {
                        start + d / velocity.length()
                    }
                    (None, Some(d)) => {
                        return Err(SceneError::new(
                            format!("{key}.distance"),
                            format!(
                                "must be a positive length (m) travelled at a nonzero velocity, got {d} at \
                                 speed {}",
                                velocity.length()
                            ),
                        ))
                    }
                };
                RigidMotion::Translate(Translation { velocity, start, stop })
            }
        };
        out.push((k as u16, motion));
    }
    Ok(out)
}

struct WallDef {
    wall: Wall,
    kn: Option<f64>,
    restitution: Option<f64>,
    friction: Option<f64>,
}

fn build_walls(list: &[WallSpec], species: &[SpeciesDef]) -> Result<Vec<WallDef>, SceneError> {
    let mut out: Vec<WallDef> = Vec::new();
    for (k, w) in list.iter().enumerate() {
        let key = format!("walls[{k}]");
        if w.name.trim().is_empty() {
            return Err(SceneError::new(format!("{key}.name"), "must not be empty"));
        }
        if out.iter().any(|o| o.wall.name == w.name) || species.iter().any(|s| s.name == w.name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("`{}` is already the name of a wall or species", w.name),
            ));
        }
        let point = vec3(w.point, &format!("{key}.point"))?;
        let normal = vec3(w.normal, &format!("{key}.normal"))?;
        if !(normal.length() > 0.0 && normal.length().is_finite()) {
            return Err(SceneError::new(
                format!("{key}.normal"),
                "must not be the zero vector: give the direction pointing into the domain, e.g. \
                 [0, 0, 1] for a floor",
            ));
        }
        out.push(WallDef {
            wall: Wall { name: w.name.clone(), point, normal: normal.normalize() },
            kn: w.kn,
            restitution: w.restitution,
            friction: w.friction,
        });
    }
    Ok(out)
}

fn check_material(kn: f64, e: f64, mu: f64, mu_r: f64, key: &str) -> Result<(), SceneError> {
    if !(kn.is_finite() && kn > 0.0) {
        return Err(SceneError::new(format!("{key}.kn"), format!("must be a positive stiffness (N/m), got {kn}")));
    }
    if !(e.is_finite() && e > 0.0 && e <= 1.0) {
        return Err(SceneError::new(
            format!("{key}.restitution"),
            format!(
                "must be in (0, 1], got {e}: 1 is elastic; 0 (perfectly plastic) and values above 1 \
                 (energy gain) have no spring–dashpot"
            ),
        ));
    }
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(SceneError::new(format!("{key}.friction"), format!("must be ≥ 0 (0 = frictionless), got {mu}")));
    }
    if !(mu_r.is_finite() && mu_r >= 0.0) {
        return Err(SceneError::new(
            format!("{key}.rolling_friction"),
            format!("must be ≥ 0 (0 disables rolling friction), got {mu_r}"),
        ));
    }
    Ok(())
}

/// How the scene sets kt: a share of each pair's kn, or one value for all pairs.
#[derive(Clone, Copy)]
enum TangentialStiffness {
    Ratio(f64),
    Fixed(f64),
}

fn check_eta_n(eta_n: Option<f64>, key: &str) -> Result<(), SceneError> {
    match eta_n {
        Some(eta) if !(eta.is_finite() && eta >= 0.0) => Err(SceneError::new(
            format!("{key}.eta_n"),
            format!("must be a normal damping coefficient ≥ 0 (N s/m), got {eta}"),
        )),
        _ => Ok(()),
    }
}

fn build_materials(c: &ContactSpec, species: &[SpeciesDef], walls: &[WallDef]) -> Result<MaterialTable, SceneError> {
    check_material(c.kn, c.restitution, c.friction, c.rolling_friction, "contact")?;
    let kt_of = match (c.kt_ratio, c.kt) {
        (Some(_), Some(_)) => {
            return Err(SceneError::new("contact", "both `kt_ratio` and `kt` are set: keep one of them"))
        }
        (Some(r), None) if !(r.is_finite() && r > 0.0) => {
            return Err(SceneError::new("contact.kt_ratio", format!("must be positive, got {r}")))
        }
        (None, Some(kt)) if !(kt.is_finite() && kt > 0.0) => {
            return Err(SceneError::new("contact.kt", format!("must be a positive stiffness (N/m), got {kt}")))
        }
        (None, Some(kt)) => TangentialStiffness::Fixed(kt),
        (r, None) => TangentialStiffness::Ratio(r.unwrap_or(2.0 / 7.0)),
    };
    if !(c.eta_t_ratio.is_finite() && c.eta_t_ratio >= 0.0) {
        return Err(SceneError::new("contact.eta_t_ratio", "must be ≥ 0"));
    }
    check_eta_n(c.eta_n, "contact")?;
    let make = |kn: f64, e: f64, mu: f64, mu_r: f64, eta_n: Option<f64>| {
        let mut m = PairMaterial::new(kn, e, mu);
        m.rolling_friction = mu_r;
        m.kt = match kt_of {
            TangentialStiffness::Fixed(kt) => kt,
            TangentialStiffness::Ratio(r) => r * kn,
        };
        m.eta_t_ratio = c.eta_t_ratio;
        m.fixed_eta_n = eta_n;
        m
    };
    let ns = species.len();
    let base = make(c.kn, c.restitution, c.friction, c.rolling_friction, c.eta_n);
    let mut pairs = vec![base; ns * ns];
    let mut wall_mats = Vec::with_capacity(walls.len() * ns);
    for (k, w) in walls.iter().enumerate() {
        let (kn, e, mu) =
            (w.kn.unwrap_or(c.kn), w.restitution.unwrap_or(c.restitution), w.friction.unwrap_or(c.friction));
        check_material(kn, e, mu, c.rolling_friction, &format!("walls[{k}]"))?;
        wall_mats.extend(std::iter::repeat_n(make(kn, e, mu, c.rolling_friction, c.eta_n), ns));
    }
    let species_index = |name: &str| species.iter().position(|s| s.name == name);
    let wall_index = |name: &str| walls.iter().position(|w| w.wall.name == name);
    for (k, p) in c.pairs.iter().enumerate() {
        let key = format!("contact.pairs[{k}]");
        let apply = |m: &PairMaterial| -> Result<PairMaterial, SceneError> {
            let (kn, e, mu, mu_r) = (
                p.kn.unwrap_or(m.kn),
                p.restitution.unwrap_or(m.restitution),
                p.friction.unwrap_or(m.friction),
                p.rolling_friction.unwrap_or(m.rolling_friction),
            );
            check_material(kn, e, mu, mu_r, &key)?;
            check_eta_n(p.eta_n, &key)?;
            // an explicit restitution for the pair replaces an inherited fixed damping
            let eta_n = p.eta_n.or(if p.restitution.is_some() { None } else { m.fixed_eta_n });
            Ok(make(kn, e, mu, mu_r, eta_n))
        };
        let [x, y] = &p.between;
        match (species_index(x), species_index(y), wall_index(x), wall_index(y)) {
            (Some(a), Some(b), _, _) => {
                let m = apply(&pairs[a * ns + b])?;
                pairs[a * ns + b] = m;
                pairs[b * ns + a] = m;
            }
            (Some(a), None, _, Some(w)) | (None, Some(a), Some(w), _) => {
                let m = apply(&wall_mats[w * ns + a])?;
                wall_mats[w * ns + a] = m;
            }
            _ => {
                let names = |v: Vec<&str>| {
                    if v.is_empty() {
                        "none".to_string()
                    } else {
                        v.join(", ")
                    }
                };
                return Err(SceneError::new(
                    format!("{key}.between"),
                    format!(
                        "[`{x}`, `{y}`] must name two species, or a species and a wall (species: {}; \
                         walls: {})",
                        names(species.iter().map(|s| s.name.as_str()).collect()),
                        names(walls.iter().map(|w| w.wall.name.as_str()).collect())
                    ),
                ));
            }
        }
    }
    Ok(MaterialTable::new(ns, pairs, wall_mats))
}

fn species_key(name: &str, species: &[SpeciesDef], key: &str) -> Result<usize, SceneError> {
    species.iter().position(|s| s.name == name).ok_or_else(|| {
        let known: Vec<&str> = species.iter().map(|s| s.name.as_str()).collect();
        SceneError::new(key, format!("unknown species `{name}` (defined: {})", known.join(", ")))
    })
}

/// The most particles a scene may create (all [[init]] blocks together). Larger requests are
/// refused before anything is allocated.
pub const MAX_PARTICLES: usize = 50_000_000;

/// Where an initial particle came from, to name it in errors.
#[derive(Clone, Debug)]
enum Origin {
    /// Generated by block `init[k]` (lattice or random).
    Generated(usize),
    /// `init[k].particles[j]`.
    Listed(usize, usize),
    /// Line `line` of the CSV file of `init[k]`.
    Csv(usize, usize, String),
}

impl Origin {
    fn key(&self) -> String {
        match self {
            Origin::Generated(k) => format!("init[{k}]"),
            Origin::Listed(k, j) => format!("init[{k}].particles[{j}]"),
            Origin::Csv(k, _, _) => format!("init[{k}].file"),
        }
    }

    /// "particle 12 (…)" with whatever locates it in the input.
    fn describe(&self, id: usize) -> String {
        match self {
            Origin::Generated(k) => format!("particle {id} (made by init[{k}])"),
            Origin::Listed(k, j) => format!("particle {id} (init[{k}].particles[{j}])"),
            Origin::Csv(_, line, file) => format!("particle {id} (`{file}` line {line})"),
        }
    }
}

fn check_region(r: &RegionSpec, domain: &Domain, key: &str) -> Result<(), SceneError> {
    let lo = vec3(r.lo, &format!("{key}.region.lo"))?;
    let hi = vec3(r.hi, &format!("{key}.region.hi"))?;
    let len = domain.length();
    for a in 0..3 {
        if hi[a] <= lo[a] {
            return Err(SceneError::new(
                format!("{key}.region.hi[{a}]"),
                format!("region.hi[{a}] = {} must exceed region.lo[{a}] = {}", hi[a], lo[a]),
            ));
        }
        let tol = 1e-9 * len[a];
        for (bound, value, outside) in
            [("lo", lo[a], lo[a] < domain.lo[a] - tol), ("hi", hi[a], hi[a] > domain.hi[a] + tol)]
        {
            if outside {
                return Err(SceneError::new(
                    format!("{key}.region.{bound}[{a}]"),
                    format!(
                        "{value} lies outside the domain ({} to {} along axis {a}): the region must lie \
                         inside the domain",
                        domain.lo[a], domain.hi[a]
                    ),
                ));
            }
        }
    }
    Ok(())
}

fn check_count(n: usize, before: usize, key: &str) -> Result<(), SceneError> {
    if n == 0 {
        return Err(SceneError::new(format!("{key}.count"), "must be at least 1 (remove the block for no particles)"));
    }
    if n > MAX_PARTICLES.saturating_sub(before) {
        return Err(SceneError::new(
            format!("{key}.count"),
            format!(
                "{n} particles (plus {before} from earlier blocks) exceed the limit of {MAX_PARTICLES} \
                 particles per scene"
            ),
        ));
    }
    Ok(())
}

fn build_particles(
    s: &SceneSpec,
    species: &[SpeciesDef],
    domain: &Domain,
    base: &Path,
) -> Result<(Vec<ParticleInit>, Vec<Origin>), SceneError> {
    if s.init.is_empty() {
        return Err(SceneError::new(
            "init",
            "no [[init]] block: the scene has no particles (add e.g. an [[init]] with kind = \"lattice\")",
        ));
    }
    let r_max_all = species.iter().map(|d| d.radius.max()).fold(0.0, f64::max);
    let mut all: Vec<ParticleInit> = Vec::new();
    let mut origins: Vec<Origin> = Vec::new();
    for (k, block) in s.init.iter().enumerate() {
        let key = format!("init[{k}]");
        let before = all.len();
        match block {
            InitSpec::Lattice { species: name, region, volume_fraction, arrangement, count, velocity, seed } => {
                let def = &species[species_key(name, species, &format!("{key}.species"))?];
                check_region(region, domain, &key)?;
                if !(volume_fraction.is_finite() && *volume_fraction > 0.0) {
                    return Err(SceneError::new(
                        format!("{key}.volume_fraction"),
                        format!("must be a positive fraction, got {volume_fraction}"),
                    ));
                }
                if let Some(n) = count {
                    check_count(*n, before, &key)?;
                }
                check_velocity(velocity, &key)?;
                let mut rng = init::rng(*seed, k);
                let mean_v = match def.radius {
                    RadiusLaw::Fixed(_) => def.radius.mean_volume(),
                    _ => 4.0 / 3.0 * std::f64::consts::PI * def.radius.max().powi(3),
                };
                let limit = match count {
                    Some(n) => init::SiteLimit::Keep(*n),
                    None => init::SiteLimit::AtMost(MAX_PARTICLES - before),
                };
                let sites =
                    init::lattice_sites(region, *arrangement, *volume_fraction, def.radius.max(), mean_v, limit, &key)?;
                if let Some(n) = count {
                    if *n > sites.len() {
                        return Err(SceneError::new(
                            format!("{key}.count"),
                            format!(
                                "{n} particles asked but the region holds only {} lattice sites at this \
                                 volume fraction: lower count, or enlarge the region",
                                sites.len()
                            ),
                        ));
                    }
                }
                if sites.is_empty() {
                    return Err(SceneError::new(
                        format!("{key}.region"),
                        format!(
                            "holds no lattice site: it is thinner than a particle diameter ({:e} m) along \
                             some axis",
                            2.0 * def.radius.max()
                        ),
                    ));
                }
                let mut ps: Vec<_> =
                    sites.into_iter().map(|x| init::make(def, def.radius.sample(&mut rng), x)).collect();
                init::assign_velocities(&mut ps, velocity, &mut rng);
                all.extend(ps);
            }
            InitSpec::Random { species: name, region, count, volume_fraction, velocity, seed } => {
                let def = &species[species_key(name, species, &format!("{key}.species"))?];
                check_region(region, domain, &key)?;
                let vol: f64 = (0..3).map(|a| region.hi[a] - region.lo[a]).product();
                let n = match (count, volume_fraction) {
                    (Some(n), None) => {
                        check_count(*n, before, &key)?;
                        *n
                    }
                    (None, Some(phi)) if phi.is_finite() && *phi > 0.0 && *phi < 1.0 => {
                        let n = (phi * vol / def.radius.mean_volume()).round();
                        let fits = n <= (MAX_PARTICLES - before) as f64; // false for NaN
                        if !fits {
                            return Err(SceneError::new(
                                format!("{key}.volume_fraction"),
                                format!(
                                    "{phi} of this region is about {n:.3e} particles, more than the limit of \
                                     {MAX_PARTICLES} particles per scene"
                                ),
                            ));
                        }
                        if n < 1.0 {
                            return Err(SceneError::new(
                                format!("{key}.volume_fraction"),
                                format!("{phi} of this region is less than one particle"),
                            ));
                        }
                        n as usize
                    }
                    (None, Some(phi)) => {
                        return Err(SceneError::new(
                            format!("{key}.volume_fraction"),
                            format!("must be in (0, 1), got {phi}"),
                        ))
                    }
                    (Some(_), Some(_)) => {
                        return Err(SceneError::new(&key, "give one of `count` or `volume_fraction`, not both"))
                    }
                    (None, None) => {
                        return Err(SceneError::new(&key, "give `count` (a number of particles) or `volume_fraction`"))
                    }
                };
                check_velocity(velocity, &key)?;
                // Random sequential addition jams near 0.38 for equal spheres (a little higher
                // for wide size distributions): refuse at once what it can never reach.
                let reachable = match def.radius {
                    RadiusLaw::Fixed(_) => 0.40,
                    _ => 0.55,
                };
                let asked = n as f64 * def.radius.mean_volume() / vol;
                if asked > reachable {
                    return Err(SceneError::new(
                        &key,
                        format!(
                            "{n} particles would fill {asked:.3} of the region, more than random sequential \
                             addition can reach (about {reachable:.2} here, 0.38 for equal spheres): lower the \
                             count or volume_fraction, enlarge the region, or use kind = \"lattice\""
                        ),
                    ));
                }
                let mut rng = init::rng(*seed, k);
                let mut grid = init::PlacementGrid::new(domain, r_max_all, &all);
                let mut ps = init::random_packing(def, region, n, &mut grid, &mut rng, &key)?;
                init::assign_velocities(&mut ps, velocity, &mut rng);
                all.extend(ps);
            }
            InitSpec::Csv { file, species: name } => {
                let path = base.join(file);
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    SceneError::new(
                        format!("{key}.file"),
                        format!(
                            "cannot read `{}`: {e} (the path is relative to the scene file's folder)",
                            path.display()
                        ),
                    )
                })?;
                let by_name: HashMap<String, SpeciesDef> =
                    species.iter().map(|d| (d.name.clone(), d.clone())).collect();
                let default = match name {
                    Some(n) => Some(&species[species_key(n, species, &format!("{key}.species"))?]),
                    None => None,
                };
                let rows =
                    init::read_csv(&text, file, &by_name, default, MAX_PARTICLES - before, &format!("{key}.file"))?;
                for (line, p) in rows {
                    origins.push(Origin::Csv(k, line, file.clone()));
                    all.push(p);
                }
            }
            InitSpec::Particles { particles } => {
                if particles.len() > MAX_PARTICLES - before {
                    return Err(SceneError::new(
                        format!("{key}.particles"),
                        format!("more than the limit of {MAX_PARTICLES} particles per scene"),
                    ));
                }
                for (j, p) in particles.iter().enumerate() {
                    let pk = format!("{key}.particles[{j}]");
                    let def = &species[species_key(&p.species, species, &format!("{pk}.species"))?];
                    let radius = match (p.radius, &def.radius) {
                        (Some(r), _) => {
                            if !(r.is_finite() && r > 0.0) {
                                return Err(SceneError::new(
                                    format!("{pk}.radius"),
                                    format!("must be a positive length in metres, got {r}"),
                                ));
                            }
                            r
                        }
                        (None, RadiusLaw::Fixed(r)) => *r,
                        (None, _) => {
                            return Err(SceneError::new(
                                format!("{pk}.radius"),
                                format!(
                                    "needed: species `{}` has a size distribution, so each listed particle \
                                     gives its own radius",
                                    def.name
                                ),
                            ))
                        }
                    };
                    let mut q = init::make(def, radius, vec3(p.position, &format!("{pk}.position"))?);
                    q.velocity = vec3(p.velocity, &format!("{pk}.velocity"))?;
                    q.omega = vec3(p.angular_velocity, &format!("{pk}.angular_velocity"))?;
                    origins.push(Origin::Listed(k, j));
                    all.push(q);
                }
            }
        }
        // generated blocks: one origin per new particle
        origins.resize(all.len(), Origin::Generated(k));
    }
    Ok((all, origins))
}

fn check_velocity(v: &VelocitySpec, key: &str) -> Result<(), SceneError> {
    vec3(v.mean, &format!("{key}.velocity.mean"))?;
    vec3(v.angular, &format!("{key}.velocity.angular"))?;
    if !(v.temperature.is_finite() && v.temperature >= 0.0) {
        return Err(SceneError::new(
            format!("{key}.velocity.temperature"),
            format!(
                "must be ≥ 0 (a granular temperature in m²/s², the variance of each velocity \
                 component), got {}",
                v.temperature
            ),
        ));
    }
    Ok(())
}

/// Radii, positions and overlaps of the initial state; species without particles.
fn check_particles(
    p: &Particles,
    inits: &[ParticleInit],
    origins: &[Origin],
    species: &[SpeciesDef],
    domain: &Domain,
    walls: &[WallDef],
    max_overlap: f64,
) -> Result<(), SceneError> {
    for (i, q) in inits.iter().enumerate() {
        let (key, who) = (origins[i].key(), origins[i].describe(i));
        if !(q.radius.is_finite() && q.radius > 0.0) {
            return Err(SceneError::new(key, format!("{who}: radius must be a positive length, got {}", q.radius)));
        }
        let mass = q.density * 4.0 / 3.0 * std::f64::consts::PI * q.radius.powi(3);
        if !(mass.is_finite() && mass > 0.0) {
            return Err(SceneError::new(
                key,
                format!(
                    "{who}: radius {:e} m and density {} kg/m³ give the mass {mass:e} kg, which is not a \
                     usable positive number",
                    q.radius, q.density
                ),
            ));
        }
        if !(q.position.is_finite() && q.velocity.is_finite() && q.omega.is_finite()) {
            return Err(SceneError::new(key, format!("{who}: position and velocities must be finite numbers")));
        }
        for a in 0..3 {
            let x = q.position[a];
            let outside = if domain.periodic[a] {
                x < domain.lo[a] || x >= domain.hi[a]
            } else {
                x < domain.lo[a] || x > domain.hi[a]
            };
            if outside {
                return Err(SceneError::new(
                    key,
                    format!(
                        "{who} of species `{}` at {:?} lies outside the domain along axis {a} ({} to {}{}): \
                         move it inside or enlarge the domain",
                        species[q.species as usize].name,
                        q.position.to_array(),
                        domain.lo[a],
                        domain.hi[a],
                        if domain.periodic[a] { ", the upper end excluded on a periodic axis" } else { "" }
                    ),
                ));
            }
        }
        // wall particles never touch a wall (neither moves): a ramp may start at one, an opened
        // gate lie behind one
        for w in walls.iter().filter(|_| !species[q.species as usize].fixed) {
            let s = w.wall.distance(q.position);
            if s < 0.0 {
                return Err(SceneError::new(
                    key,
                    format!(
                        "{who} at {:?} lies behind wall `{}` (its centre is {:.3e} m on the wrong side; the \
                         wall normal points into the domain)",
                        q.position.to_array(),
                        w.wall.name,
                        -s
                    ),
                ));
            }
            if q.radius - s > 0.01 * q.radius {
                return Err(SceneError::new(
                    key,
                    format!(
                        "{who} overlaps wall `{}` by {:.3e} m, more than 1% of its radius {:e} m: start \
                         it at least one radius from the wall",
                        w.wall.name,
                        q.radius - s,
                        q.radius
                    ),
                ));
            }
        }
    }
    for d in species {
        if !p.species.contains(&d.index) {
            return Err(SceneError::new(
                format!("species[{}]", d.index),
                format!("`{}` has no particles: add an [[init]] block for it or remove it", d.name),
            ));
        }
    }
    // pairwise overlaps, found at zero skin with a grid per factor of 2 in radius (one grid
    // sized by the largest radius would test ~lambda³ candidates per small particle)
    let mut list = NeighborList::default();
    let mut probe = p.clone();
    probe.inv_mass.iter_mut().for_each(|m| *m = 1.0); // test fixed–fixed pairs too
    let (r_min, r_max) = (p.min_radius(), p.max_radius());
    let edges: Vec<f64> = (1..).map(|k| r_min * 2f64.powi(k)).take_while(|&e| e <= r_max).collect();
    MultiGrid::new(neighbor::CutoffRule::SizeAware, TypeMap::RadiusEdges(edges)).build(&probe, domain, 0.0, &mut list);
    for (i, j) in list.sorted_pairs() {
        let (i, j) = (i as usize, j as usize);
        let d = domain.min_image(p.pos[j] - p.pos[i]).length();
        let overlap = p.radius[i] + p.radius[j] - d;
        if overlap > max_overlap * p.radius[i].min(p.radius[j]) {
            let (a, b) = (p.id[i].min(p.id[j]) as usize, p.id[i].max(p.id[j]) as usize);
            return Err(SceneError::new(
                origins[b].key(),
                format!(
                    "{} overlaps {} by {:.3e} m, more than run.max_initial_overlap = {max_overlap} of the smaller \
                     radius: the initial state must be (nearly) overlap-free; a state written by a run \
                     (`--write-state`) may start with contacts: raise run.max_initial_overlap (e.g. to 0.2)",
                    origins[b].describe(b),
                    origins[a].describe(a),
                    overlap
                ),
            ));
        }
    }
    Ok(())
}

/// A conservative relative impact speed: twice the fastest particle (or moving wall particle)
/// plus free fall across the domain along gravity.
fn estimated_impact_speed(p: &Particles, domain: &Domain, g: DVec3, wall_speed: f64) -> f64 {
    let vmax = p.vel.iter().map(|v| v.length()).fold(wall_speed, f64::max);
    let fall = if g.length() > 0.0 { (domain.length() * g.normalize()).length() } else { 0.0 };
    2.0 * vmax + (2.0 * g.length() * fall).sqrt()
}

/// The collision times of a scene's pairs.
struct PairTimes {
    /// Every pair that exists in the scene.
    pairs: Vec<PairReport>,
    /// The smallest collision time over pairs that can touch, and which pair it is.
    tmin: f64,
    limiting: String,
    /// The same, counting pairs of wall particles too (masses as if free).
    tmin_walls: f64,
    limiting_walls: String,
}

/// Collision times and peak overlaps per pair that exists in the scene.
fn pair_reports(
    p: &Particles,
    species: &[SpeciesDef],
    walls: &[WallDef],
    mats: &MaterialTable,
    speed: f64,
) -> PairTimes {
    let ns = species.len();
    // the two lightest particles (and the smallest radius) per species: the lightest pair
    // sets a species' own collision time, and a species with one particle has no such pair
    let mut light = vec![f64::INFINITY; ns];
    let mut second = vec![f64::INFINITY; ns];
    let mut small = vec![f64::INFINITY; ns];
    for i in 0..p.len() {
        let s = p.species[i] as usize;
        let m = p.mass[i];
        if m < light[s] {
            second[s] = light[s];
            light[s] = m;
        } else if m < second[s] {
            second[s] = m;
        }
        small[s] = small[s].min(p.radius[i]);
    }
    let fixed = |s: usize| species[s].fixed;
    let mut out = Vec::new();
    let (mut tmin, mut tmin_walls) = (f64::INFINITY, f64::INFINITY);
    let (mut limiting, mut limiting_walls) = (String::new(), String::new());
    // `counted`: a rule that counts pairs of wall particles times this pair
    let mut consider = |between: [String; 2], m: &PairMaterial, m_eff: f64, r_small: f64, touches: bool, counted| {
        let tcoll = m.collision_time(m_eff);
        let name = || format!("{}–{}", between[0], between[1]);
        if touches && tcoll < tmin {
            (tmin, limiting) = (tcoll, name());
        }
        if (touches || counted) && tcoll < tmin_walls {
            (tmin_walls, limiting_walls) = (tcoll, name());
        }
        out.push(PairReport {
            between,
            kn: m.kn,
            restitution: m.restitution_at(m_eff),
            friction: m.friction,
            tcoll,
            peak_overlap_ratio: m.peak_overlap(m_eff, speed) / r_small,
            sets_dt: touches,
        });
    };
    for a in 0..ns {
        for b in a..ns {
            let partner = if a == b { second[a] } else { light[b] };
            let touches = !(fixed(a) && fixed(b)) && partner.is_finite();
            let inv = |s: usize, m: f64| if fixed(s) { 0.0 } else { 1.0 / m };
            let m_eff = if touches {
                effective_mass(inv(a, light[a]), inv(b, partner))
            } else {
                effective_mass(1.0 / light[a], 1.0 / light[b])
            };
            consider(
                [species[a].name.clone(), species[b].name.clone()],
                mats.pair(a as u16, b as u16),
                m_eff,
                small[a].min(small[b]),
                touches,
                partner.is_finite(),
            );
        }
    }
    for (w, wall) in walls.iter().enumerate() {
        for a in 0..ns {
            consider(
                [species[a].name.clone(), wall.wall.name.clone()],
                mats.wall(w, a as u16),
                light[a],
                small[a],
                !fixed(a),
                false,
            );
        }
    }
    PairTimes { pairs: out, tmin, limiting, tmin_walls, limiting_walls }
}

fn species_reports(p: &Particles, species: &[SpeciesDef], domain: &Domain) -> Vec<SpeciesReport> {
    species
        .iter()
        .map(|d| {
            let idx: Vec<usize> = (0..p.len()).filter(|&i| p.species[i] == d.index).collect();
            let vol: f64 = idx.iter().map(|&i| 4.0 / 3.0 * std::f64::consts::PI * p.radius[i].powi(3)).sum();
            SpeciesReport {
                name: d.name.clone(),
                count: idx.len(),
                volume_fraction: vol / domain.volume(),
                radius_min: idx.iter().map(|&i| p.radius[i]).fold(f64::INFINITY, f64::min),
                radius_max: idx.iter().map(|&i| p.radius[i]).fold(0.0, f64::max),
                fixed: d.fixed,
            }
        })
        .collect()
}

/// The neighbor search a scene asks for: a plain strategy, a multi-grid search with one
/// binning chosen by a strategy, or the dynamic controller. `bkey` is where the binning was
/// named; the strategy checks its own settings among `c`'s keys.
fn neighbor_search(
    method: &str,
    key: &str,
    binning: Option<&str>,
    bkey: &str,
    c: &spec::ControllerSpec,
) -> Result<Box<dyn NeighborSearch>, SceneError> {
    let ckey = |k: &str| format!("neighbor.controller.{k}");
    let unknown_method = |m: &str| {
        let known = [neighbor::NAMES, &["dynamic"]].concat().join(", ");
        SceneError::new(key, format!("unknown neighbor search `{m}` (known: {known})"))
    };
    // a key neither the controller nor any binning reads (one some binning reads but the
    // chosen one does not is refused by the chosen one, which names its own)
    let binning_keys: BTreeSet<&str> =
        polydem_strategies::REGISTRY.iter().flat_map(|r| r.settings_read()).map(|p| p.name).collect();
    if let Some(k) = c.strategy.keys().find(|k| !binning_keys.contains(k.as_str())) {
        let quoted = |keys: Vec<&str>| keys.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ");
        let (controller, binnings) =
            (quoted(spec::CONTROLLER_KEYS.to_vec()), quoted(binning_keys.into_iter().collect()));
        return Err(SceneError::new(
            ckey(k),
            format!("unknown field `{k}`: the controller reads {controller}, and a binning strategy {binnings}"),
        ));
    }
    let (config_of, name): (fn(_, _) -> ControllerConfig, _) = match (method, binning) {
        ("dynamic", b) => (ControllerConfig::dynamic, b.unwrap_or("optimal")),
        ("multi-grid", Some(b)) => (ControllerConfig::fixed, b),
        (m, Some(_)) if neighbor::by_name(m).is_some() => {
            return Err(SceneError::new(
                bkey,
                format!("a binning applies to `multi-grid` and `dynamic`, not to `{m}`: drop it or change the method"),
            ))
        }
        // without a binning its settings go unread, as the controller's keys do
        (m, None) => return neighbor::by_name(m).ok_or_else(|| unknown_method(m)),
        (m, Some(_)) => return Err(unknown_method(m)),
    };
    let strategy = polydem_strategies::by_name(name).ok_or_else(|| {
        SceneError::new(
            bkey,
            format!("unknown binning strategy `{name}` (known: {})", polydem_strategies::NAMES.join(", ")),
        )
    })?;
    let settings = strategy
        .settings(c.strategy.iter().map(|(k, v)| (k.as_str(), setting_value(v))))
        .map_err(|e| SceneError::new(ckey(&e.key), e.message))?;
    let mut config = config_of(strategy, settings);
    if let Some(e) = c.every {
        if e == 0 {
            return Err(SceneError::new(ckey("every"), "must be at least 1 list build"));
        }
        config.every = if config.is_dynamic() { e } else { 0 };
    }
    if let Some(h) = c.hysteresis {
        if !(h.is_finite() && (0.0..1.0).contains(&h)) {
            return Err(SceneError::new(
                ckey("hysteresis"),
                format!("must be in [0, 1) (a fraction of the cost), got {h}"),
            ));
        }
        config.hysteresis = h;
    }
    if let Some(b) = c.box_size {
        if !(b.is_finite() && b > 0.0) {
            return Err(SceneError::new(ckey("box_size"), format!("must be a positive length in metres, got {b}")));
        }
        if config.is_dynamic() {
            config.box_size = Some(b);
        }
    }
    if let Some(n) = c.histogram_bins {
        if !(1..=1024).contains(&n) {
            return Err(SceneError::new(ckey("histogram_bins"), format!("must be between 1 and 1024, got {n}")));
        }
        config.histogram_bins = n;
    }
    if let Some(cal) = c.calibrate {
        config.calibrate = cal;
    }
    config.always_per_box = c.grids == Some(spec::GridsName::PerBox);
    Ok(Box::new(Controlled::new(config)))
}

/// A `[neighbor.controller]` value as a strategy setting: numbers and lists of numbers, and
/// anything else by its type (refused by the setting, which says what it wants).
fn setting_value(v: &toml::Value) -> polydem_strategies::Value {
    use polydem_strategies::Value;
    let number = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(x) => Some(*x),
        _ => None,
    };
    match (v, number(v)) {
        (_, Some(x)) => Value::Number(x),
        (toml::Value::Array(a), _) => match a.iter().map(number).collect::<Option<Vec<f64>>>() {
            Some(xs) => Value::List(xs.into()),
            None => Value::Other("a list with something other than numbers"),
        },
        (toml::Value::String(_), _) => Value::Other("a string"),
        (toml::Value::Boolean(_), _) => Value::Other("a boolean"),
        _ => Value::Other("a table or a date"),
    }
}
