//! Calibration files (`polydem calibrate`, `--calibration`): a run that loads one decides from
//! counts alone, so the same particles and the same file give the same decision log — every
//! column but the wall-clock measurements — in every run and at every thread count, on global
//! and on per-box grids; what `polydem calibrate` writes is a file such a run loads.

use polydem::controller::{ControllerReport, Decision, Scope, Why};
use polydem::scene::{Overrides, Scene};
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `psd-small` (a power-law gas of size ratio 16) on the dynamic controller deciding at every
/// other build, with these extra `[neighbor.controller]` lines.
fn scene(controller: &str) -> Scene {
    let dir = root().join("experiments/psd");
    let text = std::fs::read_to_string(dir.join("psd-small.toml")).unwrap();
    let text = format!("{text}\n[neighbor.controller]\nevery = 2\n{controller}\n");
    Scene::parse(&text, dir, "psd-small").unwrap()
}

/// The decisions of `steps` steps on `threads` worker threads, loading `calibration`, and the
/// controller's report.
fn decisions(scene: &Scene, calibration: &Path, threads: usize, steps: u64) -> (Vec<Decision>, ControllerReport) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let ov = Overrides {
            neighbor: Some("dynamic".into()),
            calibration: Some(calibration.to_path_buf()),
            ..Default::default()
        };
        let mut sim = scene.build(&ov).unwrap().sim;
        sim.advance(steps).unwrap();
        let r = sim.search_report().expect("a controller");
        (r.decisions.to_vec(), r.summary)
    })
}

/// Every column but the wall-clock ones.
fn without_wall_clock(d: &[Decision]) -> Vec<Decision> {
    d.iter().map(|d| Decision { measured_before_s: None, measured_after_s: None, ..d.clone() }).collect()
}

fn fixture() -> PathBuf {
    root().join("tests/fixtures/calibration.toml")
}

#[test]
fn the_same_calibration_gives_the_same_decisions_in_every_run_and_at_every_thread_count() {
    // global grids (the hierarchy against the binned search), and per-box grids forced on
    // 3 x 3 x 3 boxes (each box's binning and its closed loop)
    for (what, extra) in [("global grids", ""), ("per-box grids", "grids = \"per-box\"\nbox_size = 0.99e-3")] {
        let s = scene(extra);
        let first = without_wall_clock(&decisions(&s, &fixture(), 1, 1500).0);
        let boxes = first.iter().filter_map(|d| if let Scope::Box(b) = d.scope { Some(b + 1) } else { None }).max();
        assert!(first.len() > 10, "{what}: too few decisions to compare: {first:?}");
        if extra.is_empty() {
            assert!(first.iter().any(|d| d.scope == Scope::Hierarchy), "{what}: the hierarchy never chosen");
        } else {
            assert_eq!(boxes, Some(27), "{what}: 27 boxes");
            assert!(first.iter().any(|d| d.counted_after_s.is_some()), "{what}: no measured build logged");
        }
        for threads in [1, 2] {
            let again = without_wall_clock(&decisions(&s, &fixture(), threads, 1500).0);
            assert_eq!(again, first, "{what}: another run on {threads} thread(s) decided otherwise");
        }
    }
}

#[test]
fn a_calibration_written_by_calibrate_loads_and_decides() {
    let outcome = polydem::calibrate::calibrate(2000, 1).unwrap();
    let c = &outcome.calibration;
    assert!(c.fit.binned_builds >= 8 && c.fit.hierarchy_builds == 6 && c.fit.boxes > 0, "{:?}", c.fit);
    assert!(outcome.rows.iter().all(|r| r.measured_s > 0.0 && r.predicted_s > 0.0));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("calibration.toml");
    std::fs::write(&path, polydem::calibrate::file_text(c)).unwrap();
    let (d, report) = decisions(&scene(""), &path, 1, 200);
    assert!(!d.is_empty());
    // the file names what it was timed on, and the run's summary says so
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.starts_with("# polydem calibration") && text.contains("backend = \"cpu\""), "{text}");
    let on = report.calibrated_for.expect("calibrated for");
    assert!(on.starts_with("cpu, ") && on.ends_with(&c.machine), "{on}");
    assert!(d.iter().all(|d| d.why != Why::Trial), "a loaded calibration makes no trial: {d:?}");
}
