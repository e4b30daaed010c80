//! Every registered binning strategy, static (`multi-grid:NAME`) and per box (`dynamic:NAME`),
//! on a polydisperse periodic gas and a bidisperse bed between walls: every list build is
//! checked against brute force (`neighbor.verify`), and the final state must be the single
//! grid's, bit for bit. The names come from the registry, so a new strategy is covered here
//! without a line of its own.

use polydem::scene::{Overrides, Scene};
use polydem_strategies::{Unset, REGISTRY};

/// Lognormal radii 80-400 µm (around `fixed`'s example edge, 200 µm), fully periodic.
const POLYDISPERSE: &str = r#"
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.006, 0.006, 0.006]
periodic = [true, true, true]

[[species]]
name = "grains"
distribution = { kind = "lognormal", median = 1.5e-4, sigma = 0.5, min = 8.0e-5, max = 4.0e-4 }
density = 2500.0

[[init]]
kind = "random"
species = "grains"
region = { lo = [0.0, 0.0, 0.0], hi = [0.006, 0.006, 0.006] }
count = 700
velocity = { temperature = 0.05 }
seed = 3
"#;

/// Two species (100 and 300 µm) settling between a floor and a lid, periodic in x and y.
const WALLED: &str = r#"
gravity = [0.0, 0.0, -9.81]

[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.006, 0.006, 0.006]
periodic = [true, true, false]

[[species]]
name = "small"
radius = 1.0e-4
density = 2500.0

[[species]]
name = "large"
radius = 3.0e-4
density = 2500.0

[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]

[[walls]]
name = "lid"
point = [0.0, 0.0, 0.006]
normal = [0.0, 0.0, -1.0]

[[init]]
kind = "random"
species = "large"
region = { lo = [0.0, 0.0, 0.0], hi = [0.006, 0.006, 0.006] }
count = 60
velocity = { temperature = 0.05 }
seed = 5

[[init]]
kind = "random"
species = "small"
region = { lo = [0.0, 0.0, 0.0], hi = [0.006, 0.006, 0.006] }
count = 800
velocity = { temperature = 0.05 }
seed = 6
"#;

/// Shared by both scenes: a list build every other step, checked against brute force; the
/// controller deciding at every other build on per-box grids (static binnings ignore these).
const COMMON: &str = r#"
[contact]
model = "spring-history"
kn = 2000.0
restitution = 0.8
friction = 0.4

[run]
steps = 40

[neighbor]
rebuild = "every"
every = 2
verify = true

[neighbor.controller]
box_size = 0.002
every = 2
hysteresis = 0.0
grids = "per-box"
"#;

/// The final state hash and the controller's box count.
fn run(text: &str, neighbor: &str) -> (String, usize) {
    let scene = Scene::parse(text, ".".into(), "strategies-all").unwrap_or_else(|e| panic!("{neighbor}: {e}"));
    let ov = Overrides { neighbor: Some(neighbor.into()), ..Default::default() };
    let built = scene.build(&ov).unwrap_or_else(|e| panic!("{neighbor}: {e}"));
    let mut sim = built.sim;
    sim.advance(built.plan.steps).unwrap_or_else(|e| panic!("{neighbor}: {e}"));
    (sim.state_hash(), sim.search_report().map_or(0, |r| r.summary.boxes))
}

#[test]
fn every_registered_strategy_finds_the_brute_force_pairs_and_the_single_grids_bits() {
    for (what, scene) in [("polydisperse", POLYDISPERSE), ("walled", WALLED)] {
        let (reference, _) = run(&format!("{scene}{COMMON}"), "single-grid");
        for r in REGISTRY {
            // the settings a strategy cannot do without, from its own example
            let required: String = r
                .params
                .iter()
                .filter_map(|p| match &p.unset {
                    Unset::Required { example } => Some(format!("{} = {example}\n", p.name)),
                    Unset::Default(_) => None,
                })
                .collect();
            let text = format!("{scene}{COMMON}{required}");
            for method in ["multi-grid", "dynamic"] {
                let name = format!("{method}:{}", r.name);
                let (hash, boxes) = run(&text, &name);
                assert_eq!(hash, reference, "{what}, {name}: the state differs from the single grid's");
                if method == "dynamic" {
                    assert!(boxes > 1, "{what}, {name}: {boxes} box(es), the per-box search went untested");
                }
            }
        }
    }
}
