//! `polydem accuracy`: run time against error. A spec (TOML) names a base scene, a quantity of
//! interest, lists of numerical knobs (dt ratio, integrator, contact timing, skin, neighbor
//! strategy, rebuild policy) and tight reference settings. The reference runs first, then
//! every setting of the sweep; each row records the best wall time of a few repeats, the
//! error of the quantity against the reference (and against the analytic answer where there
//! is one) and the state hash, and the rows no other row beats on both time and error are
//! marked as the Pareto front.
//!
//! Quantities: `restitution` (the normal coefficient of restitution of the scene's binary
//! collision, averaged over impact phases within a step, against the pair's e),
//! `granular-temperature` (the per-component velocity variance of each species at `samples`
//! times) and `haff` (the same history, also against Haff's law T0 / (1 + t/tau)²).

use crate::error::{RunError, SceneError};
use crate::integrate::Integrator;
use crate::neighbor::RebuildPolicy;
use crate::particles::flags;
use crate::scene::spec::{ContactTimingName, InitSpec, IntegratorName, RebuildName};
use crate::scene::{parse_toml, Built, Overrides, Scene};
use crate::sim::Simulation;
use glam::DVec3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Free-flight steps before a restitution impact begins (the phase is added to it).
const FREE_STEPS: u64 = 5;
/// The noise-floor row runs the reference with dt_ratio scaled by this: a change whose
/// systematic effect is negligible, so its deviation from the reference is what the
/// quantity's sensitivity to any perturbation (chaos in a many-particle gas) alone gives.
const FLOOR_DT_SCALE: f64 = 1.001;

// ---------------------------------------------------------------------------------------
// The spec file.

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Quantity {
    Restitution,
    Haff,
    GranularTemperature,
}

/// What the Pareto front's error is measured against.
#[derive(Clone, Copy, Debug, Default, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Against {
    #[default]
    Reference,
    Analytic,
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    DtRatio,
    Integrator,
    Timing,
    Skin,
    Neighbor,
    Rebuild,
}

impl Knob {
    const ALL: [Knob; 6] = [Knob::DtRatio, Knob::Integrator, Knob::Timing, Knob::Skin, Knob::Neighbor, Knob::Rebuild];

