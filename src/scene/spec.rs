//! The scene file format (TOML). Every table rejects unknown keys by name.
//!
//! The tables chosen by a `kind` key (`[[init]]` blocks, radius `distribution`s) are read
//! by hand rather than by serde's internally tagged enums, which lose the key path of any
//! error inside them: an unknown key in `init[0].velocity` is reported at
//! `init[0].velocity.<key>`, not at `init[0]`.

use super::de::{axis, fields, tagged};
use super::gas::GasSpec;
use crate::contact::{ContactTiming, Model, Rolling, TorqueArms};
use crate::controller::GridChoice;
use crate::integrate::Integrator;
use crate::io::ParticleFormat;
use crate::neighbor::RebuildRule;
use serde::de::Deserializer;
use serde::Deserialize;
use std::collections::BTreeMap;

/// A whole scene as written in the TOML file.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Used to name outputs; defaults to the file stem.
    pub name: Option<String>,
    pub domain: DomainSpec,
    /// Gravity vector (m/s²); any direction.
    #[serde(default)]
    pub gravity: [f64; 3],
    pub contact: ContactSpec,
    pub species: Vec<SpeciesSpec>,
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    #[serde(default)]
    pub init: Vec<InitSpec>,
    /// Measurements at every output step (`[[probe]]` tables).
    #[serde(default)]
    pub probe: Vec<ProbeSpec>,
    pub run: RunSpec,
    #[serde(default)]
    pub neighbor: NeighborSpec,
    #[serde(default)]
    pub output: OutputSpec,
    /// The gas phase; without this table no gas stage is built.
    pub gas: Option<GasSpec>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainSpec {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
    #[serde(default)]
    pub periodic: [bool; 3],
}

/// Contact law and the default material of every pair.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// The contact model (`mfix-exa`, `spring-history`, `lammps-granular`: linear springs;
    /// `hertz-mindlin`: elastic moduli).
    pub model: Model,
    /// Default: `lammps` for the LAMMPS model, `contact` otherwise.
    pub torque_arms: Option<TorqueArms>,
    /// How steps in which a contact starts or ends are integrated. Default: `sampled` for the
    /// LAMMPS model (what LAMMPS does), `resolved` otherwise.
    pub timing: Option<ContactTiming>,
    /// Normal spring stiffness (N/m) of the linear models.
    pub kn: Option<f64>,
    /// Young's modulus (Pa) and Poisson ratio of every species that gives none (Hertz–Mindlin).
    pub young_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    /// The rolling resistance (`constant-torque`, MFIX classic, or `elastic-plastic`, Ai et al.
    /// 2011), where `rolling_friction` > 0.
    #[serde(default)]
    pub rolling_model: Rolling,
    /// The elastic–plastic rolling dashpot's ratio eta_r to critical damping (default 0.3).
    pub rolling_damping: Option<f64>,
    /// Normal restitution coefficient, in (0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient (≥ 0).
    #[serde(default)]
    pub friction: f64,
    /// Rolling friction coefficient (≥ 0; 0 disables it).
    #[serde(default)]
    pub rolling_friction: f64,
    /// kt / kn for the tangential spring (default 2/7, MFIX classic).
    pub kt_ratio: Option<f64>,
    /// The tangential spring stiffness (N/m) of every pair, in place of kt_ratio × kn (LAMMPS
    /// gives kt this way).
    pub kt: Option<f64>,
    /// eta_t / eta_n for spring-history (MFIX classic 1/2; LAMMPS's x_gammat).
    #[serde(default = "default_eta_t_ratio")]
    pub eta_t_ratio: f64,
    /// A constant normal damping coefficient eta_n (N s/m) for every pair, in place of the one
    /// the restitution coefficient gives each contact (LAMMPS `damping velocity`).
    pub eta_n: Option<f64>,
    /// Overrides for particular pairs: two species names, or a species and a wall name.
    #[serde(default)]
    pub pairs: Vec<PairSpec>,
}

