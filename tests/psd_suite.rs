//! Issue 18's robustness suite, small: the PSD suite's tiny scenes (`experiments/psd/*-small.toml`,
//! written by `experiments/psd/gen.py`: a power law of size ratio 16, a lognormal of ratio 38,
//! bidisperse at lambda 1.5, three stacked layers of ratio 3 and 9, large grains in clusters in
//! a gas of small ones), each run with every neighbor search — the single grid, the hierarchical
//! grid, `multi-grid` with every static binning that needs no settings of its own, and the dynamic
//! controller on global grids, on per-box grids forced, and on a calibration file — to the same
//! contact sets and state bits, the first steps of each checked against brute force.

use polydem::scene::{Overrides, Scene};
use polydem::sim::Simulation;
use std::path::{Path, PathBuf};

/// Steps with the O(N²) neighbor check, then steps without it.
const VERIFIED_STEPS: u64 = 40;
const STEPS: u64 = 300;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every registered binning but `fixed`, which needs its edges.
fn binnings() -> Vec<&'static str> {
    let all: Vec<&str> = polydem_strategies::REGISTRY.iter().map(|r| r.name).filter(|&n| n != "fixed").collect();
    assert!(all.len() >= 7, "{all:?}");
    all
}

/// Runs `path` with `neighbor` (and `extra` lines appended to its `[neighbor]` table's scene).
fn run(path: &Path, neighbor: &str, extra: &str, calibration: Option<PathBuf>) -> Simulation {
    let text = std::fs::read_to_string(path).unwrap();
    let text = format!("{text}\n{extra}\n");
    let dir = path.parent().unwrap().to_path_buf();
    let ov = Overrides { neighbor: Some(neighbor.into()), verify_neighbors: true, calibration, ..Default::default() };
    let what = format!("{} with {neighbor} {extra}", path.display());
    let mut sim = Scene::parse(&text, dir, "small")
        .and_then(|s| s.build(&ov))
        .unwrap_or_else(|e| panic!("{what} does not build: {e}"))
        .sim;
    sim.advance(VERIFIED_STEPS).unwrap_or_else(|e| panic!("{what}: {e}"));
    sim.set_verify_neighbors(false);
    sim.advance(STEPS - VERIFIED_STEPS).unwrap_or_else(|e| panic!("{what}: {e}"));
    sim
}

#[test]
fn every_search_reaches_the_same_state_on_every_scene_of_the_suite() {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(root().join("experiments/psd"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().ends_with("-small.toml"))
        .collect();
    scenes.sort();
    assert_eq!(scenes.len(), 5, "the suite's tiny scenes: {scenes:?}");
    let calibration = root().join("tests/fixtures/calibration.toml");
    for path in &scenes {
        let what = path.file_name().unwrap().to_string_lossy().into_owned();
        let reference = run(path, "single-grid", "", None);
        assert!(reference.rebuilds() > 1, "{what}: the list was never rebuilt: the run tests little");
        let mut runs: Vec<(String, Simulation)> = vec![("hgrid".into(), run(path, "hgrid", "", None))];
        for b in binnings() {
            runs.push((format!("multi-grid:{b}"), run(path, &format!("multi-grid:{b}"), "", None)));
        }
        runs.push(("dynamic".into(), run(path, "dynamic", "[neighbor.controller]\nevery = 2", None)));
        // per-box grids on as many boxes as the reach allows, deciding (and closing its loops) at every build
        let per_box = "[neighbor.controller]\nevery = 1\nevery_max = 1\ngrids = \"per-box\"\nbox_size = 1.0e-9";
        runs.push(("dynamic per-box".into(), run(path, "dynamic", per_box, None)));
        runs.push(("dynamic per-box calibrated".into(), run(path, "dynamic", per_box, Some(calibration.clone()))));
        for (name, sim) in &runs {
            assert_eq!(sim.contact_pairs(), reference.contact_pairs(), "{what}: {name}: contact sets differ");
            assert_eq!(sim.state_hash(), reference.state_hash(), "{what}: {name}: state differs from single-grid");
        }
        eprintln!(
            "{what}: {} searches, {} particles, {} contacts",
            runs.len() + 1,
            reference.particles().len(),
            reference.contacts()
        );
    }
}
