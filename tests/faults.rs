//! A failing output write (a full disk, injected in process: `POLYDEM_FAIL_WRITE=N` fails
//! the N-th write of the run half-way). Failing each write of a small run in turn: the run
//! exits 1 naming the file, `summary.json` records the failure (unless the failed write was
//! the summary's own or the manifest's, which must list the summary first), and nothing is
//! torn: no temporary file is left, every snapshot, the checkpoint and the final state are
//! whole (those of the run without the fault), the time series holds whole rows, and
//! `run.json` lists every file in the folder. (Kills and signals: `tests/restart.rs`.)

mod common;

use common::cli::text;
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Command;

/// Every file under `dir`, relative and `/`-separated.
fn files(dir: &Path) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut dirs = vec![dir.to_path_buf()];
    while let Some(d) = dirs.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else { continue };
        for e in entries.map(Result::unwrap) {
            if e.path().is_dir() {
                dirs.push(e.path());
            } else {
                found.insert(e.path().strip_prefix(dir).unwrap().to_string_lossy().replace('\\', "/"));
            }
        }
    }
    found
}

/// The rows of a CSV file: whole lines only (the last ends the file), each split into cells.
fn rows(path: &Path, context: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.is_empty() || text.ends_with('\n'), "{context}: {} ends in a torn row", path.display());
    text.lines().map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn a_failing_write_exits_1_with_a_summary_and_leaves_nothing_torn() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes/tiny-box.toml");
    // 20 steps: rows and VTK files at 10 and 20, a checkpoint at each, the final state
    let run = |out: &Path, fail_at: Option<usize>| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_polydem"));
        c.args(["run", scene.to_str().unwrap(), "--threads", "1", "--checkpoint-every", "10", "--write-state"]);
        c.arg("--out").arg(out);
        if let Some(n) = fail_at {
            c.env("POLYDEM_FAIL_WRITE", n.to_string());
        }
        c.output().unwrap()
    };
    let reference = tmp.path().join("reference");
    assert!(run(&reference, None).status.success());
    let reference_rows = rows(&reference.join("series.csv"), "reference");

    let mut failed = BTreeSet::new();
    for n in 1.. {
        let out = tmp.path().join(format!("fail-{n}"));
        let context = format!("write {n} failing");
        let res = run(&out, Some(n));
        if res.status.success() {
            // past the run's last write
            assert!(n > 10, "{context}: the run wrote only {} files", n - 1);
            break;
        }
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(1), "{context}: {err}");
        assert!(err.contains("no space left on device (injected by POLYDEM_FAIL_WRITE"), "{context}: {err}");
        let path = err.split("i/o error writing `").nth(1).and_then(|e| e.split('`').next()).expect("the file named");
        let file = Path::new(path).strip_prefix(&out).unwrap().to_string_lossy().replace('\\', "/");
        failed.insert(file.clone());

        let written = files(&out);
        match std::fs::read_to_string(out.join("summary.json")) {
            Ok(s) => {
                let s: Value = serde_json::from_str(&s).unwrap();
                assert_eq!(s["status"], "failed", "{context}: {s}");
                assert!(s["error"].as_str().unwrap().contains(path), "{context}: {s}");
            }
            Err(_) => assert!(["summary.json", "run.json"].contains(&file.as_str()), "{context}: no summary.json"),
        }
        let temporary: Vec<&String> =
            written.iter().filter(|f| f.rsplit('/').next().unwrap().starts_with('.') || f.ends_with(".part")).collect();
        assert!(temporary.is_empty(), "{context}: temporary files left: {temporary:?}");
        if let Ok(m) = std::fs::read_to_string(out.join("run.json")) {
            let m: Value = serde_json::from_str(&m).unwrap();
            let listed: BTreeSet<String> =
                m["files"].as_array().unwrap().iter().map(|f| f.as_str().unwrap().into()).collect();
            let unlisted: Vec<&String> = written.iter().filter(|f| *f != "run.json" && !listed.contains(*f)).collect();
            assert!(unlisted.is_empty(), "{context}: files run.json does not list: {unlisted:?}");
        } else {
            assert!(written.is_empty(), "{context}: files without a run.json: {written:?}");
        }
        for f in written.iter().filter(|f| f.starts_with("vtk/") || *f == "state.csv") {
            let whole = std::fs::read(reference.join(f)).unwrap();
            assert!(std::fs::read(out.join(f)).unwrap() == whole, "{context}: {f} is torn");
        }
        if let Ok(bytes) = std::fs::read(out.join("checkpoint.bin")) {
            polydem::checkpoint::Checkpoint::decode(&bytes).unwrap_or_else(|e| panic!("{context}: checkpoint: {e}"));
        }
        if written.contains("series.csv") {
            let rows = rows(&out.join("series.csv"), &context);
            let steps = |r: &[Vec<String>]| r.iter().map(|c| (c[0].clone(), c.len())).collect::<Vec<_>>();
            assert!(steps(&reference_rows).starts_with(&steps(&rows)), "{context}: series.csv {rows:?}");
        }
    }
    for f in ["run.json", "series.csv", "checkpoint.bin", "state.csv", "summary.json"] {
        assert!(failed.contains(f), "no failing write of {f} among {failed:?}");
    }
    assert!(failed.iter().any(|f| f.starts_with("vtk/")), "no failing write of a VTK file among {failed:?}");
}
