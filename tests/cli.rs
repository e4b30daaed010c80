//! The `polydem` command line: outputs of `run`, overrides, determinism across thread counts
//! and neighbor strategies, `check` (text and JSON), and exit codes.

mod common;

use common::cli::{polydem, scene, text};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

/// Runs a scene into a fresh folder; returns the folder, the process output and the summary.
fn run(scene_file: &str, extra: &[&str]) -> (tempfile::TempDir, Output, Value) {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let path = scene(scene_file);
    let mut args = vec!["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let res = polydem(&args);
    let summary = std::fs::read_to_string(out.join("summary.json"))
        .unwrap_or_else(|e| panic!("no summary.json ({e}); stderr: {}", text(&res.stderr)));
    let json: Value = serde_json::from_str(&summary).expect("summary.json is JSON");
    (tmp, res, json)
}

fn hash(summary: &Value) -> String {
    summary["state_hash"].as_str().unwrap().to_string()
}

/// The steps `particles.pvd` lists, as (time, file) in its order.
fn pvd_entries(out: &Path) -> Vec<(f64, String)> {
    let pvd = std::fs::read_to_string(out.join("particles.pvd")).unwrap();
    assert!(pvd.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""), "{pvd}");
    assert!(pvd.ends_with("  </Collection>\n</VTKFile>\n"), "{pvd}");
    let attr = |tag: &str, name: &str| {
        tag.split(&format!(" {name}=\"")).nth(1).unwrap().split('"').next().unwrap().to_string()
    };
    pvd.split("<DataSet").skip(1).map(|t| (attr(t, "timestep").parse().unwrap(), attr(t, "file"))).collect()
}

/// The files of `out/vtk`, sorted.
fn vtk_dir(out: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(out.join("vtk")).unwrap().map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

#[test]
fn run_writes_summary_series_and_vtu_with_their_pvd() {
    let (tmp, res, s) = run("tiny-box.toml", &["--threads", "1"]);
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    let out = tmp.path().join("x");

    for key in [
        "steps",
        "sim_time",
        "wall_seconds",
        "stage_seconds",
        "particles",
        "neighbor_pairs",
        "contacts",
        "rebuilds",
        "kinetic_energy",
        "state_hash",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks `{key}`: {s}");
    }
    assert_eq!(s["status"], "ok");
    assert_eq!(s["steps"], 20);
    assert_eq!(s["particles"], 27);
    assert!(s["sim_time"].as_f64().unwrap() > 0.0);
    assert!(s["kinetic_energy"].as_f64().unwrap() > 0.0);
    let stages = s["stage_seconds"].as_object().expect("stage_seconds is an object");
    let mut names: Vec<&str> = stages.keys().map(String::as_str).collect();
    names.sort_unstable();
    assert_eq!(names, ["contact", "gas", "integrate", "neighbor", "output"]);
    assert!(stages.values().all(|v| v.as_f64().is_some_and(|t| t >= 0.0)));
    let h = hash(&s);
    assert_eq!(h.len(), 16, "state_hash `{h}`");
    assert!(h.chars().all(|c| c.is_ascii_hexdigit()), "state_hash `{h}`");
    assert!(text(&res.stdout).contains(&h), "stdout names the hash");

    // series.csv: a header and one row per output: the initial state, then interval 10 over 20 steps
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let lines: Vec<&str> = series.lines().collect();
    assert_eq!(lines.len(), 4, "series.csv:\n{series}");
    let header: Vec<&str> = lines[0].split(',').collect();
    assert!(header.iter().any(|c| c.contains("step")), "header: {}", lines[0]);
    for row in &lines[1..] {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), header.len(), "row `{row}`");
        assert!(cells.iter().all(|c| c.trim().parse::<f64>().is_ok()), "row `{row}`");
    }
    let steps: Vec<&str> = lines[1..].iter().map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(steps, ["0", "10", "20"]);

    // particle files, one per output, and the collection that lists each with its time
    let vtu = vtk_dir(&out);
    let names: Vec<String> = vtu.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["tiny-box_000000000.vtu", "tiny-box_000000010.vtu", "tiny-box_000000020.vtu"]);
    for f in &vtu {
        assert!(vtu_is_complete(&std::fs::read(f).unwrap()), "{} is incomplete", f.display());
    }
    let pvd = pvd_entries(&out);
    let files: Vec<String> = pvd.iter().map(|(_, f)| f.clone()).collect();
    assert_eq!(files, names.iter().map(|n| format!("vtk/{n}")).collect::<Vec<_>>());
    let times: Vec<f64> = lines[1..].iter().map(|r| r.split(',').nth(1).unwrap().parse().unwrap()).collect();
    assert_eq!(pvd.iter().map(|(t, _)| *t).collect::<Vec<_>>(), times, "the pvd's times are the series'");
    assert_eq!(times[0], 0.0);
    // serde_json's parser without `float_roundtrip` may be an ulp off
    let end = s["sim_time"].as_f64().unwrap();
    assert!((times[2] - end).abs() <= 1e-15 * end, "{} vs {end}", times[2]);
}

