//! A million steps of an elastic (e = 1), frictionless gas: the energy the guard measures
//! may not drift, and the guard must stay quiet.

use crate::common::*;
use crate::{build, scene_table};

/// The bound on the relative energy change over the million steps (measured: see the
/// printout), with margin.
const DRIFT_BOUND: f64 = 1e-3;

#[test]
fn an_elastic_gas_keeps_its_energy_over_a_million_steps() {
    let _t = Timer::start("elastic gas, 1e6 steps");
    let mut built = build(&scene_table("elastic-gas-64"), "elastic-gas-64");
    let kn = 500.0;
    let steps = built.plan.steps;
    assert_eq!(steps, 1_000_000);
    let sim = &mut built.sim;
    let chunk = 10_000;
    let mut samples = Vec::new();
    let mut contacts = 0;
    while sim.steps() < steps {
        sim.advance(chunk).unwrap_or_else(|e| panic!("{e}"));
        samples.push(sim.energy().expect("the guard watches this scene's energy"));
        contacts += sim.contacts();
    }
    let e0 = samples[0];
    let drift = (samples[samples.len() - 1] - e0) / e0;
    let wander = samples.iter().map(|e| (e - e0).abs()).fold(0.0, f64::max) / e0;
    // the guard's energy is a running sum of the forces' work: check it against the energy
    // computed from the state (kinetic at the half-step velocities + springs: they differ by
    // the contacts' share of a step's work, ~1e-4 here)
    let direct = sim.particles().kinetic_energy() + sim.particles().rotational_energy() + spring_energy(sim, kn);
    let apart = (direct - samples[samples.len() - 1]).abs() / e0;
    eprintln!(
        "{} particles, {} steps at dt = {:.4e} s ({contacts} contacts in {} samples): energy drift {drift:.3e}, \
         largest deviation {wander:.3e} of E0 = {e0:.6e} J; the guard's sum and the state's energy {apart:.3e} apart",
        sim.particles().len(),
        sim.steps(),
        sim.config().dt,
        samples.len()
    );
    assert!(contacts > 0, "no collisions: the test would prove nothing");
    assert!(drift.abs() < DRIFT_BOUND && wander < DRIFT_BOUND, "energy drift {drift:.3e}, deviation {wander:.3e}");
    assert!(apart < 1e-3, "the guard's energy {apart:.3e} of E0 away from the state's");
}
