//! A run folder holds one run: its `run.json` names the scene (and its fingerprint and seeds),
//! each session's command line, polydem version, commit and start, and every file the run
//! wrote. A run into a folder that holds another run's files is refused with exit code 2,
//! naming the folder, what it holds, `--restart` and `--overwrite`, and changes nothing there;
//! `--overwrite` removes exactly the files the manifest lists; a restart into a folder of
//! another scene is refused. (The checkpoint a replacing run keeps until it has its own:
//! `tests/restart.rs`.)

mod common;

use common::cli::{polydem, scene, text};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

/// `polydem run SCENE --out OUT EXTRA...`, which must succeed.
fn run_ok(scene_file: &str, out: &Path, extra: &[&str]) {
    let path = scene(scene_file);
    let res = polydem(&[&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()], extra].concat());
    assert!(res.status.success(), "{scene_file}: stderr {}", text(&res.stderr));
}

fn manifest(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).expect("run.json")).unwrap()
}

/// The manifest's list of the run's files.
fn listed(out: &Path) -> BTreeSet<String> {
    manifest(out)["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap().to_string()).collect()
}

/// Every file under `dir` (relative, `/`-separated) with its bytes.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut found = Vec::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().map(Result::unwrap) {
            if e.path().is_dir() {
                dirs.push(e.path());
            } else {
                let rel = e.path().strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/");
                found.push((rel, std::fs::read(e.path()).unwrap()));
            }
        }
    }
    found.sort();
    found
}

fn names(dir: &Path) -> BTreeSet<String> {
    files(dir).into_iter().map(|f| f.0).collect()
}

#[test]
fn the_manifest_names_the_scene_the_session_and_every_file_the_run_wrote() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    run_ok("tiny-box.toml", &out, &["--checkpoint-every", "10", "--write-state", "--threads", "1"]);
    let m = manifest(&out);
    assert_eq!(m["scene"], "tiny-box");
    let fingerprint = m["fingerprint"].as_str().unwrap();
    assert!(fingerprint.len() == 16 && fingerprint.chars().all(|c| c.is_ascii_hexdigit()), "{m}");
    assert_eq!(m["seeds"], serde_json::json!([3]), "the lattice block's seed");
    let sessions = m["sessions"].as_array().unwrap();
    assert_eq!(sessions.len(), 1);
    let s = &sessions[0];
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    assert!(!s["commit"].as_str().unwrap().is_empty(), "{s}");
    let line: Vec<&str> = s["command_line"].as_array().unwrap().iter().map(|a| a.as_str().unwrap()).collect();
    assert_eq!(&line[1..3], ["run", scene("tiny-box.toml").to_str().unwrap()], "{s}");
    assert!(line.contains(&"--write-state"), "{s}");
    let started = s["started"].as_str().unwrap();
    assert!(started.len() == 20 && started.ends_with('Z') && started.as_bytes()[10] == b'T', "{started}");
    assert_eq!((s["from_step"].as_u64(), s["output_interval"].as_u64()), (Some(0), Some(10)));
    // exactly the run's files, every one of them
    let mut written = names(&out);
    assert!(written.remove("run.json"));
    assert_eq!(listed(&out), written);
    for f in ["summary.json", "series.csv", "checkpoint.bin", "state.csv"] {
        assert!(written.contains(f), "{f}: {written:?}");
    }
    assert_eq!(written.iter().filter(|f| f.starts_with("vtk/")).count(), 3, "{written:?}");

    // a restart adds its session and goes on with the list
    let ckpt = out.join("checkpoint.bin");
    let path = scene("tiny-box.toml");
    let res = polydem(&["run", path.to_str().unwrap(), "--steps", "30", "--restart", ckpt.to_str().unwrap()]);
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    let m = manifest(&out);
    assert_eq!(m["sessions"].as_array().unwrap().len(), 2);
    assert_eq!(m["sessions"][1]["from_step"], 20);
    let mut written = names(&out);
    written.remove("run.json");
    assert_eq!(listed(&out), written, "the continued run's final state is gone with its listing");
    assert!(!written.contains("state.csv"));
    assert_eq!(written.iter().filter(|f| f.starts_with("vtk/")).count(), 4, "{written:?}");
}