    fn name(self) -> &'static str {
        match self {
            Knob::DtRatio => "dt_ratio",
            Knob::Integrator => "integrator",
            Knob::Timing => "timing",
            Knob::Skin => "skin",
            Knob::Neighbor => "neighbor",
            Knob::Rebuild => "rebuild",
        }
    }

    /// The scene key the knob sets (to name a knob in the scene's errors).
    fn scene_key(self) -> &'static str {
        match self {
            Knob::DtRatio => "run.dt_ratio",
            Knob::Integrator => "run.integrator",
            Knob::Timing => "contact.timing",
            Knob::Skin => "neighbor.skin",
            Knob::Neighbor => "neighbor.method",
            Knob::Rebuild => "neighbor.rebuild",
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecFile {
    scene: String,
    quantity: Quantity,
    #[serde(default)]
    against: Against,
    end_time: Option<f64>,
    #[serde(default = "default_samples")]
    samples: usize,
    #[serde(default = "default_phases")]
    phases: usize,
    #[serde(default = "default_repeats")]
    repeats: usize,
    cross: Option<Vec<Knob>>,
    #[serde(default = "yes")]
    noise_floor: bool,
    reference: SettingFile,
    knobs: KnobsFile,
}

fn default_samples() -> usize {
    20
}
fn default_phases() -> usize {
    8
}
fn default_repeats() -> usize {
    3
}
fn yes() -> bool {
    true
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct SettingFile {
    dt_ratio: Option<f64>,
    integrator: Option<IntegratorName>,
    timing: Option<ContactTimingName>,
    skin: Option<f64>,
    neighbor: Option<String>,
    rebuild: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct KnobsFile {
    dt_ratio: Option<Vec<f64>>,
    integrator: Option<Vec<IntegratorName>>,
    timing: Option<Vec<ContactTimingName>>,
    skin: Option<Vec<f64>>,
    neighbor: Option<Vec<String>>,
    rebuild: Option<Vec<String>>,
}

/// A rebuild policy as a spec writes it: `displacement` or `every-N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rebuild {
    Displacement,
    Every(u64),
}

impl Rebuild {
    fn parse(text: &str, key: &str) -> Result<Rebuild, SceneError> {
        let every = text.strip_prefix("every-").map(|n| n.parse::<u64>());
        match (text, every) {
            ("displacement", _) => Ok(Rebuild::Displacement),
            (_, Some(Ok(n))) if n >= 1 => Ok(Rebuild::Every(n)),
            _ => Err(SceneError::new(
                key,
                format!("unknown rebuild policy `{text}`: expected \"displacement\" or \"every-N\" (N ≥ 1 steps)"),
            )),
        }
    }
}

/// One point of the sweep: each knob set, or left to the scene (`None`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Setting {
    pub dt_ratio: Option<f64>,
    pub integrator: Option<IntegratorName>,
    pub timing: Option<ContactTimingName>,
    pub skin: Option<f64>,
    pub neighbor: Option<String>,
    pub rebuild: Option<Rebuild>,
}

impl Setting {
    /// The base scene with this setting's knobs written into it.
    fn apply(&self, scene: &Scene, end_time: Option<f64>) -> Scene {
        let mut s = scene.clone();
        let spec = &mut s.spec;
        if let Some(r) = self.dt_ratio {
            spec.run.dt_ratio = Some(r);
            spec.run.dt = None;
        }
        if let Some(i) = self.integrator {
            spec.run.integrator = i;
        }
        if let Some(t) = self.timing {
            spec.contact.timing = Some(t);
        }
        if let Some(k) = self.skin {
            spec.neighbor.skin = Some(k);
        }
        if let Some(m) = &self.neighbor {
            spec.neighbor.method = m.clone();
        }
        match self.rebuild {
            Some(Rebuild::Displacement) => spec.neighbor.rebuild = RebuildName::Displacement,
            Some(Rebuild::Every(n)) => {
                spec.neighbor.rebuild = RebuildName::Every;
                spec.neighbor.every = n;
            }
            None => {}
        }
        if let Some(t) = end_time {
            spec.run.end_time = Some(t);
            spec.run.steps = None;
        }
        spec.neighbor.verify = false;
        s
    }

    fn set(&self, knob: Knob) -> bool {
        match knob {
            Knob::DtRatio => self.dt_ratio.is_some(),
            Knob::Integrator => self.integrator.is_some(),
            Knob::Timing => self.timing.is_some(),
            Knob::Skin => self.skin.is_some(),
            Knob::Neighbor => self.neighbor.is_some(),
            Knob::Rebuild => self.rebuild.is_some(),
        }
    }
}

/// A validated spec: the base scene, what to measure and every setting to run.
#[derive(Clone, Debug)]
pub struct AccuracySpec {
    pub name: String,
    pub scene: Scene,
    pub quantity: Quantity,
    pub against: Against,
    pub end_time: Option<f64>,
    pub samples: usize,
    pub phases: usize,
    pub repeats: usize,
    pub noise_floor: bool,
    pub reference: Setting,
    /// The sweep: the full grid of the crossed knobs (the others at their first value), then
    /// each other value of every other knob at that default point.
    pub settings: Vec<Setting>,
}

impl AccuracySpec {
    pub fn from_file(path: &Path) -> Result<AccuracySpec, SceneError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| SceneError::new(path.display().to_string(), format!("cannot read the accuracy spec: {e}")))?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "accuracy".into());
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        AccuracySpec::parse(&text, &base, &name)
    }

    /// Parses and validates a spec; the scene path is relative to `base_dir`. Every setting's
    /// scene is built once here, so a knob value the scene refuses is reported before
    /// anything runs.
    pub fn parse(text: &str, base_dir: &Path, name: &str) -> Result<AccuracySpec, SceneError> {
        let f: SpecFile = parse_toml(text, "<accuracy spec>")?;
        let scene_path: PathBuf = base_dir.join(&f.scene);
        let scene = Scene::from_file(&scene_path)
            .map_err(|e| SceneError::new(format!("scene ({})", e.key), format!("{}: {}", f.scene, e.message)))?;
        let temperature = matches!(f.quantity, Quantity::Haff | Quantity::GranularTemperature);
        if f.against == Against::Analytic && f.quantity == Quantity::GranularTemperature {
            return Err(SceneError::new(
                "against",
                "granular-temperature has no analytic answer: use against = \"reference\" (or quantity = \"haff\" \
                 for a homogeneous cooling gas)",
            ));
        }
        if f.samples < 2 {
            return Err(SceneError::new("samples", format!("must be at least 2 sample times, got {}", f.samples)));
        }
        if f.phases == 0 {
            return Err(SceneError::new("phases", "must be at least 1 impact phase"));
        }
        if f.repeats == 0 {
            return Err(SceneError::new("repeats", "must be at least 1 (the best wall time of the repeats is kept)"));
        }
        let end_time = match (f.end_time, temperature) {
            (Some(_), false) => {
                return Err(SceneError::new(
                    "end_time",
                    "a restitution run lasts until its collision ends: remove end_time",
                ))
            }
            (Some(t), true) if !(t.is_finite() && t > 0.0) => {
                return Err(SceneError::new("end_time", format!("must be a positive time (s), got {t}")))
            }
            (Some(t), true) => Some(t),
            (None, true) => match scene.spec.run.end_time {
                Some(t) => Some(t),
                None => {
                    return Err(SceneError::new(
                        "end_time",
                        "the scene gives run.steps, but the knobs change dt: set end_time (s) here or \
                         run.end_time in the scene so that every setting simulates the same time",
                    ))
                }
            },
            (None, false) => None,
        };
        let reference = setting(&f.reference, "reference")?;
        let lists = knob_lists(&f.knobs)?;
        if lists.is_empty() {
            return Err(SceneError::new(
                "knobs",
                "lists no knob to sweep: give at least one, e.g. dt_ratio = [20, 50]",
            ));
        }
        let cross: Vec<Knob> = match &f.cross {
            None => lists.keys().copied().collect(),
            Some(c) => {
                for (i, k) in c.iter().enumerate() {
                    if !lists.contains_key(k) {
                        return Err(SceneError::new(
                            format!("cross[{i}]"),
                            format!("`{}` is not a knob listed under [knobs]", k.name()),
                        ));
                    }
                }
                c.clone()
            }
        };
        let settings = sweep(&lists, &cross);
        let spec = AccuracySpec {
            name: name.to_string(),
            scene,
            quantity: f.quantity,
            against: f.against,
            end_time,
            samples: f.samples,
            phases: f.phases,
            repeats: f.repeats,
            noise_floor: f.noise_floor,
            reference,
            settings,
        };
        spec.check_builds()?;
        Ok(spec)
    }

    /// Builds the scene of every setting (nothing runs), naming the knob a refusal comes from.
    fn check_builds(&self) -> Result<(), SceneError> {
        let all = std::iter::once(("reference", &self.reference)).chain(self.settings.iter().map(|s| ("knobs", s)));
        for (table, s) in all {
            let built = self.build(s).map_err(|e| {
                let knob = Knob::ALL.into_iter().find(|k| s.set(*k) && e.key.starts_with(k.scene_key()));
                match knob {
                    Some(k) => SceneError::new(format!("{table}.{}", k.name()), e.message),
                    None => SceneError::new(format!("scene ({})", e.key), e.message),
                }
            })?;
            if self.quantity == Quantity::Restitution {
                binary_collision(&self.scene, &built)?;
            }
            if self.quantity == Quantity::Haff {
                haff_law(&built.sim, &built)?;
            }
        }
        Ok(())
    }

    fn build(&self, s: &Setting) -> Result<Built, SceneError> {
        s.apply(&self.scene, self.end_time).build(&Overrides::default())
    }
}

