//! Checkpoint/restart through the command line: a run killed with SIGKILL at pseudo-random
//! moments, and restarted each time from its last checkpoint, ends with the state_hash, the
//! series rows, the particle and gas files and the `.pvd` collection of the run that never
//! stopped, and no kill leaves a torn file: both integrators, pair and wall tangential
//! histories, the dynamic controller, a rotating drum, a chute whose hopper gate translates
//! (with its bin probe's CSV), a bed on an oscillating floor, twenty kills with particle files
//! every 5 steps. A run stopped by SIGINT or SIGTERM writes its checkpoint and summary
//! (`status = "interrupted"`), exits 130 or 143 and restarts to the same bits; a fresh run
//! that replaces a folder's run (`--overwrite`) and is killed early leaves the old checkpoint;
//! a restart after its time series was cut short or deleted says which rows are lost.
//! Truncated, corrupted
//! and foreign checkpoints are refused with exit code 2 and a message naming `--restart`.
//! In process: `advance` gives the same bits however a run is split into chunks (the run
//! driver splits at outputs, checkpoints, progress updates and a request to stop), and a state
//! that went through the checkpoint's bytes continues to the same bits.

mod common;

use common::run_in;
use polydem::checkpoint::Checkpoint;
use polydem::scene::{Overrides, Scene};
use polydem::sim::Simulation;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Kills per case (at least this many, and then the run is let finish), unless it says otherwise.
const KILLS: u32 = 6;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(name)
}

fn polydem(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_polydem"));
    c.args(args);
    c
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn summary(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary.json")).unwrap()
}

/// A scene, the flags of its runs, the steps between checkpoints and the kills.
struct Case {
    scene: PathBuf,
    flags: Vec<&'static str>,
    every: u64,
    kills: u32,
}

impl Case {
    fn args<'a>(&'a self, out: &'a str, every: &'a str) -> Vec<&'a str> {
        let mut a = vec!["run", self.scene.to_str().unwrap(), "--out", out, "--checkpoint-every", every];
        a.extend(&self.flags);
        a
    }
}

/// Starts a run; returns it and its stderr up to the banner it prints once the scene is
/// built, when stepping begins. The reader must live as long as the run (a closed pipe
/// would fail the run's next message).
fn start(args: &[&str]) -> (Child, BufReader<ChildStderr>, String) {
    let mut child = polydem(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap();
    let mut stderr = BufReader::new(child.stderr.take().unwrap());
    let mut head = String::new();
    while !head.contains("output in") {
        if stderr.read_line(&mut head).unwrap() == 0 {
            break;
        }
    }
    (child, stderr, head)
}

/// The uninterrupted run: its output folder's summary and how long its steps took.
fn uninterrupted(case: &Case, out: &Path) -> (Value, Duration) {
    let every = case.every.to_string();
    let (mut child, _stderr, head) = start(&case.args(out.to_str().unwrap(), &every));
    let t = Instant::now();
    assert!(child.wait().unwrap().success(), "stderr: {head}");
    (summary(out), t.elapsed())
}

/// splitmix64: the pseudo-random kill moments, the same at every test run.
fn next(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) as f64 / u64::MAX as f64
}

/// Runs the case into `out`, killing it with SIGKILL `case.kills` times (more if the last kill
/// left no checkpoint), each a pseudo-random share of the uninterrupted run's stepping time
/// after the run began stepping, and restarting it from its last checkpoint (from scratch,
/// replacing what the killed run wrote, while there is none); then lets it finish. After every
/// kill nothing in `out` is torn (against the uninterrupted run's folder `reference`). Also
/// returns the steps the runs restarted at.
fn killed_and_restarted(
    case: &Case,
    out: &Path,
    reference: &Path,
    stepping: Duration,
    seed: u64,
) -> (Output, Vec<u64>) {
    let (mut state, mut kills, mut restarts) = (seed, 0, Vec::new());
    let ckpt = out.join("checkpoint.bin");
    let every = case.every.to_string();
    loop {
        let mut args = case.args(out.to_str().unwrap(), &every);
        let ckpt_arg = ckpt.to_str().unwrap().to_string();
        if ckpt.exists() {
            args.extend(["--restart", &ckpt_arg]);
        } else if out.exists() {
            args.push("--overwrite");
        }
        // the last run must resume from a checkpoint: when the last kill came before a fresh
        // run's first one (a restarted run can finish before its kill, and the series then
        // starts again from scratch), kill on until there is one
        if kills >= case.kills && ckpt.exists() {
            return (polydem(&args).output().unwrap(), restarts);
        }
        let (mut child, _stderr, head) = start(&args);
        restarts.extend(restarted_at(&head));
        std::thread::sleep(stepping.mul_f64(0.03 + 0.17 * next(&mut state)));
        match child.try_wait().unwrap() {
            // finished before the kill: start the series of kills again from scratch
            Some(status) => {
                assert!(status.success(), "a run of {} failed: {head}", case.scene.display());
                std::fs::remove_dir_all(out).unwrap();
            }
            None => {
                child.kill().unwrap();
                child.wait().unwrap();
                kills += 1;
                assert_nothing_torn(out, reference, &format!("after kill {kills} of {}", case.scene.display()));
            }
        }
    }
}

