//! The variable-coefficient Poisson system of the projection, −div(eps grad p) = b on the
//! cell centres (7-point stencil), and its preconditioned conjugate-gradient solver.
//!
//! The matrix is written compactly, written here rather than taken from a crate: no
//! maintained Rust crate offers a structured-grid PCG with a deterministic parallel dot
//! product, and the whole solver is a few dozen lines. `(A x)_c = d_c x_c − Σ w_cm x_m`
//! with `w` the face coupling eps_f/h² (0 across a wall or inlet, where the pressure has a
//! zero normal gradient) and `d_c` the sum of the cell's couplings plus 2 eps_f/h² for each
//! outlet face (the Dirichlet value half a cell away). A is symmetric and weakly diagonally
//! dominant, so positive definite when an outlet exists and positive semi-definite (null
//! space: the constants) when none does.
//!
//! Preconditioner: diagonal-modified incomplete LU (DILU), M = (D + L) D⁻¹ (D + U) with L, U
//! the strict triangles of A and D chosen so that diag(M) = diag(A); for an M-matrix such as
//! this one D stays positive. Its sweeps are sequential; the matrix–vector product runs in
//! parallel element by element, and every dot product sums fixed chunks in chunk order, so
//! the solution is bitwise the same for any number of threads.

use rayon::prelude::*;

/// Cells per parallel chunk (fixed: the chunking, not the thread count, sets the sums).
const CHUNK: usize = 4096;

/// The system matrix on an `n[0] × n[1] × n[2]` cell grid, cell index `i + n0 (j + n1 k)`.
#[derive(Clone, Debug)]
pub struct Poisson {
    n: [usize; 3],
    periodic: [bool; 3],
    /// Coupling of each cell to its +axis neighbour (wrapping on periodic axes).
    w: [Vec<f64>; 3],
    diag: Vec<f64>,
    singular: bool,
    /// DILU pivots and the strict lower / upper neighbour lists (CSR) of the sweeps.
    pivot: Vec<f64>,
    lower_start: Vec<usize>,
    lower: Vec<(usize, f64)>,
    upper_start: Vec<usize>,
    upper: Vec<(usize, f64)>,
}

impl Poisson {
    /// `w[a][c]`: the coupling across the +a face of cell c (ignored across the last face of
    /// a non-periodic axis, and along a periodic axis of one cell, where it couples the cell
    /// to itself); `extra[c]`: what the cell's outlet faces add to the diagonal.
    pub fn new(n: [usize; 3], periodic: [bool; 3], w: &[Vec<f64>; 3], extra: &[f64]) -> Self {
        let cells = n[0] * n[1] * n[2];
        let mut p = Poisson {
            n,
            periodic,
            w: [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]],
            diag: vec![0.0; cells],
            singular: true,
            pivot: vec![0.0; cells],
            lower_start: vec![0; cells + 1],
            lower: Vec::new(),
            upper_start: vec![0; cells + 1],
            upper: Vec::new(),
        };
        p.assemble(w, extra);
        p
    }

    /// Re-assembles the matrix and its preconditioner for new couplings, in place (the
    /// neighbour lists keep their capacity: no allocation after the first assembly).
    pub fn assemble(&mut self, w: &[Vec<f64>; 3], extra: &[f64]) {
        let (n, cells) = (self.n, self.cells());
        for a in 0..3 {
            assert_eq!(w[a].len(), cells);
            for c in 0..cells {
                let last = coord(n, c)[a] + 1 == n[a];
                // a non-periodic axis ends at its last face; a periodic axis of one cell
                // couples the cell to itself (no flux)
                let cut = (last && !self.periodic[a]) || n[a] == 1;
                self.w[a][c] = if cut { 0.0 } else { w[a][c] };
            }
        }
        self.singular = extra.iter().all(|&d| d == 0.0);
        for c in 0..cells {
            self.diag[c] = extra[c] + self.neighbours(c).map(|(_, w)| w).sum::<f64>();
        }
        let (mut lower, mut upper) = (std::mem::take(&mut self.lower), std::mem::take(&mut self.upper));
        lower.clear();
        upper.clear();
        for c in 0..cells {
            for (m, w) in self.neighbours(c) {
                if m < c {
                    lower.push((m, w));
                } else {
                    upper.push((m, w));
                }
            }
            self.lower_start[c + 1] = lower.len();
            self.upper_start[c + 1] = upper.len();
        }
        (self.lower, self.upper) = (lower, upper);
        // Pivots: d_c = a_cc − Σ_{m<c} a_cm² / d_m, with the entries of a neighbour reached
        // through two faces (a periodic axis of two cells) merged first. A singular system
        // gets a pivot raised at cell 0 (only in M, not in A), which makes M positive definite;
        // CG on a consistent semi-definite system with such an M still converges.
        for c in 0..cells {
            let mut d = self.diag[c] * if self.singular && c == 0 { 2.0 } else { 1.0 };
            let low = &self.lower[self.lower_start[c]..self.lower_start[c + 1]];
            for (k, &(m, _)) in low.iter().enumerate() {
                if low[..k].iter().any(|&(q, _)| q == m) {
                    continue;
                }
                let a: f64 = low.iter().filter(|&&(q, _)| q == m).map(|&(_, w)| w).sum();
                d -= a * a / self.pivot[m];
            }
            self.pivot[c] = d;
        }
    }

    pub fn cells(&self) -> usize {
        self.diag.len()
    }

    /// Whether the constants are a null space (no outlet).
    pub fn singular(&self) -> bool {
        self.singular
    }

    /// The nonzero couplings of cell c: (neighbour, w), a neighbour once per shared face.
    fn neighbours(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        (0..3).flat_map(move |a| {
            let up = (self.step(c, a, true), self.w[a][c]);
            let down = self.step(c, a, false);
            let down = (down, self.w[a][down]);
            [up, down].into_iter().filter(move |&(m, w)| w != 0.0 && m != c)
        })
    }

    /// The cell one step along axis `a` (wrapping; for a non-periodic axis the wrapped cell
    /// is only ever met with a zero coupling).
    fn step(&self, c: usize, a: usize, up: bool) -> usize {
        let mut x = coord(self.n, c);
        x[a] = if up { (x[a] + 1) % self.n[a] } else { (x[a] + self.n[a] - 1) % self.n[a] };
        x[0] + self.n[0] * (x[1] + self.n[1] * x[2])
    }

    /// y = A x, element by element in parallel (each element's sum in a fixed order).
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let strides = [1, self.n[0], self.n[0] * self.n[1]];
        y.par_chunks_mut(CHUNK).enumerate().for_each(|(k, ys)| {
            for (o, y) in ys.iter_mut().enumerate() {
                let c = k * CHUNK + o;
                let xc = coord(self.n, c);
                let mut s = self.diag[c] * x[c];
                for a in 0..3 {
                    let n = self.n[a];
                    let up = if xc[a] + 1 == n { c + strides[a] - n * strides[a] } else { c + strides[a] };
                    let down = if xc[a] == 0 { c + (n - 1) * strides[a] } else { c - strides[a] };
                    s -= self.w[a][c] * x[up] + self.w[a][down] * x[down];
                }
                *y = s;
            }
        });
    }

    /// z = M⁻¹ r: forward sweep (D + L) y = r, then backward (D + U) z = D y.
    fn precondition(&self, r: &[f64], z: &mut [f64]) {
        for c in 0..r.len() {
            let s: f64 = self.lower[self.lower_start[c]..self.lower_start[c + 1]].iter().map(|&(m, w)| w * z[m]).sum();
            z[c] = (r[c] + s) / self.pivot[c];
        }
        for c in (0..r.len()).rev() {
            let s: f64 = self.upper[self.upper_start[c]..self.upper_start[c + 1]].iter().map(|&(m, w)| w * z[m]).sum();
            z[c] += s / self.pivot[c];
        }
    }
}

