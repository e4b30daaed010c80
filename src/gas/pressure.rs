//! The variable-coefficient Poisson system of the projection, −div(eps grad p) = b on the
//! cell centres ([`Stencil`]), and its preconditioned conjugate-gradient solver.
//!
//! The solver is written here rather than taken from a crate: no maintained Rust crate
//! offers a structured-grid PCG with a deterministic parallel dot product. Two
//! preconditioners ([`Preconditioner`]): DILU ([`super::dilu`]), sequential and strong on
//! small grids, and a geometric-multigrid V-cycle ([`super::multigrid`]), parallel and with
//! an iteration count that does not grow with the grid. The matrix–vector product runs in
//! parallel element by element, and every dot product sums fixed chunks in chunk order, so
//! the solution is bitwise the same for any number of threads with either of them.

use super::dilu::Dilu;
use super::multigrid::Multigrid;
pub use super::stencil::Stencil;
use super::stencil::CHUNK;
use rayon::prelude::*;

/// The pressure CG's preconditioner (the scene's `gas.pressure_preconditioner`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preconditioner {
    /// Diagonal-modified incomplete LU: sequential sweeps.
    #[default]
    Dilu,
    /// One geometric-multigrid V-cycle: parallel, iterations independent of the grid size.
    Multigrid,
}

impl Preconditioner {
    pub const NAMES: [&'static str; 2] = ["dilu", "multigrid"];

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "dilu" => Some(Self::Dilu),
            "multigrid" => Some(Self::Multigrid),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Self::Dilu => "dilu",
            Self::Multigrid => "multigrid",
        }
    }
}

/// A preconditioner's data, built for the stencil it preconditions.
#[derive(Clone, Debug)]
enum Built {
    Dilu(Dilu),
    Multigrid(Multigrid),
}

/// The system matrix and its preconditioner, assembled together.
#[derive(Clone, Debug)]
pub struct Poisson {
    stencil: Stencil,
    built: Built,
}

impl Poisson {
    /// The system of `w` and `extra` ([`Stencil::assemble`]) with a DILU preconditioner.
    pub fn new(n: [usize; 3], periodic: [bool; 3], w: &[Vec<f64>; 3], extra: &[f64]) -> Self {
        Self::with_preconditioner(n, periodic, w, extra, Preconditioner::Dilu)
    }

    pub fn with_preconditioner(
        n: [usize; 3],
        periodic: [bool; 3],
        w: &[Vec<f64>; 3],
        extra: &[f64],
        kind: Preconditioner,
    ) -> Self {
        let stencil = Stencil::new(n, periodic);
        let built = match kind {
            Preconditioner::Dilu => Built::Dilu(Dilu::new(stencil.cells())),
            Preconditioner::Multigrid => Built::Multigrid(Multigrid::new(n, periodic)),
        };
        let mut p = Poisson { stencil, built };
        p.assemble(w, extra);
        p
    }

    /// Re-assembles the matrix and its preconditioner for new couplings, in place (no
    /// allocation after the first assembly).
    pub fn assemble(&mut self, w: &[Vec<f64>; 3], extra: &[f64]) {
        self.stencil.assemble(w, extra);
        match &mut self.built {
            Built::Dilu(d) => d.build(&self.stencil),
            Built::Multigrid(m) => m.assemble(&self.stencil),
        }
    }

    pub fn preconditioner(&self) -> Preconditioner {
        match self.built {
            Built::Dilu(_) => Preconditioner::Dilu,
            Built::Multigrid(_) => Preconditioner::Multigrid,
        }
    }

    pub fn stencil(&self) -> &Stencil {
        &self.stencil
    }

    pub fn cells(&self) -> usize {
        self.stencil.cells()
    }

    /// Whether the constants are a null space (no outlet).
    pub fn singular(&self) -> bool {
        self.stencil.singular()
    }

    /// y = A x.
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        self.stencil.apply(x, y);
    }

    /// z = M⁻¹ r.
    fn precondition(&mut self, r: &[f64], z: &mut [f64]) {
        match &mut self.built {
            Built::Dilu(d) => d.apply(r, z),
            Built::Multigrid(m) => m.apply(&self.stencil, r, z),
        }
    }
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveStats {
    pub iterations: usize,
    /// max |b − A x| at the end (recomputed, not the recurrence's).
    pub residual: f64,
    pub converged: bool,
}

/// Scratch of the conjugate-gradient iteration (allocated once per grid).
#[derive(Clone, Debug, Default)]
pub struct Pcg {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    partial: Vec<f64>,
}