/// Every file a run left in `out` under its final name is whole: each snapshot is the one of
/// the same name the uninterrupted run left in `reference`, byte for byte; the checkpoint
/// reads back; the JSON files parse; the CSV files hold whole rows, the reference's first ones.
/// (Temporary `.NAME.part` files of an unfinished write may be left: the next run removes them.)
fn assert_nothing_torn(out: &Path, reference: &Path, context: &str) {
    for dir in ["vtk", "gas", "hdf5"] {
        let Ok(entries) = std::fs::read_dir(out.join(dir)) else { continue };
        for e in entries.map(Result::unwrap).filter(|e| !e.file_name().to_string_lossy().starts_with('.')) {
            let theirs = std::fs::read(reference.join(dir).join(e.file_name())).unwrap_or_default();
            assert!(std::fs::read(e.path()).unwrap() == theirs, "{context}: {} is torn", e.path().display());
        }
    }
    if let Ok(bytes) = std::fs::read(out.join("checkpoint.bin")) {
        Checkpoint::decode(&bytes).unwrap_or_else(|e| panic!("{context}: the checkpoint is torn: {e}"));
    }
    for json in ["summary.json", "run.json"] {
        if let Ok(text) = std::fs::read_to_string(out.join(json)) {
            serde_json::from_str::<Value>(&text).unwrap_or_else(|e| panic!("{context}: {json} is torn: {e}"));
        }
    }
    for e in std::fs::read_dir(out).unwrap().map(Result::unwrap) {
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.ends_with(".csv") || name.starts_with('.') || name == "decisions.csv" {
            continue;
        }
        let text = std::fs::read_to_string(e.path()).unwrap();
        assert!(text.is_empty() || text.ends_with('\n'), "{context}: {name} ends in a torn row");
        let rows = |dir: &Path| if name == "series.csv" { series(dir) } else { lines(&dir.join(&name)) };
        let (ours, theirs) = (rows(out), rows(reference));
        assert!(theirs.starts_with(&ours), "{context}: {name} holds rows the uninterrupted run does not");
    }
}

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path).unwrap().lines().map(String::from).collect()
}

/// The step a run's stderr says it restarted at.
fn restarted_at(stderr: &str) -> Option<u64> {
    let at = stderr.split("restarting at step ").nth(1)?;
    at.split_whitespace().next()?.parse().ok()
}

/// The columns of series.csv that do not depend on list builds or timing.
fn series(out: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let keep = |row: &str| {
        let c: Vec<&str> = row.split(',').collect();
        [c[0], c[1], c[2], c[3], c[4], c[5], c[8]].join(",")
    };
    text.lines().map(keep).collect()
}

/// The files of `out/dir` (`vtk`: the particles, `gas`: the gas fields), sorted by name.
fn vtk_files(out: &Path, dir: &str) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(out.join(dir))
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
        })
        .collect();
    v.sort();
    v
}

