//! One scene per kind of stop, run through the command line: exit code 1, a diagnosis that
//! names the step, the particles and what to change, and a summary that records the failure.
//! The stops at speeds no scene may start with (the step-share check refuses them) run from a
//! checkpoint that sets the speed, as a run that reached it would leave.

use crate::{run_cli, scene_path, stderr};
use polydem::checkpoint::Checkpoint;
use polydem::scene::{Overrides, Scene};
use polydem::DVec3;

/// Runs `scene` and checks what every stop has in common; returns the diagnosis.
fn stopped(scene: &str, needles: &[&str]) -> String {
    let (_tmp, res, summary) = run_cli(&scene_path(scene));
    diagnosed(scene, res, summary, needles)
}

/// Runs `scene` from a checkpoint of its initial state in which particle 0 moves at
/// `velocity`: a speed no scene may start with (the step-share check refuses it), standing
/// for one a run reaches, which only the guard can stop.
fn stopped_at_speed(scene: &str, velocity: polydem::DVec3, needles: &[&str]) -> String {
    let path = scene_path(scene);
    let built = Scene::from_file(&path).unwrap().build(&Overrides::default()).unwrap();
    let mut state = built.sim.snapshot();
    state.particles.vel[0] = velocity;
    state.max_speed = velocity.length();
    let fingerprint = built.sim.fingerprint();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let checkpoint = out.join("checkpoint.bin");
    let c = Checkpoint { fingerprint, scene: built.plan.name.clone(), wall_seconds: 0.0, state };
    c.write(&checkpoint).unwrap();
    let res = std::process::Command::new(env!("CARGO_BIN_EXE_polydem"))
        .args(["run", path.to_str().unwrap(), "--restart", checkpoint.to_str().unwrap()])
        .output()
        .unwrap();
    let summary = std::fs::read_to_string(out.join("summary.json")).ok().map(|s| serde_json::from_str(&s).unwrap());
    diagnosed(scene, res, summary, needles)
}

/// Checks what every stop has in common; returns the diagnosis.
fn diagnosed(scene: &str, res: std::process::Output, summary: Option<serde_json::Value>, needles: &[&str]) -> String {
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
    stopped_at_speed(
        "guard-nonfinite.toml",
        DVec3::new(1e200, 0.0, 0.0),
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
    stopped_at_speed(
        "guard-escape-wall.toml",
        DVec3::new(-500.0, 0.0, 0.0),
        &["particle 0 (glass)", "went through wall `plate`", "behind it", "Raise kn of glass–plate (the wall's)"],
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
            assert!(built.sim.particles().len() > 4 * 1024, "too few chunks to split");
            (built.sim.energy().unwrap().to_bits(), built.sim.state_hash())
        })
    };
    let reference = run(1, "single-grid");
    for (threads, neighbor) in [(2, "single-grid"), (1, "brute-force"), (2, "multi-grid")] {
        assert_eq!(run(threads, neighbor), reference, "{threads} threads, {neighbor}");
    }
}

/// A stop leaves the last checkpoint as it was: the run restarted from it meets the same
/// trouble at the same step with the same diagnosis (the guard's energy baseline is part of
/// the checkpoint), and a run that checks the energy at every step stops no later.
#[test]
fn a_stopped_run_keeps_its_last_checkpoint_which_restarts_into_the_same_stop() {
    let exe = env!("CARGO_BIN_EXE_polydem");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let scene = scene_path("guard-energy.toml");
    let run = |extra: &[&str]| {
        let mut args = vec!["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let res = std::process::Command::new(exe).args(&args).output().unwrap();
        assert_eq!(res.status.code(), Some(1), "{}", stderr(&res));
        let summary: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
        (summary["steps"].as_u64().unwrap(), summary["error"].as_str().unwrap().to_string())
    };
    let (stop, diagnosis) = run(&["--checkpoint-every", "1000"]);
    let checkpoint = out.join("checkpoint.bin");
    let bytes = std::fs::read(&checkpoint).expect("the checkpoint survives the stop");
    let (again, diagnosis_again) = run(&["--restart", checkpoint.to_str().unwrap()]);
    assert_eq!((again, &diagnosis_again), (stop, &diagnosis), "the restart stopped elsewhere");
    assert_eq!(std::fs::read(&checkpoint).unwrap(), bytes, "the second stop rewrote the checkpoint");

    let mut t = crate::scene_table("guard-energy");
    crate::common::set(&mut t, "run.energy_every", 1i64);
    let every_step = crate::scene_file(&t, tmp.path(), "every-step");
    let res = std::process::Command::new(exe)
        .args(["run", every_step.to_str().unwrap(), "--out", tmp.path().join("e1").to_str().unwrap()])
        .output()
        .unwrap();
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("e1/summary.json")).unwrap()).unwrap();
    let early = summary["steps"].as_u64().unwrap();
    assert_eq!(res.status.code(), Some(1));
    // every 16th step's sample is among every step's, so the lowest energy is at most as
    // low and a rise seen every 16 steps is seen every step: no later, and here (a slow drift
    // the finer samples measure from a lower dip) earlier
    assert!(early <= stop, "checked every step it stopped at {early}, every 16 at {stop}");
}