impl Pcg {
    pub fn new(cells: usize) -> Self {
        Pcg {
            r: vec![0.0; cells],
            z: vec![0.0; cells],
            p: vec![0.0; cells],
            q: vec![0.0; cells],
            partial: vec![0.0; cells.div_ceil(CHUNK)],
        }
    }

    /// Solves A x = b from the guess in `x` until max |b − A x| ≤ `tol` (at most `max_iter`
    /// iterations). For a singular A, the mean of b (round-off of a consistent right-hand
    /// side) is removed first and the mean of x is set to zero at the end.
    pub fn solve(&mut self, a: &mut Poisson, b: &mut [f64], x: &mut [f64], tol: f64, max_iter: usize) -> SolveStats {
        let n = a.cells();
        if a.singular() {
            let mean = self.sum(b) / n as f64;
            b.iter_mut().for_each(|v| *v -= mean);
        }
        let mut it = 0;
        let mut converged;
        // outer loop: restart from the true residual if the recurrence drifted
        loop {
            self.residual(a, b, x);
            converged = max_abs(&self.r) <= tol;
            if converged || it >= max_iter {
                break;
            }
            a.precondition(&self.r, &mut self.z);
            self.p.copy_from_slice(&self.z);
            let mut rz = self.dot_rz();
            while it < max_iter {
                it += 1;
                a.apply(&self.p, &mut self.q);
                let pq = dot(&mut self.partial, &self.p, &self.q);
                if pq <= 0.0 {
                    break; // only a zero direction (already converged to round-off) gets here
                }
                let alpha = rz / pq;
                crate::team::for_each(x.par_chunks_mut(CHUNK).zip(self.p.par_chunks(CHUNK)), |(x, p)| {
                    x.iter_mut().zip(p).for_each(|(x, p)| *x += alpha * p);
                });
                crate::team::for_each(self.r.par_chunks_mut(CHUNK).zip(self.q.par_chunks(CHUNK)), |(r, q)| {
                    r.iter_mut().zip(q).for_each(|(r, q)| *r -= alpha * q);
                });
                if max_abs(&self.r) <= tol {
                    break;
                }
                a.precondition(&self.r, &mut self.z);
                let rz_new = self.dot_rz();
                let beta = rz_new / rz;
                rz = rz_new;
                crate::team::for_each(self.p.par_chunks_mut(CHUNK).zip(self.z.par_chunks(CHUNK)), |(p, z)| {
                    p.iter_mut().zip(z).for_each(|(p, z)| *p = z + beta * *p);
                });
            }
        }
        if a.singular() {
            let mean = self.sum(x) / n as f64;
            x.iter_mut().for_each(|v| *v -= mean);
        }
        SolveStats { iterations: it, residual: max_abs(&self.r), converged }
    }

    /// r = b − A x.
    fn residual(&mut self, a: &Poisson, b: &[f64], x: &[f64]) {
        a.apply(x, &mut self.r);
        self.r.iter_mut().zip(b).for_each(|(r, b)| *r = b - *r);
    }

    fn dot_rz(&mut self) -> f64 {
        dot(&mut self.partial, &self.r, &self.z)
    }

    fn sum(&mut self, a: &[f64]) -> f64 {
        sum(&mut self.partial, a)
    }
}

/// Σ a_i b_i over fixed chunks, the chunk sums added in chunk order (deterministic).
fn dot(partial: &mut [f64], a: &[f64], b: &[f64]) -> f64 {
    crate::team::for_each(partial.par_iter_mut().enumerate(), |(k, s)| {
        let r = k * CHUNK..((k + 1) * CHUNK).min(a.len());
        *s = a[r.clone()].iter().zip(&b[r]).map(|(a, b)| a * b).sum();
    });
    partial.iter().sum()
}

/// Σ a_i in the same fixed chunk order.
fn sum(partial: &mut [f64], a: &[f64]) -> f64 {
    crate::team::for_each(partial.par_iter_mut().enumerate(), |(k, s)| {
        *s = a[k * CHUNK..((k + 1) * CHUNK).min(a.len())].iter().sum();
    });
    partial.iter().sum()
}

