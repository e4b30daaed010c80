//! Geometric multigrid V-cycle, the pressure CG's preconditioner that parallelizes and
//! whose iteration count does not grow with the grid (MFIX-Exa solves the same projection
//! with AMReX's geometric multigrid, MLMG).
//!
//! - Coarse grids aggregate 2 cells per axis (an axis already down to one cell is left as it
//!   is; the last aggregate of an odd axis holds one cell), so any grid shape coarsens down
//!   to at most [`BOTTOM_CELLS`] cells, the narrow beds' 8 × 3 × 80 as well as 128³.
//! - Coarse operators are 7-point stencils built from the fine one: a coarse face's
//!   coupling is the sum of the fine couplings across it divided by the axis's aggregation
//!   ratio, an outlet's diagonal share the sum over the aggregate divided by the largest
//!   ratio. Without the division that is Galerkin's Pᵀ A P for piecewise-constant P, which is
//!   twice as stiff along each coarsened axis as the coarse grid's own discretization (the
//!   sum of 4 couplings eps/h² against eps/(2h)² times the aggregate's 8 cells), so each
//!   level's correction comes out half too small, the halvings compound, and the iterations
//!   grow with the grid (measured with a fixed over-correction of 1.6 instead: 9, 12, 14 on
//!   12³, 24³, 48³; with the division 8, 9, 9). With it the coarse operator is the coarse
//!   discretization with eps averaged over each coarse face, as AMReX's MLMG rediscretizes;
//!   walls (zero couplings), outlets and periodic axes carry over. (Dividing outlets by the
//!   largest ratio is exact when the outlet's axis is coarsened, as it is on a bed's tall
//!   axis; elsewhere it only slows convergence, never changes the solution.)
//! - The smoother is a Chebyshev polynomial in D⁻¹A over the upper part of its spectrum,
//!   bounded above by Gershgorin's circles. Unlike Gauss–Seidel it is a sequence of
//!   element-wise updates and matrix–vector products, so it runs in parallel and gives the
//!   same bits for every thread count; unlike red–black ordering it needs no colouring
//!   (which odd periodic axes break). Being a symmetric polynomial, used the same way before
//!   and after the coarse correction, it makes the V-cycle a symmetric positive-definite
//!   operator, which is what CG requires of its preconditioner.
//! - Smoothing is point-wise, so cells much longer along one axis than another (not the
//!   scenes' near-cubic gas cells) would slow it down.
//! - The coarsest grid is solved exactly by a dense Cholesky factor (with the singular
//!   system's pivot at cell 0 raised, as DILU does, so that it stays positive definite).

use super::stencil::{coord, index, Stencil, CHUNK};
use rayon::prelude::*;

/// Coarsening stops at this many cells: the dense factor of the coarsest grid.
pub const BOTTOM_CELLS: usize = 64;

/// Degree of the Chebyshev smoothing polynomial (matrix–vector products per smoothing).
const DEGREE: usize = 3;

/// Lower end of the smoothed part of the spectrum of D⁻¹A, as a share of its upper bound.
const LOW_SHARE: f64 = 0.25;

/// One grid of the hierarchy: its smoother's data and the cycle's vectors.
#[derive(Clone, Debug)]
struct Level {
    n: [usize; 3],
    /// Cells per aggregate along each axis towards the next coarser grid.
    ratio: [usize; 3],
    /// The coarser cell each cell belongs to (empty on the coarsest grid).
    parent: Vec<u32>,
    inv_diag: Vec<f64>,
    /// Gershgorin's upper bound of the spectrum of D⁻¹A.
    upper: f64,
    x: Vec<f64>,
    b: Vec<f64>,
    r: Vec<f64>,
    d: Vec<f64>,
    t: Vec<f64>,
}

/// A coarse grid's operator and the couplings its assembly sums into.
#[derive(Clone, Debug)]
struct Coarse {
    stencil: Stencil,
    w: [Vec<f64>; 3],
    extra: Vec<f64>,
}

/// The hierarchy of one grid shape (allocated once; [`Self::assemble`] refills it in place).
#[derive(Clone, Debug)]
pub struct Multigrid {
    levels: Vec<Level>,
    /// `coarse[l]` is the operator of level l + 1 (level 0 is the caller's stencil).
    coarse: Vec<Coarse>,
    /// Row-major lower Cholesky factor of the coarsest operator.
    factor: Vec<f64>,
}

