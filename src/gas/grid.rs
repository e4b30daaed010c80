//! The staggered (MAC) grid: uniform Cartesian cells, pressure and void fraction at cell
//! centres, each velocity component on the faces normal to it.
//!
//! Every field (cell-centred or one velocity component) lives in one padded flat array of the
//! same shape, `(n + 1 + 2 G)` along each axis, with `G` ghost layers on each side: the
//! neighbour of any entry along axis `a` is always `± stride[a]`, so the stencils carry no
//! branches and every field shares one index function. A cell-centred field uses interior
//! indices `0..n`, component `c` uses `0..=n` along axis `c` (face `i` lies between cells
//! `i − 1` and `i`) and `0..n` along the others.

/// Ghost layers on each side (the limited second-order stencils reach two entries out).
pub const G: usize = 2;

/// Geometry and layout of the grid.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    /// Cells along each axis.
    pub n: [usize; 3],
    /// Cell size along each axis (m).
    pub h: [f64; 3],
    /// The low corner of the domain (m).
    pub lo: [f64; 3],
    pub periodic: [bool; 3],
    /// Strides of the padded layout: 1, ext₀, ext₀ ext₁.
    pub stride: [usize; 3],
    ext: [usize; 3],
}

/// `CELL` as a component index: a cell-centred field.
pub const CELL: usize = 3;

impl Grid {
    pub fn new(lo: [f64; 3], hi: [f64; 3], n: [usize; 3], periodic: [bool; 3]) -> Self {
        let ext = [n[0] + 1 + 2 * G, n[1] + 1 + 2 * G, n[2] + 1 + 2 * G];
        let h = [0, 1, 2].map(|a| (hi[a] - lo[a]) / n[a] as f64);
        Grid { n, h, lo, periodic, stride: [1, ext[0], ext[0] * ext[1]], ext }
    }

    /// Entries of one padded field.
    pub fn len(&self) -> usize {
        self.ext[0] * self.ext[1] * self.ext[2]
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A zero field.
    pub fn field(&self) -> Vec<f64> {
        vec![0.0; self.len()]
    }

    /// Flat index of interior-relative (i, j, k); ghosts are −G..0 and beyond the extent.
    #[inline(always)]
    pub fn at(&self, i: isize, j: isize, k: isize) -> usize {
        let g = G as isize;
        ((i + g) + self.stride[1] as isize * (j + g) + self.stride[2] as isize * (k + g)) as usize
    }

    /// (i, j, k) of a flat index, interior-relative.
    #[inline(always)]
    pub fn coord(&self, p: usize) -> [isize; 3] {
        let g = G as isize;
        [
            (p % self.ext[0]) as isize - g,
            ((p / self.ext[0]) % self.ext[1]) as isize - g,
            (p / self.stride[2]) as isize - g,
        ]
    }

    /// Interior entries of component `c` (or `CELL`) along each axis.
    pub fn extent(&self, c: usize) -> [usize; 3] {
        [0, 1, 2].map(|a| self.n[a] + usize::from(a == c))
    }

    /// Padded entries along axis `a`, as an interior-relative range.
    pub fn padded(&self, a: usize) -> std::ops::Range<isize> {
        -(G as isize)..(self.ext[a] - G) as isize
    }

    /// Position of entry (i, j, k) of component `c` (or a cell centre for `CELL`).
    pub fn position(&self, c: usize, x: [isize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.lo[a] + (x[a] as f64 + if a == c { 0.0 } else { 0.5 }) * self.h[a])
    }

    /// Number of cells.
    pub fn cells(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    /// Compact cell index (i + n₀ (j + n₁ k)) of interior cell (i, j, k).
    #[inline(always)]
    pub fn cell(&self, x: [isize; 3]) -> usize {
        x[0] as usize + self.n[0] * (x[1] as usize + self.n[1] * x[2] as usize)
    }

    pub fn cell_volume(&self) -> f64 {
        self.h[0] * self.h[1] * self.h[2]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_and_coordinate_are_inverse_over_the_padding() {
        let g = Grid::new([0.0; 3], [1.0, 2.0, 3.0], [3, 4, 2], [false; 3]);
        for k in g.padded(2) {
            for j in g.padded(1) {
                for i in g.padded(0) {
                    assert_eq!(g.coord(g.at(i, j, k)), [i, j, k]);
                }
            }
        }
        assert_eq!(g.at(1, 0, 0) - g.at(0, 0, 0), g.stride[0]);
        assert_eq!(g.at(0, 0, 1) - g.at(0, 0, 0), g.stride[2]);
        assert_eq!(g.h, [1.0 / 3.0, 0.5, 1.5]);
        assert_eq!(g.position(0, [0, 0, 0]), [0.0, 0.25, 0.75]);
    }
}
