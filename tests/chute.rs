//! The chute scenes (`experiments/chute/`): the hopper gate's prescribed translation is exact
//! (at rest before its start, moving at its velocity, stopped after its distance or end time),
//! wall particles never pair with each other nor set dt, the collection-bin probe gives mass
//! fractions summing to 1 in every non-empty bin, and the full-size scenes hold the seed's
//! grain counts.

mod common;

use polydem::probe::{BinsProbe, Probe};
use polydem::scene::{Built, Overrides, Scene};
use polydem::sim::Simulation;
use polydem::DVec3;
use std::path::{Path, PathBuf};

const GATE_SPEED: f64 = -0.3;
/// chute-small's gate starts opening at this time (s).
const GATE_START: f64 = 0.001;

fn chute_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/chute")
}

fn build_text(text: &str, neighbor: &str) -> Built {
    let ov = Overrides { neighbor: Some(neighbor.into()), ..Default::default() };
    Scene::parse(text, chute_dir(), "chute").and_then(|s| s.build(&ov)).unwrap_or_else(|e| panic!("{e}"))
}

fn small_text() -> String {
    std::fs::read_to_string(chute_dir().join("chute-small.toml")).unwrap()
}

fn advance_to(sim: &mut Simulation, t: f64) {
    let n = (t / sim.config().dt).round() as u64 - sim.steps();
    sim.advance(n).unwrap_or_else(|e| panic!("step {}: {e}", sim.steps()));
}

/// Stable ids and initial positions of the gate's wall particles.
fn gate(sim: &Simulation) -> Vec<(u32, DVec3)> {
    let species = sim.config().species.iter().position(|s| s == "gate").unwrap() as u16;
    let p = sim.particles();
    (0..p.len()).filter(|&i| p.species[i] == species).map(|i| (p.id[i], p.pos[i])).collect()
}

/// Every gate particle is where and as fast as the translation says at the current time.
fn check_gate(sim: &Simulation, x0: &[(u32, DVec3)], stop: f64) {
    let t = sim.time();
    let moved = t.clamp(GATE_START, stop) - GATE_START;
    let v = if (GATE_START..stop).contains(&t) { GATE_SPEED } else { 0.0 };
    for &(id, x) in x0 {
        let i = sim.particles().index_of_id(id).unwrap();
        let want = x + DVec3::new(GATE_SPEED * moved, 0.0, 0.0);
        assert!(
            (sim.particles().pos[i] - want).length() < 1e-15,
            "t = {t}: {:?}, expected {want:?}",
            sim.particles().pos[i]
        );
        assert_eq!(sim.particles().vel[i], DVec3::new(v, 0.0, 0.0), "t = {t}");
        assert_eq!(sim.particles().omega[i], DVec3::ZERO);
    }
}

#[test]
fn the_gate_follows_the_exact_translation_and_stops() {
    // as written (distance 0.15 m: moving through the whole run), and stopped early by `end`
    let text = small_text();
    let ended = text.replace("start = 0.001, distance = 0.15", "start = 0.001, end = 0.006");
    assert_ne!(text, ended);
    for (text, stop) in [(text, GATE_START + 0.15 / 0.3), (ended, 0.006)] {
        let mut sim = build_text(&text, "multi-grid").sim;
        let x0 = gate(&sim);
        assert_eq!(x0.len(), 140);
        for t in [0.0005, 0.003, 0.0062, 0.01] {
            advance_to(&mut sim, t);
            check_gate(&sim, &x0, stop);
        }
    }
}