/// (i, j, k) of cell c.
fn coord(n: [usize; 3], c: usize) -> [usize; 3] {
    [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])]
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
    pub fn solve(&mut self, a: &Poisson, b: &mut [f64], x: &mut [f64], tol: f64, max_iter: usize) -> SolveStats {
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
                x.par_chunks_mut(CHUNK).zip(self.p.par_chunks(CHUNK)).for_each(|(x, p)| {
                    x.iter_mut().zip(p).for_each(|(x, p)| *x += alpha * p);
                });
                self.r.par_chunks_mut(CHUNK).zip(self.q.par_chunks(CHUNK)).for_each(|(r, q)| {
                    r.iter_mut().zip(q).for_each(|(r, q)| *r -= alpha * q);
                });
                if max_abs(&self.r) <= tol {
                    break;
                }
                a.precondition(&self.r, &mut self.z);
                let rz_new = self.dot_rz();
                let beta = rz_new / rz;
                rz = rz_new;
                self.p.par_chunks_mut(CHUNK).zip(self.z.par_chunks(CHUNK)).for_each(|(p, z)| {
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
    partial.par_iter_mut().enumerate().for_each(|(k, s)| {
        let r = k * CHUNK..((k + 1) * CHUNK).min(a.len());
        *s = a[r.clone()].iter().zip(&b[r]).map(|(a, b)| a * b).sum();
    });
    partial.iter().sum()
}

/// Σ a_i in the same fixed chunk order.
fn sum(partial: &mut [f64], a: &[f64]) -> f64 {
    partial.par_iter_mut().enumerate().for_each(|(k, s)| {
        *s = a[k * CHUNK..((k + 1) * CHUNK).min(a.len())].iter().sum();
    });
    partial.iter().sum()
}

/// max |v_i| (max is order-independent, so any parallel split gives the same value).
pub fn max_abs(v: &[f64]) -> f64 {
    v.par_chunks(CHUNK).map(|c| c.iter().fold(0.0f64, |m, x| m.max(x.abs()))).reduce(|| 0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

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

    /// Couplings from a cell-centred eps (face value: the mean of its two cells), h = 1/n.
    fn system(n: [usize; 3], periodic: [bool; 3], dirichlet_z: bool, eps: impl Fn([f64; 3]) -> f64) -> Poisson {
        let cells = n[0] * n[1] * n[2];
        let h = [1.0 / n[0] as f64, 1.0 / n[1] as f64, 1.0 / n[2] as f64];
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
                f[2] = if x[2] == 0 { 0.0 } else { 1.0 };
                dir[c] = 2.0 * eps(f) / (h[2] * h[2]);
            }
        }
        Poisson::new(n, periodic, &w, &dir)
    }

    fn eps_of(x: [f64; 3]) -> f64 {
        0.7 + 0.25 * (2.0 * PI * x[0]).sin() * (2.0 * PI * x[1]).cos()
    }

    #[test]
    fn the_matrix_is_symmetric_and_positive_definite() {
        for (n, periodic, dz) in [([5, 4, 3], [false; 3], true), ([4, 2, 3], [true, true, false], true)] {
            let a = system(n, periodic, dz, eps_of);
            let cells = a.cells();
            let (x, y) = (noise(cells, 1), noise(cells, 2));
            let (mut ax, mut ay) = (vec![0.0; cells], vec![0.0; cells]);
            a.apply(&x, &mut ax);
            a.apply(&y, &mut ay);
            let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
            let (yax, xay) = (dot(&y, &ax), dot(&x, &ay));
            assert!((yax - xay).abs() <= 1e-12 * yax.abs().max(1.0), "not symmetric: {yax} vs {xay}");
            assert!(dot(&x, &ax) > 0.0 && dot(&y, &ay) > 0.0);
            assert!(a.pivot.iter().all(|&d| d > 0.0), "DILU pivots must stay positive");
        }
    }

    #[test]
    fn without_an_outlet_the_constants_are_the_null_space() {
        let a = system([4, 3, 5], [true, false, false], false, eps_of);
        assert!(a.singular());
        let mut y = vec![1.0; a.cells()];
        a.apply(&vec![1.0; a.cells()], &mut y);
        assert!(max_abs(&y) < 1e-10, "A·1 = {}", max_abs(&y));
        // a consistent right-hand side (the image of some x) is solved to round-off
        let x0 = noise(a.cells(), 3);
        let mut b = vec![0.0; a.cells()];
        a.apply(&x0, &mut b);
        let mut x = vec![0.0; a.cells()];
        let s = Pcg::new(a.cells()).solve(&a, &mut b, &mut x, 1e-12, 500);
        assert!(s.converged, "{s:?}");
        let mean = x0.iter().sum::<f64>() / x0.len() as f64;
        let err = x.iter().zip(&x0).map(|(x, x0)| (x - (x0 - mean)).abs()).fold(0.0, f64::max);
        assert!(err < 1e-9, "error {err}");
    }

    /// phi = cos(2πx) cos(2πy) e^z on the unit cube, periodic in x and y, phi given at z = 0
    /// and 1; eps = 0.7 + 0.25 sin(2πx) cos(2πy); f = −div(eps grad phi) analytically.
    fn manufactured_error(m: usize) -> (f64, usize) {
        let n = [m, m, m];
        let a = system(n, [true, true, false], true, eps_of);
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
        let s = Pcg::new(cells).solve(&a, &mut b, &mut x, 1e-10, 10 * cells);
        assert!(s.converged, "{s:?}");
        let err = x.iter().zip(&exact).map(|(x, e)| (x - e).abs()).fold(0.0, f64::max);
        (err, s.iterations)
    }

    #[test]
    fn pcg_converges_on_a_manufactured_solution_at_second_order() {
        let (e16, it16) = manufactured_error(16);
        let (e32, it32) = manufactured_error(32);
        let order = (e16 / e32).log2();
        println!("manufactured: max error {e16:.3e} (16³, {it16} its), {e32:.3e} (32³, {it32} its), order {order:.3}");
        assert!(order > 1.9 && order < 2.2, "observed order {order}");
        assert!(e32 < 1e-2, "error {e32} (phi is of order 1)");
    }

    #[test]
    fn dilu_beats_no_preconditioning() {
        // plain CG on the same system takes many more iterations (M = I reference)
        let a = system([24, 24, 24], [true, true, false], true, eps_of);
        let cells = a.cells();
        let b0 = noise(cells, 7);
        let mut x = vec![0.0; cells];
        let s = Pcg::new(cells).solve(&a, &mut b0.clone(), &mut x, 1e-8, 10 * cells);
        let mut identity = a.clone();
        identity.lower.iter_mut().chain(identity.upper.iter_mut()).for_each(|e| e.1 = 0.0);
        identity.pivot.iter_mut().for_each(|d| *d = 1.0);
        let mut x2 = vec![0.0; cells];
        let s2 = Pcg::new(cells).solve(&identity, &mut b0.clone(), &mut x2, 1e-8, 10 * cells);
        println!("DILU {} iterations, none {}", s.iterations, s2.iterations);
        assert!(s.converged && s2.converged);
        assert!(s.iterations * 3 < s2.iterations * 2, "DILU {} vs none {}", s.iterations, s2.iterations);
    }
}
