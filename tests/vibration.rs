//! Sinusoidal prescribed motion (`motion = { kind = "oscillate", ... }`) of a planar wall and
//! of wall particles: a grain resting on a floor shaken at Γ = A ω² / g < 1 rides it without
//! ever leaving it, and at Γ > 1 takes off where the floor's downward acceleration first
//! exceeds g, at the phase sin ψ = 1/Γ of the floor's sine (the textbook bouncing-ball onset);
//! a run checkpointed mid-oscillation continues to the bits of one that never stopped.

use polydem::checkpoint::Checkpoint;
use polydem::scene::{Overrides, Scene};
use polydem::sim::Simulation;
use std::f64::consts::{FRAC_PI_2, TAU};

const G: f64 = 9.81;
const FREQUENCY: f64 = 20.0;
/// The grain's radius, and the wall particle's under it (the floor made of one sphere).
const R: f64 = 1e-3;
const R_FLOOR: f64 = 20e-3;
/// Where the floor's oscillation starts in its sine: at its lowest point, at rest, so that the
/// grain resting on it is not kicked at the start.
const PHASE: f64 = -FRAC_PI_2;

/// The floor under the grain: a wall, or one wall particle with the grain on its top.
#[derive(Clone, Copy, Debug)]
enum Floor {
    Wall,
    Sphere,
}

/// A grain at rest on a floor oscillating vertically at Γ (20 Hz, from its lowest point).
fn shaken(floor: Floor, gamma: f64) -> Simulation {
    let amplitude = gamma * G / (TAU * FREQUENCY).powi(2);
    let motion = format!(
        "motion = {{ kind = \"oscillate\", direction = [0.0, 0.0, 1.0], amplitude = {amplitude:e}, frequency = \
         {FREQUENCY:e}, phase = {PHASE:e} }}"
    );
    let (floor_species, floor_wall, top) = match floor {
        Floor::Wall => (
            String::new(),
            format!("[[walls]]\nname = \"floor\"\npoint = [0.0, 0.0, 0.0]\nnormal = [0.0, 0.0, 1.0]\n{motion}\n"),
            0.0,
        ),
        Floor::Sphere => (
            format!(
                "[[species]]\nname = \"floor\"\nradius = {R_FLOOR:e}\ndensity = 2500.0\nfixed = true\n{motion}\n\
                 [[init]]\nkind = \"particles\"\nparticles = [{{ species = \"floor\", position = [0.0, 0.0, 0.0] }}]\n"
            ),
            String::new(),
            R_FLOOR,
        ),
    };
    let text = format!(
        r#"
gravity = [0.0, 0.0, -{G:e}]
[domain]
lo = [-0.03, -0.03, -0.03]
hi = [0.03, 0.03, 0.05]
[contact]
model = "spring-history"
kn = 1.0e4
restitution = 0.5
friction = 0.3
[[species]]
name = "grain"
radius = {R:e}
density = 2500.0
{floor_species}{floor_wall}
[[init]]
kind = "particles"
particles = [{{ species = "grain", position = [0.0, 0.0, {z:e}] }}]
[run]
end_time = 1.0
"#,
        z = top + R
    );
    Scene::parse(&text, ".".into(), "shaken").unwrap().build(&Overrides::default()).unwrap().sim
}

/// The grain's height, the floor's top, and the floor's velocity.
fn heights(sim: &Simulation) -> (f64, f64, f64) {
    let p = sim.particles();
    let grain = (0..p.len()).find(|&i| p.inv_mass[i] > 0.0).unwrap();
    match sim.walls().first() {
        Some(w) => (p.pos[grain].z, w.point.z, w.velocity.z),
        None => {
            let f = 1 - grain;
            (p.pos[grain].z, p.pos[f].z + p.radius[f], p.vel[f].z)
        }
    }
}

/// The floor's phase ψ (the argument of its sine) at time `t`.
fn phase(t: f64) -> f64 {
    TAU * FREQUENCY * t + PHASE
}