fn setting(f: &SettingFile, table: &str) -> Result<Setting, SceneError> {
    Ok(Setting {
        dt_ratio: f.dt_ratio,
        integrator: f.integrator,
        timing: f.timing,
        skin: f.skin,
        neighbor: f.neighbor.clone(),
        rebuild: f.rebuild.as_deref().map(|r| Rebuild::parse(r, &format!("{table}.rebuild"))).transpose()?,
    })
}

/// Each listed knob's values, as one-knob settings.
fn knob_lists(f: &KnobsFile) -> Result<BTreeMap<Knob, Vec<Setting>>, SceneError> {
    fn list<T: Clone>(
        out: &mut BTreeMap<Knob, Vec<Setting>>,
        knob: Knob,
        values: &Option<Vec<T>>,
        make: impl Fn(usize, &T) -> Result<Setting, SceneError>,
    ) -> Result<(), SceneError> {
        let Some(v) = values else { return Ok(()) };
        if v.is_empty() {
            return Err(SceneError::new(
                format!("knobs.{}", knob.name()),
                "is empty: list at least one value, or leave the knob out (the scene's value is used)",
            ));
        }
        let settings = v.iter().enumerate().map(|(i, x)| make(i, x)).collect::<Result<Vec<_>, _>>()?;
        for (i, s) in settings.iter().enumerate() {
            if settings[..i].contains(s) {
                return Err(SceneError::new(format!("knobs.{}[{i}]", knob.name()), "repeats an earlier value"));
            }
        }
        out.insert(knob, settings);
        Ok(())
    }
    let mut out = BTreeMap::new();
    list(&mut out, Knob::DtRatio, &f.dt_ratio, |_, &r| Ok(Setting { dt_ratio: Some(r), ..Default::default() }))?;
    list(&mut out, Knob::Integrator, &f.integrator, |_, &i| Ok(Setting { integrator: Some(i), ..Default::default() }))?;
    list(&mut out, Knob::Timing, &f.timing, |_, &t| Ok(Setting { timing: Some(t), ..Default::default() }))?;
    list(&mut out, Knob::Skin, &f.skin, |_, &k| Ok(Setting { skin: Some(k), ..Default::default() }))?;
    list(&mut out, Knob::Neighbor, &f.neighbor, |_, m| {
        Ok(Setting { neighbor: Some(m.clone()), ..Default::default() })
    })?;
    list(&mut out, Knob::Rebuild, &f.rebuild, |i, r| {
        Ok(Setting { rebuild: Some(Rebuild::parse(r, &format!("knobs.rebuild[{i}]"))?), ..Default::default() })
    })?;
    Ok(out)
}

/// Overlays the knobs that `b` sets onto `a`.
fn merge(a: &Setting, b: &Setting) -> Setting {
    Setting {
        dt_ratio: b.dt_ratio.or(a.dt_ratio),
        integrator: b.integrator.or(a.integrator),
        timing: b.timing.or(a.timing),
        skin: b.skin.or(a.skin),
        neighbor: b.neighbor.clone().or_else(|| a.neighbor.clone()),
        rebuild: b.rebuild.or(a.rebuild),
    }
}

/// The full grid of the `cross` knobs with every other knob at its first value, then each
/// further value of the other knobs, one at a time, at the default point (the first value of
/// every knob).
fn sweep(lists: &BTreeMap<Knob, Vec<Setting>>, cross: &[Knob]) -> Vec<Setting> {
    let default = lists.values().fold(Setting::default(), |acc, v| merge(&acc, &v[0]));
    let mut grid = vec![default.clone()];
    for k in Knob::ALL.into_iter().filter(|k| cross.contains(k)) {
        grid = grid.iter().flat_map(|g| lists[&k].iter().map(move |v| merge(g, v))).collect();
    }
    for (k, values) in lists {
        if !cross.contains(k) {
            for v in &values[1..] {
                grid.push(merge(&default, v));
            }
        }
    }
    grid
}

// ---------------------------------------------------------------------------------------
// Quantities of interest.

/// What one setting's run measured (the best wall time of the repeats).
#[derive(Clone)]
struct Measured {
    /// The quantity: one COR per impact phase, or each species' temperature at each sample.
    values: Vec<f64>,
    /// Impact phases (fractions of a step) or sample times (s), one per value.
    at: Vec<f64>,
    /// The species of each value (temperature), or the pair (restitution).
    label: Vec<String>,
    /// The analytic answer at each value, where there is one.
    analytic: Option<Vec<f64>>,
    wall_s: f64,
    steps: u64,
    particles: usize,
    state_hash: String,
}

