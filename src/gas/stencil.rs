//! The 7-point operator of the pressure system, −div(eps grad p) on the cell centres, that
//! the solver and both of its preconditioners share: `(A x)_c = d_c x_c − Σ w_cm x_m` with
//! `w` the face coupling eps_f/h² (0 across a wall or inlet, where the pressure has a zero
//! normal gradient) and `d_c` the sum of the cell's couplings plus `extra_c`, what its outlet
//! faces add (2 eps_f/h² each: the Dirichlet value half a cell away). A is symmetric and
//! weakly diagonally dominant, so positive definite when an outlet exists and positive
//! semi-definite (null space: the constants) when none does. Multigrid's coarse operators
//! are stencils of the same form, so one type serves every level.

use rayon::prelude::*;

/// Cells per parallel chunk (fixed: the chunking, not the thread count, sets the sums).
pub const CHUNK: usize = 4096;

/// The operator on an `n[0] × n[1] × n[2]` cell grid, cell index `i + n0 (j + n1 k)`.
#[derive(Clone, Debug)]
pub struct Stencil {
    n: [usize; 3],
    periodic: [bool; 3],
    /// Coupling of each cell to its +axis neighbour (wrapping on periodic axes).
    w: [Vec<f64>; 3],
    extra: Vec<f64>,
    diag: Vec<f64>,
    singular: bool,
}

impl Stencil {
    /// A zero operator of the grid's shape (to be assembled).
    pub fn new(n: [usize; 3], periodic: [bool; 3]) -> Self {
        let cells = n[0] * n[1] * n[2];
        Stencil {
            n,
            periodic,
            w: [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]],
            extra: vec![0.0; cells],
            diag: vec![0.0; cells],
            singular: true,
        }
    }

    /// `w[a][c]`: the coupling across the +a face of cell c (ignored across the last face of
    /// a non-periodic axis, and along a periodic axis of one cell, where it couples the cell
    /// to itself); `extra[c]`: what the cell's outlet faces add to the diagonal. In place.
    pub fn assemble(&mut self, w: &[Vec<f64>; 3], extra: &[f64]) {
        let (n, cells) = (self.n, self.cells());
        assert_eq!(extra.len(), cells);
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
        self.extra.copy_from_slice(extra);
        self.singular = extra.iter().all(|&d| d == 0.0);
        for c in 0..cells {
            self.diag[c] = extra[c] + self.neighbours(c).map(|(_, w)| w).sum::<f64>();
        }
    }

    pub fn n(&self) -> [usize; 3] {
        self.n
    }

    pub fn periodic(&self) -> [bool; 3] {
        self.periodic
    }

    pub fn cells(&self) -> usize {
        self.diag.len()
    }

    /// Whether the constants are a null space (no outlet).
    pub fn singular(&self) -> bool {
        self.singular
    }

    pub fn diag(&self) -> &[f64] {
        &self.diag
    }

    /// The couplings across the +a faces (zero where the stencil cuts them).
    pub fn w(&self, a: usize) -> &[f64] {
        &self.w[a]
    }

    /// What the outlet faces add to each cell's diagonal.
    pub fn extra(&self) -> &[f64] {
        &self.extra
    }

    /// The nonzero couplings of cell c: (neighbour, w), a neighbour once per shared face.
    pub fn neighbours(&self, c: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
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
        index(self.n, x)
    }

    /// y = A x, element by element in parallel (each element's sum in a fixed order).
    pub fn apply(&self, x: &[f64], y: &mut [f64]) {
        let strides = [1, self.n[0], self.n[0] * self.n[1]];
        crate::team::for_each(y.par_chunks_mut(CHUNK).enumerate(), |(k, ys)| {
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
}

/// (i, j, k) of cell c.
pub fn coord(n: [usize; 3], c: usize) -> [usize; 3] {
    [c % n[0], (c / n[0]) % n[1], c / (n[0] * n[1])]
}

/// Cell index of (i, j, k).
pub fn index(n: [usize; 3], x: [usize; 3]) -> usize {
    x[0] + n[0] * (x[1] + n[1] * x[2])
}
