//! The stability guard: stops a run in the step it goes wrong, with a diagnosis that names the
//! step, the particles and what to change (the CLI exits 1, the summary records it).
//!
//! Four things give a run away, each measured inside a pass the step makes anyway (the
//! contact stage's pair pass and its gather with the fused integration pass), so that the
//! checks themselves are O(1) per step; only a failing run pays for its diagnosis:
//!
//! - an overlap beyond `run.max_overlap` of the smaller radius: the contact is too soft for
//!   the impact speed (peak overlap ≈ v sqrt(m_eff/kn)) or the step too large;
//! - a non-finite position or velocity;
//! - a particle centre past a closed boundary (a wall, or the domain's bounds on an axis that
//!   is not periodic) by more than its radius: it went through;
//! - growth of the total energy where nothing supplies any (see [`ENERGY_TOLERANCE`]).

use crate::contact::{ContactStats, TorqueArms};
use crate::domain::Domain;
use crate::material::{effective_mass, PairMaterial};
use crate::particles::Particles;
use crate::sim::{SimConfig, Simulation};
use crate::wall::Wall;
use glam::DVec3;

/// How far the total energy may rise above the lowest value it had, as a share of its initial
/// value, before the run is stopped. Without a source, the energy of a dissipative system
/// only falls; what the measurement itself may add is the integrator's energy error, which is
/// exactly zero for the leapfrog's shadow energy over steps spent fully in linear contact
/// and small where contacts start and end: an elastic gas at dt = tcoll/10 drifts by about
/// 1e-3 over thousands of collisions, a settling bed and a dense packing stay below 1e-4
/// (tests/stress). Two percent leaves an order of magnitude of margin and still stops an
/// instability, which grows geometrically, within a few steps of its start. No absolute floor
/// is needed: an initial energy of exactly zero is a state in which nothing ever moves.
pub const ENERGY_TOLERANCE: f64 = 0.02;

/// The suggested stiffness keeps the peak overlap at the measured speed to this share of
/// `run.max_overlap` (0.1 of the smaller radius at the default 0.5).
const TARGET_SHARE: f64 = 0.2;

/// Where particle centres may be: inside every wall, and within the domain's bounds on its
/// walled (non-periodic) axes. A bound that a wall covers (a wall along the face, at or inside
/// it) needs no check of its own: the wall's is stricter; the others are open faces.
#[derive(Clone, Copy, Debug)]
pub struct Enclosure<'a> {
    walls: &'a [Wall],
    /// The open faces as planes (normal into the domain), the first `n_faces` of them.
    faces: [Plane; 6],
    n_faces: usize,
}

/// A plane through `point` with unit `normal`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Plane {
    point: DVec3,
    normal: DVec3,
}

impl Plane {
    /// Signed distance of `x` from the plane (positive on the normal's side).
    #[inline(always)]
    pub fn distance(&self, x: DVec3) -> f64 {
        (x - self.point).dot(self.normal)
    }
}

impl<'a> Enclosure<'a> {
    pub fn new(domain: &Domain, walls: &'a [Wall]) -> Self {
        let mut faces = [Plane::default(); 6];
        let mut n_faces = 0;
        for a in (0..3).filter(|&a| !domain.periodic[a]) {
            for (side, bound) in [(1.0, domain.lo[a]), (-1.0, domain.hi[a])] {
                let normal = side * DVec3::AXES[a];
                let covered = walls.iter().any(|w| w.normal == normal && side * (w.point[a] - bound) >= 0.0);
                if !covered {
                    faces[n_faces] = Plane { point: normal.abs() * bound, normal };
                    n_faces += 1;
                }
            }
        }
        Self { walls, faces, n_faces }
    }

    /// The domain faces no wall covers.
    #[inline(always)]
    pub fn open_faces(&self) -> &[Plane] {
        &self.faces[..self.n_faces]
    }

    /// How far a centre at `x` lies past the farthest closed boundary, less the radius `r`:
    /// positive once the particle went through (the contact stage measures the same in its
    /// pass over the walls).
    pub fn excess(&self, x: DVec3, r: f64) -> f64 {
        let faces = self.open_faces().iter().map(|f| f.distance(x));
        self.walls.iter().map(|w| w.distance(x)).chain(faces).map(|s| -s - r).fold(f64::NEG_INFINITY, f64::max)
    }
}

