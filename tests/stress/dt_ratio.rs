//! Time steps at and below the limit the scene validator allows, dt = tcoll/10: below it a
//! scene is refused (tcoll/5, tcoll/8), at it collisions keep their restitution and an elastic
//! gas its energy.

use crate::common::*;
use crate::{build, run_cli, scene_file, scene_table, stderr, try_build};
use polydem::DVec3;

/// The relative restitution error that dt = tcoll/10 keeps within over the impact phases, per
/// restitution (measured worst: 0.8%, 1.6% and 7.2%; see the printout).
const RESTITUTION_TOLERANCE: [(f64, f64); 3] = [(1.0, 0.01), (0.7, 0.02), (0.3, 0.08)];

#[test]
fn time_steps_below_a_tenth_of_tcoll_are_refused_with_the_key_and_the_limit() {
    let _t = Timer::start("dt below tcoll/10");
    let probe = build_table(&fixture_table("restitution_sphere_sphere"), "probe");
    let tcoll = probe.report.pairs.iter().filter(|p| p.sets_dt).map(|p| p.tcoll).fold(f64::INFINITY, f64::min);
    for ratio in [5.0, 8.0] {
        let mut t = fixture_table("restitution_sphere_sphere");
        set(&mut t, "run.dt_ratio", ratio);
        let e = try_build(&t, "ratio").err().expect("a dt ratio below 10 is refused");
        assert_eq!(e.key, "run.dt_ratio", "{e}");
        assert!(e.message.contains("at least 10") && e.message.contains(&format!("got {ratio}")), "{e}");
        // the same step given as a time
        let mut t = fixture_table("restitution_sphere_sphere");
        set(&mut t, "run.dt", tcoll / ratio);
        let e = try_build(&t, "dt").err().expect("a dt above tcoll/10 is refused");
        assert_eq!(e.key, "run.dt", "{e}");
        assert!(e.message.contains("tcoll(light–heavy) / 10"), "{e}");
        // the command line exits 2 and writes nothing
        let dir = tempfile::tempdir().unwrap();
        let (tmp, res, summary) = run_cli(&scene_file(&t, dir.path(), "coarse"));
        assert_eq!(res.status.code(), Some(2), "{}", stderr(&res));
        assert!(stderr(&res).contains("run.dt"), "{}", stderr(&res));
        assert!(summary.is_none() && !tmp.path().join("out").exists());
    }
}

/// Restitution of a head-on impact at dt = tcoll/10, contact starting `phase` of a step after
/// step 5: sphere onto sphere (unequal sizes and densities), or onto a wall.
fn restitution(e: f64, phase: f64, wall: bool) -> f64 {
    let fixture = if wall { "restitution_sphere_wall" } else { "restitution_sphere_sphere" };
    let mut t = fixture_table(fixture);
    set(&mut t, "contact.restitution", e);
    set(&mut t, "run.dt_ratio", 10.0);
    let dt = build_table(&t, "probe").sim.config().dt;
    let (v1, v2): (f64, f64) = if wall { (-1.0, 0.0) } else { (1.0, -0.5) };
    let gap = gap_for_phase(dt, (v1 - v2).abs(), 5, phase);
    if wall {
        set(&mut t, "init.0.particles.0.position", v3(DVec3::new(0.01 + gap, 0.0, 0.0)));
    } else {
        set(&mut t, "init.0.particles.0.position", v3(DVec3::new(-(0.01 + gap), 0.0, 0.0)));
        set(&mut t, "init.0.particles.1.position", v3(DVec3::new(0.015, 0.0, 0.0)));
        set(&mut t, "init.0.particles.1.velocity", v3(DVec3::new(v2, 0.0, 0.0)));
    }
    set(&mut t, "init.0.particles.0.velocity", v3(DVec3::new(v1, 0.0, 0.0)));
    let mut built = build_table(&t, "impact");
    let sim = &mut built.sim;
    if wall {
        run_collision(sim, 100_000, |s| gap_wall(s, 0, 0));
        vel(sim, 0).x / -v1
    } else {
        run_collision(sim, 100_000, |s| gap_pp(s, 0, 1));
        -(vel(sim, 0).x - vel(sim, 1).x) / (v1 - v2)
    }
}

#[test]
fn collisions_at_a_tenth_of_tcoll_keep_their_restitution() {
    let _t = Timer::start("restitution at tcoll/10");
    for wall in [false, true] {
        for (e, tolerance) in RESTITUTION_TOLERANCE {
            let worst = (0..8).map(|k| rel_err(restitution(e, (k as f64 + 0.5) / 8.0, wall), e)).fold(0.0, f64::max);
            let what = if wall { "sphere–wall" } else { "sphere–sphere" };
            eprintln!("dt = tcoll/10, {what}, e = {e}: worst relative error over 8 phases {worst:.3e} (tolerance {tolerance})");
            assert!(worst < tolerance, "{what}, e = {e}: restitution off by {worst:.3e} at dt = tcoll/10");
        }
    }
}

/// At tcoll/10 an elastic gas is not conservative enough: its collisions gain energy (the
/// restitution of an elastic impact errs by up to 0.8% either way, depending on the phase),
/// about 2% in 2e4 steps, and the energy guard stops it; the energy computed from the state
/// confirms the gain. (At tcoll/50 the same gas keeps its energy to 3e-4 over a million steps:
/// elastic_drift.rs.)
#[test]
fn an_elastic_gas_at_a_tenth_of_tcoll_gains_energy_until_the_guard_stops_it() {
    let _t = Timer::start("elastic gas at tcoll/10");
    // guard-energy is elastic-gas-64 at tcoll/10
    let mut built = build(&scene_table("guard-energy"), "guard-energy");
    let sim = &mut built.sim;
    let e0 = sim.particles().kinetic_energy();
    let err = (0..200).find_map(|_| sim.advance(1000).err()).expect("the energy guard stops the gas");
    let diagnosis = err.to_string();
    eprintln!("elastic gas at tcoll/10: {diagnosis}");
    for needle in ["total energy", "(tolerance 2%)", "nothing in this scene supplies energy", "lower the time step"] {
        assert!(diagnosis.contains(needle), "no `{needle}` in: {diagnosis}");
    }
    let direct = sim.particles().kinetic_energy() + sim.particles().rotational_energy() + spring_energy(sim, 500.0);
    eprintln!(
        "stopped after {} steps; the state's energy is then {:.3e} above the initial",
        sim.steps(),
        direct / e0 - 1.0
    );
    assert!(direct > 1.015 * e0, "the state's energy {direct:e} J does not confirm the gain over {e0:e} J");
}