#[test]
fn wall_particles_never_pair_with_each_other_nor_set_dt() {
    let Built { mut sim, report, .. } = build_text(&small_text(), "multi-grid");
    // chute-small.toml's numbers: kn 35 kN/m, e 0.7, dt_ratio 20; small grains 6 mm of density
    // 952, wall particles 5 mm of 1000. Equal spheres: m_eff = m/2. The formula is pinned by a
    // hand computation of the small grains' figure.
    let tcoll = |r: f64, rho: f64| common::linear_spring_tcoll(35000.0, 0.7, common::sphere_mass(r, rho) / 2.0);
    let (small, gate) = (tcoll(0.003, 952.0) / 20.0, tcoll(0.0025, 1000.0) / 20.0);
    assert!((small - 6.20007e-6).abs() < 1e-11, "hand value of tcoll(small–small)/20: {small:e}");
    assert_eq!(report.limiting_pair, "small–small");
    assert!(common::rel_err(report.dt, small) < 1e-12, "dt {:e}, expected {small:e}", report.dt);
    // the seed's rule would count the wall particles' pairs: 1.28x more steps
    assert_eq!(report.limiting_pair_counting_wall_pairs, "gate–gate");
    let counting = report.dt_counting_wall_pairs;
    assert!(common::rel_err(counting, gate) < 1e-12, "dt counting wall pairs {counting:e}, expected {gate:e}");
    let gain = report.dt / counting;
    assert!((1.27..1.30).contains(&gain), "{gain}");
    for _ in 0..4 {
        sim.advance(100).unwrap();
        let p = sim.particles();
        let pairs = sim.list().sorted_pairs();
        assert!(!pairs.is_empty());
        for (i, j) in pairs {
            assert!(p.inv_mass[i as usize] > 0.0 || p.inv_mass[j as usize] > 0.0, "a pair of wall particles");
        }
    }
    assert!(sim.contacts() > 0);
}

#[test]
fn bin_mass_fractions_sum_to_one_in_every_non_empty_bin() {
    let mut sim = build_text(&small_text(), "multi-grid").sim;
    sim.advance(50).unwrap();
    // bins across the hopper, where the grains are
    let probe = BinsProbe {
        name: "hopper".into(),
        axis: 0,
        edges: (0..=10).map(|k| 0.015 * k as f64).collect(),
        lo: DVec3::new(0.0, 0.0, 1.1),
        hi: DVec3::new(0.15, 0.03, 1.6),
    };
    let free: Vec<(u16, String)> = ["large", "medium", "small"]
        .iter()
        .map(|&n| (sim.config().species.iter().position(|s| s == n).unwrap() as u16, n.to_string()))
        .collect();
    let r = probe.read(sim.particles(), &free);
    let p = sim.particles();
    let grains: f64 = (0..p.len()).filter(|&i| p.inv_mass[i] > 0.0).map(|i| p.mass[i]).sum();
    let collected: f64 = r.mass.iter().flatten().sum();
    assert!((collected / grains - 1.0).abs() < 1e-12, "every grain is in a bin: {collected} of {grains}");
    let mut non_empty = 0;
    for (m, f) in r.mass.iter().zip(&r.fraction) {
        if m.iter().sum::<f64>() > 0.0 {
            non_empty += 1;
            assert!((f.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{f:?}");
        } else {
            assert!(f.iter().all(|&x| x == 0.0));
        }
    }
    assert!(non_empty >= 8, "{non_empty} non-empty bins");
    // the scene's own probe: the floor bins, empty while the grains are in the hopper
    let built = build_text(&small_text(), "multi-grid");
    let Probe::Bins(bins) = &built.plan.probes[0] else { panic!("the chute's probe is a bins probe") };
    assert_eq!((bins.name.as_str(), bins.edges.len()), ("bins", 21));
    assert!(bins.read(built.sim.particles(), &free).mass.iter().flatten().all(|&m| m == 0.0));
}

#[test]
fn full_scenes_hold_the_seed_counts() {
    for theta in [30, 45] {
        let path = chute_dir().join(format!("chute-{theta}.toml"));
        let built = Scene::from_file(&path).and_then(|s| s.build(&Overrides::default())).unwrap();
        let count = |name: &str| built.report.species.iter().find(|s| s.name == name).unwrap().count;
        assert_eq!(count("large"), 237);
        assert_eq!(count("medium") + count("small"), 15791);
        // 7 and 6 mm carry equal mass (the split README.md derives)
        let mass = |name: &str, d: f64, rho: f64| count(name) as f64 * rho * std::f64::consts::PI / 6.0 * d * d * d;
        let (m2, m1) = (mass("medium", 7e-3, 1148.0), mass("small", 6e-3, 952.0));
        assert!((m2 / m1 - 1.0).abs() < 2e-4, "{m2} {m1}");
        assert!(matches!(&built.plan.probes[0], Probe::Bins(b) if b.edges.len() == 21));
    }
}
