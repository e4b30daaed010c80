//! The seed's §3 verification made stronger: bidisperse and tridisperse scenes run 10,000 steps
//! with single-grid and multi-grid search under both cutoff rules. Every strategy must see the
//! identical collision set at every step, and strategies with the same cutoff rule must end in
//! the identical state (bitwise; in fact every strategy does, which is also checked). The
//! dynamic controller is held to the same, on 27 boxes that regrid at every list build.

use polydem::scene::{Overrides, Scene};

const STEPS: u64 = 10_000;

/// Particles of the given (radius mm, count) classes in a box periodic in x and y, floor and
/// lid, gravity: collisions in the gas above and lasting contacts in the bed below.
fn scene(classes: &[(f64, usize)]) -> String {
    let mut species = String::new();
    let mut init = String::new();
    for (k, &(r, n)) in classes.iter().enumerate() {
        species += &format!("[[species]]\nname = \"s{k}\"\nradius = {}\ndensity = 2500.0\n", r * 1e-3);
        init += &format!(
            "[[init]]\nkind = \"random\"\nspecies = \"s{k}\"\nregion = {{ lo = [0.0, 0.0, 0.0], hi = [0.008, 0.008, 0.008] }}\n\
             count = {n}\nvelocity = {{ temperature = 0.25 }}\nseed = {}\n",
            11 + k
        );
    }
    format!(
        r#"
gravity = [0.0, 0.0, -9.81]
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.008, 0.008, 0.008]
periodic = [true, true, false]
[contact]
model = "spring-history"
kn = 1000.0
restitution = 0.7
friction = 0.3
[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
[[walls]]
name = "lid"
point = [0.0, 0.0, 0.008]
normal = [0.0, 0.0, -1.0]
{species}{init}
[run]
steps = {STEPS}
dt_ratio = 20
"#
    )
}

/// The controller on per-box grids (27 boxes of 2.6 mm), deciding at every list build.
const PER_BOX: &str =
    "[neighbor.controller]\nbox_size = 0.0026\nevery = 1\nevery_max = 1\nhysteresis = 0.0\ngrids = \"per-box\"\n";

/// Order-independent fingerprint of one step's sorted contact set.
fn fingerprint(pairs: &[(u32, u32)]) -> u64 {
    pairs.iter().fold(pairs.len() as u64, |h, &(a, b)| {
        (h ^ ((a as u64) << 32 | b as u64)).wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(17)
    })
}

/// (per-step contact fingerprints, total contacts, final state hash).
fn run(text: &str, neighbor: &str) -> (Vec<u64>, usize, String) {
    let (neighbor, binning) = match neighbor.split_once(':') {
        Some((n, b)) => (n, Some(b.to_string())),
        None => (neighbor, None),
    };
    let text = if neighbor == "dynamic" { format!("{text}{PER_BOX}") } else { text.to_string() };
    let overrides = Overrides { neighbor: Some(neighbor.into()), binning, ..Default::default() };
    let mut sim =
        Scene::parse(&text, ".".into(), "equivalence").and_then(|s| s.build(&overrides)).expect("scene builds").sim;
    let mut prints = Vec::with_capacity(STEPS as usize);
    let mut total = 0;
    for _ in 0..STEPS {
        sim.step().expect("the run is stable");
        let pairs = sim.contact_pairs();
        total += pairs.len();
        prints.push(fingerprint(&pairs));
    }
    if let Some(report) = sim.search_report().filter(|_| neighbor == "dynamic") {
        let r = report.summary;
        let decided = r.builds - r.trial_builds;
        assert!(r.trial_builds > 0, "the cost model is calibrated by the first builds");
        assert_eq!((r.boxes, r.boxed_builds, r.controls), (27, decided, decided), "per-box grids at every build");
        let types: std::collections::BTreeSet<usize> = r.final_types.iter().copied().collect();
        eprintln!("{neighbor}: {} builds, {} regrids, types per box at the end {types:?}", r.builds, r.regrids);
    }
    (prints, total, sim.state_hash())
}

fn check(classes: &[(f64, usize)]) {
    let text = scene(classes);
    let runs: Vec<_> =
        ["single-grid", "multi-grid", "single-grid-paper", "multi-grid-paper", "dynamic", "dynamic:geometric", "hgrid"]
            .iter()
            .map(|n| (*n, run(&text, n)))
            .collect();
    let (_, (reference, total, _)) = &runs[0];
    eprintln!("{classes:?}: {total} contact-steps over {STEPS} steps, {} strategies agree", runs.len());
    assert!(*total > 20 * STEPS as usize, "the scene must keep colliding, saw {total} contacts over the run");
    for (name, (prints, _, _)) in &runs[1..] {
        if let Some(step) = reference.iter().zip(prints).position(|(a, b)| a != b) {
            panic!("{name}: collision set differs from single-grid at step {}", step + 1);
        }
    }
    // same cutoff rule: identical state; across rules too, since the contacts are identical
    assert_eq!(runs[0].1 .2, runs[1].1 .2, "size-aware rule: single-grid and multi-grid end in different states");
    assert_eq!(runs[2].1 .2, runs[3].1 .2, "paper rule: single-grid and multi-grid end in different states");
    assert_eq!(runs[0].1 .2, runs[2].1 .2, "the cutoff rule changed the result");
    for (name, (_, _, hash)) in &runs[4..] {
        assert_eq!(&runs[0].1 .2, hash, "{name} ends in another state than single-grid");
    }
}

#[test]
fn bidisperse_ten_thousand_steps() {
    check(&[(0.6, 150), (0.15, 1500)]);
}

#[test]
fn tridisperse_ten_thousand_steps() {
    check(&[(0.6, 110), (0.3, 400), (0.15, 1200)]);
}
