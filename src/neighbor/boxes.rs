//! Boxes: the domain tiled into axis-aligned boxes, the unit that owns particles, carries its
//! own size binning and grids, and (later) maps onto an MPI rank or a GPU work group.
//!
//! A particle is owned by the box holding its centre. Each box also sees a halo: every
//! particle (or periodic image of one) within the particle's reach of the box, so that a
//! box's owned particles find all their partners among its own and its halo particles.

use crate::domain::Domain;
use glam::DVec3;

/// A regular tiling of the domain into boxes.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxLayout {
    pub dims: [usize; 3],
    /// Edge lengths of one box.
    pub size: DVec3,
    lo: DVec3,
    len: DVec3,
    periodic: [bool; 3],
}

/// One halo entry a particle contributes: the box that sees it and the shift of the image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HaloImage {
    pub box_index: usize,
    pub shift: DVec3,
}

impl BoxLayout {
    /// Boxes at least `edge` wide (fewer if the domain is smaller), never narrower than
    /// `reach`, the farthest a particle's partners can be: a halo then only spans the
    /// adjacent boxes.
    pub fn new(domain: &Domain, edge: f64, reach: f64) -> Self {
        let len = domain.length();
        let h = edge.max(reach).max(f64::MIN_POSITIVE);
        let dims = [0, 1, 2].map(|a| ((len[a] / h).floor() as usize).clamp(1, 1 << 10));
        let size = DVec3::new(len.x / dims[0] as f64, len.y / dims[1] as f64, len.z / dims[2] as f64);
        Self { dims, size, lo: domain.lo, len, periodic: domain.periodic }
    }

    pub fn n_boxes(&self) -> usize {
        self.dims.iter().product()
    }

    /// Box coordinates of a position (clamped: particles pressed slightly past a wall belong
    /// to the edge box).
    #[inline(always)]
    pub fn coords(&self, x: DVec3) -> [usize; 3] {
        let r = (x - self.lo) / self.size;
        [0, 1, 2].map(|a| (r[a].max(0.0) as usize).min(self.dims[a] - 1))
    }

    #[inline(always)]
    pub fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.dims[1] + c[1]) * self.dims[0] + c[0]
    }

    /// The lower corner and the upper corner of box `b`.
    pub fn bounds(&self, b: usize) -> (DVec3, DVec3) {
        let c = [b % self.dims[0], (b / self.dims[0]) % self.dims[1], b / (self.dims[0] * self.dims[1])];
        let lo = self.lo + DVec3::new(c[0] as f64, c[1] as f64, c[2] as f64) * self.size;
        (lo, lo + self.size)
    }

    pub fn box_volume(&self) -> f64 {
        self.size.x * self.size.y * self.size.z
    }

    /// Calls `f` for every box (other than its owner, unshifted) whose halo holds the
    /// particle at `x` with the given reach, with the shift of the image that box sees.
    /// Along each axis a particle is seen by its own box and by the neighbor across each face
    /// it is within `reach` of (wrapping with a shift of ± the period on periodic axes).
    #[inline]
    pub fn for_each_halo(&self, x: DVec3, owner: [usize; 3], reach: f64, mut f: impl FnMut(HaloImage)) {
        // per axis: (box coordinate, shift) of up to three boxes
        let mut axis = [[(0usize, 0.0f64); 3]; 3];
        let mut count = [0usize; 3];
        for a in 0..3 {
            let (c, n) = (owner[a], self.dims[a]);
            axis[a][0] = (c, 0.0);
            count[a] = 1;
            let box_lo = self.lo[a] + c as f64 * self.size[a];
            if x[a] - box_lo < reach {
                if c > 0 {
                    axis[a][count[a]] = (c - 1, 0.0);
                    count[a] += 1;
                } else if self.periodic[a] {
                    axis[a][count[a]] = (n - 1, self.len[a]);
                    count[a] += 1;
                }
            }
            if box_lo + self.size[a] - x[a] < reach {
                if c + 1 < n {
                    axis[a][count[a]] = (c + 1, 0.0);
                    count[a] += 1;
                } else if self.periodic[a] {
                    axis[a][count[a]] = (0, -self.len[a]);
                    count[a] += 1;
                }
            }
        }
        for &(cz, sz) in &axis[2][..count[2]] {
            for &(cy, sy) in &axis[1][..count[1]] {
                for &(cx, sx) in &axis[0][..count[0]] {
                    let shift = DVec3::new(sx, sy, sz);
                    let box_index = self.index([cx, cy, cz]);
                    if [cx, cy, cz] != owner || shift != DVec3::ZERO {
                        f(HaloImage { box_index, shift });
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corner_particle_is_seen_by_the_seven_other_boxes_around_the_corner() {
        let d = Domain::new(DVec3::ZERO, DVec3::splat(3.0), [true; 3]);
        let l = BoxLayout::new(&d, 1.0, 0.2);
        assert_eq!(l.dims, [3, 3, 3]);
        let x = DVec3::splat(0.1);
        let mut seen = Vec::new();
        l.for_each_halo(x, l.coords(x), 0.2, |h| seen.push(h));
        assert_eq!(seen.len(), 7);
        // the image in the far corner box is shifted by a whole period on every axis
        assert!(seen.iter().any(|h| h.box_index == 26 && h.shift == DVec3::splat(3.0)));
    }

    #[test]
    fn one_periodic_box_sees_the_images_of_its_own_particles() {
        let d = Domain::new(DVec3::ZERO, DVec3::new(1.0, 5.0, 5.0), [true, false, false]);
        let l = BoxLayout::new(&d, 2.0, 0.2);
        assert_eq!(l.dims, [1, 2, 2]);
        let x = DVec3::new(0.05, 1.0, 1.0);
        let mut seen = Vec::new();
        l.for_each_halo(x, l.coords(x), 0.2, |h| seen.push(h));
        assert_eq!(seen, vec![HaloImage { box_index: 0, shift: DVec3::new(1.0, 0.0, 0.0) }]);
    }

    #[test]
    fn walls_give_no_images() {
        let d = Domain::new(DVec3::ZERO, DVec3::splat(2.0), [false; 3]);
        let l = BoxLayout::new(&d, 1.0, 0.2);
        let x = DVec3::splat(0.05);
        let mut n = 0;
        l.for_each_halo(x, l.coords(x), 0.2, |_| n += 1);
        assert_eq!(n, 0);
    }
}