/// The two particles of a restitution scene, and the e and tcoll of their pair.
struct Collision {
    radius: [f64; 2],
    e: f64,
    tcoll: f64,
    pair: String,
}

fn binary_collision(scene: &Scene, built: &Built) -> Result<Collision, SceneError> {
    let two = matches!(scene.spec.init.as_slice(), [InitSpec::Particles { particles }] if particles.len() == 2);
    let p = &built.sim.particles;
    if !two || p.len() != 2 || p.flags.iter().any(|f| f & flags::FIXED != 0) {
        return Err(SceneError::new(
            "quantity",
            "restitution needs a scene of exactly two moving particles in one `kind = \"particles\"` [[init]] \
             block (the first is moved to set the impact phase)",
        ));
    }
    let i = |id| p.id.iter().position(|&x| x == id).expect("ids 0 and 1");
    let (a, b) = (i(0), i(1));
    let names = [&built.plan.species[p.species[a] as usize], &built.plan.species[p.species[b] as usize]];
    let pair = built
        .report
        .pairs
        .iter()
        .find(|r| {
            (&r.between[0] == names[0] && &r.between[1] == names[1])
                || (&r.between[0] == names[1] && &r.between[1] == names[0])
        })
        .expect("every species pair is reported");
    let n = p.pos[b] - p.pos[a];
    if n.length() == 0.0 || (p.vel[a] - p.vel[b]).dot(n) <= 0.0 {
        return Err(SceneError::new(
            "quantity",
            "restitution: the two particles of the scene do not approach each other",
        ));
    }
    Ok(Collision {
        radius: [p.radius[a], p.radius[b]],
        e: pair.restitution,
        tcoll: pair.tcoll,
        pair: format!("{}–{}", names[0], names[1]),
    })
}

/// One impact per phase: the first particle is placed on the line of centres so that contact
/// begins `phase` of a step after `FREE_STEPS` steps of free flight; the run goes on until
/// the two have separated. The COR is −(normal relative velocity after) / (before).
fn restitution(spec: &AccuracySpec, s: &Setting) -> Result<Measured, RunError> {
    let scene = s.apply(&spec.scene, None);
    let probe = scene.build(&Overrides::default()).expect("validated");
    let c = binary_collision(&scene, &probe).expect("validated");
    let dt = probe.sim.config.dt;
    let InitSpec::Particles { particles } = &scene.spec.init[0] else { unreachable!("validated") };
    let (xa, xb) = (DVec3::from(particles[0].position), DVec3::from(particles[1].position));
    let n = (xb - xa).normalize();
    let v = (DVec3::from(particles[0].velocity) - DVec3::from(particles[1].velocity)).dot(n);
    let phases: Vec<f64> = (0..spec.phases).map(|k| (k as f64 + 0.5) / spec.phases as f64).collect();
    let sims: Vec<Scene> = phases
        .iter()
        .map(|ph| {
            let mut sc = scene.clone();
            let gap = (FREE_STEPS as f64 + ph) * v * dt;
            let InitSpec::Particles { particles } = &mut sc.spec.init[0] else { unreachable!() };
            particles[0].position = (xb - n * (c.radius[0] + c.radius[1] + gap)).into();
            sc
        })
        .collect();
    let contact_steps = (c.tcoll / dt).ceil() as u64;
    let mut best = f64::INFINITY;
    let mut out = (Vec::new(), 0, String::new());
    for _ in 0..spec.repeats {
        let mut wall = 0.0;
        let mut values = Vec::new();
        let mut steps = 0;
        let mut hashes = String::new();
        for sc in &sims {
            let mut sim = sc.build(&Overrides::default()).expect("validated").sim;
            let gap = |sim: &Simulation| {
                let (a, b) = ends(sim);
                (sim.particles.pos[b] - sim.particles.pos[a]).length() - c.radius[0] - c.radius[1]
            };
            let t = Instant::now();
            sim.advance(FREE_STEPS + 2 + contact_steps)?;
            let mut extra = 0;
            while gap(&sim) <= 0.0 {
                if extra == 20 {
                    return Err(RunError::Unstable {
                        step: sim.steps,
                        diagnosis: "restitution: the particles are still in contact after 6 collision times".into(),
                    });
                }
                sim.advance(contact_steps / 4 + 1)?;
                extra += 1;
            }
            wall += t.elapsed().as_secs_f64();
            let (a, b) = ends(&sim);
            let p = &sim.particles;
            let n1 = (p.pos[b] - p.pos[a]).normalize();
            values.push(-(p.vel[a] - p.vel[b]).dot(n1) / v);
            steps += sim.steps;
            hashes.push_str(&sim.state_hash());
        }
        if wall < best {
            best = wall;
        }
        out = (values, steps, hashes);
    }
    let (values, steps, hashes) = out;
    Ok(Measured {
        analytic: Some(vec![c.e; values.len()]),
        label: vec![c.pair; values.len()],
        values,
        at: phases,
        wall_s: best,
        steps,
        particles: 2,
        state_hash: format!("{:016x}", crate::hash::fnv1a(hashes.as_bytes())),
    })
}

/// Storage indices of the particles of stable ids 0 and 1.
fn ends(sim: &Simulation) -> (usize, usize) {
    let i = |id| sim.particles.id.iter().position(|&x| x == id).expect("ids 0 and 1");
    (i(0), i(1))
}

