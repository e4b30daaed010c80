//! Neighbor-list build benchmarks, single grid vs multi-grid, at size ratio 1 (the built-in
//! granular gas, 20k particles) and 8 (the lambda-8 mixing layer, 97k particles).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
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

criterion_group!(benches, build);
criterion_main!(benches);