/// What the guard found wrong.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Trip {
    /// The largest overlap and its pair's stable ids (`ids.1 == u32::MAX`: a wall).
    Overlap {
        ratio: f64,
        ids: (u32, u32),
    },
    NonFinite,
    /// A particle went through a closed boundary (found again by the diagnosis).
    Escape,
    /// The total energy rose from `lowest` (at step `lowest_step`) to `now`.
    Energy {
        now: f64,
        initial: f64,
        lowest: f64,
        lowest_step: u64,
    },
}

/// The total energy's history, where no source can raise it.
///
/// Both integrators are leapfrogs, and their conserved energy at force sample n is
/// Σ ½ m v_{n−½}·v_{n+½} − m g·x_n + ½ I ω_{n−½}·ω_{n+½} plus the springs', whose motion part
/// changes from sample n−1 to n by exactly ½ dt Σ v_{n−½}·(F_n + F_{n−1}) + ω_{n−½}·(T_n +
/// T_{n−1}): gravity's work cancels against the potential energy, and a particle without a
/// contact force keeps its energy. v_{n−½} being v_{n−3/2} + dt (F_{n−1}/m + g), the second
/// half is the previous forces' power at the velocities a step of kicks by them led to, so the
/// gather measures both halves for each particle in contact before it kicks
/// ([`ContactStats::power`]): a few flops per particle in contact, a branch for the others.
/// (The first step kicks half a step from the initial velocities; that shifts the reference by
/// ¼ dt² Σ |F₀|²/m, negligible.) The spring energy at the sample positions comes from the pair
/// pass and the walls'.
#[derive(Clone, Copy, Debug)]
struct EnergyWatch {
    /// Kinetic + rotational + potential energy (above the domain's lowest point) at the last
    /// sample: the initial state's, then advanced by the forces' work.
    motion: f64,
    half_dt: f64,
    /// The power of the last forces at the velocities a step of kicks by them leads to.
    after: Option<f64>,
    initial: Option<f64>,
    lowest: (f64, u64),
    last: Option<f64>,
}

/// The guard's settings and what it has seen of the run.
#[derive(Clone, Debug)]
pub struct Guard {
    max_overlap_ratio: f64,
    energy: Option<EnergyWatch>,
    /// False once any position or velocity became NaN or infinite.
    finite: bool,
}

impl Guard {
    /// The guard of a run; the total energy is watched unless something can supply energy:
    /// wall particles with a prescribed motion, gravity along a periodic axis (a particle falls
    /// through it forever), or MFIX-Exa's swapped torque arms (their friction torque does work
    /// the slip does not dissipate). Gravity with fixed walls does no net work, so the energy
    /// then includes the potential energy.
    pub fn new(config: &SimConfig, p: &Particles, domain: &Domain, moving_walls: bool) -> Self {
        let gravity = config.gravity;
        let periodic_fall = (0..3).any(|a| domain.periodic[a] && gravity[a] != 0.0);
        let swapped = config.law.arms == TorqueArms::MfixExaSwapped;
        let energy = (!moving_walls && !periodic_fall && !swapped).then(|| {
            // height above the corner where −g·x is lowest (periodic axes carry no gravity)
            let low = DVec3::from([0, 1, 2].map(|a| if gravity[a] > 0.0 { domain.hi[a] } else { domain.lo[a] }));
            let height = |i: usize| p.mass[i] * gravity.dot(low - p.pos[i]);
            let potential: f64 = p.id_order().into_iter().filter(|&i| p.inv_mass[i] > 0.0).map(height).sum();
            EnergyWatch {
                motion: p.kinetic_energy() + p.rotational_energy() + potential,
                half_dt: 0.5 * config.dt,
                after: None,
                initial: None,
                lowest: (0.0, 0),
                last: None,
            }
        });
        Self { max_overlap_ratio: config.max_overlap_ratio, energy, finite: true }
    }

    pub fn finite(&self) -> bool {
        self.finite
    }

    /// The total energy at the last force evaluation (kinetic + rotational + elastic, +
    /// potential above the domain's lowest point under gravity), when watched.
    pub fn energy(&self) -> Option<f64> {
        self.energy.and_then(|w| w.last)
    }

    /// Records whether an integration pass left every position and velocity finite.
    pub fn moved(&mut self, finite: bool) {
        self.finite &= finite;
    }