/// Per-component velocity variance (mean removed) of the moving particles of each species
/// that has any, in species order, summed in stable-id order (storage order depends on the
/// neighbor search, and the sums must not).
fn temperatures(sim: &Simulation, species: &[u16]) -> Vec<f64> {
    let p = &sim.particles;
    let mut order: Vec<usize> = (0..p.len()).collect();
    order.sort_unstable_by_key(|&i| p.id[i]);
    species
        .iter()
        .map(|&s| {
            let idx: Vec<usize> =
                order.iter().copied().filter(|&i| p.species[i] == s && p.flags[i] & flags::FIXED == 0).collect();
            let n = idx.len() as f64;
            let mean = idx.iter().map(|&i| p.vel[i]).sum::<DVec3>() / n;
            idx.iter().map(|&i| (p.vel[i] - mean).length_squared()).sum::<f64>() / (3.0 * n)
        })
        .collect()
}

fn moving_species(sim: &Simulation) -> Vec<u16> {
    let p = &sim.particles;
    let mut s: Vec<u16> = (0..p.len()).filter(|&i| p.flags[i] & flags::FIXED == 0).map(|i| p.species[i]).collect();
    s.sort_unstable();
    s.dedup();
    s
}

/// Haff's tau for a homogeneous cooling gas of one monodisperse species: T0 / (1 + t/tau)².
fn haff_law(sim: &Simulation, built: &Built) -> Result<(f64, f64), SceneError> {
    let p = &sim.particles;
    let species = moving_species(sim);
    let periodic = sim.domain.periodic.iter().all(|&x| x);
    let mono = p.radius.iter().all(|&r| r == p.radius[0]);
    if species.len() != 1 || !periodic || !sim.walls.is_empty() || !mono || p.len() < 2 {
        return Err(SceneError::new(
            "quantity",
            "haff needs a homogeneous cooling gas: one species of one radius, a fully periodic domain and no \
             walls (use granular-temperature for other scenes)",
        ));
    }
    let name = &built.plan.species[species[0] as usize];
    let e = built
        .report
        .pairs
        .iter()
        .find(|r| &r.between[0] == name && &r.between[1] == name)
        .expect("the pair")
        .restitution;
    let d = 2.0 * p.radius[0];
    let phi = p.len() as f64 * std::f64::consts::PI / 6.0 * d.powi(3) / sim.domain.volume();
    let g0 = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
    let t0 = temperatures(sim, &species)[0];
    let tau = d * std::f64::consts::PI.sqrt() / (4.0 * (1.0 - e * e) * phi * g0 * t0.sqrt());
    Ok((t0, tau))
}

/// Each species' temperature at `samples` + 1 evenly spaced times from 0 to the end, each
/// interpolated linearly between the steps around it (the knobs change dt, so no two
/// settings step through the same times).
fn temperature_history(spec: &AccuracySpec, s: &Setting) -> Result<Measured, RunError> {
    let end = spec.end_time.expect("validated");
    let times: Vec<f64> = (0..=spec.samples).map(|k| end * k as f64 / spec.samples as f64).collect();
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..spec.repeats {
        let built = spec.build(s).expect("validated");
        let analytic = match spec.quantity {
            Quantity::Haff => Some(haff_law(&built.sim, &built).expect("validated")),
            _ => None,
        };
        let mut sim = built.sim;
        let species = moving_species(&sim);
        let dt = sim.config.dt;
        let mut values = Vec::new();
        let start = Instant::now();
        for &t in &times {
            let target = (t / dt).floor() as u64;
            if target > sim.steps {
                sim.advance(target - sim.steps)?;
            }
            let (ta, a) = (sim.time, temperatures(&sim, &species));
            if t <= ta {
                values.extend(a);
                continue;
            }
            sim.advance(1)?;
            let (tb, b) = (sim.time, temperatures(&sim, &species));
            let w = (t - ta) / (tb - ta);
            values.extend(a.iter().zip(&b).map(|(a, b)| a + w * (b - a)));
        }
        best = best.min(start.elapsed().as_secs_f64());
        let names: Vec<String> = species.iter().map(|&k| built.plan.species[k as usize].clone()).collect();
        last = Some((values, sim.steps, sim.particles.len(), sim.state_hash(), names, analytic));
    }
    let (values, steps, particles, state_hash, names, haff) = last.expect("at least one repeat");
    let k = names.len();
    let at = times.iter().flat_map(|&t| std::iter::repeat_n(t, k)).collect();
    let label = times.iter().flat_map(|_| names.iter().cloned()).collect();
    let analytic = haff.map(|(t0, tau)| times.iter().map(|t| t0 / (1.0 + t / tau).powi(2)).collect());
    Ok(Measured { values, at, label, analytic, wall_s: best, steps, particles, state_hash })
}

/// Deviation of `v` from `r`: for restitution the mean and the largest relative deviation
/// over the impact phases; for a temperature history the relative L2 norm and the largest
/// relative deviation over the samples.
fn deviation(q: Quantity, v: &[f64], r: &[f64]) -> (f64, f64) {
    let max = v.iter().zip(r).map(|(v, r)| (v / r - 1.0).abs()).fold(0.0, f64::max);
    let main = match q {
        Quantity::Restitution => v.iter().zip(r).map(|(v, r)| (v / r - 1.0).abs()).sum::<f64>() / v.len() as f64,
        _ => {
            let num: f64 = v.iter().zip(r).map(|(v, r)| (v - r).powi(2)).sum();
            let den: f64 = r.iter().map(|r| r * r).sum();
            (num / den).sqrt()
        }
    };
    (main, max)
}

// ---------------------------------------------------------------------------------------
// The sweep.

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    Reference,
    /// The reference at dt_ratio × 1.001: the deviation a negligible perturbation gives.
    Floor,
    Sweep,
}

