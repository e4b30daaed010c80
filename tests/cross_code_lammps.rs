//! Cross-code check against LAMMPS (29 Sep 2021, `pair_style granular hooke ... tangential
//! linear_history ... damping velocity`, `fix nve/sphere`): the mixing-layer scenes of
//! `experiments/mixing-layer/make_cases.py` at size ratios 1, 4 and 8, run 1000 steps from the
//! identical initial state. Translational and rotational kinetic energy must equal LAMMPS's
//! at every thermo step to every digit LAMMPS prints (8), and the final contact count exactly.
//! The LAMMPS numbers are in `tests/fixtures/lammps/NAME.lammps.toml`
//! (written by `experiments/mixing-layer/cross_check.py --fixture`).

use polydem::scene::{Overrides, Scene};
use serde::Deserialize;
use std::path::Path;

#[derive(Deserialize)]
struct Reference {
    contacts: usize,
    thermo: Vec<Thermo>,
}

#[derive(Deserialize)]
struct Thermo {
    step: u64,
    ke: f64,
    erot: f64,
}

/// `x` as LAMMPS prints it (%.8g), read back.
fn printed(x: f64) -> f64 {
    format!("{x:.7e}").parse().unwrap()
}

fn check(name: &str, neighbor: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lammps");
    let reference: Reference =
        toml::from_str(&std::fs::read_to_string(dir.join(format!("{name}.lammps.toml"))).unwrap())
            .expect("reference parses");
    let scene = Scene::from_file(&dir.join(format!("{name}.toml"))).expect("scene parses");
    let mut sim = scene
        .build(&Overrides { steps: None, neighbor: Some(neighbor.into()), ..Default::default() })
        .expect("scene builds")
        .sim;
    let mut mismatches = Vec::new();
    for t in &reference.thermo {
        while sim.steps() < t.step {
            sim.step().expect("run stays stable");
        }
        let (ke, erot) = (sim.particles().kinetic_energy(), sim.particles().rotational_energy());
        if printed(ke) != t.ke || printed(erot) != t.erot {
            mismatches.push(format!(
                "step {}: KE {ke:.9e} vs LAMMPS {:e}, KE_rot {erot:.9e} vs LAMMPS {:e}",
                t.step, t.ke, t.erot
            ));
        }
    }
    assert!(mismatches.is_empty(), "{name} ({neighbor}) differs from LAMMPS:\n{}", mismatches.join("\n"));
    assert_eq!(sim.contacts(), reference.contacts, "{name} ({neighbor}): contacts at the end");
}

#[test]
fn size_ratio_1_matches_lammps() {
    check("l1_N3k", "single-grid");
}

#[test]
fn size_ratio_4_matches_lammps() {
    check("l4_N3k", "multi-grid");
}

#[test]
fn size_ratio_8_matches_lammps_with_either_grid() {
    check("l8_N5k", "multi-grid");
    check("l8_N5k", "single-grid");
}