    /// Judges the state after the force evaluation at step `step` from its contact statistics.
    pub fn judge(&mut self, step: u64, s: &ContactStats) -> Option<Trip> {
        // a particle through a wall also overlaps it by twice its radius: name the wall
        if s.excess > 0.0 {
            return Some(Trip::Escape);
        }
        let (ratio, ids) = (s.max_overlap_ratio, s.max_overlap_ids);
        if ratio > self.max_overlap_ratio {
            return Some(Trip::Overlap { ratio, ids });
        }
        // a NaN overlap comes from a NaN position
        if !self.finite || ratio.is_nan() {
            return Some(Trip::NonFinite);
        }
        let w = self.energy.as_mut()?;
        let (now_power, after) = s.power;
        let before = std::mem::replace(&mut w.after, Some(after));
        let Some(initial) = w.initial else {
            // the first force evaluation is at the initial state
            let now = w.motion + s.elastic_energy;
            (w.initial, w.lowest, w.last) = (Some(now), (now, step), Some(now));
            return None;
        };
        w.motion += w.half_dt * (now_power + before?);
        let now = w.motion + s.elastic_energy;
        w.last = Some(now);
        if now > w.lowest.0 + ENERGY_TOLERANCE * initial {
            return Some(Trip::Energy { now, initial, lowest: w.lowest.0, lowest_step: w.lowest.1 });
        }
        if now < w.lowest.0 {
            w.lowest = (now, step);
        }
        None
    }

    /// After the last step of an `advance`: whether a particle went through a closed boundary
    /// in its drift (the passes see each position at the next force evaluation).
    pub fn escaped(p: &Particles, enclosure: &Enclosure) -> Option<Trip> {
        let out = (0..p.len()).any(|i| p.inv_mass[i] > 0.0 && enclosure.excess(p.pos[i], p.radius[i]) > 0.0);
        out.then_some(Trip::Escape)
    }
}

/// The diagnosis of `trip` in the simulation's current state: what went wrong, where, and what
/// to change.
pub fn diagnose(trip: &Trip, sim: &Simulation) -> String {
    match *trip {
        Trip::Overlap { ratio, ids } => overlap(sim, ratio, ids),
        Trip::NonFinite => non_finite(sim),
        Trip::Escape => escape(sim),
        Trip::Energy { now, initial, lowest, lowest_step } => energy(sim, now, initial, lowest, lowest_step),
    }
}

fn species(sim: &Simulation, i: usize) -> &str {
    &sim.config.species[sim.particles.species[i] as usize]
}

fn index(sim: &Simulation, id: u32) -> usize {
    sim.particles.index_of_id(id).expect("the guard names particles that exist")
}

fn vec(v: DVec3) -> String {
    format!("[{:.4e}, {:.4e}, {:.4e}]", v.x, v.y, v.z)
}

/// What stiffer contact would stop a pair (effective mass `m_eff`, smaller radius `r`) that
/// meets at `speed` within the target overlap, and the time step the same dt_ratio then gives.
fn stiffer(sim: &Simulation, mat: &PairMaterial, m_eff: f64, r: f64, speed: f64, pair: &str) -> String {
    let max = sim.config.max_overlap_ratio;
    let target = TARGET_SHARE * max * r;
    let kn = m_eff * (speed / target).powi(2);
    let peak = speed * (m_eff / mat.kn).sqrt() / r;
    let design = max * r * (mat.kn / m_eff).sqrt();
    format!(
        "at kn = {:.4e} N/m the peak overlap at this speed is ≈ v sqrt(m_eff/kn) = {peak:.3} of the radius \
         (speeds up to {design:.4e} m/s stay within run.max_overlap). Raise kn of {pair} to at least {kn:.4e} N/m \
         (peak overlap {:.3} of the radius at this speed); with run.dt_ratio the time step then shrinks to about \
         {:.4e} s (a fixed run.dt must be at most that), or lower the speeds",
        mat.kn,
        TARGET_SHARE * max,
        sim.config.dt * (mat.kn / kn).sqrt().min(1.0)
    )
}