fn default_eta_t_ratio() -> f64 {
    0.5
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PairSpec {
    pub between: [String; 2],
    pub kn: Option<f64>,
    pub restitution: Option<f64>,
    pub friction: Option<f64>,
    pub rolling_friction: Option<f64>,
    pub eta_n: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    pub name: String,
    /// Radius (m) of a monodisperse species; give this or `distribution`.
    pub radius: Option<f64>,
    pub distribution: Option<DistributionSpec>,
    /// Material density (kg/m³).
    pub density: f64,
    /// Young's modulus (Pa) and Poisson ratio (Hertz–Mindlin; default: `[contact]`'s).
    pub young_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    /// Wall particles: never moved by forces, never collide with each other, do not set dt.
    #[serde(default)]
    pub fixed: bool,
    /// A prescribed motion of the wall particles (`fixed = true` only).
    pub motion: Option<MotionSpec>,
}

/// A prescribed motion of wall particles or a wall (`rotate = {..}`, `translate = {..}` or
/// `oscillate = {..}`; walls translate or oscillate only).
#[derive(Clone, Debug, PartialEq)]
pub enum MotionSpec {
    /// A rigid rotation at `omega` rad/s about `axis` (normalised on build) through `center`,
    /// right-handed, at rest before `start` seconds.
    Rotate { axis: [f64; 3], center: [f64; 3], omega: f64, start: f64 },
    /// A translation at `velocity` (m/s) from `start` seconds, stopping at time `end` or after
    /// travelling `distance` (m), whichever is given (neither: for ever).
    Translate { velocity: [f64; 3], start: f64, end: Option<f64>, distance: Option<f64> },
    /// A sinusoidal translation along `direction` (normalised on build): displacement
    /// `amplitude · (sin(2π frequency t' + phase) − sin phase)`, t' = t − `start` (m, Hz, rad, s).
    /// Shaking a floor vertically gives the peak acceleration Γ g, Γ = A (2π f)² / g.
    Oscillate { direction: [f64; 3], amplitude: f64, frequency: f64, phase: f64, start: f64 },
}

/// A measurement at every output step (`kind = "bins" | "segregation" | "pressure"`).
#[derive(Clone, Debug, PartialEq)]
pub enum ProbeSpec {
    /// Collection bins: the mass per species (and its fractions) of the free particles whose
    /// centre lies between consecutive `edges` along `axis` and inside `region` (default: the
    /// domain).
    Bins { name: String, axis: usize, edges: Vec<f64>, region: Option<RegionSpec> },
    /// Mean heights of species `small` and `large` above `datum` along `axis` (default z, the
    /// domain's low face) and the segregation index; `s_max` overrides (2 − x1)/(1 − x1).
    Segregation { name: String, small: String, large: String, axis: usize, datum: Option<f64>, s_max: Option<f64> },
    /// Cross-section mean gas pressure on the planes `at` along `axis` (default z).
    Pressure { name: String, axis: usize, at: Vec<f64> },
}

/// A radius distribution (`kind = "uniform" | "lognormal" | "power-law" | "discrete"`).
#[derive(Clone, Debug, PartialEq)]
pub enum DistributionSpec {
    Uniform {
        min: f64,
        max: f64,
    },
    /// Lognormal in radius, truncated to [min, max] by resampling.
    Lognormal {
        median: f64,
        sigma: f64,
        min: f64,
        max: f64,
    },
    /// Number density of radii ∝ r^-exponent on [min, max] (Krijgsman, Ogarko & Luding's
    /// test distributions for hierarchical grids).
    PowerLaw {
        exponent: f64,
        min: f64,
        max: f64,
    },
    /// A discrete set of radii with relative number weights.
    Discrete {
        radii: Vec<f64>,
        weights: Vec<f64>,
    },
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    pub name: String,
    pub point: [f64; 3],
    /// Points into the domain (normalised on read).
    pub normal: [f64; 3],
    pub kn: Option<f64>,
    pub restitution: Option<f64>,
    pub friction: Option<f64>,
    /// The wall's Young's modulus (Pa) and Poisson ratio (Hertz–Mindlin); neither: rigid.
    pub young_modulus: Option<f64>,
    pub poisson_ratio: Option<f64>,
    /// A prescribed translation or oscillation of the plane (`point` is where it starts).
    pub motion: Option<MotionSpec>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RegionSpec {
    pub lo: [f64; 3],
    pub hi: [f64; 3],
}

#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum LatticeKind {
    #[default]
    Hcp,
    Cubic,
}

/// Initial velocities of a block of particles.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VelocitySpec {
    #[serde(default)]
    pub mean: [f64; 3],
    /// Granular temperature T0 (m²/s²): Gaussian components of variance T0.
    #[serde(default)]
    pub temperature: f64,
    #[serde(default)]
    pub angular: [f64; 3],
}