/// The killed and restarted run matches the uninterrupted one; returns both summaries.
fn check(case: &Case, seed: u64) -> (Value, Value) {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("uninterrupted"), tmp.path().join("killed"));
    let (reference, stepping) = uninterrupted(case, &a);
    let (res, mut restarts) = killed_and_restarted(case, &b, &a, stepping, seed);
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    let last = restarted_at(&text(&res.stderr));
    assert!(last.is_some(), "the last run restarted: {}", text(&res.stderr));
    restarts.extend(last);
    // the kills hit the run at different stages, not all before its first checkpoint
    let mut distinct = restarts.clone();
    distinct.dedup();
    assert!(distinct.len() >= 3, "restarted at steps {restarts:?}");
    let restarted = summary(&b);
    for key in ["state_hash", "steps", "sim_time", "kinetic_energy", "rotational_energy", "contacts", "wall_contacts"] {
        assert_eq!(restarted[key], reference[key], "{key} after {} kills of {}", case.kills, case.scene.display());
    }
    assert!(reference["contacts"].as_u64().unwrap() > 0, "no contacts: {reference}");
    assert_eq!(series(&b), series(&a), "series.csv");
    let probes = |dir: &Path| -> Vec<(std::ffi::OsString, String)> {
        let mut files: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap())
            .filter(|e| e.file_name().to_string_lossy().starts_with("probe-"))
            .map(|e| (e.file_name(), std::fs::read_to_string(e.path()).unwrap()))
            .collect();
        files.sort();
        files
    };
    assert!(probes(&b) == probes(&a), "probe CSV files differ");
    let dirs: &[&str] = if a.join("gas").exists() { &["vtk", "gas"] } else { &["vtk"] };
    for dir in dirs {
        let (va, vb) = (vtk_files(&a, dir), vtk_files(&b, dir));
        assert_eq!(vb.iter().map(|f| &f.0).collect::<Vec<_>>(), va.iter().map(|f| &f.0).collect::<Vec<_>>());
        assert!(!va.is_empty() && va == vb, "{dir}/ VTK files differ (or there are none)");
    }
    let pvd = |out: &Path| std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert_eq!(pvd(&b), pvd(&a), "particles.pvd");
    assert_eq!(pvd(&a).matches("<DataSet ").count(), vtk_files(&a, "vtk").len(), "{}", pvd(&a));
    eprintln!(
        "{} {:?}: {} kills, restarted at steps {restarts:?}, state_hash {} ({} rebuilds uninterrupted, {} \
         restarted)",
        case.scene.file_name().unwrap().to_string_lossy(),
        case.flags,
        case.kills,
        reference["state_hash"],
        reference["rebuilds"],
        restarted["rebuilds"]
    );
    (reference, restarted)
}

fn walled_box() -> PathBuf {
    fixture("tests/fixtures/restart/walled-box.toml")
}

#[test]
fn symplectic_euler_with_wall_and_pair_history() {
    let case = Case { scene: walled_box(), flags: vec!["--threads", "1"], every: 50, kills: KILLS };
    check(&case, 1);
}

#[test]
fn velocity_verlet_with_wall_and_pair_history() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("walled-box-verlet.toml");
    let text = std::fs::read_to_string(walled_box()).unwrap();
    let verlet = text.replace("integrator = \"symplectic-euler\"", "integrator = \"velocity-verlet\"");
    assert_ne!(text, verlet);
    std::fs::write(&scene, verlet).unwrap();
    check(&Case { scene, flags: vec!["--threads", "1"], every: 70, kills: KILLS }, 2);
}

/// Hertz–Mindlin with the elastic–plastic rolling resistance: the restart must carry the rolling
/// spring torques of pairs and walls beside the sliding histories.
#[test]
fn hertz_mindlin_with_rolling_springs_in_the_history() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("walled-box-hertz.toml");
    let text = std::fs::read_to_string(walled_box()).unwrap();
    let hertz = text.replace(
        "model = \"spring-history\"\nkn = 2000.0\n",
        "model = \"hertz-mindlin\"\nyoung_modulus = 2.0e7\npoisson_ratio = 0.3\nrolling_model = \"elastic-plastic\"\n",
    );
    assert_ne!(text, hertz);
    std::fs::write(&scene, hertz).unwrap();
    check(&Case { scene, flags: vec!["--threads", "1"], every: 50, kills: KILLS }, 4);
}

#[test]
fn dynamic_controller_resumes_its_binnings() {
    let case =
        Case { scene: walled_box(), flags: vec!["--threads", "1", "--neighbor", "dynamic"], every: 60, kills: KILLS };
    let (reference, restarted) = check(&case, 3);
    let (r, s) = (&reference["controller"], &restarted["controller"]);
    assert_eq!(r["boxes"], 54, "{r}");
    // calibration is not done again, and counts go on from the checkpoint (the restarts'
    // own list builds come on top)
    assert_eq!(s["trial_builds"], r["trial_builds"]);
    assert!(s["builds"].as_u64() >= r["builds"].as_u64(), "{s}\n{r}");
    assert!(s["controls"].as_u64() >= r["controls"].as_u64(), "{s}\n{r}");
}