impl RowKind {
    pub fn name(self) -> &'static str {
        match self {
            RowKind::Reference => "reference",
            RowKind::Floor => "floor",
            RowKind::Sweep => "sweep",
        }
    }
}

/// One setting's result. Knob values are the ones the run used (the scene's where the spec
/// left a knob out).
#[derive(Clone, Debug)]
pub struct Row {
    pub kind: RowKind,
    pub dt_ratio: f64,
    pub integrator: &'static str,
    pub timing: &'static str,
    pub skin: f64,
    pub neighbor: String,
    pub rebuild: String,
    pub steps: u64,
    pub particles: usize,
    pub wall_s: f64,
    pub ns_per_particle_step: f64,
    /// Against the reference: mean (restitution) or relative L2 (temperature), and largest.
    pub error_ref: f64,
    pub error_ref_max: f64,
    /// Against the analytic answer, where there is one.
    pub error_analytic: Option<f64>,
    pub error_analytic_max: Option<f64>,
    pub state_hash: String,
    pub pareto: bool,
    /// `ok`, or why the run failed.
    pub status: String,
    values: Vec<f64>,
}

impl Row {
    /// The error the Pareto front uses.
    pub fn error(&self, against: Against) -> f64 {
        match against {
            Against::Reference => self.error_ref,
            Against::Analytic => self.error_analytic.unwrap_or(f64::NAN),
        }
    }

    /// The knobs that change results (the others must leave the bits alone).
    fn result_knobs(&self) -> String {
        format!("dt_ratio {} {} {}", self.dt_ratio, self.integrator, self.timing)
    }
}

/// Settings that differ only in speed knobs (skin, neighbor strategy, rebuild policy): their
/// state hashes must all be equal.
#[derive(Clone, Debug)]
pub struct Invariance {
    /// dt_ratio, integrator and timing of the group.
    pub knobs: String,
    pub rows: usize,
    pub identical: bool,
}

/// Everything one `accuracy` run measured.
#[derive(Clone, Debug)]
pub struct AccuracyReport {
    pub quantity: Quantity,
    pub against: Against,
    pub rows: Vec<Row>,
    pub invariance: Vec<Invariance>,
    /// Per row and value: (row, at, label, value, analytic) for `samples.csv`.
    samples: Vec<(usize, f64, String, f64, Option<f64>)>,
}

/// Runs the reference, the noise-floor row (if asked) and every setting, `spec.repeats` times
/// each; the reference failing is an error, another setting failing is a row with its status.
pub fn run(spec: &AccuracySpec, mut progress: impl FnMut(&str)) -> Result<AccuracyReport, SceneError> {
    let measure = |s: &Setting| match spec.quantity {
        Quantity::Restitution => restitution(spec, s),
        _ => temperature_history(spec, s),
    };
    let mut jobs = vec![(RowKind::Reference, spec.reference.clone())];
    if spec.noise_floor {
        let base = spec.build(&spec.reference).expect("validated").report.dt_ratio;
        jobs.push((RowKind::Floor, Setting { dt_ratio: Some(base * FLOOR_DT_SCALE), ..spec.reference.clone() }));
    }
    jobs.extend(spec.settings.iter().map(|s| (RowKind::Sweep, s.clone())));
    let mut rows = Vec::new();
    let mut samples = Vec::new();
    let mut reference: Option<Measured> = None;
    for (k, (kind, s)) in jobs.iter().enumerate() {
        let built = spec.build(s).expect("validated");
        let label = format!(
            "[{}/{}] {} dt_ratio {} {} {} skin {:e} {} {}",
            k + 1,
            jobs.len(),
            kind.name(),
            built.report.dt_ratio,
            integrator_name(built.sim.config.integrator),
            timing_name(built.sim.config.law.timing),
            built.report.skin,
            built.report.neighbor,
            rebuild_name(built.sim.config.rebuild)
        );
        progress(&label);
        let measured = measure(s);
        let reference = match (&reference, &measured) {
            (Some(r), _) => r,
            (None, Ok(m)) => reference.insert(m.clone()),
            (None, Err(e)) => {
                return Err(SceneError::new(
                    "reference",
                    format!("the reference run failed: {e} (the [reference] settings must run to the end)"),
                ))
            }
        };
        let mut row = Row {
            kind: *kind,
            dt_ratio: built.report.dt_ratio,
            integrator: integrator_name(built.sim.config.integrator),
            timing: timing_name(built.sim.config.law.timing),
            skin: built.report.skin,
            neighbor: built.report.neighbor.clone(),
            rebuild: rebuild_name(built.sim.config.rebuild),
            steps: 0,
            particles: built.report.particles,
            wall_s: f64::NAN,
            ns_per_particle_step: f64::NAN,
            error_ref: f64::NAN,
            error_ref_max: f64::NAN,
            error_analytic: None,
            error_analytic_max: None,
            state_hash: String::new(),
            pareto: false,
            status: "ok".into(),
            values: Vec::new(),
        };
        match measured {
            Ok(m) => {
                (row.error_ref, row.error_ref_max) = deviation(spec.quantity, &m.values, &reference.values);
                if let Some(a) = &m.analytic {
                    let (e, emax) = deviation(spec.quantity, &m.values, a);
                    (row.error_analytic, row.error_analytic_max) = (Some(e), Some(emax));
                }
                row.steps = m.steps;
                row.particles = m.particles;
                row.wall_s = m.wall_s;
                row.ns_per_particle_step = m.wall_s / (m.steps.max(1) as f64 * m.particles.max(1) as f64) * 1e9;
                row.state_hash = m.state_hash.clone();
                for (i, v) in m.values.iter().enumerate() {
                    samples.push((k, m.at[i], m.label[i].clone(), *v, m.analytic.as_ref().map(|a| a[i])));
                }
                row.values = m.values;
            }
            Err(e) => row.status = format!("failed: {e}"),
        }
        rows.push(row);
    }
    mark_pareto(&mut rows, spec.against);
    let invariance = invariance(&rows);
    Ok(AccuracyReport { quantity: spec.quantity, against: spec.against, rows, invariance, samples })
}