impl Multigrid {
    pub fn new(n: [usize; 3], periodic: [bool; 3]) -> Self {
        let (mut levels, mut coarse) = (Vec::new(), Vec::new());
        let mut m = n;
        loop {
            let cells = m[0] * m[1] * m[2];
            let bottom = cells <= BOTTOM_CELLS;
            let ratio = if bottom { [1; 3] } else { m.map(|k| if k > 1 { 2 } else { 1 }) };
            let mc = [0, 1, 2].map(|a| m[a].div_ceil(ratio[a]));
            let parent = if bottom {
                Vec::new()
            } else {
                (0..cells)
                    .map(|c| {
                        let x = coord(m, c);
                        index(mc, [0, 1, 2].map(|a| x[a] / ratio[a])) as u32
                    })
                    .collect()
            };
            let zeros = || vec![0.0; cells];
            levels.push(Level {
                n: m,
                ratio,
                parent,
                inv_diag: zeros(),
                upper: 0.0,
                x: zeros(),
                b: zeros(),
                r: zeros(),
                d: zeros(),
                t: zeros(),
            });
            if bottom {
                break;
            }
            let cc = mc[0] * mc[1] * mc[2];
            coarse.push(Coarse {
                stencil: Stencil::new(mc, periodic),
                w: [vec![0.0; cc], vec![0.0; cc], vec![0.0; cc]],
                extra: vec![0.0; cc],
            });
            m = mc;
        }
        let bottom = m[0] * m[1] * m[2];
        Multigrid { levels, coarse, factor: vec![0.0; bottom * bottom] }
    }

    /// Grids in the hierarchy, the finest included.
    pub fn depth(&self) -> usize {
        self.levels.len()
    }

    /// Rebuilds every coarse operator, smoother and the coarsest factor from `fine`.
    pub fn assemble(&mut self, fine: &Stencil) {
        assert_eq!(fine.n(), self.levels[0].n, "the hierarchy was built for another grid");
        for l in 0..self.coarse.len() {
            let (done, rest) = self.coarse.split_at_mut(l);
            let a = if l == 0 { fine } else { &done[l - 1].stencil };
            let c = &mut rest[0];
            galerkin(a, &self.levels[l], c);
            c.stencil.assemble(&c.w, &c.extra);
        }
        for (l, level) in self.levels.iter_mut().enumerate() {
            let a = if l == 0 { fine } else { &self.coarse[l - 1].stencil };
            smoother(a, level);
        }
        let last = self.levels.len() - 1;
        let a = if last == 0 { fine } else { &self.coarse[last - 1].stencil };
        cholesky(a, &mut self.factor);
    }

    /// z = B r, one V-cycle from zero (B is symmetric positive definite, fixed between
    /// assemblies: what CG needs of a preconditioner).
    pub fn apply(&mut self, fine: &Stencil, r: &[f64], z: &mut [f64]) {
        self.levels[0].b.copy_from_slice(r);
        cycle(0, fine, &self.coarse, &mut self.levels, &self.factor);
        z.copy_from_slice(&self.levels[0].x);
    }
}

