//! Wall particles with a prescribed rotation (`[[species]] motion = { kind = "rotate", ... }`):
//! they follow the exact rigid rotation, drag the particles they touch along the moving
//! surface, never outrun the neighbor list, and leave the results bitwise independent of the
//! thread count and the neighbor strategy.

use polydem::scene::{Overrides, Scene};
use polydem::sim::Simulation;
use polydem::DVec3;
use std::f64::consts::PI;

/// Drum radius (to the wall particles' centres), wall particle radius, axis position (x, z).
const R_DRUM: f64 = 5e-3;
const R_WALL: f64 = 0.5e-3;
const CENTER: f64 = 6e-3;
/// Rings of wall particles along the periodic y axis (even, for the staggered rows to wrap).
const ROWS: usize = 4;
/// Ring spacing along y: hexagonal rows of touching spheres, a hair apart.
const DY: f64 = 0.866_025_4 * 2.0 * R_WALL * 1.001;

/// Wall particles on the cylinder x, z about (CENTER, CENTER), each ring as dense as the
/// particles allow, odd rings turned by half a spacing.
fn shell() -> Vec<DVec3> {
    let n = (PI / (R_WALL / R_DRUM).asin()).floor() as usize;
    let mut out = Vec::new();
    for row in 0..ROWS {
        for k in 0..n {
            let a = 2.0 * PI * (k as f64 + 0.5 * (row % 2) as f64) / n as f64;
            out.push(DVec3::new(CENTER + R_DRUM * a.cos(), (row as f64 + 0.5) * DY, CENTER + R_DRUM * a.sin()));
        }
    }
    out
}

/// `(species, position, velocity)` as an `[[init]] kind = "particles"` entry.
fn particle(species: &str, x: DVec3, v: DVec3) -> String {
    format!(
        "  {{ species = \"{species}\", position = [{:e}, {:e}, {:e}], velocity = [{:e}, {:e}, {:e}] }},\n",
        x.x, x.y, x.z, v.x, v.y, v.z
    )
}

/// A drum of wall particles rotating at `omega` from `start`, gravity −z, holding the listed
/// free particles (species `small`, radius 0.25 mm, and `large`, 0.5 mm, defined when used).
fn drum(omega: f64, start: f64, integrator: &str, verify: bool, free: &str) -> String {
    let walls: String = shell().into_iter().map(|x| particle("shell", x, DVec3::ZERO)).collect();
    let species: String = [("small", 0.25e-3), ("large", 0.5e-3)]
        .into_iter()
        .filter(|(name, _)| free.contains(&format!("\"{name}\"")))
        .map(|(name, r)| format!("[[species]]\nname = \"{name}\"\nradius = {r:e}\ndensity = 2500.0\n"))
        .collect();
    format!(
        r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [{side:e}, {ly:e}, {side:e}]
periodic = [false, true, false]
[contact]
model = "spring-history"
kn = 1000.0
restitution = 0.9
friction = 0.3
[[species]]
name = "shell"
radius = {R_WALL:e}
density = 2500.0
fixed = true
motion = {{ kind = "rotate", axis = [0.0, 1.0, 0.0], center = [{CENTER:e}, 0.0, {CENTER:e}], omega = {omega:e}, start = {start:e} }}
{species}[[init]]
kind = "particles"
particles = [
{walls}{free}]
[run]
steps = 1
integrator = "{integrator}"
[neighbor]
verify = {verify}
"#,
        side = 2.0 * CENTER,
        ly = ROWS as f64 * DY,
    )
}

fn build(text: &str, neighbor: &str) -> Simulation {
    Scene::parse(text, ".".into(), "drum")
        .and_then(|s| s.build(&Overrides { neighbor: Some(neighbor.into()), ..Default::default() }))
        .unwrap_or_else(|e| panic!("the drum does not build: {e}"))
        .sim
}

fn run(sim: &mut Simulation, steps: u64) {
    sim.advance(steps).unwrap_or_else(|e| panic!("step {} failed: {e}", sim.steps()));
}

/// Small particles in rings just inside the shell (2 µm from the wall particles' surface where
/// a wall particle lies straight outside, more between them), thrown outwards so that they hit
/// the bumpy moving wall, and a few large ones in the core.
fn crowd() -> String {
    let (r, gap) = (0.25e-3, 2e-6);
    let ring = R_DRUM - R_WALL - r - gap;
    let n = (PI / (r / ring).asin()).floor() as usize;
    let mut out = String::new();
    for row in 0..ROWS {
        for k in 0..n {
            let a = 2.0 * PI * (k as f64 + 0.3 * row as f64) / n as f64;
            let dir = DVec3::new(a.cos(), 0.0, a.sin());
            let x = DVec3::new(CENTER, (row as f64 + 0.5) * DY, CENTER) + ring * dir;
            out += &particle("small", x, 0.02 * dir);
        }
    }
    for (k, dx) in [-1.5e-3, 0.0, 1.5e-3].into_iter().enumerate() {
        out += &particle("large", DVec3::new(CENTER + dx, (k as f64 + 0.5) * DY, CENTER), DVec3::ZERO);
    }
    out
}

