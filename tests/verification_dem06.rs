//! DEM06 through the whole engine: scene file → coupled gas stage → DEM substeps.

use polydem::scene::{Overrides, Scene};
use polydem::timers::Stage;
use std::path::Path;

#[test]
fn dem06_terminal_velocity_through_the_step_loop() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/physics/dem06.toml");
    let mut built =
        Scene::from_file(&path).and_then(|s| s.build(&Overrides::default())).unwrap_or_else(|e| panic!("{e}"));
    let steps = built.plan.steps;
    built.sim.advance(steps).unwrap_or_else(|e| panic!("{e}"));
    let v = built.sim.particles().vel[0].z;
    let gas = built.sim.gas().unwrap();
    let err = (v + 0.0574).abs() / 0.0574;
    println!(
        "DEM06 (step loop): v = {v:.5} m/s after {steps} DEM steps, {} fluid steps of {} substeps; {:.2}% from -0.0574; \
         gas stage {:.3} s",
        gas.fluid_steps,
        gas.nsub,
        100.0 * err,
        built.sim.timers().seconds(Stage::Gas)
    );
    assert!(gas.last.converged);
    assert!(err < 0.01, "terminal velocity {v}");
    assert!(built.sim.timers().seconds(Stage::Gas) > 0.0);
}