#[test]
fn below_one_g_the_grain_rides_the_floor() {
    for floor in [Floor::Wall, Floor::Sphere] {
        let gamma = 0.6;
        let amplitude = gamma * G / (TAU * FREQUENCY).powi(2);
        let mut sim = shaken(floor, gamma);
        let (z0, top0, _) = heights(&sim);
        let (mut lowest, mut highest) = (f64::INFINITY, f64::NEG_INFINITY);
        // two periods
        let steps = (2.0 / FREQUENCY / sim.config().dt) as u64;
        for _ in 0..steps {
            sim.step().unwrap();
            let (z, top, _) = heights(&sim);
            // in contact: the grain presses on the floor, by m (g + a) / kn ≲ 2e-8 m
            let gap = z - R - top;
            assert!((-3e-8..=0.0).contains(&gap), "{floor:?} at t = {}: gap {gap:e} m", sim.time());
            // and so follows the floor's own displacement A (sin ψ − sin φ)
            let floor = amplitude * (phase(sim.time()).sin() - PHASE.sin());
            assert!((top - top0 - floor).abs() < 1e-15 + 1e-12 * amplitude, "{floor:?}: the floor is off its sine");
            assert!((z - z0 - floor).abs() < 0.01 * amplitude, "{floor:?} at t = {}", sim.time());
            (lowest, highest) = (lowest.min(z), highest.max(z));
        }
        // the grain's height swings through the floor's stroke 2A
        assert!(((highest - lowest) / (2.0 * amplitude) - 1.0).abs() < 0.01, "{floor:?}: {}", highest - lowest);
    }
}

#[test]
fn above_one_g_the_grain_takes_off_where_the_floor_decelerates_faster_than_gravity() {
    for floor in [Floor::Wall, Floor::Sphere] {
        for gamma in [1.5, 3.0] {
            let mut sim = shaken(floor, gamma);
            let steps = (1.0 / FREQUENCY / sim.config().dt) as u64;
            let takeoff = (0..steps).find_map(|_| {
                sim.step().unwrap();
                let (z, top, v_floor) = heights(&sim);
                (z - R - top > 0.0).then_some((sim.time(), v_floor))
            });
            let (t, v_floor) = takeoff.unwrap_or_else(|| panic!("{floor:?}, Γ = {gamma}: the grain never took off"));
            // the floor moves up (its phase ψ past its lowest point −π/2 but before its top π/2)
            // and the grain leaves it at sin ψ = 1/Γ
            let psi = phase(t);
            let expected = (1.0 / gamma).asin();
            eprintln!("{floor:?}, Γ = {gamma}: takeoff at ψ = {psi:.5} rad, arcsin(1/Γ) = {expected:.5}");
            assert!(v_floor > 0.0, "{floor:?}, Γ = {gamma}: took off with the floor moving down");
            assert!(
                (psi - expected).abs() < 0.01,
                "{floor:?}, Γ = {gamma}: took off at ψ = {psi:.4}, expected {expected:.4}"
            );
        }
    }
}

/// The vibrated bed's tiny variant (its floor oscillates from the first step), stopped
/// mid-period: the checkpoint's bytes continue to the bits of the run that never stopped
/// (the floor's position is a function of time, not state).
#[test]
fn a_run_checkpointed_mid_oscillation_continues_to_the_same_bits() {
    let scene =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/vibrated-bed/vibrated-bed-small.toml");
    let build = || Scene::from_file(&scene).unwrap().build(&Overrides::default()).unwrap().sim;
    let (first, second) = (517, 700);
    let mut whole = build();
    whole.advance(first + second).unwrap();
    let mut sim = build();
    let fingerprint = sim.fingerprint();
    sim.advance(first).unwrap();
    let floor = sim.walls()[0].point.z;
    assert!(floor.abs() > 1e-5, "the floor has not moved by step {first}: {floor:e}");
    let c = Checkpoint { fingerprint, scene: "vibrated-bed-small".into(), wall_seconds: 0.0, state: sim.snapshot() };
    let mut restored = build();
    assert_eq!(restored.fingerprint(), fingerprint);
    restored.restore(Checkpoint::decode(&c.encode()).unwrap().state).unwrap();
    assert_eq!(restored.walls()[0].point, sim.walls()[0].point);
    restored.advance(second).unwrap();
    assert_eq!(restored.state_hash(), whole.state_hash());
    assert_eq!(restored.walls()[0].point, whole.walls()[0].point);
    assert!(whole.contacts() > 0 && whole.particles().len() > 100);
}
