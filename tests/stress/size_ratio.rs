//! Size ratios 20 and 50: two large spheres in a dilute cloud of small ones. Correct means
//! no missed contact (the list checked against brute force at every step), an energy that
//! only falls, and the same state, bit for bit, from the single-grid and multi-grid searches.

use crate::common::*;
use crate::{build, scene_table};
use polydem::sim::Simulation;

/// The scene at size ratio `ratio`: the small radius 1 mm / ratio, kn scaled with it (the
/// peak overlap then stays the same share of the small radius).
fn scene(ratio: f64, method: &str, verify: bool) -> toml::Table {
    let mut t = scene_table("size-ratio");
    set(&mut t, "species.1.radius", 0.001 / ratio);
    set(&mut t, "contact.kn", 4.0 * 20.0 / ratio);
    set(&mut t, "neighbor.method", method);
    set(&mut t, "neighbor.verify", verify);
    t
}

/// Runs `steps`; returns the small–large contacts seen (summed over steps) and the energy at
/// the start and the end.
fn run(sim: &mut Simulation, steps: u64) -> (usize, f64, f64) {
    let mut e0 = None;
    let mut small_large = 0;
    for _ in 0..steps {
        step(sim);
        e0.get_or_insert(sim.energy().expect("the guard watches this scene's energy"));
        small_large += sim.contact_pairs().iter().filter(|&&(a, _)| a < 2).count();
    }
    (small_large, e0.unwrap(), sim.energy().unwrap())
}

fn size_ratio(ratio: f64, steps: u64) {
    let mut checked = build(&scene(ratio, "multi-grid", true), "checked");
    assert!(checked.sim.config().verify_neighbors);
    let (hits, e0, e1) = run(&mut checked.sim, steps);
    let mut single = build(&scene(ratio, "single-grid", false), "single");
    run(&mut single.sim, steps);
    eprintln!(
        "size ratio {ratio}: {} particles, {steps} steps checked against brute force, {hits} small–large contact-steps, \
         energy {e0:.6e} -> {e1:.6e} J, state {} (multi-grid) / {} (single-grid)",
        checked.sim.particles().len(),
        checked.sim.state_hash(),
        single.sim.state_hash()
    );
    assert!(hits > 100, "only {hits} small–large contact-steps: the case would prove little");
    assert!(e1 <= e0, "the energy grew from {e0:e} to {e1:e} J");
    assert_eq!(checked.sim.state_hash(), single.sim.state_hash(), "single-grid and multi-grid differ");
}

#[test]
fn size_ratio_20_misses_no_contact_and_matches_across_searches() {
    let _t = Timer::start("size ratio 20");
    size_ratio(20.0, 3000);
}

#[test]
fn size_ratio_50_misses_no_contact_and_matches_across_searches() {
    let _t = Timer::start("size ratio 50");
    size_ratio(50.0, 3000);
}
