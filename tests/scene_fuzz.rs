//! No input panics: valid scenes, randomly mutated (lines deleted, duplicated or swapped,
//! numbers replaced by hostile values, random bytes inserted), must parse and build to `Ok`
//! or `Err`, never panic; built scenes then run 5 steps without panicking either. A failing
//! case is kept in `scene_fuzz.proptest-regressions` (commit it) and replayed first on every
//! run; the mutated scenes and CSV files count how many mutants are still accepted, which must
//! be neither none nor all, so that both the error paths and the run are exercised.

use polydem::scene::{init, Overrides, Scene};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{FileFailurePersistence, TestRunner};
use std::cell::Cell;
use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// 200 cases by default; `POLYDEM_FUZZ_CASES=20000` for a longer hunt.
fn cases() -> u32 {
    std::env::var("POLYDEM_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(200)
}

/// Failures persist beside this file, as `tests/scene_fuzz.proptest-regressions`.
fn config() -> ProptestConfig {
    ProptestConfig {
        cases: cases(),
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("proptest-regressions"))),
        source_file: Some(file!()),
        ..ProptestConfig::default()
    }
}

/// Runs `case` on generated values (the persisted failures first) and counts the mutants it
/// accepts (`Ok(true)`): a count of none or all would mean the mutations never reach one of
/// the two paths.
fn fuzz<S: Strategy>(what: &str, strategy: S, case: impl Fn(S::Value) -> Result<bool, TestCaseError>) {
    let (accepted, total) = (Cell::new(0u32), Cell::new(0u32));
    let result = TestRunner::new(config()).run(&strategy, |v| {
        let ok = case(v)?;
        total.set(total.get() + 1);
        accepted.set(accepted.get() + u32::from(ok));
        Ok(())
    });
    if let Err(e) = result {
        panic!("{what}: {e}");
    }
    let (accepted, total) = (accepted.get(), total.get());
    eprintln!("{what}: {accepted} of {total}");
    assert!(0 < accepted && accepted < total, "{what}: {accepted} of {total}, want some but not all");
}

fn fixtures_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/scenes")
}

fn bases() -> Vec<String> {
    ["tiny-box.toml", "tiny-gas.toml", "tiny-random.toml"]
        .iter()
        .map(|f| std::fs::read_to_string(fixtures_dir().join(f)).unwrap())
        .collect()
}

#[derive(Clone, Debug)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    SwapLines(Index, Index),
    ReplaceNumber(Index, String),
    InsertBytes(Index, Vec<u8>),
}

fn hostile_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("0.0".to_string()),
        Just("-0.0".to_string()),
        Just("-1".to_string()),
        Just("-1e-3".to_string()),
        Just("nan".to_string()),
        Just("-nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("\"NaN\"".to_string()),
        Just("1e300".to_string()),
        Just("-1e300".to_string()),
        Just("1e-300".to_string()),
        Just("5e-324".to_string()),
        Just("1000000000".to_string()),
        Just("4294967296".to_string()),
        Just("9223372036854775807".to_string()),
        Just("-9223372036854775808".to_string()),
        Just("[]".to_string()),
        Just("true".to_string()),
        Just("\"x\"".to_string()),
        Just("{}".to_string()),
        (-1000i64..1000).prop_map(|v| v.to_string()),
        (-10.0f64..10.0).prop_map(|v| format!("{v:?}")),
        (1e-6f64..1e-2).prop_map(|v| format!("{v:e}")),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => any::<Index>().prop_map(Mutation::DuplicateLine),
        1 => (any::<Index>(), any::<Index>()).prop_map(|(a, b)| Mutation::SwapLines(a, b)),
        3 => (any::<Index>(), hostile_number()).prop_map(|(i, s)| Mutation::ReplaceNumber(i, s)),
        1 => (any::<Index>(), prop::collection::vec(any::<u8>(), 1..6))
            .prop_map(|(i, b)| Mutation::InsertBytes(i, b)),
    ]
}

