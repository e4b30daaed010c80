//! Dense packings: a random close packing at phi = 0.62 and a jiggled lattice at 0.6 (dense
//! granular fluids cooling in a periodic box) and a bed settling under gravity onto a floor,
//! each at dt = tcoll/50 and at the coarsest step allowed, tcoll/10. Correct means stable: the guard stays quiet, overlaps
//! stay small and the energy never rises.

use crate::common::*;
use crate::{build, scene_table};
use polydem::sim::Simulation;

/// What a run of a dense scene saw.
struct Dense {
    /// The largest overlap over all steps, in smaller radii.
    max_overlap: f64,
    /// The largest rise of the energy above its lowest value before, relative to the initial.
    max_rise: f64,
    e0: f64,
    e1: f64,
    /// Mean contacts per particle at the end.
    coordination: f64,
    /// Kinetic energy at the end.
    kinetic: f64,
}

fn run(sim: &mut Simulation, steps: u64) -> Dense {
    let (mut max_overlap, mut max_rise, mut lowest, mut e0) = (0.0f64, 0.0f64, f64::INFINITY, None);
    for _ in 0..steps {
        step(sim);
        let e = sim.energy().expect("the guard watches this scene's energy");
        let e0 = *e0.get_or_insert(e);
        lowest = lowest.min(e);
        max_rise = max_rise.max((e - lowest) / e0);
        max_overlap = max_overlap.max(sim.contact_stats().max_overlap_ratio);
    }
    let c = sim.contact_stats();
    let coordination = (2 * c.contacts + c.wall_contacts) as f64 / sim.particles().len() as f64;
    let kinetic = sim.particles().kinetic_energy();
    Dense { max_overlap, max_rise, e0: e0.unwrap(), e1: sim.energy().unwrap(), coordination, kinetic }
}

fn dense(name: &str, ratio: f64, time: f64) -> Dense {
    let mut t = scene_table(name);
    set(&mut t, "run.dt_ratio", ratio);
    let mut built = build(&t, name);
    let steps = (time / built.sim.config().dt).ceil() as u64;
    let d = run(&mut built.sim, steps);
    eprintln!(
        "{name} at tcoll/{ratio}: {} particles, {steps} steps, largest overlap {:.4} of the radius, energy \
         {:.4e} -> {:.4e} J (kinetic at the end {:.3e} J), largest rise {:.3e} of E0, {:.2} contacts per particle \
         at the end",
        built.sim.particles().len(),
        d.max_overlap,
        d.e0,
        d.e1,
        d.kinetic,
        d.max_rise,
        d.coordination
    );
    d
}

/// A dense granular fluid in a periodic box, at tcoll/50 and tcoll/10: stable and cooling.
fn cools_stably(name: &str) {
    for ratio in [50.0, 10.0] {
        let d = dense(name, ratio, 4.6e-3);
        assert!(d.max_overlap < 0.05, "overlap {} of the radius", d.max_overlap);
        assert!(d.max_rise < 1e-3, "the energy rose by {:.3e} of E0", d.max_rise);
        assert!(d.e1 < 0.5 * d.e0, "{name} did not cool: {:e} -> {:e} J", d.e0, d.e1);
    }
}

#[test]
fn a_random_close_packing_at_phi_0_62_cools_stably() {
    let _t = Timer::start("random close packing");
    let built = build(&scene_table("rcp"), "rcp");
    let (p, d) = (built.sim.particles(), built.sim.domain());
    let solid: f64 = p.radius.iter().map(|r| 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)).sum();
    let phi = solid / (d.hi - d.lo).element_product();
    assert!((phi - 0.62).abs() < 1e-4, "phi {phi}");
    cools_stably("rcp");
}

#[test]
fn a_jiggled_lattice_at_phi_0_6_cools_stably() {
    let _t = Timer::start("dense gas");
    cools_stably("dense-gas");
}

#[test]
fn a_bed_settles_under_gravity_into_a_stable_dense_packing() {
    let _t = Timer::start("dense bed");
    for ratio in [50.0, 10.0] {
        let d = dense("dense-bed", ratio, 0.025);
        assert!(d.max_overlap < 0.05, "overlap {} of the radius", d.max_overlap);
        assert!(d.max_rise < 1e-3, "the energy rose by {:.3e} of E0", d.max_rise);
        assert!(d.coordination > 4.0, "not a packing: {} contacts per particle", d.coordination);
        // settled: less than 1% left of the energy the fall released
        assert!(
            d.kinetic < 1e-2 * (d.e0 - d.e1),
            "still moving: kinetic {:e} J of {:e} released",
            d.kinetic,
            d.e0 - d.e1
        );
    }
}