/// Marks the rows (reference and sweep, runs that finished) that no other row beats on both
/// wall time and error.
fn mark_pareto(rows: &mut [Row], against: Against) {
    let candidates: Vec<(usize, f64, f64)> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.kind != RowKind::Floor && r.status == "ok" && r.error(against).is_finite())
        .map(|(i, r)| (i, r.wall_s, r.error(against)))
        .collect();
    for &(i, w, e) in &candidates {
        let dominated = candidates.iter().any(|&(j, wj, ej)| j != i && wj <= w && ej <= e && (wj < w || ej < e));
        rows[i].pareto = !dominated;
    }
}

/// Groups the finished rows by the knobs that change results and checks that each group's
/// values and hashes are identical.
fn invariance(rows: &[Row]) -> Vec<Invariance> {
    let mut groups: BTreeMap<String, Vec<&Row>> = BTreeMap::new();
    for r in rows.iter().filter(|r| r.status == "ok" && r.kind != RowKind::Floor) {
        groups.entry(r.result_knobs()).or_default().push(r);
    }
    groups
        .into_iter()
        .filter(|(_, g)| g.len() > 1)
        .map(|(knobs, g)| Invariance {
            knobs,
            rows: g.len(),
            identical: g.iter().all(|r| r.state_hash == g[0].state_hash && r.values == g[0].values),
        })
        .collect()
}

pub fn integrator_name(i: Integrator) -> &'static str {
    match i {
        Integrator::SymplecticEuler => "symplectic-euler",
        Integrator::VelocityVerlet => "velocity-verlet",
    }
}

fn timing_name(t: crate::contact::ContactTiming) -> &'static str {
    match t {
        crate::contact::ContactTiming::Resolved => "resolved",
        crate::contact::ContactTiming::Sampled => "sampled",
    }
}

fn rebuild_name(r: RebuildPolicy) -> String {
    match r {
        RebuildPolicy::Displacement => "displacement".into(),
        RebuildPolicy::Every(k) => format!("every-{k}"),
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| x.to_string())
}