#[test]
fn a_run_into_a_folder_that_holds_another_run_is_refused_and_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let o = out.to_str().unwrap();
    run_ok("tiny-box.toml", &out, &["--checkpoint-every", "10"]);
    let before = files(&out);
    // the same scene again, and another scene
    for other in ["tiny-box.toml", "tiny-gas.toml"] {
        let path = scene(other);
        let res = polydem(&["run", path.to_str().unwrap(), "--out", o]);
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{other}: {err}");
        assert!(err.contains(&format!("`{o}` holds another run")), "{other}: {err}");
        assert!(
            err.contains("scene `tiny-box`") && err.contains("summary.json") && err.contains("vtk/ (3 files)"),
            "{err}"
        );
        assert!(err.contains(&format!("--restart {}", out.join("checkpoint.bin").display())), "{err}");
        assert!(err.contains("--overwrite"), "{err}");
        assert!(files(&out) == before, "{other}: a refused run changed the folder");
    }
    // a restart into it of another scene's checkpoint
    let gas = tmp.path().join("gas");
    run_ok("tiny-gas.toml", &gas, &["--checkpoint-every", "5"]);
    let path = scene("tiny-gas.toml");
    let ckpt = gas.join("checkpoint.bin");
    let res = polydem(&["run", path.to_str().unwrap(), "--restart", ckpt.to_str().unwrap(), "--out", o]);
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(err.contains(&format!("`{o}` holds a run of another scene")), "{err}");
    assert!(files(&out) == before, "a refused restart changed the folder");

    // polydem outputs without a run.json (an older polydem's folder): refused, --overwrite too
    std::fs::remove_file(out.join("run.json")).unwrap();
    let path = scene("tiny-box.toml");
    for extra in [&[][..], &["--overwrite"]] {
        let res = polydem(&[&["run", path.to_str().unwrap(), "--out", o][..], extra].concat());
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{extra:?}: {err}");
        assert!(err.contains("holds the outputs of a run without a run.json") && err.contains("series.csv"), "{err}");
    }
    // files that are not polydem's are no run: the folder is used, and they stay
    let mine = tmp.path().join("mine");
    std::fs::create_dir_all(mine.join("vtk")).unwrap();
    std::fs::write(mine.join("notes.txt"), "mine").unwrap();
    run_ok("tiny-box.toml", &mine, &[]);
    assert_eq!(std::fs::read_to_string(mine.join("notes.txt")).unwrap(), "mine");
}

#[test]
fn overwrite_removes_exactly_the_files_the_manifest_lists() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    // 20 steps: VTK at 10 and 20, a checkpoint, the final state
    run_ok("tiny-box.toml", &out, &["--checkpoint-every", "10", "--write-state"]);
    let first = listed(&out);
    // files that are not the run's, beside its own and among its VTK files
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join("vtk/mine.txt"), "mine too").unwrap();
    // another scene, without a checkpoint or a final state
    run_ok("tiny-gas.toml", &out, &["--overwrite"]);
    let second = listed(&out);
    assert_eq!(manifest(&out)["scene"], "tiny-gas");
    let mut left = names(&out);
    assert!(left.remove("run.json"));
    assert!(left.remove("notes.txt") && left.remove("vtk/mine.txt"), "files not the run's were removed");
    assert_eq!(left, second, "the folder holds the new run's files and only those");
    assert!(first.difference(&second).all(|f| !out.join(f).exists()), "the old run's files are gone");
    assert!(
        first.contains("checkpoint.bin") && !out.join("checkpoint.bin").exists(),
        "the run ended: no kept checkpoint"
    );
    assert!(manifest(&out).get("kept").is_none());
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["scene"], "tiny-gas");
}