/// Byte ranges of the numbers in `text` (a digit run with sign, point, exponent, `_`).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || ((b[i] == b'-' || b[i] == b'+') && i + 1 < b.len() && b[i + 1].is_ascii_digit());
        let after_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !after_word {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || matches!(b[i], b'.' | b'e' | b'E' | b'_')
                    || ((b[i] == b'-' || b[i] == b'+') && matches!(b[i - 1], b'e' | b'E')))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, muts: &[Mutation]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for m in muts {
        let s = String::from_utf8_lossy(&bytes).into_owned();
        let mut lines: Vec<String> = s.lines().map(str::to_string).collect();
        match m {
            Mutation::DeleteLine(i) if !lines.is_empty() => {
                lines.remove(i.index(lines.len()));
            }
            Mutation::DuplicateLine(i) if !lines.is_empty() => {
                let k = i.index(lines.len());
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            Mutation::SwapLines(a, b) if !lines.is_empty() => {
                let (a, b) = (a.index(lines.len()), b.index(lines.len()));
                lines.swap(a, b);
            }
            Mutation::ReplaceNumber(i, v) => {
                let spans = number_spans(&s);
                if !spans.is_empty() {
                    let (a, b) = spans[i.index(spans.len())];
                    bytes = [&s.as_bytes()[..a], v.as_bytes(), &s.as_bytes()[b..]].concat();
                    continue;
                }
            }
            Mutation::InsertBytes(i, extra) => {
                let k = i.index(bytes.len() + 1);
                bytes.splice(k..k, extra.iter().copied());
                continue;
            }
            _ => {}
        }
        bytes = (lines.join("\n") + "\n").into_bytes();
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Parses and builds; runs 5 steps when the scene builds. Panics propagate to the caller.
fn parse_build_step(text: &str) -> Result<(), String> {
    let scene = Scene::parse(text, fixtures_dir(), "fuzz").map_err(|e| e.to_string())?;
    let mut built = scene.build(&Overrides::default()).map_err(|e| e.to_string())?;
    if std::env::var_os("POLYDEM_FUZZ_VERBOSE").is_some() {
        eprintln!("fuzz: built {} particles", built.sim.particles().len());
    }
    if built.sim.particles().len() <= 20_000 {
        for _ in 0..5 {
            if built.sim.step().is_err() {
                break;
            }
        }
    }
    Ok(())
}

/// Whether the scene built; a panic fails the case.
fn no_panic(text: &str) -> Result<bool, TestCaseError> {
    let r = catch_unwind(AssertUnwindSafe(|| parse_build_step(text)));
    prop_assert!(r.is_ok(), "panicked on this scene:\n{text}");
    Ok(matches!(r, Ok(Ok(()))))
}

#[test]
fn the_base_scenes_are_valid() {
    for (k, text) in bases().iter().enumerate() {
        let s = Scene::parse(text, fixtures_dir(), "base").unwrap();
        s.build(&Overrides::default()).unwrap_or_else(|e| panic!("base scene {k}: {e}"));
    }
}

#[test]
fn number_spans_finds_the_numbers() {
    let s = "a = [0.0, -1e-3, 25]\nname2 = \"x\"\nkn = 1_000.5\n";
    let got: Vec<&str> = number_spans(s).iter().map(|&(a, b)| &s[a..b]).collect();
    assert_eq!(got, ["0.0", "-1e-3", "25", "1_000.5"]);
}

#[test]
fn mutated_scenes_never_panic() {
    let strategy = (0usize..3, prop::collection::vec(mutation(), 1..5));
    let bases = bases();
    fuzz("mutated scenes that still build", strategy, |(base, muts)| no_panic(&apply(&bases[base], &muts)));
}

#[test]
fn mutated_csv_never_panics() {
    let csv = "# a comment\nx,y,z,radius,species,vx,vy,vz,wx,wy,wz\n\
               0.001,0.002,0.003,0.0005,glass,0.1,0,0,0,0,1\n\
               0.004,0.005,0.006,0.0004,glass,0,0.2,0,0,1,0\n";
    let def = init::SpeciesDef {
        index: 0,
        name: "glass".into(),
        radius: init::RadiusLaw::Fixed(0.0005),
        density: 2500.0,
        fixed: false,
    };
    let by_name: HashMap<String, init::SpeciesDef> = [("glass".to_string(), def.clone())].into();
    fuzz("mutated CSV files that still read", prop::collection::vec(mutation(), 1..5), |muts| {
        let text = apply(csv, &muts);
        let r = catch_unwind(AssertUnwindSafe(|| {
            init::read_csv(&text, "p.csv", &by_name, Some(&def), 1000, "init[0].file").map(|v| v.len())
        }));
        prop_assert!(r.is_ok(), "read_csv panicked on:\n{text}");
        Ok(matches!(r, Ok(Ok(_))))
    });
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn arbitrary_text_never_panics(text in "\\PC{0,200}") {
        no_panic(&text)?;
    }
}
