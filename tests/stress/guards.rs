//! One scene per kind of stop, run through the command line: exit code 1, a diagnosis that
//! names the step, the particles and what to change, and a summary that records the failure.

use crate::{run_cli, scene_path, stderr};

/// Runs `scene` and checks what every stop has in common; returns the diagnosis.
fn stopped(scene: &str, needles: &[&str]) -> String {
    let (_tmp, res, summary) = run_cli(&scene_path(scene));
    let err = stderr(&res);
    assert_eq!(res.status.code(), Some(1), "{scene}: {err}");
    let summary = summary.unwrap_or_else(|| panic!("{scene}: no summary.json; {err}"));
    assert_eq!(summary["status"], "failed", "{summary}");
    let recorded = summary["error"].as_str().expect("the summary records the error").to_string();
    let steps = summary["steps"].as_u64().unwrap();
    assert!(recorded.contains(&format!("run stopped at step {steps}:")), "{recorded}");
    assert!(err.contains(&recorded), "stderr and summary differ: {err}");
    for needle in needles {
        assert!(recorded.contains(needle), "{scene}: no `{needle}` in: {recorded}");
    }
    eprintln!("{scene}: {recorded}");
    recorded
}

#[test]
fn an_overlap_beyond_the_limit_stops_the_run_with_a_stiffness_and_a_time_step() {
    stopped(
        "impact-10x.toml",
        &[
            "overlap of particles 0 and 1 (glass–glass)",
            "run.max_overlap = 0.5",
            "Raise kn of glass–glass to at least",
            "time step then shrinks to about",
        ],
    );
}

#[test]
fn energy_growth_without_a_source_stops_the_run_with_a_time_step() {
    stopped(
        "guard-energy.toml",
        &[
            "total energy (kinetic + rotational + elastic)",
            "(tolerance 2%)",
            "nothing in this scene supplies energy",
            "Fastest particle",
            "to at most 5.6832e-6 s",
        ],
    );
}

#[test]
fn a_non_finite_velocity_stops_the_run() {
    stopped(
        "guard-nonfinite.toml",
        &["particle 0 (glass", "non-finite position or speed", "velocity [1.0000e200", "run.dt_ratio"],
    );
}

#[test]
fn a_particle_leaving_through_an_open_face_stops_the_run() {
    stopped(
        "guard-escape-face.toml",
        &["particle 0 (glass)", "left the domain", "domain.hi[0] = 0.02", "axis 0 is not periodic", "[[walls]]"],
    );
}

#[test]
fn a_particle_through_a_wall_stops_the_run_with_the_wall_and_a_stiffness() {
    stopped(
        "guard-escape-wall.toml",
        &["particle 0 (glass)", "went through wall `plate`", "behind it", "Raise kn of glass–plate (the wall's kn)"],
    );
}

/// The guard's energy is part of the run's output (it decides a stop): like the state, it may
/// not depend on the thread count or the neighbor strategy.
#[test]
fn the_energy_the_guard_measures_is_the_same_whatever_the_threads_and_the_search() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes/threads-gas.toml");
    let run = |threads: usize, neighbor: &str| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let scene = polydem::scene::Scene::from_file(&path).unwrap();
            let ov = polydem::scene::Overrides { neighbor: Some(neighbor.into()), ..Default::default() };
            let mut built = scene.build(&ov).unwrap();
            built.sim.advance(200).unwrap();
            assert!(built.sim.particles.len() > 4 * 1024, "too few chunks to split");
            (built.sim.energy().unwrap().to_bits(), built.sim.state_hash())
        })
    };
    let reference = run(1, "single-grid");
    for (threads, neighbor) in [(2, "single-grid"), (1, "brute-force"), (2, "multi-grid")] {
        assert_eq!(run(threads, neighbor), reference, "{threads} threads, {neighbor}");
    }
}