#[test]
fn rotating_drum() {
    let scene = fixture("experiments/rotating-drum/rotating-drum-small.toml");
    check(&Case { scene, flags: vec!["--threads", "1"], every: 100, kills: KILLS }, 4);
}

#[test]
fn chute_with_a_translating_gate_and_its_bin_probe() {
    let scene = fixture("experiments/chute/chute-small.toml");
    let (reference, restarted) = check(&Case { scene, flags: vec!["--threads", "1"], every: 100, kills: KILLS }, 5);
    assert_eq!(restarted["probes"], reference["probes"]);
}

/// A bed on a floor wall that oscillates from the first step: the wall's position and velocity
/// come back from the restored time, not from the checkpoint. A checkpoint every 50 of its
/// 1200 steps: the run is short, so that the kills land past several different checkpoints.
#[test]
fn vibrated_bed_with_an_oscillating_floor() {
    let scene = fixture("experiments/vibrated-bed/vibrated-bed-small.toml");
    check(&Case { scene, flags: vec!["--threads", "1"], every: 50, kills: KILLS }, 8);
}

/// A fluidized bed: the gas fields, the pressure solves' starting points and the force the
/// gas holds on each particle between fluid steps come back from the checkpoint.
#[test]
fn goldschmidt_bed_with_gas_and_its_probes() {
    let scene = fixture("experiments/goldschmidt/goldschmidt-tiny.toml");
    let (reference, restarted) = check(&Case { scene, flags: vec!["--threads", "1"], every: 700, kills: KILLS }, 6);
    assert_eq!(restarted["probes"], reference["probes"]);
}

/// Twenty kills of a run that writes VTK files every 5 steps (so that many land inside a
/// write): none leaves a torn file, and the run restarted after each ends as the one that
/// never stopped.
#[test]
fn twenty_kills_with_vtk_files_every_5_steps() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = tmp.path().join("walled-box-vtk5.toml");
    let text = std::fs::read_to_string(walled_box()).unwrap();
    let often = text.replace("interval = 500", "interval = 5");
    assert_ne!(text, often);
    std::fs::write(&scene, often).unwrap();
    check(&Case { scene, flags: vec!["--threads", "1", "--steps", "600"], every: 50, kills: 20 }, 7);
}

/// SIGINT and SIGTERM stop a run after a whole step: exit codes 130 and 143, the summary says
/// "interrupted" at that step, the series ends with that step's row and a checkpoint holds
/// it (none was asked for); restarted from it, the run ends with the state_hash, VTK files
/// and series rows of the run that never stopped (the stop's own row besides).
#[test]
fn sigint_and_sigterm_stop_after_a_step_with_a_checkpoint_that_restarts_to_the_same_bits() {
    let tmp = tempfile::tempdir().unwrap();
    let case = Case { scene: walled_box(), flags: vec!["--threads", "1", "--steps", "1500"], every: 0, kills: 0 };
    let a = tmp.path().join("uninterrupted");
    let (reference, stepping) = uninterrupted(&case, &a);
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        let out = tmp.path().join(signal);
        let (mut child, _stderr, head) = start(&case.args(out.to_str().unwrap(), "0"));
        std::thread::sleep(stepping.mul_f64(0.4));
        let pid = child.id().to_string();
        assert!(Command::new("kill").args(["-s", signal, &pid]).status().unwrap().success());
        let status = child.wait().unwrap();
        assert_eq!(status.code(), Some(code), "SIG{signal}: {status:?}, {head}");
        let stopped = summary(&out);
        assert_eq!(stopped["status"], "interrupted", "{stopped}");
        let step = stopped["steps"].as_u64().unwrap();
        assert!(step > 0 && step < 1500, "SIG{signal} stopped the run at step {step}");
        let rows = series(&out);
        assert_eq!(rows.last().unwrap().split(',').next(), Some(step.to_string().as_str()), "series.csv");
        let ckpt = out.join("checkpoint.bin");
        assert_eq!(Checkpoint::decode(&std::fs::read(&ckpt).unwrap()).unwrap().state.steps, step);

        let ckpt_arg = ckpt.to_str().unwrap();
        let res =
            polydem(&[case.args(out.to_str().unwrap(), "0"), vec!["--restart", ckpt_arg]].concat()).output().unwrap();
        assert!(res.status.success(), "stderr: {}", text(&res.stderr));
        let restarted = summary(&out);
        assert_eq!(restarted["status"], "ok");
        for key in ["state_hash", "steps", "kinetic_energy", "contacts"] {
            assert_eq!(restarted[key], reference[key], "{key} after SIG{signal} at step {step} and a restart");
        }
        assert_eq!(vtk_files(&out, "vtk"), vtk_files(&a, "vtk"), "VTK files after SIG{signal}");
        let stop_row = |r: &String| r.split(',').next() == Some(step.to_string().as_str()) && !step.is_multiple_of(500);
        let rows: Vec<String> = series(&out).into_iter().filter(|r| !stop_row(r)).collect();
        assert_eq!(rows, series(&a), "series.csv after SIG{signal}");
    }
}

