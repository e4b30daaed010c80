//! glam `DVec3` against nalgebra `Vector3<f64>` in a contact-style pair kernel: which math
//! library the hot structure-of-arrays paths should use (docs/ARCHITECTURE.md, "Math libraries").
//!
//! One generic kernel, monomorphized per library, so both run the same operations in the same order
//! on the same data: the list entries of the λ = 8 mixing layer (97k particles) in its initial
//! state, each evaluated as a contact (the engine's kernel sees only contacts; the distance filter
//! in front of it is not measured here, and the arithmetic does not depend on the sign of the
//! overlap). Per pair: minimum image, distance, normal, overlap, relative normal and tangential
//! velocity at the contact point with both spins, a linear spring–dashpot normal force, a
//! Coulomb-capped tangential dashpot and both torques, written to per-pair outputs.
//!
//! The VM is shared and drifts, so the times are this process's CPU time (not wall time, which
//! other work stretches) and the backends are measured in five interleaved repetitions
//! (`glam/1`, `nalgebra/1`, `nalgebra/2`, `glam/2`, ...: the order alternates); compare the
//! per-repetition medians in `target/criterion/vector_math/*/new/estimates.json`, not one pair
//! of runs.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use glam::DVec3;
use nalgebra::Vector3;
use polydem::bench::cpu_seconds;
use polydem::domain::Domain;
use polydem::neighbor::{CutoffRule, MultiGrid, NeighborList, NeighborSearch, TypeMap};
use polydem::particles::Particles;
use polydem::scene::{Overrides, Scene};
use std::hint::black_box;
use std::ops::{Add, Mul, Sub};
use std::path::Path;
use std::time::Duration;

const REPETITIONS: usize = 5;

/// The vector operations the kernel needs, each delegating to the library's own.
trait Vec3: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self> {
    fn from_glam(v: DVec3) -> Self;
    fn to_glam(self) -> DVec3;
    fn dot(self, o: Self) -> f64;
    fn cross(self, o: Self) -> Self;
    fn length_squared(self) -> f64;
    /// `Domain::min_image`'s branch-free form: d − (l where d > h, −l where d < −h).
    fn min_image(self, period: Self, half: Self) -> Self;
}

impl Vec3 for DVec3 {
    fn from_glam(v: DVec3) -> Self {
        v
    }
    fn to_glam(self) -> DVec3 {
        self
    }
    #[inline(always)]
    fn dot(self, o: Self) -> f64 {
        DVec3::dot(self, o)
    }
    #[inline(always)]
    fn cross(self, o: Self) -> Self {
        DVec3::cross(self, o)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        DVec3::length_squared(self)
    }
    #[inline(always)]
    fn min_image(self, period: Self, half: Self) -> Self {
        self - (DVec3::select(self.cmpgt(half), period, DVec3::ZERO)
            + DVec3::select(self.cmplt(-half), -period, DVec3::ZERO))
    }
}

impl Vec3 for Vector3<f64> {
    fn from_glam(v: DVec3) -> Self {
        Vector3::new(v.x, v.y, v.z)
    }
    fn to_glam(self) -> DVec3 {
        DVec3::new(self.x, self.y, self.z)
    }
    #[inline(always)]
    fn dot(self, o: Self) -> f64 {
        Vector3::dot(&self, &o)
    }
    #[inline(always)]
    fn cross(self, o: Self) -> Self {
        Vector3::cross(&self, &o)
    }
    #[inline(always)]
    fn length_squared(self) -> f64 {
        self.norm_squared()
    }
    #[inline(always)]
    fn min_image(self, period: Self, half: Self) -> Self {
        self.zip_zip_map(&period, &half, |d, l, h| {
            d - ((if d > h { l } else { 0.0 }) + (if d < -h { -l } else { 0.0 }))
        })
    }
}

/// The particle fields the kernel reads, as the engine stores them (one array per field).
struct Soa<V> {
    pos: Vec<V>,
    vel: Vec<V>,
    omega: Vec<V>,
    radius: Vec<f64>,
    inv_mass: Vec<f64>,
    period: V,
    half: V,
}

/// One material for every pair (the per-pair lookup is the same scalar work for both).
struct Law {
    kn: f64,
    damping: f64,
    eta_t_ratio: f64,
    friction: f64,
}

/// Force on the owner and the torques on both bodies, per pair.
struct Out<V> {
    force: Vec<V>,
    torque_a: Vec<V>,
    torque_b: Vec<V>,
}

#[inline(always)]
fn pair<V: Vec3>(s: &Soa<V>, law: &Law, a: usize, b: usize) -> (V, V, V) {
    let dx = (s.pos[b] - s.pos[a]).min_image(s.period, s.half);
    let d = dx.length_squared().sqrt();
    let n = dx * (1.0 / d);
    let (ra, rb) = (s.radius[a], s.radius[b]);
    let delta = ra + rb - d;
    let arm_a = (d * d + ra * ra - rb * rb) / (2.0 * d);
    let arm_b = d - arm_a;
    let dv = s.vel[a] - s.vel[b];
    let vn = dv.dot(n);
    let vt = dv - n * vn + (s.omega[a] * arm_a + s.omega[b] * arm_b).cross(n);
    let eta_n = 2.0 * law.damping * (law.kn / (s.inv_mass[a] + s.inv_mass[b])).sqrt();
    let fn_mag = law.kn * delta + eta_n * vn;
    let trial = vt * (-law.eta_t_ratio * eta_n);
    let (cap, t2) = (law.friction * fn_mag.abs(), trial.length_squared());
    let f_t = trial * if t2 > cap * cap { cap / t2.sqrt() } else { 1.0 };
    let nxf = n.cross(f_t);
    (n * -fn_mag + f_t, nxf * arm_a, nxf * arm_b)
}