/// max |v_i| (max is order-independent, so any parallel split gives the same value).
pub fn max_abs(v: &[f64]) -> f64 {
    crate::team::reduce(v.par_chunks(CHUNK).map(|c| c.iter().fold(0.0f64, |m, x| m.max(x.abs()))), 0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::super::stencil::coord;
    use super::*;
    use std::f64::consts::PI;

    const KINDS: [Preconditioner; 2] = [Preconditioner::Dilu, Preconditioner::Multigrid];

    /// A deterministic pseudo-random vector in [−1, 1).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (0..n)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    /// The unit cube's edges.
    const UNIT: [f64; 3] = [1.0; 3];

    /// Couplings from a cell-centred eps (face value: the mean of its two cells) on a box of
    /// edges `lengths` (cubic cells where `lengths` ∝ `n`; [`UNIT`]: the unit cube, h = 1/n),
    /// with the z faces Dirichlet (outlets) when `dirichlet_z`.
    fn system_in(
        lengths: [f64; 3],
        n: [usize; 3],
        periodic: [bool; 3],
        dirichlet_z: bool,
        eps: impl Fn([f64; 3]) -> f64,
        kind: Preconditioner,
    ) -> Poisson {
        let cells = n[0] * n[1] * n[2];
        let h = [0, 1, 2].map(|a| lengths[a] / n[a] as f64);
        let centre = |c: usize| {
            let x = coord(n, c);
            [(x[0] as f64 + 0.5) * h[0], (x[1] as f64 + 0.5) * h[1], (x[2] as f64 + 0.5) * h[2]]
        };
        let mut w = [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]];
        let mut dir = vec![0.0; cells];
        for c in 0..cells {
            let x = coord(n, c);
            for a in 0..3 {
                let mut y = x;
                y[a] = (x[a] + 1) % n[a];
                let m = y[0] + n[0] * (y[1] + n[1] * y[2]);
                w[a][c] = 0.5 * (eps(centre(c)) + eps(centre(m))) / (h[a] * h[a]);
            }
            if dirichlet_z && (x[2] == 0 || x[2] + 1 == n[2]) {
                let mut f = centre(c);
                f[2] = if x[2] == 0 { 0.0 } else { lengths[2] };
                dir[c] = 2.0 * eps(f) / (h[2] * h[2]);
            }
        }
        Poisson::with_preconditioner(n, periodic, &w, &dir, kind)
    }

    fn eps_of(x: [f64; 3]) -> f64 {
        0.7 + 0.25 * (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1]).cos()
    }

    /// A packed-bed-like eps: 0.4 in the lower half, 1 above (a jump of 2.5 across a plane).
    fn bed_eps(x: [f64; 3]) -> f64 {
        if x[2] < 0.5 {
            0.4
        } else {
            1.0
        }
    }

    fn dot(u: &[f64], v: &[f64]) -> f64 {
        u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>()
    }

    #[test]
    fn the_matrix_is_symmetric_and_positive_definite() {
        for (n, periodic, dz) in [([5, 4, 3], [false; 3], true), ([4, 2, 3], [true, true, false], true)] {
            let a = system_in(UNIT, n, periodic, dz, eps_of, Preconditioner::Dilu);
            let cells = a.cells();
            let (x, y) = (noise(cells, 1), noise(cells, 2));
            let (mut ax, mut ay) = (vec![0.0; cells], vec![0.0; cells]);
            a.apply(&x, &mut ax);
            a.apply(&y, &mut ay);
            let (yax, xay) = (dot(&y, &ax), dot(&x, &ay));
            assert!((yax - xay).abs() <= 1e-12 * yax.abs().max(1.0), "not symmetric: {yax} vs {xay}");
            assert!(dot(&x, &ax) > 0.0 && dot(&y, &ay) > 0.0);
            let Built::Dilu(d) = &a.built else { unreachable!() };
            assert!(d.pivot.iter().all(|&d| d > 0.0), "DILU pivots must stay positive");
        }
    }

    /// CG needs a symmetric positive-definite preconditioner: the V-cycle is one on grids
    /// that coarsen unevenly (odd, periodic, one-cell axes), with and without an outlet.
    #[test]
    fn the_v_cycle_is_symmetric_and_positive_definite() {
        for (n, periodic, dz) in [
            ([9, 3, 20], [false, true, false], true),
            ([6, 5, 7], [true, true, true], false),
            ([1, 4, 33], [false; 3], true),
            ([16, 16, 16], [true, true, false], true),
        ] {
            let mut a = system_in(UNIT, n, periodic, dz, bed_eps, Preconditioner::Multigrid);
            let cells = a.cells();
            let (x, y) = (noise(cells, 4), noise(cells, 5));
            let (mut bx, mut by) = (vec![0.0; cells], vec![0.0; cells]);
            a.precondition(&x, &mut bx);
            a.precondition(&y, &mut by);
            let (ybx, xby) = (dot(&y, &bx), dot(&x, &by));
            let scale = dot(&x, &bx).abs().max(dot(&y, &by).abs());
            assert!((ybx - xby).abs() <= 1e-11 * scale, "{n:?}: not symmetric: {ybx} vs {xby}");
            assert!(dot(&x, &bx) > 0.0 && dot(&y, &by) > 0.0, "{n:?}: not positive");
        }
    }

    #[test]
    fn without_an_outlet_the_constants_are_the_null_space() {
        for kind in KINDS {
            let mut a = system_in(UNIT, [4, 3, 5], [true, false, false], false, eps_of, kind);
            assert!(a.singular());
            let mut y = vec![1.0; a.cells()];
            a.apply(&vec![1.0; a.cells()], &mut y);
            assert!(max_abs(&y) < 1e-10, "A·1 = {}", max_abs(&y));
            // a consistent right-hand side (the image of some x) is solved to round-off
            let x0 = noise(a.cells(), 3);
            let mut b = vec![0.0; a.cells()];
            a.apply(&x0, &mut b);
            let mut x = vec![0.0; a.cells()];
            let s = Pcg::new(a.cells()).solve(&mut a, &mut b, &mut x, 1e-12, 500);
            assert!(s.converged, "{kind:?}: {s:?}");
            let mean = x0.iter().sum::<f64>() / x0.len() as f64;
            let err = x.iter().zip(&x0).map(|(x, x0)| (x - (x0 - mean)).abs()).fold(0.0, f64::max);
            assert!(err < 1e-9, "{kind:?}: error {err}");
        }
    }

    /// phi = cos(2πx) cos(2πy) e^z on the unit cube, periodic in x and y, phi given at z = 0
    /// and 1; eps = 0.7 + 0.25 sin(2πx) cos(2πy); f = −div(eps grad phi) analytically.
    fn manufactured_error(m: usize, kind: Preconditioner) -> (f64, usize) {
        let n = [m, m, m];
        let mut a = system_in(UNIT, n, [true, true, false], true, eps_of, kind);
        let h = 1.0 / m as f64;
        let tp = 2.0 * PI;
        let phi = |x: [f64; 3]| (tp * x[0]).cos() * (tp * x[1]).cos() * x[2].exp();
        let f = |x: [f64; 3]| {
            let (sx, cx, sy, cy, ez) =
                ((tp * x[0]).sin(), (tp * x[0]).cos(), (tp * x[1]).sin(), (tp * x[1]).cos(), x[2].exp());
            let eps = eps_of(x);
            let (ex, ey) = (0.25 * tp * cx * cy, -0.25 * tp * sx * sy);
            let (px, py) = (-tp * sx * cy * ez, -tp * cx * sy * ez);
            let lap = (-2.0 * tp * tp + 1.0) * cx * cy * ez;
            -(ex * px + ey * py + eps * lap)
        };
        let cells = a.cells();
        let mut b = vec![0.0; cells];
        let mut exact = vec![0.0; cells];
        for c in 0..cells {
            let x = coord(n, c);
            let ctr = [(x[0] as f64 + 0.5) * h, (x[1] as f64 + 0.5) * h, (x[2] as f64 + 0.5) * h];
            b[c] = f(ctr);
            exact[c] = phi(ctr);
            for (k, zb) in [(0, 0.0), (m - 1, 1.0)] {
                if x[2] == k {
                    let fb = [ctr[0], ctr[1], zb];
                    b[c] += 2.0 * eps_of(fb) / (h * h) * phi(fb);
                }
            }
        }
        let mut x = vec![0.0; cells];
        let s = Pcg::new(cells).solve(&mut a, &mut b, &mut x, 1e-10, 10 * cells);
        assert!(s.converged, "{kind:?}: {s:?}");
        let err = x.iter().zip(&exact).map(|(x, e)| (x - e).abs()).fold(0.0, f64::max);
        (err, s.iterations)
    }

    #[test]
    fn pcg_converges_on_a_manufactured_solution_at_second_order() {
        for kind in KINDS {
            let (e16, it16) = manufactured_error(16, kind);
            let (e32, it32) = manufactured_error(32, kind);
            let order = (e16 / e32).log2();
            println!("{kind:?}: max error {e16:.3e} (16³, {it16} its), {e32:.3e} (32³, {it32} its), order {order:.3}");
            assert!(order > 1.9 && order < 2.2, "{kind:?}: observed order {order}");
            assert!(e32 < 1e-2, "{kind:?}: error {e32} (phi is of order 1)");
        }
    }

    /// Iterations to a relative residual of 1e-10 on a bed with a void-fraction jump (cubic
    /// cells, height 1).
    fn iterations(n: [usize; 3], periodic: [bool; 3], kind: Preconditioner) -> usize {
        let lengths = [0, 1, 2].map(|a| n[a] as f64 / n[2] as f64);
        let mut a = system_in(lengths, n, periodic, true, bed_eps, kind);
        let cells = a.cells();
        let mut b = noise(cells, 9);
        let tol = 1e-10 * max_abs(&b);
        let mut x = vec![0.0; cells];
        let s = Pcg::new(cells).solve(&mut a, &mut b, &mut x, tol, 10 * cells);
        assert!(s.converged, "{kind:?} {n:?}: {s:?}");
        s.iterations
    }

    #[test]
    fn multigrid_iterations_do_not_grow_with_the_grid() {
        let (mg, dilu): (Vec<usize>, Vec<usize>) = [12, 24, 48]
            .iter()
            .map(|&m| {
                let n = [m, m, m];
                let p = [true, true, false];
                (iterations(n, p, Preconditioner::Multigrid), iterations(n, p, Preconditioner::Dilu))
            })
            .unzip();
        println!("multigrid {mg:?}, DILU {dilu:?} iterations on 12³, 24³, 48³");
        assert!(mg[2] as f64 <= 1.5 * mg[0] as f64, "multigrid iterations grow: {mg:?}");
        assert!(dilu[2] as f64 >= 2.5 * dilu[0] as f64, "DILU was expected to grow ~ n: {dilu:?}");
        assert!(mg[2] < dilu[2], "multigrid {mg:?} against DILU {dilu:?}");
    }

    #[test]
    fn multigrid_converges_on_uneven_grids() {
        // a narrow bed's shape (odd, thin, tall) and one with a periodic odd axis
        for (n, periodic) in [([7, 3, 81], [false; 3]), ([5, 9, 40], [true, false, false])] {
            let (it, dilu) =
                (iterations(n, periodic, Preconditioner::Multigrid), iterations(n, periodic, Preconditioner::Dilu));
            println!("{n:?}: multigrid {it}, DILU {dilu} iterations");
            assert!(it < 40, "{n:?}: {it} iterations");
        }
    }

    #[test]
    fn the_solution_has_the_same_bits_for_every_thread_count() {
        for kind in KINDS {
            let solve = |threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("pool");
                pool.install(|| {
                    let mut a = system_in(UNIT, [20, 18, 40], [true, false, false], true, bed_eps, kind);
                    let cells = a.cells();
                    let mut b = noise(cells, 11);
                    let mut x = vec![0.0; cells];
                    Pcg::new(cells).solve(&mut a, &mut b, &mut x, 1e-9, 10 * cells);
                    x.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
                })
            };
            let one = solve(1);
            for t in [2, 3, 7] {
                assert!(solve(t) == one, "{kind:?}: {t} threads differ from 1");
            }
        }
    }

    #[test]
    fn dilu_beats_no_preconditioning() {
        // plain CG on the same system takes many more iterations (M = I reference)
        let mut a = system_in(UNIT, [24, 24, 24], [true, true, false], true, eps_of, Preconditioner::Dilu);
        let cells = a.cells();
        let b0 = noise(cells, 7);
        let mut x = vec![0.0; cells];
        let s = Pcg::new(cells).solve(&mut a, &mut b0.clone(), &mut x, 1e-8, 10 * cells);
        let mut identity = a.clone();
        let Built::Dilu(d) = &mut identity.built else { unreachable!() };
        d.lower.iter_mut().chain(d.upper.iter_mut()).for_each(|e| e.1 = 0.0);
        d.pivot.iter_mut().for_each(|d| *d = 1.0);
        let mut x2 = vec![0.0; cells];
        let s2 = Pcg::new(cells).solve(&mut identity, &mut b0.clone(), &mut x2, 1e-8, 10 * cells);
        println!("DILU {} iterations, none {}", s.iterations, s2.iterations);
        assert!(s.converged && s2.converged);
        assert!(s.iterations * 3 < s2.iterations * 2, "DILU {} vs none {}", s.iterations, s2.iterations);
    }
}