/// A fresh run into a folder that holds a run is refused and changes nothing there; told to
/// replace it (`--overwrite`) and killed before its own first checkpoint, it leaves the old
/// run's checkpoint as it was (kept in the new run's manifest), and the old run restarts from
/// it (which makes it the restarted run's own).
#[test]
fn a_run_that_replaces_another_and_is_killed_early_leaves_the_old_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, out) = (walled_box(), tmp.path().join("x"));
    let (scene, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let first = ["run", scene, "--threads", "1", "--steps", "200", "--checkpoint-every", "100", "--out", o];
    let res = polydem(&first).output().unwrap();
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    let ckpt = out.join("checkpoint.bin");
    let bytes = std::fs::read(&ckpt).unwrap();

    let res = polydem(&["run", scene, "--out", o]).output().unwrap();
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(err.contains(o) && err.contains("--overwrite") && err.contains("--restart"), "{err}");
    assert_eq!(std::fs::read(&ckpt).unwrap(), bytes, "a refused run changed the checkpoint");

    // 30000 steps (some 5 s here), the first checkpoint due at step 20000
    let replace =
        ["run", scene, "--threads", "1", "--steps", "30000", "--checkpoint-every", "20000", "--overwrite", "--out", o];
    let (mut child, _stderr, head) = start(&replace);
    assert!(head.contains("output in"), "the replacing run did not start: {head}");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(std::fs::read(&ckpt).unwrap(), bytes, "the replacing run removed the checkpoint");
    assert!(child.try_wait().unwrap().is_none(), "the replacing run ended early: {head}");
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(std::fs::read(&ckpt).unwrap(), bytes, "the checkpoint after the kill");
    let manifest: Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(manifest["kept"], serde_json::json!(["checkpoint.bin"]), "{manifest}");
    assert!(!out.join("summary.json").exists(), "the replaced run's summary is still there");

    let res = polydem(&["run", scene, "--threads", "1", "--steps", "300", "--restart", ckpt.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    assert_eq!(summary(&out)["steps"], 300);
    // the checkpoint it restarted from is the restarted run's own
    let manifest: Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert!(manifest.get("kept").is_none(), "{manifest}");
    assert!(manifest["files"].as_array().unwrap().contains(&"checkpoint.bin".into()), "{manifest}");
}

/// A restart after its time series was cut short, or deleted, says which rows are lost and
/// records the gap in `run.json`, then goes on.
#[test]
fn a_restart_after_a_torn_or_deleted_series_says_which_rows_are_lost() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, out) = (fixture("tests/fixtures/scenes/tiny-box.toml"), tmp.path().join("x"));
    let (scene, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let ckpt = out.join("checkpoint.bin");
    let c = ckpt.to_str().unwrap();
    // rows every 10 steps, the checkpoint at the end
    let res = polydem(&["run", scene, "--steps", "20", "--checkpoint-every", "20", "--out", o]).output().unwrap();
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    let path = out.join("series.csv");
    let full = std::fs::read(&path).unwrap();
    std::fs::write(&path, &full[..full.len() - 30]).unwrap();
    let res = polydem(&["run", scene, "--steps", "30", "--checkpoint-every", "30", "--restart", c]).output().unwrap();
    let err = text(&res.stderr);
    assert!(res.status.success(), "stderr: {err}");
    assert!(err.contains("warning:") && err.contains("series.csv` ends at step 10"), "{err}");
    assert!(err.contains("rows after step 10 up to step 20 are lost"), "{err}");
    let rows: Vec<String> = series(&out).into_iter().map(|r| r.split(',').next().unwrap().to_string()).collect();
    assert_eq!(rows, ["step", "0", "10", "30"]);

    std::fs::remove_file(&path).unwrap();
    let res = polydem(&["run", scene, "--steps", "40", "--restart", c]).output().unwrap();
    let err = text(&res.stderr);
    assert!(res.status.success(), "stderr: {err}");
    assert!(err.contains("series.csv` is missing or holds no rows") && err.contains("rows up to step 30"), "{err}");
    let manifest: Value = serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    let gaps = serde_json::json!([
        { "file": "series.csv", "after": 10, "to": 20, "restart": 20 },
        { "file": "series.csv", "after": null, "to": 30, "restart": 30 },
    ]);
    assert_eq!(manifest["gaps"], gaps, "{manifest}");
}

#[test]
fn damaged_and_foreign_checkpoints_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // the scene key instead of the flag
    let scene = dir.join("walled-box.toml");
    let toml = std::fs::read_to_string(walled_box()).unwrap();
    std::fs::write(&scene, toml.replace("interval = 500", "interval = 500\ncheckpoint_interval = 100")).unwrap();
    let (scene, out) = (scene.to_str().unwrap(), dir.join("a"));
    let res = polydem(&["run", scene, "--steps", "250", "--out", out.to_str().unwrap()]).output().unwrap();
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    let good = std::fs::read(out.join("checkpoint.bin")).unwrap();

    let refused = |scene: &str, bytes: &[u8], extra: &[&str], why: &str| {
        let path = dir.join("bad.bin");
        std::fs::write(&path, bytes).unwrap();
        let fresh = dir.join("fresh");
        let mut args = vec!["run", scene, "--restart", path.to_str().unwrap(), "--out", fresh.to_str().unwrap()];
        args.extend(extra);
        let res = polydem(&args).output().unwrap();
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{why}: stderr {err}");
        assert!(err.contains("--restart") && err.contains(why), "{why}: stderr {err}");
        assert!(!fresh.exists(), "{why}: nothing is written");
    };
    refused(scene, &good[..good.len() / 2], &[], "truncated");
    refused(scene, &good[..20], &[], "truncated");
    let mut flipped = good.clone();
    flipped[good.len() / 3] ^= 1;
    refused(scene, &flipped, &[], "corrupted");
    refused(scene, b"step,time\n1,2\n", &[], "not a polydem checkpoint");
    refused(scene, &good, &["--steps", "100"], "past this run's end at step 100");
    let other = fixture("tests/fixtures/scenes/tiny-box.toml");
    refused(other.to_str().unwrap(), &good, &[], "belongs to another scene");
    let stiffer = dir.join("stiffer.toml");
    std::fs::write(&stiffer, toml.replace("kn = 2000.0", "kn = 2500.0")).unwrap();
    refused(stiffer.to_str().unwrap(), &good, &[], "belongs to another scene");

    // the good one restarts, appending to the run's own folder by default
    let ckpt = out.join("checkpoint.bin");
    let res = polydem(&["run", scene, "--steps", "300", "--restart", ckpt.to_str().unwrap()]).output().unwrap();
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    assert_eq!(summary(&out)["steps"], 300);
    let rows: Vec<String> = series(&out).into_iter().map(|r| r.split(',').next().unwrap().to_string()).collect();
    assert_eq!(rows, ["step", "0", "250", "300"], "series.csv rows");
}