#[inline(never)]
fn kernel<V: Vec3>(s: &Soa<V>, law: &Law, pairs: &[(u32, u32)], out: &mut Out<V>) {
    let outputs = out.force.iter_mut().zip(&mut out.torque_a).zip(&mut out.torque_b);
    for (&(a, b), ((f, ta), tb)) in pairs.iter().zip(outputs) {
        (*f, *ta, *tb) = pair(s, law, a as usize, b as usize);
    }
}

impl<V: Vec3> Out<V> {
    fn zeros(pairs: usize) -> Self {
        let zero = V::from_glam(DVec3::ZERO);
        Out { force: vec![zero; pairs], torque_a: vec![zero; pairs], torque_b: vec![zero; pairs] }
    }

    fn get(&self, k: usize) -> [DVec3; 3] {
        [self.force[k], self.torque_a[k], self.torque_b[k]].map(V::to_glam)
    }
}

impl<V: Vec3> Soa<V> {
    fn new(p: &Particles, domain: &Domain) -> Self {
        let convert = |v: &Vec<DVec3>| v.iter().map(|&x| V::from_glam(x)).collect();
        let length = domain.hi - domain.lo;
        let axis = |k: usize| if domain.periodic[k] { (length[k], 0.5 * length[k]) } else { (0.0, f64::INFINITY) };
        Soa {
            pos: convert(&p.pos),
            vel: convert(&p.vel),
            omega: convert(&p.omega),
            radius: p.radius.clone(),
            inv_mass: p.inv_mass.clone(),
            period: V::from_glam(DVec3::from_array([0, 1, 2].map(|k| axis(k).0))),
            half: V::from_glam(DVec3::from_array([0, 1, 2].map(|k| axis(k).1))),
        }
    }
}

fn vector_math(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let scene = Scene::from_file(&root.join("experiments/mixing-layer/lambda8-N97k.toml")).expect("scene loads");
    let sim = scene.build(&Overrides::default()).expect("builds").sim;
    // the initial state has no spins: give every particle one of rolling size, |v| / r
    let mut p = sim.particles().clone();
    for ((w, v), r) in p.omega.iter_mut().zip(&p.vel).zip(&p.radius) {
        *w = DVec3::new(v.y, v.z, v.x) / *r;
    }
    let mut list = NeighborList::default();
    // the paper's cutoffs (`multi-grid-paper`): a few hundred thousand pairs where the
    // size-aware ones list under one per particle in the initial lattice
    MultiGrid::new(CutoffRule::Paper, TypeMap::PerSpecies).build(&p, sim.domain(), sim.config().skin, &mut list);
    let pairs: Vec<(u32, u32)> = list.owners().iter().copied().zip(list.neighbors().iter().copied()).collect();
    let glam_data = Soa::<DVec3>::new(&p, sim.domain());
    let nalgebra_data = Soa::<Vector3<f64>>::new(&p, sim.domain());
    let mat = sim.materials().pair(0, 0);
    let law = Law { kn: mat.kn, damping: mat.damping_factor, eta_t_ratio: mat.eta_t_ratio, friction: mat.friction };
    let (mut glam_out, mut nalgebra_out) = (Out::zeros(pairs.len()), Out::zeros(pairs.len()));

    kernel(&glam_data, &law, &pairs, &mut glam_out);
    kernel(&nalgebra_data, &law, &pairs, &mut nalgebra_out);
    let mut bitwise = 0;
    for k in 0..pairs.len() {
        let (g, n) = (glam_out.get(k), nalgebra_out.get(k));
        for (x, y) in g.iter().zip(&n) {
            let scale = x.length().max(y.length()).max(f64::MIN_POSITIVE);
            assert!((*x - *y).length() <= 1e-12 * scale, "pair {k}: glam {x} nalgebra {y}");
        }
        bitwise += (g == n) as usize;
    }
    eprintln!(
        "vector_math: {} pairs over {} particles; results of {bitwise} bitwise equal, the rest within 1e-12",
        pairs.len(),
        sim.particles().len()
    );

    let mut group = c.benchmark_group("vector_math");
    // flat sampling: every sample the same number of whole passes over the pairs
    group
        .sample_size(20)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(4));
    group.throughput(Throughput::Elements(pairs.len() as u64));
    for rep in 1..=REPETITIONS {
        // alternating which runs first, so that neither always follows the other
        let order = if rep % 2 == 1 { ["glam", "nalgebra"] } else { ["nalgebra", "glam"] };
        for backend in order {
            group.bench_function(format!("{backend}/{rep}"), |b| {
                b.iter_custom(|iters| {
                    let start = cpu_seconds().expect("this process's CPU time (Linux)");
                    for _ in 0..iters {
                        match backend {
                            "glam" => kernel(&glam_data, &law, &pairs, black_box(&mut glam_out)),
                            _ => kernel(&nalgebra_data, &law, &pairs, black_box(&mut nalgebra_out)),
                        }
                    }
                    Duration::from_secs_f64(cpu_seconds().expect("CPU time") - start)
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, vector_math);
criterion_main!(benches);