/// The next coarser grid's operator (module text): the couplings across each coarse +a face
/// summed over the fine faces it is made of and divided by the ratio along a, the outlet
/// diagonals summed over the aggregate's cells and divided by the largest ratio. Each coarse
/// cell sums its own children in a fixed order (parallel, deterministic).
fn galerkin(a: &Stencil, fine: &Level, c: &mut Coarse) {
    let (n, r, nc) = (fine.n, fine.ratio, c.stencil.n());
    let [w0, w1, w2] = &mut c.w;
    crate::team::for_each(
        w0.par_chunks_mut(CHUNK)
            .zip(w1.par_chunks_mut(CHUNK))
            .zip(w2.par_chunks_mut(CHUNK).zip(c.extra.par_chunks_mut(CHUNK)))
            .enumerate(),
        |(k, ((w0, w1), (w2, extra)))| {
            for o in 0..w0.len() {
                let big = coord(nc, k * CHUNK + o);
                let lo = [0, 1, 2].map(|ax| big[ax] * r[ax]);
                let hi = [0, 1, 2].map(|ax| (lo[ax] + r[ax]).min(n[ax]));
                let (mut w, mut e) = ([0.0; 3], 0.0);
                for z in lo[2]..hi[2] {
                    for y in lo[1]..hi[1] {
                        for x in lo[0]..hi[0] {
                            let f = index(n, [x, y, z]);
                            e += a.extra()[f];
                            let at = [x, y, z];
                            for (ax, w) in w.iter_mut().enumerate() {
                                if at[ax] + 1 == hi[ax] {
                                    *w += a.w(ax)[f];
                                }
                            }
                        }
                    }
                }
                let rmax = r.iter().copied().max().unwrap_or(1) as f64;
                (w0[o], w1[o], w2[o], extra[o]) =
                    (w[0] / r[0] as f64, w[1] / r[1] as f64, w[2] / r[2] as f64, e / rmax);
            }
        },
    );
}

/// The smoother's inverse diagonal and Gershgorin's bound max_c (d_c + Σ_m w_cm) / d_c of
/// the spectrum of D⁻¹A (a max: the same for any split).
fn smoother(a: &Stencil, level: &mut Level) {
    level.inv_diag.iter_mut().zip(a.diag()).for_each(|(i, &d)| *i = if d > 0.0 { 1.0 / d } else { 0.0 });
    let bounds = (0..a.cells()).into_par_iter().map(|c| {
        let d = a.diag()[c];
        if d > 0.0 {
            (d + a.neighbours(c).map(|(_, w)| w).sum::<f64>()) / d
        } else {
            0.0
        }
    });
    level.upper = crate::team::reduce(bounds, 0.0, f64::max);
}

/// The dense Cholesky factor L (row-major, lower) of `a`, with the pivot at cell 0 raised for
/// a singular operator.
fn cholesky(a: &Stencil, l: &mut [f64]) {
    let m = a.cells();
    l.iter_mut().for_each(|v| *v = 0.0);
    for c in 0..m {
        l[c * m + c] = a.diag()[c] * if a.singular() && c == 0 { 2.0 } else { 1.0 };
        for (q, w) in a.neighbours(c) {
            l[c * m + q] -= w;
        }
    }
    for j in 0..m {
        let mut d = l[j * m + j];
        for k in 0..j {
            d -= l[j * m + k] * l[j * m + k];
        }
        // positive for a positive-definite matrix; the floor only keeps round-off finite
        let d = d.max(1e-300).sqrt();
        l[j * m + j] = d;
        for i in j + 1..m {
            let mut s = l[i * m + j];
            for k in 0..j {
                s -= l[i * m + k] * l[j * m + k];
            }
            l[i * m + j] = s / d;
        }
        for i in 0..j {
            l[i * m + j] = 0.0;
        }
    }
}

/// x = (L Lᵀ)⁻¹ b.
fn cholesky_solve(l: &[f64], b: &[f64], x: &mut [f64]) {
    let m = b.len();
    for i in 0..m {
        let s: f64 = (0..i).map(|k| l[i * m + k] * x[k]).sum();
        x[i] = (b[i] - s) / l[i * m + i];
    }
    for i in (0..m).rev() {
        let s: f64 = (i + 1..m).map(|k| l[k * m + i] * x[k]).sum();
        x[i] = (x[i] - s) / l[i * m + i];
    }
}

/// One V-cycle on level `l`: approximately solves A_l x = b from x = 0.
fn cycle(l: usize, fine: &Stencil, coarse: &[Coarse], levels: &mut [Level], factor: &[f64]) {
    let a = if l == 0 { fine } else { &coarse[l - 1].stencil };
    if l + 1 == levels.len() {
        let lv = &mut levels[l];
        cholesky_solve(factor, &lv.b, &mut lv.x);
        return;
    }
    {
        let (here, below) = levels[l..].split_first_mut().expect("level l exists");
        smooth(a, here, true);
        a.apply(&here.x, &mut here.r);
        crate::team::for_each(here.r.par_chunks_mut(CHUNK).zip(here.b.par_chunks(CHUNK)), |(r, b)| {
            r.iter_mut().zip(b).for_each(|(r, b)| *r = b - *r);
        });
        restrict(here, &mut below[0]);
    }
    cycle(l + 1, fine, coarse, levels, factor);
    let (here, below) = levels[l..].split_first_mut().expect("level l exists");
    let e = &below[0].x;
    crate::team::for_each(here.x.par_chunks_mut(CHUNK).zip(here.parent.par_chunks(CHUNK)), |(x, parent)| {
        x.iter_mut().zip(parent).for_each(|(x, &p)| *x += e[p as usize]);
    });
    smooth(a, here, false);
}

