//! Running the `polydem` binary from a test: the scene fixtures, the call, its text.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `tests/fixtures/scenes/<name>`.
pub fn scene(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes").join(name)
}

/// `polydem ARGS`, run to its end.
pub fn polydem(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_polydem")).args(args).output().expect("polydem runs")
}

/// A process's output as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}