/// One block of initial particles (`kind = "lattice" | "random" | "csv" | "particles"`).
#[derive(Clone, Debug, PartialEq)]
pub enum InitSpec {
    /// Lattice sites filling `region` at a target volume fraction: the lattice's own (bulk)
    /// fraction. Sites start one radius inside the region's faces, so the region as a whole
    /// holds a little less (a few % for regions tens of spacings wide).
    Lattice {
        species: String,
        region: RegionSpec,
        volume_fraction: f64,
        arrangement: LatticeKind,
        /// Keep only the first `count` sites.
        count: Option<usize>,
        velocity: VelocitySpec,
        seed: u64,
    },
    /// Random non-overlapping placement in `region` (random sequential addition).
    Random {
        species: String,
        region: RegionSpec,
        count: Option<usize>,
        volume_fraction: Option<f64>,
        velocity: VelocitySpec,
        seed: u64,
    },
    /// Particles from a CSV file with a header: x,y,z and optionally radius, species,
    /// vx,vy,vz, wx,wy,wz. The path is relative to the scene file.
    Csv { file: String, species: Option<String> },
    /// An explicit list.
    Particles { particles: Vec<ParticleSpec> },
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    pub species: String,
    pub position: [f64; 3],
    #[serde(default)]
    pub velocity: [f64; 3],
    #[serde(default)]
    pub angular_velocity: [f64; 3],
    pub radius: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    pub steps: Option<u64>,
    pub end_time: Option<f64>,
    /// dt = min tcoll over pairs that can touch / dt_ratio (≥ 10; default 50).
    pub dt_ratio: Option<f64>,
    /// An explicit time step (s) instead of dt_ratio, which must still resolve every collision
    /// with at least 10 steps; or a table `{ adaptive = true, ... }` for the error-controlled
    /// adaptive step.
    pub dt: Option<DtSpec>,
    #[serde(default)]
    pub integrator: Integrator,
    /// Stop when an overlap exceeds this fraction of the smaller radius.
    #[serde(default = "default_max_overlap")]
    pub max_overlap: f64,
    /// The largest overlap (fraction of the smaller radius) the initial state may hold: 1% by
    /// default; a state written by a run starts with its contacts (tangential history restarts
    /// from zero).
    #[serde(default = "default_max_initial_overlap")]
    pub max_initial_overlap: f64,
    /// The stability guard measures the total energy every this many steps (1: every step,
    /// which costs the step about a fifth on a dilute gas).
    #[serde(default = "default_energy_every")]
    pub energy_every: u64,
}

/// `run.dt`: a number of seconds, or the adaptive step's table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DtSpec {
    Fixed(f64),
    Adaptive(AdaptiveDtSpec),
}

/// `run.dt = { adaptive = true, tolerance = …, min = …, max = …, resolution = … }`.
#[derive(Clone, Copy, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveDtSpec {
    pub adaptive: bool,
    /// The local error per step aimed at (default 2e-3: as accurate as dt = tcoll / 50).
    pub tolerance: Option<f64>,
    /// The smallest and largest step (s).
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Steps per collision at the least (default 10).
    pub resolution: Option<f64>,
}