/// The coarse right-hand side: each coarse cell sums its children's residuals (Pᵀ r).
fn restrict(fine: &Level, coarse: &mut Level) {
    let (n, r, nc) = (fine.n, fine.ratio, coarse.n);
    crate::team::for_each(coarse.b.par_chunks_mut(CHUNK).enumerate(), |(k, bs)| {
        for (o, b) in bs.iter_mut().enumerate() {
            let big = coord(nc, k * CHUNK + o);
            let lo = [0, 1, 2].map(|ax| big[ax] * r[ax]);
            let hi = [0, 1, 2].map(|ax| (lo[ax] + r[ax]).min(n[ax]));
            let mut s = 0.0;
            for z in lo[2]..hi[2] {
                for y in lo[1]..hi[1] {
                    for x in lo[0]..hi[0] {
                        s += fine.r[index(n, [x, y, z])];
                    }
                }
            }
            *b = s;
        }
    });
}

/// Chebyshev smoothing of A x = b on [LOW_SHARE, 1] × the upper bound of D⁻¹A's spectrum:
/// x ← x + q(D⁻¹A) D⁻¹ (b − A x), from x = 0 when `from_zero`.
fn smooth(a: &Stencil, lv: &mut Level, from_zero: bool) {
    let (hi, lo) = (lv.upper, LOW_SHARE * lv.upper);
    if hi <= 0.0 {
        return;
    }
    let (theta, delta) = (0.5 * (hi + lo), 0.5 * (hi - lo));
    let sigma = theta / delta;
    let mut rho = 1.0 / sigma;
    if from_zero {
        crate::team::for_each(lv.x.par_iter_mut(), |x| *x = 0.0);
        lv.r.copy_from_slice(&lv.b);
    } else {
        a.apply(&lv.x, &mut lv.t);
        crate::team::for_each(
            lv.r.par_chunks_mut(CHUNK).zip(lv.b.par_chunks(CHUNK).zip(lv.t.par_chunks(CHUNK))),
            |(r, (b, t))| {
                r.iter_mut().zip(b.iter().zip(t)).for_each(|(r, (b, t))| *r = b - t);
            },
        );
    }
    crate::team::for_each(
        lv.d.par_chunks_mut(CHUNK).zip(lv.r.par_chunks(CHUNK).zip(lv.inv_diag.par_chunks(CHUNK))),
        |(d, (r, id))| {
            d.iter_mut().zip(r.iter().zip(id)).for_each(|(d, (r, id))| *d = r * id / theta);
        },
    );
    for k in 0..DEGREE {
        crate::team::for_each(lv.x.par_chunks_mut(CHUNK).zip(lv.d.par_chunks(CHUNK)), |(x, d)| {
            x.iter_mut().zip(d).for_each(|(x, d)| *x += d);
        });
        if k + 1 == DEGREE {
            break;
        }
        a.apply(&lv.d, &mut lv.t);
        let rho_new = 1.0 / (2.0 * sigma - rho);
        let (keep, add) = (rho_new * rho, 2.0 * rho_new / delta);
        crate::team::for_each(
            lv.r.par_chunks_mut(CHUNK)
                .zip(lv.t.par_chunks(CHUNK))
                .zip(lv.d.par_chunks_mut(CHUNK).zip(lv.inv_diag.par_chunks(CHUNK))),
            |((r, t), (d, id))| {
                for o in 0..r.len() {
                    r[o] -= t[o];
                    d[o] = keep * d[o] + add * id[o] * r[o];
                }
            },
        );
        rho = rho_new;
    }
}