/// The first output is the initial state: series.csv's and a probe's first rows are those of
/// the scene as built, before any step.
#[test]
fn step_0_is_the_initial_state_in_the_series_and_the_probes() {
    let tmp = tempfile::tempdir().unwrap();
    let toml = std::fs::read_to_string(scene("tiny-box.toml")).unwrap()
        + "\n[[probe]]\nkind = \"segregation\"\nname = \"seg\"\nsmall = \"sand\"\nlarge = \"glass\"\n";
    let path = tmp.path().join("tiny-box.toml");
    std::fs::write(&path, &toml).unwrap();
    let out = tmp.path().join("x");
    let res = polydem(&["run", path.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));

    let built = polydem::scene::Scene::from_file(&path).unwrap().build(&Default::default()).unwrap();
    let p = built.sim.particles();
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let row: Vec<&str> = series.lines().nth(1).unwrap().split(',').collect();
    // no force has been evaluated yet: no contacts, pairs or list builds
    let initial = format!("0,0e0,{:e},{:e},0,0,0,0,0e0", p.kinetic_energy(), p.rotational_energy());
    assert_eq!(row[..9].join(","), initial, "series.csv:\n{series}");
    assert!(p.kinetic_energy() > 0.0);

    let mut want = Vec::new();
    built.plan.probes[0].read(&built.sim, &built.plan.free_species).write_rows(&mut want, 0, 0.0).unwrap();
    let probe = std::fs::read_to_string(out.join("probe-seg.csv")).unwrap();
    assert_eq!(probe.lines().nth(1).unwrap(), String::from_utf8(want).unwrap().trim_end(), "probe-seg.csv:\n{probe}");
    let steps: Vec<&str> = probe.lines().skip(1).map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(steps, ["0", "10", "20"]);
}

/// `output.particle_format = "legacy"` writes legacy VTK files and no collection; a fresh run
/// into a folder removes the particle files and the collection an earlier run left there.
#[test]
fn particle_format_legacy_writes_vtk_and_an_overwriting_run_clears_the_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let toml = std::fs::read_to_string(scene("tiny-box.toml")).unwrap();
    let legacy = tmp.path().join("legacy.toml");
    std::fs::write(&legacy, toml.replace("[output]\n", "[output]\nparticle_format = \"legacy\"\n")).unwrap();
    let vtu = tmp.path().join("vtu.toml");
    std::fs::write(&vtu, toml.replace("[output]\n", "[output]\nparticle_format = \"vtu\"\n")).unwrap();
    let out = tmp.path().join("x");
    let run = |scene: &Path, steps: &str| {
        let mut args = vec!["run", scene.to_str().unwrap(), "--steps", steps, "--out", out.to_str().unwrap()];
        if out.exists() {
            args.push("--overwrite");
        }
        let res = polydem(&args);
        assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    };
    // both scenes are named `tiny-box` (the `name` key), so their files share names
    let names = |ext: &str, steps: &[u64]| -> Vec<PathBuf> {
        steps.iter().map(|s| out.join(format!("vtk/tiny-box_{s:09}.{ext}"))).collect()
    };

    run(&vtu, "30");
    assert_eq!(vtk_dir(&out), names("vtu", &[0, 10, 20, 30]));
    run(&legacy, "20");
    assert_eq!(vtk_dir(&out), names("vtk", &[0, 10, 20]));
    assert!(!out.join("particles.pvd").exists(), "no collection of legacy files");
    for f in vtk_dir(&out) {
        assert!(vtk_is_complete(&std::fs::read(&f).unwrap()), "{} is incomplete", f.display());
    }
    run(&vtu, "10");
    assert_eq!(vtk_dir(&out), names("vtu", &[0, 10]));
    assert_eq!(pvd_entries(&out).len(), 2);
}

