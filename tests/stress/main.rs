//! The stress suite: the engine at the edges of its operating range. Every case either runs
//! correctly (what that means is asserted) or is stopped by the stability guard with a
//! diagnosis the case checks; none may end silently wrong. The measured figures are printed
//! (`cargo test --release --test stress -- --nocapture`).

#[path = "../common/mod.rs"]
mod common;

mod dense;
mod dt_ratio;
mod elastic_drift;
mod guards;
mod impact;
mod size_ratio;

use polydem::error::SceneError;
use polydem::scene::{Built, Overrides, Scene};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `tests/stress/scenes/<file>`.
pub fn scene_path(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/stress/scenes").join(file)
}

/// A stress scene (`tests/stress/scenes/<name>.toml`) as a table to patch with `common::set`.
pub fn scene_table(name: &str) -> toml::Table {
    let path = scene_path(&format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    text.parse().unwrap_or_else(|e| panic!("{name} is not valid TOML: {e}"))
}

/// Builds a (patched) scene; its files (CSV) are found next to the stress scenes.
pub fn try_build(t: &toml::Table, name: &str) -> Result<Built, SceneError> {
    let text = toml::to_string(t).expect("a TOML table serialises");
    Scene::parse(&text, scene_path(""), name)?.build(&Overrides::default())
}

pub fn build(t: &toml::Table, name: &str) -> Built {
    try_build(t, name).unwrap_or_else(|e| panic!("scene {name} does not build: {e}"))
}

/// `polydem run SCENE --out DIR` into a fresh folder: the folder, the process output and the
/// summary (when one was written).
pub fn run_cli(scene: &Path) -> (tempfile::TempDir, Output, Option<serde_json::Value>) {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let out = tmp.path().join("out");
    let res = Command::new(env!("CARGO_BIN_EXE_polydem"))
        .args(["run", scene.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .expect("polydem runs");
    let summary = std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .map(|s| serde_json::from_str(&s).expect("summary.json is JSON"));
    (tmp, res, summary)
}

/// A patched scene written to a temporary file (for the command line).
pub fn scene_file(t: &toml::Table, dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, toml::to_string(t).unwrap()).unwrap();
    path
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