#[test]
fn a_particle_on_the_bottom_is_carried_along_the_moving_wall() {
    // dropped just off the top of the lowest wall particle, the free particle rolls into a
    // pocket of the shell while the drum rests, then rides with it
    let (omega, start) = (2.0, 0.2);
    let bottom = shell().into_iter().min_by(|a, b| a.z.total_cmp(&b.z)).unwrap();
    let x = bottom + DVec3::new(0.1e-3, 0.0, 2.0 * R_WALL + 5e-6);
    let free = particle("large", x, DVec3::ZERO);
    let mut sim = build(&drum(omega, start, "symplectic-euler", false, &free), "single-grid");
    let id = sim.particles().len() as u32 - 1;
    let steps = (start / sim.config().dt) as u64;
    run(&mut sim, steps);
    let i = sim.particles().index_of_id(id).unwrap();
    let (rest, v_rest) = (sim.particles().pos[i], sim.particles().vel[i]);
    let steps = (0.02 / sim.config().dt) as u64;
    run(&mut sim, steps);
    let i = sim.particles().index_of_id(id).unwrap();
    // about +y the bottom of the drum moves towards −x, at omega R_drum
    let (v, wall_speed) = (sim.particles().vel[i], omega * R_DRUM);
    eprintln!("free particle at rest: v = {v_rest:?}; {:.3} s later: v = {v:?} (wall speed {wall_speed:e} m/s)", 0.02);
    assert!(v_rest.length() < 1e-3 * wall_speed, "not at rest before the drum turns: v = {v_rest:?}");
    assert!(sim.contacts() > 0, "the particle should rest on the wall");
    assert!(v.x < -0.5 * wall_speed, "not carried along towards −x: v = {v:?}");
    assert!(sim.particles().pos[i].x < rest.x, "not carried towards −x: x = {:?}", sim.particles().pos[i]);
}

#[test]
fn wall_particles_follow_the_exact_rotation() {
    let (omega, start) = (3.0, 1e-3);
    for integrator in ["symplectic-euler", "velocity-verlet"] {
        let mut sim = build(&drum(omega, start, integrator, false, &crowd()), "multi-grid");
        let x0 = shell();
        let steps = (5e-3 / sim.config().dt) as u64;
        // resting before the start, rotating after; checked at a few times, once per storage
        // order (particles are re-sorted between them)
        for n in [(0.5 * start / sim.config().dt) as u64, steps / 2, steps] {
            let todo = n - sim.steps();
            run(&mut sim, todo);
            let theta = omega * (sim.time() - start).max(0.0);
            let (c, s) = (theta.cos(), theta.sin());
            for (id, &x0) in x0.iter().enumerate() {
                let i = sim.particles().index_of_id(id as u32).unwrap();
                let (dx, dz) = (x0.x - CENTER, x0.z - CENTER);
                let want = DVec3::new(CENTER + dx * c + dz * s, x0.y, CENTER - dx * s + dz * c);
                let got = sim.particles().pos[i];
                assert!(
                    (got - want).length() <= 1e-12 * want.length(),
                    "{integrator}: wall particle {id} at t = {}: {got:?}, expected {want:?}",
                    sim.time()
                );
                let w = if sim.time() >= start { DVec3::new(0.0, omega, 0.0) } else { DVec3::ZERO };
                assert_eq!(sim.particles().omega[i], w);
                let v = w.cross(want - DVec3::new(CENTER, want.y, CENTER));
                assert!((sim.particles().vel[i] - v).length() <= 1e-12 * omega * R_DRUM, "{integrator}: velocity");
            }
        }
    }
}

#[test]
fn a_fast_drum_never_outruns_the_neighbor_list() {
    // 1 m/s at the wall: the shell moves several skins over the run while the free particles
    // barely move, so the rebuilds are the walls' doing; the check stops at any missed pair
    let mut sim = build(&drum(200.0, 0.0, "symplectic-euler", true, &crowd()), "multi-grid");
    run(&mut sim, 3000);
    let travelled = 200.0 * R_DRUM * sim.time();
    eprintln!(
        "shell travelled {travelled:e} m (skin {:e} m) in {} steps with {} rebuilds, {} contacts at the end",
        sim.config().skin,
        sim.steps(),
        sim.rebuilds(),
        sim.contacts()
    );
    assert!(travelled > 5.0 * sim.config().skin);
    assert!(sim.rebuilds() as f64 > travelled / sim.config().skin, "too few rebuilds for the walls' motion");
    assert!(sim.contacts() > 0);
}

#[test]
fn a_drum_gives_the_same_bits_for_any_thread_count_and_strategy() {
    let text = drum(200.0, 0.0, "symplectic-euler", false, &crowd());
    let hash = |neighbor: &str, threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut sim = build(&text, neighbor);
            run(&mut sim, 3000);
            sim.state_hash()
        })
    };
    let reference = hash("single-grid", 1);
    for (neighbor, threads) in [("single-grid", 2), ("multi-grid", 1), ("multi-grid", 2), ("brute-force", 2)] {
        assert_eq!(hash(neighbor, threads), reference, "{neighbor} on {threads} threads");
    }
}
