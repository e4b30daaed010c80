//! Limits checked before anything is allocated or written (issue 16, item 3): `check` prints
//! the estimates, and `run` refuses (exit 2, writing nothing) memory above what the process
//! may use, outputs above the free disk space and a thread count above the cap, at once.
//! The process limits are injected through the documented test hooks.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

fn scene() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes/tiny-box.toml")
}

/// `polydem ARGS` with the environment variables `env`.
fn polydem(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_polydem"));
    c.args(args).env_remove("POLYDEM_MEMORY_LIMIT").env_remove("POLYDEM_DISK_FREE");
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("polydem runs")
}

/// Runs the tiny box into a fresh folder with `env` and expects a refusal naming `key` and
/// `fragments`, with nothing written.
fn refused(extra: &[&str], env: &[(&str, &str)], key: &str, fragments: &[&str]) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let path = scene();
    let mut args = vec!["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let res = polydem(&args, env);
    let stderr = String::from_utf8_lossy(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.contains(&format!("`{key}`")), "stderr: {stderr}");
    for f in fragments {
        assert!(stderr.contains(f), "stderr lacks {f:?}: {stderr}");
    }
    assert!(!out.exists(), "wrote {}", out.display());
}

#[test]
fn check_json_prints_memory_steps_and_outputs() {
    let path = scene();
    let res = polydem(&["check", path.to_str().unwrap(), "--json"], &[("POLYDEM_MEMORY_LIMIT", "8000000000")]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", String::from_utf8_lossy(&res.stderr));
    let r: Value = serde_json::from_str(&String::from_utf8_lossy(&res.stdout)).unwrap();
    let particles = r["particles"].as_u64().unwrap();
    let memory = r["memory_bytes"].as_u64().unwrap();
    assert!(memory >= 27 * 160 && memory < particles * 100_000, "memory {memory}");
    assert_eq!(r["memory_limit"]["bytes"], 8_000_000_000u64);
    assert!(r["steps"].as_u64().unwrap() > 0);
    assert!(r["output"]["files"].as_u64().unwrap() >= 2);
    assert!(r["output"]["bytes"].as_u64().unwrap() >= particles * 96);
    let text = polydem(&["check", path.to_str().unwrap()], &[]);
    let stdout = String::from_utf8_lossy(&text.stdout);
    assert!(stdout.contains("estimated memory:") && stdout.contains("outputs:"), "{stdout}");
}

#[test]
fn memory_above_the_limit_is_refused_with_the_estimate() {
    refused(&[], &[("POLYDEM_MEMORY_LIMIT", "10000")], "init[0].region", &["of memory", "POLYDEM_MEMORY_LIMIT"]);
}

#[test]
fn outputs_above_the_free_space_are_refused() {
    refused(&[], &[("POLYDEM_DISK_FREE", "1000")], "output.interval", &["files", "more than the 1.0 kB"]);
}

#[test]
fn thread_count_above_the_cap_is_refused_at_once() {
    let t = Instant::now();
    refused(&["--threads", "100000"], &[], "--threads", &["limit of 1024"]);
    assert!(t.elapsed() < Duration::from_secs(5), "took {:?}", t.elapsed());
}
