//! The benchmark experiments under `experiments/` (segregated column, lognormal gas, rotating
//! drum, chute): their default scenes build (no initial overlap), and each tiny variant
//! (`experiments/*/*-small.toml`) runs with the brute-force neighbor check on, then on to the same
//! bits with single-grid, multi-grid and hierarchical-grid search.

use polydem::scene::{Overrides, Scene};
use polydem::sim::Simulation;
use std::path::{Path, PathBuf};

/// The experiments these tests cover (each has a default scene `NAME/NAME.toml`).
const EXPERIMENTS: &[&str] = &["segregated-column", "lognormal", "rotating-drum"];
/// Experiments with a tiny variant whose default scene is tested elsewhere (`tests/chute.rs`); the
/// PSD suite's tiny scenes (`experiments/psd/*-small.toml`) run in `tests/psd_suite.rs`.
const SMALL_ONLY: &[&str] = &["chute"];
/// Steps with the O(N²) neighbor check, then steps without it.
const VERIFIED_STEPS: u64 = 100;
const STEPS: u64 = 400;

fn experiments() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments")
}

fn build(path: &Path, neighbor: &str, verify: bool) -> Simulation {
    let ov = Overrides { neighbor: Some(neighbor.into()), verify_neighbors: verify, ..Default::default() };
    Scene::from_file(path)
        .and_then(|s| s.build(&ov))
        .unwrap_or_else(|e| panic!("{} does not build: {e}", path.display()))
        .sim
}

fn advance(sim: &mut Simulation, steps: u64, what: &str) {
    sim.advance(steps).unwrap_or_else(|e| panic!("{what}: {e}"));
}

#[test]
fn default_scenes_build() {
    for name in EXPERIMENTS {
        let path = experiments().join(name).join(format!("{name}.toml"));
        let n = build(&path, "multi-grid", false).particles().len();
        eprintln!("{name}: {n} particles");
        assert!((30_000..=80_000).contains(&n), "{name}: {n} particles, expected 30k-80k");
    }
}

#[test]
fn small_variants_run_verified_and_match_across_strategies() {
    let mut small: Vec<PathBuf> = EXPERIMENTS
        .iter()
        .chain(SMALL_ONLY)
        .flat_map(|name| std::fs::read_dir(experiments().join(name)).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with("-small.toml"))
        .collect();
    small.sort();
    assert_eq!(small.len(), EXPERIMENTS.len() + SMALL_ONLY.len(), "one *-small.toml per experiment: {small:?}");
    for path in &small {
        let what = path.file_name().unwrap().to_string_lossy().into_owned();
        let start = std::time::Instant::now();
        let mut multi = build(path, "multi-grid", true);
        let n = multi.particles().len();
        assert!((1_000..=8_000).contains(&n), "{what}: {n} particles, expected a few thousand");
        advance(&mut multi, VERIFIED_STEPS, &what);
        multi.set_verify_neighbors(false);
        advance(&mut multi, STEPS - VERIFIED_STEPS, &what);
        let mut single = build(path, "single-grid", false);
        advance(&mut single, STEPS, &what);
        eprintln!(
            "{what}: {n} particles, {STEPS} steps, {} rebuilds, {} contacts, {:.1} s",
            multi.rebuilds(),
            multi.contacts(),
            start.elapsed().as_secs_f64()
        );
        assert!(multi.rebuilds() > 1, "{what}: the list was never rebuilt: the run tests little");
        assert_eq!(multi.contact_pairs(), single.contact_pairs(), "{what}: contact sets differ");
        assert_eq!(multi.state_hash(), single.state_hash(), "{what}: multi-grid and single-grid states differ");
        let mut hgrid = build(path, "hgrid", true);
        advance(&mut hgrid, VERIFIED_STEPS, &what);
        hgrid.set_verify_neighbors(false);
        advance(&mut hgrid, STEPS - VERIFIED_STEPS, &what);
        assert_eq!(hgrid.contact_pairs(), single.contact_pairs(), "{what}: hgrid contact sets differ");
        assert_eq!(hgrid.state_hash(), single.state_hash(), "{what}: hgrid and single-grid states differ");
    }
}