impl AccuracyReport {
    /// `accuracy.csv`: one row per setting.
    pub fn csv(&self) -> String {
        let mut s = String::from(
            "kind,dt_ratio,integrator,timing,skin,neighbor,rebuild,steps,particles,wall_s,ns_per_particle_step,\
             error_ref,error_ref_max,error_analytic,error_analytic_max,pareto,state_hash,status\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.kind.name(),
                r.dt_ratio,
                r.integrator,
                r.timing,
                r.skin,
                r.neighbor,
                r.rebuild,
                r.steps,
                r.particles,
                r.wall_s,
                r.ns_per_particle_step,
                r.error_ref,
                r.error_ref_max,
                opt(r.error_analytic),
                opt(r.error_analytic_max),
                r.pareto,
                r.state_hash,
                r.status.replace(',', ";")
            );
        }
        s
    }

    /// `samples.csv`: every value of every row (the COR per impact phase, or each species'
    /// temperature per sample time) and the analytic answer there.
    pub fn samples_csv(&self) -> String {
        let at = if self.quantity == Quantity::Restitution { "phase" } else { "time" };
        let mut s = format!("row,kind,dt_ratio,integrator,{at},label,value,analytic\n");
        for (k, t, label, v, a) in &self.samples {
            let r = &self.rows[*k];
            let _ = writeln!(s, "{k},{},{},{},{t},{label},{v},{}", r.kind.name(), r.dt_ratio, r.integrator, opt(*a));
        }
        s
    }

    /// The table `polydem accuracy` prints.
    pub fn table(&self) -> String {
        let what = match self.quantity {
            Quantity::Restitution => "mean |e/e_ref - 1| over impact phases",
            _ => "relative L2 of T(t)",
        };
        let mut s = format!(
            "{:<3} {:<9} {:>9} {:<16} {:<8} {:>10} {:<26} {:<12} {:>10} {:>9} {:>11} {:>11} {:>11}  state_hash\n",
            "",
            "kind",
            "dt_ratio",
            "integrator",
            "timing",
            "skin",
            "neighbor",
            "rebuild",
            "wall_s",
            "ns/p-step",
            "err_ref",
            "err_ref_max",
            "err_analyt"
        );
        for r in &self.rows {
            let _ = writeln!(
                s,
                "{:<3} {:<9} {:>9.3} {:<16} {:<8} {:>10.3e} {:<26} {:<12} {:>10.4} {:>9.1} {:>11.3e} {:>11.3e} {:>11}  {}{}",
                if r.pareto { "*" } else { "" },
                r.kind.name(),
                r.dt_ratio,
                r.integrator,
                r.timing,
                r.skin,
                r.neighbor,
                r.rebuild,
                r.wall_s,
                r.ns_per_particle_step,
                r.error_ref,
                r.error_ref_max,
                r.error_analytic.map_or("-".into(), |e| format!("{e:.3e}")),
                r.state_hash,
                if r.status == "ok" { String::new() } else { format!("  {}", r.status) }
            );
        }
        let _ = writeln!(
            s,
            "error: {what}; * = Pareto front (wall time vs error against the {})",
            match self.against {
                Against::Reference => "reference",
                Against::Analytic => "analytic answer",
            }
        );
        for g in &self.invariance {
            let _ = writeln!(
                s,
                "{}: {} settings differing only in skin / neighbor / rebuild: {}",
                g.knobs,
                g.rows,
                if g.identical { "bitwise identical (same state_hash and values)" } else { "DIFFER" }
            );
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SCENE: &str = "tests/fixtures/physics/restitution_sphere_sphere.toml";

    fn parse(body: &str) -> Result<AccuracySpec, SceneError> {
        let text = format!("scene = \"{SCENE}\"\n{body}");
        AccuracySpec::parse(&text, Path::new(env!("CARGO_MANIFEST_DIR")), "t")
    }

    fn key_of(body: &str) -> String {
        parse(body).expect_err("must be refused").key
    }

    #[test]
    fn a_valid_spec_sweeps_the_grid_then_one_knob_at_a_time() {
        let s = parse(
            "quantity = \"restitution\"\ncross = [\"dt_ratio\", \"integrator\"]\n[reference]\ndt_ratio = 200\n\
             [knobs]\ndt_ratio = [20, 50]\nintegrator = [\"symplectic-euler\", \"velocity-verlet\"]\n\
             neighbor = [\"single-grid\", \"brute-force\"]\nrebuild = [\"displacement\", \"every-5\"]\n",
        )
        .unwrap();
        // 2 × 2 grid at single-grid + displacement, then brute-force, then every-5
        assert_eq!(s.settings.len(), 6);
        assert_eq!(s.settings[0].dt_ratio, Some(20.0));
        assert_eq!(s.settings[3].integrator, Some(IntegratorName::VelocityVerlet));
        assert_eq!(s.settings[4].neighbor.as_deref(), Some("brute-force"));
        assert_eq!(s.settings[5].rebuild, Some(Rebuild::Every(5)));
        assert_eq!(s.settings[5].dt_ratio, Some(20.0));
    }

    #[test]
    fn bad_specs_name_the_key() {
        let q = "quantity = \"restitution\"\n[reference]\n";
        assert_eq!(key_of(&format!("{q}[knobs]\ndt_ratio = [5]\n")), "knobs.dt_ratio");
        assert_eq!(key_of(&format!("{q}dt_ratio = 3\n[knobs]\ndt_ratio = [50]\n")), "reference.dt_ratio");
        assert_eq!(key_of(&format!("{q}[knobs]\nrebuild = [\"every-0\"]\n")), "knobs.rebuild[0]");
        assert_eq!(key_of(&format!("{q}[knobs]\nneighbor = [\"quadtree\"]\n")), "knobs.neighbor");
        assert_eq!(key_of(&format!("{q}[knobs]\nintegrator = [\"rk4\"]\n")), "knobs.integrator[0]");
        assert_eq!(key_of(&format!("{q}[knobs]\ndt_ratio = []\n")), "knobs.dt_ratio");
        assert_eq!(key_of(&format!("{q}[knobs]\ndt_ratio = [20, 20]\n")), "knobs.dt_ratio[1]");
        assert_eq!(key_of(&format!("{q}[knobs]\n")), "knobs");
        assert_eq!(key_of(&format!("{q}[knobs]\nstep = [1]\n")), "knobs.step");
        assert_eq!(key_of(&format!("cross = [\"skin\"]\n{q}[knobs]\ndt_ratio = [20]\n")), "cross[0]");
        assert_eq!(key_of(&format!("end_time = 1.0\n{q}[knobs]\ndt_ratio = [20]\n")), "end_time");
        assert_eq!(key_of(&format!("repeats = 0\n{q}[knobs]\ndt_ratio = [20]\n")), "repeats");
        assert_eq!(key_of("quantity = \"haff\"\n[reference]\n[knobs]\ndt_ratio = [20]\n"), "end_time");
        let q = "quantity = \"haff\"\nend_time = 0.01\n[reference]\n[knobs]\ndt_ratio = [20]\n";
        assert_eq!(key_of(q), "quantity", "two species of unequal radius are no Haff gas");
        let q = "quantity = \"granular-temperature\"\nagainst = \"analytic\"\nend_time = 0.01\n[reference]\n";
        assert_eq!(key_of(&format!("{q}[knobs]\ndt_ratio = [20]\n")), "against");
        assert_eq!(key_of("quantity = \"speed\"\n[reference]\n[knobs]\n"), "quantity");
    }

    #[test]
    fn pareto_keeps_only_undominated_rows() {
        let row = |w: f64, e: f64| Row {
            kind: RowKind::Sweep,
            dt_ratio: 1.0,
            integrator: "",
            timing: "",
            skin: 0.0,
            neighbor: String::new(),
            rebuild: String::new(),
            steps: 1,
            particles: 1,
            wall_s: w,
            ns_per_particle_step: 0.0,
            error_ref: e,
            error_ref_max: e,
            error_analytic: None,
            error_analytic_max: None,
            state_hash: String::new(),
            pareto: false,
            status: "ok".into(),
            values: vec![],
        };
        let mut rows = vec![row(1.0, 1.0), row(2.0, 0.5), row(2.0, 0.7), row(3.0, 0.5), row(0.5, 2.0)];
        mark_pareto(&mut rows, Against::Reference);
        let marks: Vec<bool> = rows.iter().map(|r| r.pareto).collect();
        assert_eq!(marks, [true, true, false, false, true]);
    }
}