fn build(scene: &Path, integrator: &str, neighbor: &str) -> Simulation {
    let text = std::fs::read_to_string(scene).unwrap();
    let text = text.replace("integrator = \"symplectic-euler\"", &format!("integrator = \"{integrator}\""));
    let ov = Overrides { neighbor: Some(neighbor.into()), ..Default::default() };
    Scene::parse(&text, scene.parent().unwrap().into(), "restart").unwrap().build(&ov).unwrap().sim
}

#[test]
fn chunked_and_restored_runs_match_one_advance() {
    let steps = 600;
    for integrator in ["symplectic-euler", "velocity-verlet"] {
        for neighbor in ["single-grid", "dynamic"] {
            let mut whole = build(&walled_box(), integrator, neighbor);
            whole.advance(steps).unwrap();
            // irregular chunks, and a trip through the checkpoint's bytes into a fresh build
            let mut sim = build(&walled_box(), integrator, neighbor);
            let fingerprint = sim.fingerprint();
            for n in [1, 2, 3, 50, 7] {
                sim.advance(n).unwrap();
            }
            // a run asked to stop (as by a signal) before the forces of its 41st step of this call
            let asked = std::cell::Cell::new(0);
            sim.advance_until(1000, || {
                asked.set(asked.get() + 1);
                asked.get() == 41
            })
            .unwrap();
            assert_eq!(sim.steps(), 63 + 41);
            sim.advance(96).unwrap();
            let c = Checkpoint { fingerprint, scene: "restart".into(), wall_seconds: 0.0, state: sim.snapshot() };
            let mut restored = build(&walled_box(), integrator, neighbor);
            assert_eq!(restored.fingerprint(), fingerprint);
            restored.restore(Checkpoint::decode(&c.encode()).unwrap().state).unwrap();
            for sim in [&mut sim, &mut restored] {
                for n in [1, 99, 4, 296] {
                    sim.advance(n).unwrap();
                }
                assert_eq!(sim.steps(), steps);
                assert_eq!(sim.state_hash(), whole.state_hash(), "{integrator}, {neighbor}");
                assert_eq!(sim.contact_pairs(), whole.contact_pairs(), "{integrator}, {neighbor}");
            }
        }
    }
}

