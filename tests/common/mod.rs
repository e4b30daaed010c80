//! Shared helpers of the physics verification suite (`tests/verification_*.rs`), the golden
//! hashes (`tests/golden.rs`) and the determinism tests.
//!
//! Scenes are real TOML files under `tests/fixtures/physics/`, loaded through the public
//! scene API (`Scene::parse` → `build`). Sweeps patch a parsed copy of a fixture
//! (`set`) and re-serialise it, so they depend only on the file format, never on the
//! scene structs. Particles are always found by stable id: storage order changes at
//! every neighbor rebuild.

#![allow(dead_code)]

pub mod cli;

use polydem::checkpoint::Resumed;
use polydem::run::folder::{Claim, RunFolder};
use polydem::run::interrupt::Interrupt;
use polydem::scene::{Built, Overrides, Scene};
use polydem::sim::Simulation;
use polydem::DVec3;
use std::path::{Path, PathBuf};

pub const G: f64 = 9.80665;

pub fn fixture_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/physics")
}

/// The text of `tests/fixtures/physics/<name>.toml`.
pub fn fixture_text(name: &str) -> String {
    let path = fixture_dir().join(format!("{name}.toml"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// A fixture parsed into a TOML table, to patch with [`set`] before [`build_table`].
pub fn fixture_table(name: &str) -> toml::Table {
    fixture_text(name).parse::<toml::Table>().unwrap_or_else(|e| panic!("fixture {name} is not valid TOML: {e}"))
}

/// Parses and builds a scene from its text (base directory: the fixture folder).
pub fn build_text(text: &str, name: &str) -> Built {
    let scene =
        Scene::parse(text, fixture_dir(), name).unwrap_or_else(|e| panic!("scene {name} does not parse: {e}\n{text}"));
    scene.build(&Overrides::default()).unwrap_or_else(|e| panic!("scene {name} does not build: {e}\n{text}"))
}

/// Loads and builds a fixture file through `Scene::from_file`.
pub fn build_fixture(name: &str) -> Built {
    let path = fixture_dir().join(format!("{name}.toml"));
    let scene = Scene::from_file(&path).unwrap_or_else(|e| panic!("fixture {name}: {e}"));
    scene.build(&Overrides::default()).unwrap_or_else(|e| panic!("fixture {name} does not build: {e}"))
}

/// Every neighbor search a scene can name: the static strategies and the dynamic controller.
pub fn strategies() -> Vec<&'static str> {
    polydem::neighbor::names().chain(["dynamic"]).collect()
}

/// Builds `scene` with the neighbor search `neighbor` in place of the scene's own.
pub fn build_with(scene: &Scene, neighbor: &str) -> Built {
    let ov = Overrides { neighbor: Some(neighbor.into()), ..Default::default() };
    scene.build(&ov).unwrap_or_else(|e| panic!("scene {} does not build with {neighbor}: {e}", scene.name))
}

/// Builds a (patched) fixture table.
pub fn build_table(t: &toml::Table, name: &str) -> Built {
    let text = toml::to_string(t).expect("a TOML table serialises");
    build_text(&text, name)
}

/// Sets a value at a dotted path, e.g. `contact.restitution` or
/// `init.0.particles.1.velocity` (numbers index arrays). Missing tables are created.
pub fn set(t: &mut toml::Table, path: &str, value: impl Into<toml::Value>) {
    let keys: Vec<&str> = path.split('.').collect();
    let mut cur: &mut toml::Value =
        t.entry(keys[0].to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    for k in &keys[1..] {
        cur = match cur {
            toml::Value::Array(a) => {
                let i: usize = k.parse().unwrap_or_else(|_| panic!("{path}: `{k}` indexes an array"));
                &mut a[i]
            }
            toml::Value::Table(tb) => tb.entry(k.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new())),
            _ => panic!("{path}: `{k}` goes below a scalar"),
        };
    }
    *cur = value.into();
}

/// A vector as a TOML array.
pub fn v3(x: DVec3) -> toml::Value {
    toml::Value::Array(x.to_array().iter().map(|&c| toml::Value::Float(c)).collect())
}

/// Current storage index of stable id `id`.
pub fn idx(sim: &Simulation, id: u32) -> usize {
    sim.particles().index_of_id(id).unwrap_or_else(|| panic!("no particle with id {id}"))
}

pub fn pos(sim: &Simulation, id: u32) -> DVec3 {
    sim.particles().pos[idx(sim, id)]
}

pub fn vel(sim: &Simulation, id: u32) -> DVec3 {
    sim.particles().vel[idx(sim, id)]
}

pub fn omega(sim: &Simulation, id: u32) -> DVec3 {
    sim.particles().omega[idx(sim, id)]
}

pub fn radius(sim: &Simulation, id: u32) -> f64 {
    sim.particles().radius[idx(sim, id)]
}

pub fn mass(sim: &Simulation, id: u32) -> f64 {
    sim.particles().mass[idx(sim, id)]
}

/// One step; a run error fails the test with its diagnosis.
pub fn step(sim: &mut Simulation) {
    if let Err(e) = sim.step() {
        panic!("step {} failed: {e}", sim.steps());
    }
}

pub fn run_steps(sim: &mut Simulation, n: u64) {
    for _ in 0..n {
        step(sim);
    }
}

/// Steps until `done` holds (checked after each step); returns the steps taken, or panics
/// after `max_steps`.
pub fn run_until(sim: &mut Simulation, max_steps: u64, what: &str, mut done: impl FnMut(&Simulation) -> bool) -> u64 {
    for k in 1..=max_steps {
        step(sim);
        if done(sim) {
            return k;
        }
    }
    panic!("{what}: not reached within {max_steps} steps (t = {})", sim.time());
}

/// A sign change of a probe g found within one step, linearly interpolated.
#[derive(Clone, Debug)]
pub struct Crossing {
    /// Interpolated time of g = 0.
    pub time: f64,
    /// Fraction of the step at which g = 0.
    pub frac: f64,
    /// The tracked quantities, linearly interpolated to `time`.
    pub values: Vec<f64>,
    /// Time and tracked quantities at the ends of the step that crossed.
    pub t_before: f64,
    pub before: Vec<f64>,
    pub t_after: f64,
    pub after: Vec<f64>,
}

/// Steps until the probe `g` changes sign (from the sign it has now), and interpolates time
/// and the tracked quantities `h` linearly within that step.
pub fn step_until_sign_change(
    sim: &mut Simulation,
    max_steps: u64,
    what: &str,
    g: impl Fn(&Simulation) -> f64,
    h: impl Fn(&Simulation) -> Vec<f64>,
) -> Crossing {
    let mut g0 = g(sim);
    let mut h0 = h(sim);
    let mut t0 = sim.time();
    assert!(g0 != 0.0, "{what}: the probe is already zero at t = {t0}");
    let positive = g0 > 0.0;
    for _ in 0..max_steps {
        step(sim);
        let (g1, h1, t1) = (g(sim), h(sim), sim.time());
        let crossed = if positive { g1 <= 0.0 } else { g1 >= 0.0 };
        if crossed {
            let frac = g0 / (g0 - g1);
            let values = h0.iter().zip(&h1).map(|(a, b)| a + frac * (b - a)).collect();
            return Crossing {
                time: t0 + frac * (t1 - t0),
                frac,
                values,
                t_before: t0,
                before: h0,
                t_after: t1,
                after: h1,
            };
        }
        g0 = g1;
        h0 = h1;
        t0 = t1;
    }
    panic!("{what}: no sign change within {max_steps} steps (t = {})", sim.time());
}

pub fn rel_err(measured: f64, expected: f64) -> f64 {
    (measured - expected).abs() / expected.abs()
}

/// Prints a measured figure against its target and asserts the relative error.
pub fn check_rel(label: &str, measured: f64, expected: f64, tol: f64) {
    let err = rel_err(measured, expected);
    eprintln!(
        "{label}: measured {measured:.8e}, expected {expected:.8e}, rel. error {err:.3e} (tol {tol:.1e}) {}",
        if err <= tol { "ok" } else { "FAIL" }
    );
    assert!(
        err <= tol,
        "{label}: measured {measured:.8e}, expected {expected:.8e}, relative error {err:.3e} > {tol:.1e}"
    );
}

/// Least-squares slope and intercept of y against x.
pub fn fit_line(x: &[f64], y: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

/// Solid-sphere mass.
pub fn sphere_mass(radius: f64, density: f64) -> f64 {
    density * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3)
}

/// The collision time of a linear spring-dashpot, written out here so that the code's
/// own figure is checked against an independent one: eta_n from e, then
/// t_c = pi / sqrt(kn/m_eff − eta_n²/(4 m_eff²)).
pub fn linear_spring_tcoll(kn: f64, e: f64, m_eff: f64) -> f64 {
    let pi = std::f64::consts::PI;
    let eta = 2.0 * (kn * m_eff).sqrt() * e.ln().abs() / (pi * pi + e.ln().powi(2)).sqrt();
    pi / (kn / m_eff - eta * eta / (4.0 * m_eff * m_eff)).sqrt()
}

/// Wall-clock timer printed at the end of a test (for the report).
pub struct Timer(std::time::Instant, &'static str);

impl Timer {
    pub fn start(name: &'static str) -> Self {
        Timer(std::time::Instant::now(), name)
    }
}

impl Drop for Timer {
    fn drop(&mut self) {
        eprintln!("[{}] wall time {:.2} s", self.1, self.0.elapsed().as_secs_f64());
    }
}

/// Surface gap between particles `a` and `b` (non-periodic scenes): negative in contact.
pub fn gap_pp(sim: &Simulation, a: u32, b: u32) -> f64 {
    (pos(sim, b) - pos(sim, a)).length() - radius(sim, a) - radius(sim, b)
}

/// Gap between particle `a` and wall number `w`: negative in contact.
pub fn gap_wall(sim: &Simulation, a: u32, w: usize) -> f64 {
    sim.walls()[w].distance(pos(sim, a)) - radius(sim, a)
}

/// Start and end of one collision, from the sign changes of the gap, interpolated linearly.
#[derive(Clone, Debug)]
pub struct Collision {
    pub t_start: f64,
    pub t_end: f64,
}

impl Collision {
    pub fn duration(&self) -> f64 {
        self.t_end - self.t_start
    }
}

/// Steps until the gap closes and opens again. On return the state is the first one after
/// separation (in a scene without gravity the velocities are then the final ones).
pub fn run_collision(sim: &mut Simulation, max_steps: u64, gap: impl Fn(&Simulation) -> f64) -> Collision {
    let none = |_: &Simulation| Vec::new();
    let start = step_until_sign_change(sim, max_steps, "contact start", &gap, none);
    let end = step_until_sign_change(sim, max_steps, "contact end", &gap, none);
    Collision { t_start: start.time, t_end: end.time }
}

/// The initial surface gap that makes contact begin `phase` (0..1) of a step after step
/// `n_free` for a closing speed `v` with time step `dt`: the same phase for every dt.
pub fn gap_for_phase(dt: f64, v: f64, n_free: u64, phase: f64) -> f64 {
    (n_free as f64 + phase) * v * dt
}

/// Impulse theory of an impact that slides throughout (Coulomb, gross sliding): bodies 1 and
/// 2 with masses m, radii (lever arms) r, normal n from 1 to 2; relative normal approach
/// speed vn (> 0), restitution e, friction mu. Returns the normal impulse J_n and the
/// tangential impulse J_t = mu J_n.
pub fn sliding_impulses(m1: f64, m2: f64, vn: f64, e: f64, mu: f64) -> (f64, f64) {
    let m_eff = if m2.is_infinite() { m1 } else { m1 * m2 / (m1 + m2) };
    let jn = m_eff * (1.0 + e) * vn;
    (jn, mu * jn)
}

/// Elastic energy stored in the normal springs, sum of 0.5 kn delta² over every touching
/// pair at the current positions (periodic images included), found with a cell grid.
/// Assumes one kn for all pairs and no walls.
pub fn spring_energy(sim: &Simulation, kn: f64) -> f64 {
    let p = sim.particles();
    let d = sim.domain();
    let n = p.len();
    let x: Vec<DVec3> = p.pos.iter().map(|&q| d.wrap(q)).collect();
    let cell = 2.0 * p.max_radius();
    let len = d.length();
    let dims: [usize; 3] = std::array::from_fn(|a| ((len[a] / cell).floor() as usize).max(1));
    let cell_of = |q: DVec3| -> [usize; 3] {
        std::array::from_fn(|a| {
            (((q[a] - d.lo[a]) / len[a] * dims[a] as f64).floor().max(0.0) as usize).min(dims[a] - 1)
        })
    };
    let flat = |c: [usize; 3]| (c[2] * dims[1] + c[1]) * dims[0] + c[0];
    let mut heads = vec![usize::MAX; dims[0] * dims[1] * dims[2]];
    let mut next = vec![usize::MAX; n];
    for i in 0..n {
        let c = flat(cell_of(x[i]));
        next[i] = heads[c];
        heads[c] = i;
    }
    let mut e = 0.0;
    for i in 0..n {
        let ci = cell_of(x[i]);
        let mut seen = Vec::with_capacity(27);
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let off = [dx, dy, dz];
                    let mut c = [0usize; 3];
                    let mut ok = true;
                    for a in 0..3 {
                        let k = ci[a] as i64 + off[a];
                        let m = dims[a] as i64;
                        c[a] = if d.periodic[a] {
                            k.rem_euclid(m) as usize
                        } else if k < 0 || k >= m {
                            ok = false;
                            0
                        } else {
                            k as usize
                        };
                    }
                    let f = flat(c);
                    if !ok || seen.contains(&f) {
                        continue;
                    }
                    seen.push(f);
                    let mut j = heads[f];
                    while j != usize::MAX {
                        if j > i {
                            let s = d.min_image(x[j] - x[i]).length();
                            let delta = p.radius[i] + p.radius[j] - s;
                            if delta > 0.0 {
                                e += 0.5 * kn * delta * delta;
                            }
                        }
                        j = next[j];
                    }
                }
            }
        }
    }
    e
}

/// Runs `built` in `dir` as a fresh run or, with `resumed`, continuing from the folder's own
/// checkpoint, claiming the folder as `polydem run` does.
pub fn run_in(built: Built, dir: &Path, resumed: Option<Resumed>) -> Result<(), polydem::error::RunError> {
    let checkpoint = dir.join("checkpoint.bin");
    let claim = match resumed {
        Some(r) => Claim::Restart { checkpoint: &checkpoint, step: r.step },
        None => Claim::Fresh,
    };
    let fingerprint = resumed.map_or_else(|| built.sim.fingerprint(), |r| r.fingerprint);
    let folder = RunFolder::claim(dir, claim, &built.plan, fingerprint).unwrap_or_else(|e| panic!("{e}"));
    polydem::run::run(built, folder, resumed, &Interrupt::never()).map(|_| ())
}
