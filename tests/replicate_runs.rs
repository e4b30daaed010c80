//! Replicates without copying files: `run --seed K` is the scene with `seed = K` in every
//! generated `[[init]]` block, and `run --replicates R` runs R of them (seeds K..K+R−1) into
//! `DIR/rep-1..R` and takes the statistics of every probe column across them, the same as
//! `polydem replicates` on their CSVs.

mod common;

use common::cli::{polydem, text};
use serde_json::Value;
use std::path::{Path, PathBuf};

fn json(path: &Path) -> Value {
    let s = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&s).unwrap()
}

/// `tiny-box` (a lattice block with `seed = 3`, explicit particles) with a segregation probe,
/// written to `dir`; `seed` replaces the block's seed.
fn scene(dir: &Path, file: &str, seed: u64) -> PathBuf {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes/tiny-box.toml");
    let text = std::fs::read_to_string(base).unwrap();
    assert!(text.contains("seed = 3\n"), "the fixture's seed moved");
    let text = text.replace("seed = 3\n", &format!("seed = {seed}\n")).replace("steps = 20", "steps = 40")
        + "\n[[probe]]\nkind = \"segregation\"\nname = \"seg\"\nsmall = \"sand\"\nlarge = \"glass\"\n";
    let path = dir.join(file);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn seed_flag_is_the_scene_with_that_seed_in_every_generated_block() {
    let tmp = tempfile::tempdir().unwrap();
    let (base, seven) = (scene(tmp.path(), "base.toml", 3), scene(tmp.path(), "seven.toml", 7));
    let run = |scene: &Path, out: &str, extra: &[&str]| {
        let out = tmp.path().join(out);
        let mut args = vec!["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap(), "--threads", "1"];
        args.extend_from_slice(extra);
        let res = polydem(&args);
        assert!(res.status.success(), "{}", text(&res.stderr));
        (json(&out.join("summary.json"))["state_hash"].clone(), json(&out.join("run.json"))["seeds"].clone())
    };
    let edited = run(&seven, "edited", &[]);
    let flagged = run(&base, "flagged", &["--seed", "7"]);
    assert_eq!(flagged, edited);
    assert_eq!(flagged.1, serde_json::json!([7]));
    let own = run(&base, "own", &[]);
    assert_ne!(own.0, flagged.0, "another seed, another packing");

    // nothing to seed: refused by name
    let fixed = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes/blowup.toml");
    let res =
        polydem(&["run", fixed.to_str().unwrap(), "--seed", "2", "--out", tmp.path().join("x").to_str().unwrap()]);
    assert_eq!(res.status.code(), Some(2), "{}", text(&res.stderr));
    assert!(text(&res.stderr).contains("`--seed`"), "{}", text(&res.stderr));
    assert!(!tmp.path().join("x").exists(), "nothing is written");
}

#[test]
fn replicates_run_into_numbered_folders_and_give_the_statistics_of_every_probe_column() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = scene(tmp.path(), "s.toml", 3);
    let dir = tmp.path().join("batch");
    let (s, d) = (scene.to_str().unwrap(), dir.to_str().unwrap());
    let res = polydem(&["run", s, "--replicates", "3", "--seed", "5", "--out", d, "--threads", "2"]);
    let err = text(&res.stderr);
    assert!(res.status.success(), "{err}");
    assert!(err.contains("3 replicates") && err.contains("seeds 5..=7"), "{err}");
    let mut hashes = Vec::new();
    for (r, seed) in [(1, 5), (2, 6), (3, 7)] {
        let rep = dir.join(format!("rep-{r}"));
        assert_eq!(json(&rep.join("run.json"))["seeds"], serde_json::json!([seed]));
        let summary = json(&rep.join("summary.json"));
        assert_eq!(summary["status"], "ok");
        hashes.push(summary["state_hash"].clone());
        // each is the run `--seed` gives, whatever the threads
        let alone = tmp.path().join(format!("alone-{r}"));
        let a = alone.to_str().unwrap();
        let res = polydem(&["run", s, "--seed", &seed.to_string(), "--out", a, "--threads", "1"]);
        assert!(res.status.success(), "{}", text(&res.stderr));
        assert_eq!(json(&alone.join("summary.json"))["state_hash"], summary["state_hash"]);
    }
    assert!(hashes[0] != hashes[1] && hashes[1] != hashes[2], "the seeds differ: {hashes:?}");

    // every value column of the probe, as `polydem replicates` gives it
    let stats = dir.join("replicates");
    let files: Vec<String> =
        (1..=3).map(|r| dir.join(format!("rep-{r}/probe-seg.csv")).display().to_string()).collect();
    for column in ["mean_small", "mean_large", "x_small", "s_max", "S", "s"] {
        let mut args = vec!["replicates"];
        args.extend(files.iter().map(String::as_str));
        args.extend(["--column", column]);
        let res = polydem(&args);
        assert!(res.status.success(), "{}", text(&res.stderr));
        let table = std::fs::read_to_string(stats.join(format!("seg-{column}.csv"))).unwrap();
        assert_eq!(table, text(&res.stdout), "{column}");
    }
    let last = std::fs::read_to_string(stats.join("last-step.csv")).unwrap();
    assert_eq!(last.lines().count(), 7, "{last}");
    assert!(last.lines().nth(5).unwrap().starts_with("seg,S,,40,"), "{last}");
    let out = text(&res.stdout);
    assert!(out.contains("seg S: ") && out.contains("over 3 runs"), "{out}");

    // the batch again: the folders hold runs, refused before anything runs; --overwrite replaces them
    let res = polydem(&["run", s, "--replicates", "3", "--seed", "5", "--out", d]);
    assert_eq!(res.status.code(), Some(2), "{}", text(&res.stderr));
    assert!(text(&res.stderr).contains("rep-1") && text(&res.stderr).contains("--overwrite"), "{}", text(&res.stderr));
    let res = polydem(&["run", s, "--replicates", "2", "--out", d, "--overwrite", "--threads", "1"]);
    assert!(res.status.success(), "{}", text(&res.stderr));
    assert_eq!(json(&dir.join("rep-2/run.json"))["seeds"], serde_json::json!([2]));

    // bad counts are refused by name
    for bad in ["1", "0"] {
        let res = polydem(&["run", s, "--replicates", bad, "--out", tmp.path().join("y").to_str().unwrap()]);
        assert_eq!(res.status.code(), Some(2), "{}", text(&res.stderr));
        assert!(text(&res.stderr).contains("`--replicates`"), "{}", text(&res.stderr));
    }
}