/// A run stopped after step 30's output with its checkpoint at step 20 (its `.pvd` already
/// naming step 30, and a later step whose file is gone) and restarted to step 40 leaves the
/// particle files and the `.pvd` of the run that never stopped, byte for byte; restarted with
/// legacy files instead, its `.pvd` keeps the steps up to the checkpoint and names no other.
#[test]
fn a_restart_keeps_the_collection_up_to_its_checkpoint() {
    let scene = |format: &str| {
        let path = fixture("tests/fixtures/scenes/tiny-box.toml");
        let text = std::fs::read_to_string(&path)
            .unwrap()
            .replace("[output]\n", &format!("[output]\ncheckpoint_interval = 20\nparticle_format = \"{format}\"\n"));
        Scene::parse(&text, path.parent().unwrap().into(), "tiny-box").unwrap()
    };
    let steps = |n| Overrides { steps: Some(n), ..Default::default() };
    let listing = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir.join("vtk"))
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        v.sort();
        v
    };
    let pvd = |dir: &Path| std::fs::read_to_string(dir.join("particles.pvd")).unwrap();
    let whole = tempfile::tempdir().unwrap();
    run_in(scene("vtu").build(&steps(40)).unwrap(), whole.path(), None).unwrap();
    assert_eq!(listing(whole.path()).len(), 5);
    assert_eq!(pvd(whole.path()).matches("<DataSet ").count(), 5);

    let stopped = || {
        let dir = tempfile::tempdir().unwrap();
        run_in(scene("vtu").build(&steps(20)).unwrap(), dir.path(), None).unwrap();
        let late = "vtk/tiny-box_000000030.vtu";
        std::fs::copy(whole.path().join(late), dir.path().join(late)).unwrap();
        std::fs::copy(whole.path().join("particles.pvd"), dir.path().join("particles.pvd")).unwrap();
        dir
    };
    let restart = |dir: &Path, format: &str| {
        let mut built = scene(format).build(&steps(40)).unwrap();
        let resumed = polydem::checkpoint::resume(&dir.join("checkpoint.bin"), &mut built).unwrap();
        assert_eq!(resumed.step, 20);
        run_in(built, dir, Some(resumed)).unwrap();
    };
    let split = stopped();
    restart(split.path(), "vtu");
    assert_eq!(listing(split.path()), listing(whole.path()));
    for name in listing(whole.path()) {
        let file = format!("vtk/{name}");
        assert_eq!(std::fs::read(split.path().join(&file)).unwrap(), std::fs::read(whole.path().join(&file)).unwrap());
    }
    assert_eq!(pvd(split.path()), pvd(whole.path()));

    let legacy = stopped();
    restart(legacy.path(), "legacy");
    let names: Vec<String> = [0, 10, 20].iter().map(|s| format!("tiny-box_{s:09}.vtu")).collect();
    let mut files = names.clone();
    files.extend([30, 40].iter().map(|s| format!("tiny-box_{s:09}.vtk")));
    assert_eq!(listing(legacy.path()), files);
    let all = pvd(whole.path());
    let kept: Vec<&str> = all.lines().filter(|l| names.iter().any(|n| l.contains(n.as_str()))).collect();
    let text = pvd(legacy.path());
    assert_eq!(text.lines().filter(|l| l.contains("<DataSet ")).collect::<Vec<_>>(), kept, "{text}");
}