#[test]
fn steps_flag_overrides_the_scene() {
    let (_tmp, res, s) = run("tiny-box.toml", &["--steps", "7"]);
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    assert_eq!(s["steps"], 7);
    let dt = s["dt"].as_f64().unwrap();
    assert!((s["sim_time"].as_f64().unwrap() - 7.0 * dt).abs() < 1e-12 * dt);

    // zero steps: writes the initial state only
    let (tmp, res, s) = run("tiny-gas.toml", &["--steps", "0"]);
    assert!(res.status.success(), "stderr: {}", text(&res.stderr));
    assert_eq!(s["steps"], 0);
    assert_eq!(std::fs::read_dir(tmp.path().join("x/vtk")).unwrap().count(), 1);
}

#[test]
fn thread_count_does_not_change_the_result() {
    // ~5k particles: five 1024-particle chunks, so parallel stages really split
    let (_a, r1, s1) = run("threads-gas.toml", &["--threads", "1"]);
    let (_b, r2, s2) = run("threads-gas.toml", &["--threads", "2"]);
    assert!(r1.status.success(), "stderr: {}", text(&r1.stderr));
    assert!(r2.status.success(), "stderr: {}", text(&r2.stderr));
    assert!(s1["particles"].as_u64().unwrap() > 4 * 1024);
    assert_eq!(s1["steps"], 200);
    assert!(s1["contacts"].as_u64().unwrap() > 0, "no contacts: {s1}");
    assert_eq!(s1["threads"], 1);
    assert_eq!(s2["threads"], 2);
    assert_eq!(hash(&s1), hash(&s2));
    assert_eq!(s1["contacts"], s2["contacts"]);
    assert_eq!(s1["neighbor_pairs"], s2["neighbor_pairs"]);
    assert_eq!(s1["kinetic_energy"], s2["kinetic_energy"]);
}

#[test]
fn neighbor_strategy_does_not_change_the_result() {
    let (_a, r1, grid) = run("small-gas.toml", &[]);
    let (_b, r2, brute) = run("small-gas.toml", &["--neighbor", "brute-force"]);
    assert!(r1.status.success(), "stderr: {}", text(&r1.stderr));
    assert!(r2.status.success(), "stderr: {}", text(&r2.stderr));
    assert_eq!(grid["neighbor"], "single-grid");
    assert_eq!(brute["neighbor"], "brute-force");
    assert!(grid["contacts"].as_u64().unwrap() > 0, "no contacts: {grid}");
    assert_eq!(hash(&grid), hash(&brute));
    assert_eq!(grid["neighbor_pairs"], brute["neighbor_pairs"]);
}