fn overlap(sim: &Simulation, ratio: f64, ids: (u32, u32)) -> String {
    let p = &sim.particles;
    let a = index(sim, ids.0);
    let (who, mat, m_eff, r, delta, rate, pair) = if ids.1 == u32::MAX {
        // the wall it overlaps most
        let (w, wall) = sim
            .walls
            .iter()
            .enumerate()
            .min_by(|x, y| x.1.distance(p.pos[a]).total_cmp(&y.1.distance(p.pos[a])))
            .expect("a wall contact has a wall");
        let who = format!("particle {} ({}) and wall `{}`", ids.0, species(sim, a), wall.name);
        let pair = format!("{}–{} (the wall's kn)", species(sim, a), wall.name);
        let delta = p.radius[a] - wall.distance(p.pos[a]);
        let rate = -p.vel[a].dot(wall.normal);
        (who, sim.materials.wall(w, p.species[a]), p.mass[a], p.radius[a], delta, rate, pair)
    } else {
        let b = index(sim, ids.1);
        let who = format!("particles {} and {} ({}–{})", ids.0, ids.1, species(sim, a), species(sim, b));
        let pair = format!("{}–{}", species(sim, a), species(sim, b));
        let dx = sim.domain.min_image(p.pos[b] - p.pos[a]);
        let delta = p.radius[a] + p.radius[b] - dx.length();
        let rate = (p.vel[a] - p.vel[b]).dot(dx.normalize_or_zero());
        let mat = sim.materials.pair(p.species[a], p.species[b]);
        (who, mat, effective_mass(p.inv_mass[a], p.inv_mass[b]), p.radius[a].min(p.radius[b]), delta, rate, pair)
    };
    // the speed the pair met at, from its approach rate and the energy now in the spring
    let speed = (rate * rate + mat.kn / m_eff * delta.max(0.0).powi(2)).sqrt();
    format!(
        "overlap of {who} is {ratio:.3} of the smaller radius ({r:.4e} m), above run.max_overlap = {}: the contact \
         is too soft for the impact speed, measured ≈ {speed:.4e} m/s (approach rate {rate:.4e} m/s at overlap \
         {delta:.4e} m); {}",
        sim.config.max_overlap_ratio,
        stiffer(sim, mat, m_eff, r, speed, &pair)
    )
}

fn non_finite(sim: &Simulation) -> String {
    let p = &sim.particles;
    // the state or its squared speeds (the pass checks Σ|v|²)
    let finite = |i: usize| p.pos[i].is_finite() && p.vel[i].length_squared().is_finite() && p.omega[i].is_finite();
    let bad = (0..p.len()).find(|&i| !finite(i));
    let who = bad.map_or("a particle".to_string(), |i| {
        format!("particle {} ({}, position {}, velocity {})", p.id[i], species(sim, i), vec(p.pos[i]), vec(p.vel[i]))
    });
    format!(
        "{who} has a non-finite position or speed: forces or speeds overflowed; check the initial velocities \
         and lower the time step {:.4e} s (raise run.dt_ratio)",
        sim.config.dt
    )
}

fn escape(sim: &Simulation) -> String {
    let p = &sim.particles;
    let enclosure = Enclosure::new(&sim.domain, &sim.walls);
    let i = (0..p.len())
        .filter(|&i| p.inv_mass[i] > 0.0)
        .max_by(|&x, &y| enclosure.excess(p.pos[x], p.radius[x]).total_cmp(&enclosure.excess(p.pos[y], p.radius[y])))
        .expect("an escape has a mobile particle");
    let (x, v, r) = (p.pos[i], p.vel[i], p.radius[i]);
    let who =
        format!("particle {} ({}) at {} moving at {:.4e} m/s {}", p.id[i], species(sim, i), vec(x), v.length(), vec(v));
    // the domain face it is farthest past (walled axes only) and the wall it is farthest behind
    let face = (0..3)
        .filter(|&a| !sim.domain.periodic[a])
        .flat_map(|a| [(a, "lo", sim.domain.lo[a] - x[a]), (a, "hi", x[a] - sim.domain.hi[a])])
        .max_by(|u, v| u.2.total_cmp(&v.2));
    let wall =
        sim.walls.iter().enumerate().map(|(w, wall)| (w, wall, -wall.distance(x))).max_by(|u, v| u.2.total_cmp(&v.2));
    // a wall on a domain face is the more useful name
    if let Some((w, wall, past)) = wall.filter(|u| face.is_none_or(|f| u.2 >= f.2)) {
        let mat = sim.materials.wall(w, p.species[i]);
        let speed = v.dot(wall.normal).abs();
        let pair = format!("{}–{} (the wall's kn)", species(sim, i), wall.name);
        return format!(
            "{who} went through wall `{}`: its centre is {past:.4e} m behind it, more than its radius {r:.4e} m. It \
             crosses the wall at {speed:.4e} m/s, {:.3} radii per step of {:.4e} s; {}",
            wall.name,
            speed * sim.config.dt / r,
            sim.config.dt,
            stiffer(sim, mat, p.mass[i], r, speed, &pair)
        );
    }
    let (a, side, past) = face.expect("a particle escapes through a wall or a walled axis");
    let bound = if side == "lo" { sim.domain.lo[a] } else { sim.domain.hi[a] };
    format!(
        "{who} left the domain: its centre is {past:.4e} m beyond domain.{side}[{a}] = {bound}, more than its radius \
         {r:.4e} m, and axis {a} is not periodic (the domain is closed there). Enlarge the domain, close it with a \
         [[walls]] plane (normal pointing inside) or make axis {a} periodic"
    )
}