impl<'de> Deserialize<'de> for DtSpec {
    /// A number or a table (serde's untagged enums would lose the key of an error inside the table).
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = DtSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(
                    "a time step in seconds, or a table { adaptive = true, tolerance = ..., min = ..., max = ... }",
                )
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<DtSpec, E> {
                Ok(DtSpec::Fixed(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<DtSpec, E> {
                Ok(DtSpec::Fixed(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<DtSpec, E> {
                Ok(DtSpec::Fixed(v as f64))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, map: A) -> Result<DtSpec, A::Error> {
                AdaptiveDtSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map)).map(DtSpec::Adaptive)
            }
        }
        d.deserialize_any(V)
    }
}

/// dt = tcoll / 50 unless the scene says otherwise.
pub const DEFAULT_DT_RATIO: f64 = 50.0;
fn default_max_overlap() -> f64 {
    0.5
}
fn default_energy_every() -> u64 {
    crate::guard::DEFAULT_ENERGY_EVERY
}
fn default_max_initial_overlap() -> f64 {
    0.01
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NeighborSpec {
    #[serde(default = "default_method")]
    pub method: String,
    /// Verlet skin (m); default a quarter of the smallest radius.
    pub skin: Option<f64>,
    #[serde(default)]
    pub rebuild: RebuildRule,
    /// Steps between rebuilds for `rebuild = "every"`.
    #[serde(default = "default_every")]
    pub every: u64,
    /// Debug: check the list against brute force at every step and stop at the first missed
    /// pair (O(N²) per step: for small scenes).
    #[serde(default)]
    pub verify: bool,
    /// The binning strategy: with `multi-grid` one binning for the run (default: one type per
    /// species); with `dynamic` the strategy the controller runs per box (default `optimal`).
    pub binning: Option<String>,
    #[serde(default)]
    pub controller: ControllerSpec,
}

impl Default for NeighborSpec {
    fn default() -> Self {
        Self {
            method: default_method(),
            skin: None,
            rebuild: RebuildRule::default(),
            every: default_every(),
            verify: false,
            binning: None,
            controller: ControllerSpec::default(),
        }
    }
}

/// Settings of the dynamic controller and of the binning strategy (`[neighbor.controller]`);
/// every key has a default.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
pub struct ControllerSpec {
    /// Decide every this many list builds (dynamic; default 10).
    pub every: Option<u64>,
    /// The most builds between decisions once they change nothing (default 8 × every; = every:
    /// a fixed interval).
    pub every_max: Option<u64>,
    /// Regrid only for a predicted gain above this fraction (default 0.1).
    pub hysteresis: Option<f64>,
    /// Box edge (m) of the dynamic controller (default 8 largest cutoffs).
    pub box_size: Option<f64>,
    /// Log bins of each box's radius histogram (default 32).
    pub histogram_bins: Option<usize>,
    /// Time a few binnings at the first build to calibrate the cost model (default: dynamic
    /// and `optimal`).
    pub calibrate: Option<bool>,
    /// A calibration file (`polydem calibrate`; relative to the scene's folder): its costs
    /// instead of the run's own timings, so that decisions follow from counts alone.
    pub calibration: Option<String>,
    /// Write the controller's decisions to `decisions.csv` in the output folder (default true).
    pub log: Option<bool>,
    /// `auto` (default): per-box grids only where the cost model says they pay for their
    /// halos; `per-box`: always (to study or test them).
    pub grids: Option<GridChoice>,
    /// Every other key (`max_types`, `ratio`, `edges`, ...): the chosen binning strategy's
    /// settings, checked by the strategy, which refuses those it does not read. Unknown keys
    /// land here too, so this table has no `deny_unknown_fields`.
    #[serde(flatten)]
    pub strategy: BTreeMap<String, toml::Value>,
}

/// The keys of [`ControllerSpec`]'s own fields, for the message refusing an unknown key
/// (the flattened `strategy` leaves serde no list to give).
pub const CONTROLLER_KEYS: &[&str] =
    &["every", "every_max", "hysteresis", "box_size", "histogram_bins", "calibrate", "calibration", "log", "grids"];

fn default_method() -> String {
    "single-grid".into()
}
fn default_every() -> u64 {
    25
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Steps between outputs (particle files and time-series rows, and the initial state);
    /// 0 = the initial and final states only.
    #[serde(default)]
    pub interval: u64,
    /// Particle (and gas) files at every output.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// The particle files' format: VTK XML `.vtu` with `particles.pvd`, or legacy `.vtk`.
    #[serde(default)]
    pub particle_format: ParticleFormat,
    #[serde(default = "yes")]
    pub csv: bool,
    /// Write the final state as `state.csv`, readable by a `kind = "csv"` init.
    #[serde(default)]
    pub state: bool,
    /// Steps between checkpoints (`checkpoint.bin`, for `--restart`); 0 = none.
    #[serde(default)]
    pub checkpoint_interval: u64,
    /// Also write HDF5 snapshots and their XDMF time series (needs the cargo feature `hdf5`).
    #[serde(default)]
    pub hdf5: bool,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            interval: 0,
            vtk: true,
            particle_format: ParticleFormat::default(),
            csv: true,
            state: false,
            checkpoint_interval: 0,
            hdf5: false,
        }
    }
}

fn yes() -> bool {
    true
}

// ---------------------------------------------------------------------------------------
// Tables selected by `kind`.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct UniformFields {
    min: f64,
    max: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LognormalFields {
    median: f64,
    sigma: f64,
    min: f64,
    max: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PowerLawFields {
    exponent: f64,
    min: f64,
    max: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DiscreteFields {
    radii: Vec<f64>,
    weights: Vec<f64>,
}

impl<'de> Deserialize<'de> for DistributionSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, t) = tagged(d, "distribution", &["uniform", "lognormal", "power-law", "discrete"])?;
        Ok(match kind.as_str() {
            "uniform" => {
                let f: UniformFields = fields::<D, _>(t)?;
                DistributionSpec::Uniform { min: f.min, max: f.max }
            }
            "lognormal" => {
                let f: LognormalFields = fields::<D, _>(t)?;
                DistributionSpec::Lognormal { median: f.median, sigma: f.sigma, min: f.min, max: f.max }
            }
            "power-law" => {
                let f: PowerLawFields = fields::<D, _>(t)?;
                DistributionSpec::PowerLaw { exponent: f.exponent, min: f.min, max: f.max }
            }
            _ => {
                let f: DiscreteFields = fields::<D, _>(t)?;
                DistributionSpec::Discrete { radii: f.radii, weights: f.weights }
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RotateFields {
    axis: [f64; 3],
    center: [f64; 3],
    omega: f64,
    #[serde(default)]
    start: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TranslateFields {
    velocity: [f64; 3],
    #[serde(default)]
    start: f64,
    end: Option<f64>,
    distance: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OscillateFields {
    direction: [f64; 3],
    amplitude: f64,
    frequency: f64,
    #[serde(default)]
    phase: f64,
    #[serde(default)]
    start: f64,
}

impl<'de> Deserialize<'de> for MotionSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, t) = tagged(d, "motion", &["rotate", "translate", "oscillate"])?;
        Ok(match kind.as_str() {
            "rotate" => {
                let f: RotateFields = fields::<D, _>(t)?;
                MotionSpec::Rotate { axis: f.axis, center: f.center, omega: f.omega, start: f.start }
            }
            "translate" => {
                let f: TranslateFields = fields::<D, _>(t)?;
                MotionSpec::Translate { velocity: f.velocity, start: f.start, end: f.end, distance: f.distance }
            }
            _ => {
                let f: OscillateFields = fields::<D, _>(t)?;
                MotionSpec::Oscillate {
                    direction: f.direction,
                    amplitude: f.amplitude,
                    frequency: f.frequency,
                    phase: f.phase,
                    start: f.start,
                }
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BinsFields {
    name: String,
    #[serde(deserialize_with = "axis")]
    axis: usize,
    edges: Vec<f64>,
    region: Option<RegionSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SegregationFields {
    name: String,
    small: String,
    large: String,
    #[serde(default = "z_axis", deserialize_with = "axis")]
    axis: usize,
    datum: Option<f64>,
    s_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PressureFields {
    name: String,
    #[serde(default = "z_axis", deserialize_with = "axis")]
    axis: usize,
    at: Vec<f64>,
}

fn z_axis() -> usize {
    2
}

impl<'de> Deserialize<'de> for ProbeSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, t) = tagged(d, "probe", &["bins", "segregation", "pressure"])?;
        Ok(match kind.as_str() {
            "bins" => {
                let f: BinsFields = fields::<D, _>(t)?;
                ProbeSpec::Bins { name: f.name, axis: f.axis, edges: f.edges, region: f.region }
            }
            "segregation" => {
                let f: SegregationFields = fields::<D, _>(t)?;
                ProbeSpec::Segregation {
                    name: f.name,
                    small: f.small,
                    large: f.large,
                    axis: f.axis,
                    datum: f.datum,
                    s_max: f.s_max,
                }
            }
            _ => {
                let f: PressureFields = fields::<D, _>(t)?;
                ProbeSpec::Pressure { name: f.name, axis: f.axis, at: f.at }
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LatticeFields {
    species: String,
    region: RegionSpec,
    volume_fraction: f64,
    #[serde(default)]
    arrangement: LatticeKind,
    count: Option<usize>,
    #[serde(default)]
    velocity: VelocitySpec,
    #[serde(default)]
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RandomFields {
    species: String,
    region: RegionSpec,
    count: Option<usize>,
    volume_fraction: Option<f64>,
    #[serde(default)]
    velocity: VelocitySpec,
    #[serde(default)]
    seed: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CsvFields {
    file: String,
    species: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ParticlesFields {
    particles: Vec<ParticleSpec>,
}

impl<'de> Deserialize<'de> for InitSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (kind, t) = tagged(d, "[[init]] block", &["lattice", "random", "csv", "particles"])?;
        Ok(match kind.as_str() {
            "lattice" => {
                let f: LatticeFields = fields::<D, _>(t)?;
                InitSpec::Lattice {
                    species: f.species,
                    region: f.region,
                    volume_fraction: f.volume_fraction,
                    arrangement: f.arrangement,
                    count: f.count,
                    velocity: f.velocity,
                    seed: f.seed,
                }
            }
            "random" => {
                let f: RandomFields = fields::<D, _>(t)?;
                InitSpec::Random {
                    species: f.species,
                    region: f.region,
                    count: f.count,
                    volume_fraction: f.volume_fraction,
                    velocity: f.velocity,
                    seed: f.seed,
                }
            }
            "csv" => {
                let f: CsvFields = fields::<D, _>(t)?;
                InitSpec::Csv { file: f.file, species: f.species }
            }
            _ => {
                let f: ParticlesFields = fields::<D, _>(t)?;
                InitSpec::Particles { particles: f.particles }
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_keys_are_the_fields_of_the_controller_table() {
        // "ControllerSpec { every: None, ..., strategy: {} }"
        let debug = format!("{:?}", ControllerSpec::default());
        let fields: Vec<&str> = debug.split([',', '{']).filter_map(|f| f.split_once(':')).map(|f| f.0.trim()).collect();
        assert_eq!(fields, [CONTROLLER_KEYS, &["strategy"]].concat());
        // and none of them is a binning's setting, which would never reach the binning
        for r in polydem_strategies::REGISTRY {
            assert!(r.settings_read().all(|p| !CONTROLLER_KEYS.contains(&p.name)), "{}", r.name);
        }
    }
}