#[test]
fn check_prints_the_derived_quantities() {
    let path = scene("tiny-random.toml");
    let res = polydem(&["check", path.to_str().unwrap()]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let out = text(&res.stdout);
    assert!(out.contains("particles: 65"), "{out}");
    // per species: count and volume fraction
    for name in ["grain", "bed"] {
        let line =
            out.lines().find(|l| l.starts_with(name)).unwrap_or_else(|| panic!("no line for species {name}:\n{out}"));
        let cells: Vec<&str> = line.split_whitespace().collect();
        assert!(cells[1].parse::<usize>().unwrap() > 0, "{line}");
        let phi: f64 = cells[2].parse().unwrap();
        assert!(phi > 0.0 && phi < 1.0, "{line}");
    }
    assert!(out.contains("phi"), "{out}");
    // per pair: tcoll and peak overlap; fixed pairs marked
    assert!(out.contains("tcoll"), "{out}");
    assert!(out.contains("peak overlap"), "{out}");
    for pair in ["grain–grain", "grain–bed", "bed–bed", "grain–floor"] {
        assert!(out.contains(pair), "no pair {pair}:\n{out}");
    }
    assert!(out.contains("never touch"), "{out}");
    assert!(out.contains("dt = "), "{out}");
    // nothing is written by check
    assert!(!Path::new("out/tiny-random").exists());
}

#[test]
fn check_json_parses() {
    let path = scene("tiny-box.toml");
    let res = polydem(&["check", path.to_str().unwrap(), "--json"]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let r: Value = serde_json::from_str(&text(&res.stdout)).expect("check --json prints JSON");
    assert_eq!(r["particles"], 27);
    assert_eq!(r["species"].as_array().unwrap().len(), 2);
    // 3 species pairs + 2 species × 2 walls
    let pairs = r["pairs"].as_array().unwrap();
    assert_eq!(pairs.len(), 7);
    for p in pairs {
        assert!(p["tcoll"].as_f64().unwrap() > 0.0);
        assert!(p["peak_overlap_ratio"].as_f64().unwrap() > 0.0);
    }
    let dt = r["dt"].as_f64().unwrap();
    let tmin = pairs
        .iter()
        .filter(|p| p["sets_dt"] == true)
        .map(|p| p["tcoll"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!((dt - tmin / 40.0).abs() < 1e-12 * dt, "dt {dt} vs tcoll {tmin} / 40");
    // the pair override on glass–sand is in effect
    let gs = pairs.iter().find(|p| p["between"][0] == "glass" && p["between"][1] == "sand").unwrap();
    assert_eq!(gs["restitution"], 0.7);
}

/// `polydem check` on a Hertz–Mindlin scene prints the model's collision time and peak overlap
/// at the estimated impact speed (C&O test 1: two glass spheres meeting at 20 m/s), and dt is
/// tcoll / 50 of them.
#[test]
fn check_prints_the_hertz_collision_time_and_peak_overlap() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/physics/co1_two_spheres_hertz.toml");
    let res = polydem(&["check", path.to_str().unwrap(), "--json"]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let r: Value = serde_json::from_str(&text(&res.stdout)).expect("check --json prints JSON");
    assert_eq!(r["contact_model"], "hertz-mindlin");
    assert_eq!(r["estimated_impact_speed"], 20.0);
    let p = &r["pairs"][0];
    assert!(p.get("kn").is_none(), "{p}");
    // Hertz at 20 m/s: E* = 2.5e10 Pa, R* = 5 mm, m* = 5.8643e-3 kg (the paper's 40.3 µs, 274.1 µm)
    let tcoll = p["tcoll"].as_f64().unwrap();
    assert!((tcoll / 40.34e-6 - 1.0).abs() < 1e-3, "tcoll {tcoll}");
    let peak = p["peak_overlap_ratio"].as_f64().unwrap() * 0.01;
    assert!((peak / 274.11e-6 - 1.0).abs() < 1e-3, "peak overlap {peak}");
    assert!((p["young_eff"].as_f64().unwrap() / 2.5e10 - 1.0).abs() < 1e-12, "{p}");
    assert!((r["dt"].as_f64().unwrap() - tcoll / 50.0).abs() < 1e-12 * tcoll);
    let res = polydem(&["check", path.to_str().unwrap()]);
    let out = text(&res.stdout);
    assert!(out.contains("contact model: hertz-mindlin"), "{out}");
    assert!(out.contains("E* (Pa)"), "{out}");
}

#[test]
fn a_run_that_blows_up_exits_1_and_still_writes_the_summary() {
    let (tmp, res, s) = run("blowup.toml", &[]);
    assert_eq!(res.status.code(), Some(1), "stderr: {}", text(&res.stderr));
    let err = text(&res.stderr);
    assert!(err.contains("step 1"), "stderr names the step: {err}");
    assert!(err.contains("particles 0 and 1"), "stderr names the particles: {err}");
    assert!(err.contains("overlap"), "{err}");
    assert_eq!(s["status"], "failed");
    assert!(s["error"].as_str().unwrap().contains("particles 0 and 1"));
    assert_eq!(s["steps"], 1);
    // the state where it stopped is written too, after the initial state
    assert_eq!(vtk_dir(&tmp.path().join("x")).len(), 2);
    let series = std::fs::read_to_string(tmp.path().join("x/series.csv")).unwrap();
    let steps: Vec<&str> = series.lines().skip(1).map(|r| r.split(',').next().unwrap()).collect();
    assert_eq!(steps, ["0", "1"], "{series}");
    // `check` saw it coming
    let path = scene("blowup.toml");
    let res = polydem(&["check", path.to_str().unwrap()]);
    assert_eq!(res.status.code(), Some(0));
    assert!(text(&res.stdout).contains("warning: glass–glass would overlap"), "{}", text(&res.stdout));
}

#[test]
fn bad_flags_exit_2() {
    let path = scene("tiny-gas.toml");
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let p = path.to_str().unwrap();
    let o = out.to_str().unwrap();

    let res = polydem(&["run", p, "--out", o, "--neighbor", "kd-tree"]);
    assert_eq!(res.status.code(), Some(2));
    assert!(text(&res.stderr).contains("`--neighbor`"), "{}", text(&res.stderr));
    assert!(!out.exists());

    // a binning named with the method is reported under the flag that named it
    for args in [&["run", p, "--out", o][..], &["bench", p, "--steps", "1", "--repeat", "1"]] {
        let res = polydem(&[args, &["--neighbor", "multi-grid:log4"]].concat());
        assert_eq!(res.status.code(), Some(2));
        assert!(text(&res.stderr).contains("`--neighbor`: unknown binning strategy `log4`"), "{}", text(&res.stderr));
        assert!(!out.exists());
    }

    let res = polydem(&["run", p, "--out", o, "--threads", "0"]);
    assert_eq!(res.status.code(), Some(2));
    assert!(text(&res.stderr).contains("`--threads`"), "{}", text(&res.stderr));
    assert!(!out.exists());

    let res = polydem(&["run", "no/such/scene.toml", "--out", o]);
    assert_eq!(res.status.code(), Some(2));
    assert!(text(&res.stderr).contains("cannot read the scene file"));
    assert!(!out.exists());
}

#[test]
fn bench_reports_every_strategy_and_the_list_ratios() {
    let tmp = tempfile::tempdir().unwrap();
    let json_path = tmp.path().join("bench.json");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lammps/l4_N3k.toml");
    let names = "single-grid,multi-grid,single-grid-paper,multi-grid-paper";
    let args = ["bench", path.to_str().unwrap(), "--neighbor", names, "--steps", "20", "--repeat", "1"];
    let res = polydem(&[&args[..], &["--json", json_path.to_str().unwrap()]].concat());
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let out = text(&res.stdout);
    assert!(out.contains("N_SG/N_MG (paper rule)") && out.contains("seed Eq. (3) predicts"), "{out}");
    // the split names what is timed: the integrator's passes run inside the contact stage
    assert!(out.contains("contact+kick ms") && out.contains("other ms") && !out.contains("integ ms"), "{out}");
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let strategies = report["strategies"].as_array().expect("one object per strategy");
    assert_eq!(strategies.len(), 4);
    let fields =
        ["neighbor", "particles", "seconds_per_step", "stage_seconds", "neighbor_pairs", "candidate_tests", "rebuilds"];
    for s in strategies {
        for key in fields.iter().chain(&["contacts", "state_hash"]) {
            assert!(s.get(key).is_some(), "bench JSON lacks `{key}`: {s}");
        }
        assert_eq!(s["state_hash"], strategies[0]["state_hash"], "strategies disagree: {report}");
        assert_eq!(s["particles"], 3022);
    }
    let ratios = report["list_ratios"].as_array().unwrap();
    let paper = ratios.iter().find(|r| r["rule"] == "paper").expect("paper-rule ratio");
    // lambda 4: the single grid's 3 R_max sphere holds many more small neighbors
    assert!(paper["measured"].as_f64().unwrap() > 4.0, "{paper}");
    assert!(paper["eq3_predicted"].as_f64().unwrap() > 4.0, "{paper}");
}

/// `bench --repeat R`: every timing carries its R repetitions, their median and minimum and
/// the order-statistic interval for the median with its confidence (0.75 for 3), the clocks
/// and the machine's load; `--repeat 0` is refused, and the default is 6.
#[test]
fn bench_json_carries_every_repeat_and_its_statistics() {
    let tmp = tempfile::tempdir().unwrap();
    let json_path = tmp.path().join("bench.json");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lammps/l4_N3k.toml");
    let args = ["bench", path.to_str().unwrap(), "--neighbor", "single-grid,multi-grid", "--steps", "10"];
    let res = polydem(&[&args[..], &["--repeat", "0"]].concat());
    assert_eq!(res.status.code(), Some(2));
    assert!(text(&res.stderr).contains("`--repeat`: must be at least 1"), "{}", text(&res.stderr));
    // six by default: the fewest repetitions whose [min, max] holds the median with 95% confidence
    let help = text(&polydem(&["bench", "--help"]).stdout);
    let repeat_help = help.split("--repeat").nth(1).and_then(|h| h.split("--json").next()).unwrap_or_default();
    assert!(repeat_help.contains("[default: 6]"), "{help}");
    let repeats = 3;
    let res = polydem(
        &[&args[..], &["--repeat", &repeats.to_string(), "--threads", "1", "--json", json_path.to_str().unwrap()]]
            .concat(),
    );
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let out = text(&res.stdout);
    assert!(out.contains("over 3 interleaved repetitions") && out.contains("wall ms/step"), "{out}");
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    assert!(report["clocks"]["cpu"].as_str().unwrap().contains("CLOCK_PROCESS_CPUTIME_ID"), "{report}");
    assert!(report["clocks"]["cpu_resolution_seconds"].as_f64().unwrap() <= 1e-6, "{report}");
    assert!(report["load_average_1min"]["before"].as_f64().is_some(), "{report}");
    let f = |v: &Value| v.as_f64().unwrap();
    for s in report["strategies"].as_array().unwrap() {
        assert_eq!(s["repeats"], repeats);
        for key in ["wall_per_step", "cpu_per_step", "build_wall", "build_cpu"] {
            let t = &s[key];
            let samples: Vec<f64> =
                t["samples"].as_array().unwrap_or_else(|| panic!("{key}: {s}")).iter().map(f).collect();
            assert_eq!(samples.len(), repeats, "{key}: {t}");
            let (median, min, [lo, hi]) = (f(&t["median"]), f(&t["min"]), [f(&t["interval"][0]), f(&t["interval"][1])]);
            assert!(samples.iter().all(|&x| x > 0.0 && x >= min) && samples.contains(&min), "{key}: {t}");
            assert!(min <= lo && lo <= median && median <= hi, "{key}: {t}");
            assert_eq!((lo, hi), (min, samples.iter().copied().fold(0.0, f64::max)), "3 repeats: [min, max]: {t}");
            assert!((f(&t["interval_confidence"]) - 0.75).abs() < 1e-12, "{key}: {t}");
        }
        // the keys the papers' scripts read are the summaries' minima and median
        assert_eq!(s["seconds_per_step"], s["wall_per_step"]["min"]);
        assert_eq!(s["median_seconds_per_step"], s["wall_per_step"]["median"]);
        assert_eq!(s["cpu_seconds_per_step"], s["cpu_per_step"]["min"]);
        assert_eq!(s["build_seconds"], s["build_wall"]["min"]);
        assert_eq!(s["build_cpu_seconds"], s["build_cpu"]["min"]);
    }
}

/// `bench --from`: a developed fluidized bed (a checkpoint at step 6000) is timed instead of
/// the initial pour, the gas stage among the split; the bench of N steps from the checkpoint
/// ends where the run continued for N + 1 steps from it does (the warm-up step is one of them).
#[test]
fn bench_starts_from_a_checkpoint_and_times_the_gas() {
    let tmp = tempfile::tempdir().unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/goldschmidt/goldschmidt-tiny.toml");
    let (scene, run) = (scene.to_str().unwrap(), tmp.path().join("run"));
    let res = polydem(&["run", scene, "--steps", "6000", "--checkpoint-every", "6000", "--out", run.to_str().unwrap()]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let checkpoint = run.join("checkpoint.bin");
    let json = tmp.path().join("bench.json");
    let res = polydem(&[
        "bench",
        scene,
        "--steps",
        "1500",
        "--repeat",
        "1",
        "--from",
        checkpoint.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    assert!(text(&res.stdout).contains("gas ms"), "{}", text(&res.stdout));
    let report: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let s = &report["strategies"][0];
    assert!(s["stage_seconds"]["gas"].as_f64().unwrap() > 0.0, "{s}");
    let more = tmp.path().join("more");
    let res = polydem(&[
        "run",
        scene,
        "--restart",
        checkpoint.to_str().unwrap(),
        "--steps",
        "7501",
        "--out",
        more.to_str().unwrap(),
    ]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let continued: Value = serde_json::from_str(&std::fs::read_to_string(more.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["state_hash"], continued["state_hash"]);
}

#[test]
fn written_state_reads_back_bit_for_bit() {
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/lammps/l4_N3k.toml");
    let tmp = tempfile::tempdir().unwrap();
    let first = tmp.path().join("first");
    let res = polydem(&[
        "run",
        fixture.to_str().unwrap(),
        "--steps",
        "400",
        "--out",
        first.to_str().unwrap(),
        "--write-state",
    ]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let summary: Value = serde_json::from_str(&std::fs::read_to_string(first.join("summary.json")).unwrap()).unwrap();
    assert!(summary["contacts"].as_u64().unwrap() > 0, "the state must hold contacts: {summary}");
    // the same scene starting from the written state (it holds contacts, so allow overlaps)
    let text_scene = std::fs::read_to_string(&fixture)
        .unwrap()
        .replace("file = \"l4_N3k.csv\"", &format!("file = {:?}", first.join("state.csv").to_str().unwrap()))
        .replace("[run]\n", "[run]\nmax_initial_overlap = 0.3\n");
    let scene2 = tmp.path().join("restart.toml");
    std::fs::write(&scene2, text_scene).unwrap();
    let second = tmp.path().join("second");
    let res = polydem(&["run", scene2.to_str().unwrap(), "--steps", "0", "--out", second.to_str().unwrap()]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let again: Value = serde_json::from_str(&std::fs::read_to_string(second.join("summary.json")).unwrap()).unwrap();
    assert_eq!(again["state_hash"], summary["state_hash"], "the state file lost bits");
}

/// `bench` and `accuracy` validate, then run: a run the stability guard stops exits 1 with
/// the guard's diagnosis, as `run` does, and bad input still exits 2.
#[test]
fn bench_and_accuracy_exit_1_when_a_run_fails_and_2_on_bad_input() {
    let blowup = scene("blowup.toml");
    let b = blowup.to_str().unwrap();
    let res = polydem(&["bench", b, "--steps", "5", "--repeat", "1", "--threads", "1"]);
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(err.contains("the run with `single-grid` failed: run stopped at step 1"), "{err}");
    assert!(err.contains("overlap of particles 0 and 1"), "{err}");
    let res = polydem(&["bench", b, "--neighbor", "kd-tree"]);
    assert_eq!(res.status.code(), Some(2), "{}", text(&res.stderr));
    assert!(text(&res.stderr).contains("`--neighbor`"), "{}", text(&res.stderr));

    let tmp = tempfile::tempdir().unwrap();
    let (spec, out) = (tmp.path().join("spec.toml"), tmp.path().join("out"));
    let accuracy = |dt_ratios: &str| {
        let body = format!(
            "scene = {b:?}\nquantity = \"restitution\"\nphases = 1\nrepeats = 1\n[reference]\n[knobs]\n\
             dt_ratio = {dt_ratios}\n"
        );
        std::fs::write(&spec, body).unwrap();
        polydem(&["accuracy", spec.to_str().unwrap(), "--threads", "1", "--out", out.to_str().unwrap()])
    };
    let res = accuracy("[60]");
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(1), "{err}");
    assert!(err.contains("the impact at phase 0.5 of the reference setting"), "{err}");
    assert!(err.contains("run stopped at step 6") && err.contains("overlap of particles 0 and 1"), "{err}");
    // at tcoll/40 the run-up puts the first particle behind the domain's face
    let res = accuracy("[60, 40]");
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(err.contains("`knobs.dt_ratio`") && err.contains("outside the domain"), "{err}");
    // at tcoll/20 a step takes the particles 1.7 radii: refused before any run-up
    let res = accuracy("[60, 20]");
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(err.contains("`knobs.dt_ratio`") && err.contains("more than 1 of the smallest radius"), "{err}");
    assert!(!out.exists(), "nothing is written");
}

/// Whether `bytes` is a whole legacy VTK file as `io::vtk` writes it: the last section, a
/// vector field over every point (particles) or cell (gas), ends the file.
fn vtk_is_complete(bytes: &[u8]) -> bool {
    let find = |needle: &[u8]| bytes.windows(needle.len()).position(|w| w == needle);
    let count = |key: &[u8]| {
        let from = find(key)? + key.len();
        let digits = bytes[from..].iter().take_while(|b| b.is_ascii_digit()).count();
        std::str::from_utf8(&bytes[from..from + digits]).ok()?.parse::<usize>().ok()
    };
    let (Some(n), Some(last)) = (
        count(b"POINTS ").or(count(b"CELL_DATA ")),
        find(b"VECTORS angular_velocity double\n").or(find(b"VECTORS velocity double\n")),
    ) else {
        return false;
    };
    let data = last + bytes[last..].iter().position(|&b| b == b'\n').unwrap() + 1;
    bytes.starts_with(b"# vtk DataFile Version 3.0\n") && bytes.len() == data + 24 * n + 1 && bytes.ends_with(b"\n")
}

/// Whether `bytes` is a whole `.vtu` as `io::vtu` writes it: its appended section holds a block
/// (a UInt64 byte count, then the bytes) at every offset the XML names, one after the other in
/// the reverse of the XML's order, and ends the file.
fn vtu_is_complete(bytes: &[u8]) -> bool {
    let mark = b"<AppendedData encoding=\"raw\">\n   _";
    let Some(start) = bytes.windows(mark.len()).position(|w| w == mark).map(|at| at + mark.len()) else {
        return false;
    };
    let Ok(xml) = std::str::from_utf8(&bytes[..start]) else { return false };
    let mut at = start;
    let offsets: Vec<&str> = xml.split(" offset=\"").skip(1).collect();
    for offset in offsets.into_iter().rev() {
        let offset = offset.split('"').next().and_then(|o| o.parse::<usize>().ok());
        let Some(len) = bytes.get(at..at + 8).filter(|_| offset == Some(at - start)) else { return false };
        at += 8 + u64::from_le_bytes(len.try_into().unwrap()) as usize;
    }
    xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\"")
        && bytes.get(at..) == Some(&b"\n  </AppendedData>\n</VTKFile>\n"[..])
}

/// Every output file is written under a temporary name and renamed: after a run with gas,
/// checkpoints, the state file and the controller's log, no `.NAME.part` is left in the
/// output folders and every particle and gas file is complete.
#[test]
fn a_run_leaves_no_temporary_file_and_only_complete_vtk_files() {
    let tmp = tempfile::tempdir().unwrap();
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/goldschmidt/goldschmidt-tiny.toml");
    let scene = tmp.path().join("bed.toml");
    let toml = std::fs::read_to_string(source).unwrap();
    std::fs::write(&scene, toml.replace("interval = 500", "interval = 50")).unwrap();
    let out = tmp.path().join("x");
    let res = polydem(&[
        "run",
        scene.to_str().unwrap(),
        "--steps",
        "200",
        "--checkpoint-every",
        "100",
        "--write-state",
        "--neighbor",
        "dynamic",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(res.status.code(), Some(0), "stderr: {}", text(&res.stderr));
    let mut files = Vec::new();
    let mut dirs = vec![out.clone()];
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                dirs.push(path);
            } else {
                files.push(path);
            }
        }
    }
    let name = |p: &PathBuf| p.file_name().unwrap().to_string_lossy().into_owned();
    let left: Vec<String> = files.iter().map(name).filter(|n| n.starts_with('.') && n.ends_with(".part")).collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    for f in ["summary.json", "series.csv", "state.csv", "decisions.csv", "checkpoint.bin", "particles.pvd"] {
        assert!(out.join(f).exists(), "no {f}");
    }
    let with =
        |ext: &str| -> Vec<&PathBuf> { files.iter().filter(|p| p.extension().is_some_and(|e| e == ext)).collect() };
    let (gas, particles) = (with("vtk"), with("vtu"));
    assert_eq!(gas.len(), 5, "gas at steps 0, 50, 100, 150 and 200: {gas:?}");
    assert!(gas.iter().all(|p| p.starts_with(out.join("gas"))), "{gas:?}");
    for f in gas {
        assert!(vtk_is_complete(&std::fs::read(f).unwrap()), "{} is incomplete", f.display());
    }
    assert_eq!(particles.len(), 5, "particles at steps 0, 50, 100, 150 and 200: {particles:?}");
    for f in particles {
        assert!(vtu_is_complete(&std::fs::read(f).unwrap()), "{} is incomplete", f.display());
    }
    assert_eq!(pvd_entries(&out).len(), 5);
    let checkpoint = std::fs::read(out.join("checkpoint.bin")).unwrap();
    polydem::checkpoint::Checkpoint::decode(&checkpoint).expect("the checkpoint reads back");
}

/// What the message names comes first: a flag is a bad argument, a replicate's CSV a file,
/// neither a "scene error"; an `--out` that is a file is called one.
#[test]
fn errors_name_a_flag_a_file_or_a_folder_for_what_it_is() {
    let tmp = tempfile::tempdir().unwrap();
    let (scene, file) = (scene("tiny-box.toml"), tmp.path().join("a-file"));
    std::fs::write(&file, "not a folder").unwrap();
    let s = scene.to_str().unwrap();
    for out in [file.clone(), file.join("below")] {
        let res = polydem(&["run", s, "--out", out.to_str().unwrap()]);
        let err = text(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{err}");
        assert!(err.contains(&format!("`{}` is a file, not a folder", file.display())), "{err}");
        assert!(!err.contains("File exists") && !err.contains("scene error"), "{err}");
    }
    let res = polydem(&["run", s, "--threads", "0"]);
    assert!(text(&res.stderr).contains("error: bad argument `--threads`: must be at least 1"), "{}", text(&res.stderr));

    let out = tmp.path().join("r");
    let res = polydem(&["run", s, "--out", out.to_str().unwrap()]);
    assert!(res.status.success(), "{}", text(&res.stderr));
    let series = out.join("series.csv");
    let res = polydem(&["replicates", series.to_str().unwrap(), series.to_str().unwrap(), "--column", "WRONG"]);
    let err = text(&res.stderr);
    assert_eq!(res.status.code(), Some(2), "{err}");
    assert!(
        err.starts_with(&format!("error: `{}` has no column `WRONG` (its columns: step, time,", series.display())),
        "{err}"
    );
    assert!(!err.contains("scene error"), "{err}");
}
