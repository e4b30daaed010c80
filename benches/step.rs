//! Full-step benchmark on the built-in granular gas (~20k particles, phi ≈ 0.33, periodic),
//! 1 and 2 threads. Throughput is reported in particle-steps per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use polydem::scene::{Overrides, Scene};
use std::path::Path;
use std::time::{Duration, Instant};

fn step(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("experiments/granular-gas/granular-gas.toml");
    let scene = Scene::from_file(&path).expect("the built-in scene loads");
    let mut group = c.benchmark_group("step/granular-gas");
    group.sample_size(20).measurement_time(Duration::from_secs(10));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
        let mut sim = scene.build(&Overrides::default()).expect("the built-in scene builds").sim;
        group.throughput(Throughput::Elements(sim.particles().len() as u64));
        // settle the initial lattice a little so the list has its steady-state size
        pool.install(|| (0..200).for_each(|_| sim.step().expect("stable")));
        group.bench_function(format!("threads={threads}"), |b| {
            b.iter_custom(|iters| {
                pool.install(|| {
                    let t = Instant::now();
                    for _ in 0..iters {
                        sim.step().expect("stable");
                    }
                    t.elapsed()
                })
            })
        });
    }
    group.finish();
}

criterion_group!(benches, step);
criterion_main!(benches);