/// The time-step limits of one contact's springs and dashpots: (what, largest safe dt).
fn contact_limits(mat: &PairMaterial, m_eff: f64, tangential_spring: bool) -> [(&'static str, f64); 3] {
    // tangential motion of spheres moves 3.5 times as easily as normal motion (1/m + r²/I)
    let eta_n = mat.eta_n(m_eff);
    let tangential =
        if tangential_spring { std::f64::consts::PI * (m_eff / (3.5 * mat.kt)).sqrt() / 10.0 } else { f64::INFINITY };
    [
        ("normal spring (tcoll/10)", mat.collision_time(m_eff) / 10.0),
        ("tangential spring (its tcoll/10)", tangential),
        // an explicit dashpot is stable for eta dt / m_eff < 2: keep half of that
        ("normal dashpot (eta_n dt / m_eff ≤ 1)", m_eff / eta_n.max(f64::MIN_POSITIVE)),
    ]
}

fn energy(sim: &Simulation, now: f64, initial: f64, lowest: f64, lowest_step: u64) -> String {
    let p = &sim.particles;
    let dt = sim.config.dt;
    let fastest =
        (0..p.len()).max_by(|&x, &y| p.vel[x].length_squared().total_cmp(&p.vel[y].length_squared())).unwrap_or(0);
    let stats = sim.contact_stats();
    // the tightest time-step limit over the current contacts
    let spring = sim.config.law.needs_history();
    let order = p.id_order();
    let mut tightest = ("halving the step", 0.5 * dt, String::new());
    for (a, b) in sim.contact_pairs() {
        let (i, j) = (order[a as usize], order[b as usize]);
        let m_eff = effective_mass(p.inv_mass[i], p.inv_mass[j]);
        for (what, limit) in contact_limits(sim.materials.pair(p.species[i], p.species[j]), m_eff, spring) {
            if limit < tightest.1 {
                tightest = (what, limit, format!("particles {a} and {b} ({}–{})", species(sim, i), species(sim, j)));
            }
        }
    }
    for (w, wall) in sim.walls.iter().enumerate() {
        for i in (0..p.len()).filter(|&i| p.inv_mass[i] > 0.0 && wall.distance(p.pos[i]) < p.radius[i]) {
            for (what, limit) in contact_limits(sim.materials.wall(w, p.species[i]), p.mass[i], spring) {
                if limit < tightest.1 {
                    let who =
                        format!("particle {} and wall `{}` ({}–{})", p.id[i], wall.name, species(sim, i), wall.name);
                    tightest = (what, limit, who);
                }
            }
        }
    }
    let cause = if tightest.2.is_empty() {
        String::new()
    } else {
        format!(" The contact of {} is limited by its {}: dt ≤ {:.4e} s.", tightest.2, tightest.0, tightest.1)
    };
    let overlap = if stats.max_overlap_ids.1 == u32::MAX {
        format!("particle {} and a wall", stats.max_overlap_ids.0)
    } else {
        format!("particles {} and {}", stats.max_overlap_ids.0, stats.max_overlap_ids.1)
    };
    let overlap = if stats.max_overlap_ids.0 == u32::MAX {
        "no overlaps".to_string()
    } else {
        format!("largest overlap {:.3} of the smaller radius, {overlap}", stats.max_overlap_ratio)
    };
    format!(
        "total energy (kinetic + rotational + elastic{}) is {now:.6e} J, {:.2}% of the initial {initial:.6e} J \
         above its lowest value {lowest:.6e} J at step {lowest_step} (tolerance {}%), and nothing in this scene \
         supplies energy: the integration is unstable. Fastest particle {} ({}) at {:.4e} m/s; {overlap}.{cause} \
         Lower the time step {dt:.4e} s to at most {:.4e} s (raise run.dt_ratio by a factor {:.3})",
        if sim.config.gravity != DVec3::ZERO { " + potential above the domain's lowest point" } else { "" },
        100.0 * (now - lowest) / initial,
        100.0 * ENERGY_TOLERANCE,
        p.id[fastest],
        species(sim, fastest),
        p.vel[fastest].length(),
        tightest.1,
        dt / tightest.1
    )
}
