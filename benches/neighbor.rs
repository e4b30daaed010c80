//! Neighbor-list build benchmarks, single grid vs multi-grid, at size ratio 1 (the built-in
//! granular gas, 20k particles) and 8 (the lambda-8 mixing layer, 97k particles); and issue 18's
//! robustness suite: the built-in gases of `polydem calibrate` (one size to power laws of size
//! ratio 40, 20k particles) with the hierarchical grid, `multi-grid` with every static binning
//! that needs no settings, and the dynamic controller (its list builds, decisions included).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use polydem::controller::{Controlled, ControllerConfig};
use polydem::neighbor::{CutoffRule, MultiGrid, NeighborList, NeighborSearch, SingleGrid, TypeMap};
use polydem::scene::{Overrides, Scene};
use std::path::Path;
use std::time::Duration;

fn build(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (label, file) in [
        ("lambda1", "experiments/granular-gas/granular-gas.toml"),
        ("lambda8", "experiments/mixing-layer/lambda8-N97k.toml"),
    ] {
        let scene = Scene::from_file(&root.join(file)).expect("scene loads");
        let sim = scene.build(&Overrides::default()).expect("scene builds").sim;
        let (p, domain, skin) = (sim.particles(), sim.domain(), sim.config().skin);
        let mut group = c.benchmark_group(format!("neighbor-build/{label}"));
        group.sample_size(10).measurement_time(Duration::from_secs(5));
        group.throughput(Throughput::Elements(p.len() as u64));
        let mut strategies: Vec<(&str, Box<dyn NeighborSearch>)> = vec![
            ("single-grid", Box::new(SingleGrid::new(CutoffRule::SizeAware))),
            ("multi-grid", Box::new(MultiGrid::new(CutoffRule::SizeAware, TypeMap::PerSpecies))),
        ];
        for (name, search) in strategies.iter_mut() {
            let mut list = NeighborList::default();
            group.bench_function(*name, |b| b.iter(|| search.build(p, domain, skin, &mut list)));
        }
        group.finish();
    }
}

fn psd_suite(c: &mut Criterion) {
    for (gas, p, domain) in polydem::calibrate::gases(20_000) {
        let mut group = c.benchmark_group(format!("neighbor-build/psd/{gas}"));
        group.sample_size(10).measurement_time(Duration::from_secs(3));
        group.throughput(Throughput::Elements(p.len() as u64));
        let mut searches: Vec<(String, Box<dyn NeighborSearch>)> = vec![("hgrid".into(), Box::new(MultiGrid::hgrid()))];
        for r in polydem_strategies::REGISTRY.iter().filter(|r| r.name != "fixed") {
            let settings = r.settings(std::iter::empty()).expect("defaults");
            searches.push((
                format!("multi-grid:{}", r.name),
                Box::new(Controlled::new(ControllerConfig::fixed(r, settings))),
            ));
        }
        let optimal = polydem_strategies::by_name("optimal").expect("registered");
        let settings = optimal.settings(std::iter::empty()).expect("defaults");
        searches.push(("dynamic".into(), Box::new(Controlled::new(ControllerConfig::dynamic(optimal, settings)))));
        let wide = p.max_radius() > 8.0 * p.min_radius();
        for (name, search) in searches.iter_mut() {
            // one grid (or per-species types, one here) over a size ratio of 10 or more costs tens of builds
            if wide && ["multi-grid:single", "multi-grid:per-species"].contains(&name.as_str()) {
                continue;
            }
            let mut list = NeighborList::default();
            group.bench_function(name.as_str(), |b| {
                b.iter(|| search.build(&p, &domain, polydem::calibrate::SKIN, &mut list))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, build, psd_suite);
criterion_main!(benches);
