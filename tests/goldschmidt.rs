//! The Goldschmidt bidisperse bed's scenes (experiments/goldschmidt): the seed's counts and
//! compositions, its inlet protocol, and the probes that read s(t) and the bed's pressure drop.

use polydem::probe::{Probe, Reading};
use polydem::scene::{Built, Overrides, Scene};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/goldschmidt")
}

fn build(name: &str) -> Built {
    Scene::from_file(&dir().join(name)).and_then(|s| s.build(&Overrides::default())).unwrap_or_else(|e| panic!("{e}"))
}

fn count(b: &Built, name: &str) -> usize {
    b.report.species.iter().find(|s| s.name == name).unwrap().count
}

/// The inlet's superficial velocity at time t.
fn inlet(b: &Built, t: f64) -> f64 {
    b.sim.gas().expect("a gas stage").gas.config().boundaries.faces[2][0].velocity(t)[2]
}

/// The segregation probe's reading of the built (initial) state.
fn segregation(b: &Built) -> polydem::probe::SegregationReading {
    let p = b.plan.probes.iter().find(|p| matches!(p, Probe::Segregation(_))).expect("a segregation probe");
    match p.read(&b.sim, &b.plan.free_species) {
        Reading::Segregation(r) => r,
        r => panic!("{r:?}"),
    }
}

#[test]
fn full_beds_hold_the_seed_counts_compositions_and_protocol() {
    // (scene, small, large, x1, S_max): x1 from the counts (PHYSICS.md), S_max = (2 − x1)/(1 − x1)
    for (name, ns, nl, x1, smax) in
        [("goldschmidt-x25.toml", 28000, 18000, 0.2614, 2.354), ("goldschmidt-x75.toml", 83000, 6000, 0.7590, 5.149)]
    {
        let b = build(name);
        assert_eq!((count(&b, "small"), count(&b, "large")), (ns, nl), "{name}");
        let r = segregation(&b);
        assert!((r.x_small - x1).abs() < 5e-4 && (r.s_max - smax).abs() < 5e-3, "{name}: {r:?}");
        // a random array: no segregation to start with
        assert!(r.index.abs() < 0.05, "{name}: {r:?}");
        // 0.8 m/s to 1.8 s, linearly up to 1.15 m/s at 2.0 s, then held
        for (t, u) in [(0.0, 0.8), (1.8, 0.8), (1.9, 0.975), (2.0, 1.15), (60.0, 1.15)] {
            assert!((inlet(&b, t) - u).abs() < 1e-12, "{name}: inlet {} at {t} s", inlet(&b, t));
        }
        let report = &b.report;
        let dt = report.pairs.iter().find(|p| p.sets_dt).unwrap();
        // the seed's dt = min tcoll / 20 = 5e-6 s (tcoll small–small 1.000e-4 s, PHYSICS.md)
        assert!((dt.tcoll - 1.0003e-4).abs() < 1e-7, "{dt:?}");
    }
}

#[test]
fn narrow_beds_are_a_quarter_of_the_full_ones_in_three_packings() {
    for x in ["x25", "x75"] {
        // the three replicates of one composition differ only in their packing, so any two
        // equal starting states (adjacent or not) mean a repeated seed
        let mut starts = BTreeSet::new();
        for r in 1..=3 {
            let b = build(&format!("goldschmidt-{x}-narrow-r{r}.toml"));
            let (ns, nl) = if x == "x25" { (7000, 4500) } else { (20750, 1500) };
            assert_eq!((count(&b, "small"), count(&b, "large")), (ns, nl));
            assert!((inlet(&b, 0.5) - 0.975).abs() < 1e-12);
            starts.insert(b.sim.state_hash());
        }
        assert_eq!(starts.len(), 3, "{x}: the replicates must start from three different packings: {starts:?}");
    }
}
