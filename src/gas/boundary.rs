//! What each domain face does to the gas, and the ghost values that make the interior
//! stencils see it.
//!
//! A boundary face of the MAC grid carries the normal velocity component itself; the other
//! components and cell fields sit half a cell inside, so a value imposed at the face is met
//! by a mirrored ghost (ghost = 2 v_b − inside: the mean of the two is v_b).

use super::grid::{Grid, CELL, G};
use std::ops::Range;

/// The condition on one domain face.
#[derive(Clone, Debug, PartialEq)]
pub enum Face {
    /// Follows the domain: the opposite face's values wrap around.
    Periodic,
    /// A prescribed velocity (m/s, all three components) that follows a schedule in time.
    /// The pressure has a zero normal gradient there.
    Inlet(InletSchedule),
    /// A prescribed pressure (Pa); the velocity has a zero normal gradient.
    Outlet { pressure: f64 },
    /// Zero velocity.
    NoSlip,
    /// Zero normal velocity, zero tangential stress.
    FreeSlip,
}

/// An inlet's velocity in time: linear between the points `(time, velocity)` (times
/// ascending), held at the first before it and at the last after it. A fluidized bed's
/// protocol (settle at one speed, then step up over an interval) and a defluidization curve
/// (a slow decrease) are schedules; a plain inlet is one point, or a ramp from rest.
#[derive(Clone, Debug, PartialEq)]
pub struct InletSchedule {
    pub points: Vec<(f64, [f64; 3])>,
}

impl InletSchedule {
    /// `velocity` reached linearly over `ramp` seconds from rest (0: at once): no impulsive
    /// start.
    pub fn ramp(velocity: [f64; 3], ramp: f64) -> Self {
        let points = if ramp > 0.0 { vec![(0.0, [0.0; 3]), (ramp, velocity)] } else { vec![(0.0, velocity)] };
        Self { points }
    }

    /// The velocity at time t.
    pub fn at(&self, t: f64) -> [f64; 3] {
        let p = &self.points;
        let k = p.partition_point(|&(tk, _)| tk <= t);
        if k == 0 {
            return p[0].1;
        }
        if k == p.len() {
            return p[k - 1].1;
        }
        let ((t0, v0), (t1, v1)) = (p[k - 1], p[k]);
        let s = (t - t0) / (t1 - t0);
        std::array::from_fn(|c| v0[c] + s * (v1[c] - v0[c]))
    }
}

impl Face {
    /// A constant inlet reached over `ramp` seconds from rest.
    pub fn inlet(velocity: [f64; 3], ramp: f64) -> Self {
        Face::Inlet(InletSchedule::ramp(velocity, ramp))
    }

    /// The inlet's velocity at time t (zero for the other kinds).
    pub fn velocity(&self, t: f64) -> [f64; 3] {
        match self {
            Face::Inlet(schedule) => schedule.at(t),
            _ => [0.0; 3],
        }
    }

    /// An outlet's pressure (0 for the other kinds).
    pub fn outlet_pressure(&self) -> f64 {
        if let Face::Outlet { pressure } = *self {
            pressure
        } else {
            0.0
        }
    }

    pub fn is_outlet(&self) -> bool {
        matches!(self, Face::Outlet { .. })
    }
}

/// The six faces: `faces[axis][0]` the low one, `faces[axis][1]` the high one.
#[derive(Clone, Debug, PartialEq)]
pub struct Boundaries {
    pub faces: [[Face; 2]; 3],
}

impl Boundaries {
    /// Entries of component `c` that the momentum equation advances (the rest are imposed):
    /// along its own axis the interior faces, plus an outlet's boundary face (its normal
    /// velocity is free) or, on a periodic axis, face 0 (face n is its copy).
    pub fn active(&self, grid: &Grid, c: usize) -> [Range<isize>; 3] {
        [0, 1, 2].map(|a| {
            let n = grid.n[a] as isize;
            if a != c {
                0..n
            } else if grid.periodic[a] {
                0..n
            } else {
                let lo = if self.faces[a][0].is_outlet() { 0 } else { 1 };
                let hi = if self.faces[a][1].is_outlet() { n + 1 } else { n };
                lo..hi
            }
        })
    }

    /// Sets the imposed normal velocity of component `c` on the inlet and wall faces along
    /// its axis at time t.
    pub fn set_normal(&self, grid: &Grid, c: usize, u: &mut [f64], t: f64) {
        if grid.periodic[c] {
            return;
        }
        for (side, face) in self.faces[c].iter().enumerate() {
            if face.is_outlet() {
                continue;
            }
            let v = face.velocity(t)[c];
            let idx = if side == 0 { 0 } else { grid.n[c] as isize };
            for_lines(grid, c, |at| u[at(idx)] = v);
        }
    }

    /// Copies face 0 of each periodic component onto face n (the same face), where the
    /// divergence reads it.
    pub fn wrap_faces(&self, grid: &Grid, u: &mut [Vec<f64>; 3]) {
        for (c, uc) in u.iter_mut().enumerate() {
            if grid.periodic[c] {
                let n = grid.n[c] as isize;
                for_lines(grid, c, |at| uc[at(n)] = uc[at(0)]);
            }
        }
    }

    /// Fills the ghost layers of component `c` (0..3) or of a cell field (`CELL`, zero
    /// normal gradient at every non-periodic face) for time t. Axis by axis over the padded
    /// lines, so that edge and corner ghosts end up consistent.
    pub fn fill_ghosts(&self, grid: &Grid, c: usize, u: &mut [f64], t: f64) {
        for a in 0..3 {
            let n = grid.n[a] as isize;
            if grid.periodic[a] {
                for_lines(grid, a, |at| {
                    for g in (-(G as isize)..0).chain(n..n + G as isize + 1) {
                        u[at(g)] = u[at(g.rem_euclid(n))];
                    }
                });
                continue;
            }
            for (side, face) in self.faces[a].iter().enumerate() {
                let hi = side == 1;
                if a == c {
                    // the normal component: odd mirror about the imposed face value (an even
                    // one at an outlet, whose value is free)
                    let b = if hi { n } else { 0 };
                    let outlet = face.is_outlet();
                    for_lines(grid, a, |at| {
                        let ub = u[at(b)];
                        for m in 1..=G as isize {
                            let (ghost, inside) = if hi { (b + m, b - m.min(n)) } else { (b - m, b + m.min(n)) };
                            u[at(ghost)] = if outlet { ub } else { 2.0 * ub - u[at(inside)] };
                        }
                    });
                } else {
                    // tangential components and cell fields: even or odd mirror about the face
                    let (sign, vb) = match face {
                        _ if c == CELL => (1.0, 0.0),
                        Face::NoSlip => (-1.0, 0.0),
                        Face::Inlet(_) => (-1.0, 2.0 * face.velocity(t)[c]),
                        Face::FreeSlip | Face::Outlet { .. } | Face::Periodic => (1.0, 0.0),
                    };
                    for_lines(grid, a, |at| {
                        for m in 1..=G as isize {
                            let (ghost, inside) =
                                if hi { (n - 1 + m, (n - m).max(0)) } else { (-m, (m - 1).min(n - 1)) };
                            u[at(ghost)] = vb + sign * u[at(inside)];
                        }
                    });
                }
            }
        }
    }

    /// Whether any face is an outlet (the pressure level is then fixed).
    pub fn has_outlet(&self) -> bool {
        self.faces.iter().flatten().any(Face::is_outlet)
    }

    /// The first outlet's pressure (the reference level the solve works relative to).
    pub fn reference_pressure(&self) -> f64 {
        self.faces
            .iter()
            .flatten()
            .find_map(|f| if let Face::Outlet { pressure } = f { Some(*pressure) } else { None })
            .unwrap_or(0.0)
    }
}

/// Calls `f` once per padded line along axis `a`, with the flat index of entry `g` on it.
fn for_lines(grid: &Grid, a: usize, mut f: impl FnMut(&dyn Fn(isize) -> usize)) {
    let (b, c) = ((a + 1) % 3, (a + 2) % 3);
    for y in grid.padded(c) {
        for x in grid.padded(b) {
            let mut base = [0isize; 3];
            base[b] = x;
            base[c] = y;
            let p0 = grid.at(base[0], base[1], base[2]) as isize;
            let s = grid.stride[a] as isize;
            f(&|g: isize| (p0 + g * s) as usize);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walls() -> Boundaries {
        Boundaries {
            faces: [
                [Face::inlet([2.0, 1.0, 0.0], 1.0), Face::Outlet { pressure: 5.0 }],
                [Face::NoSlip, Face::FreeSlip],
                [Face::Periodic, Face::Periodic],
            ],
        }
    }

    #[test]
    fn ghosts_mirror_each_face_condition() {
        let grid = Grid::new([0.0; 3], [1.0; 3], [4, 3, 2], [false, false, true]);
        let bc = walls();
        // v (component 1): tangential to x faces, normal to y faces
        let mut v = grid.field();
        for p in 0..v.len() {
            let x = grid.coord(p);
            v[p] = 1.0 + x[0] as f64 + 10.0 * x[1] as f64 + 100.0 * x[2] as f64;
        }
        bc.set_normal(&grid, 1, &mut v, 0.5);
        bc.fill_ghosts(&grid, 1, &mut v, 0.5);
        let at = |i, j, k| v[grid.at(i, j, k)];
        // inlet at x-lo: v = 0.5 (ramped), ghost = 2·0.5 − inside
        assert_eq!(at(-1, 1, 0), 1.0 - at(0, 1, 0));
        assert_eq!(at(-2, 1, 0), 1.0 - at(1, 1, 0));
        // outlet at x-hi: zero gradient
        assert_eq!(at(4, 1, 0), at(3, 1, 0));
        // no-slip y-lo: the normal face value is 0, ghosts odd about it
        assert_eq!(at(2, 0, 1), 0.0);
        assert_eq!(at(2, -1, 1), -at(2, 1, 1));
        // periodic z: wraps
        assert_eq!(at(2, 1, -1), at(2, 1, 1));
        assert_eq!(at(2, 1, 2), at(2, 1, 0));
        // u (component 0) at the no-slip wall: odd; at the free-slip wall: even
        let mut u = grid.field();
        for p in 0..u.len() {
            u[p] = 1.0 + grid.coord(p)[1] as f64;
        }
        bc.fill_ghosts(&grid, 0, &mut u, 0.5);
        assert_eq!(u[grid.at(2, -1, 0)], -u[grid.at(2, 0, 0)]);
        assert_eq!(u[grid.at(2, 3, 0)], u[grid.at(2, 2, 0)]);
        assert_eq!(u[grid.at(2, 4, 0)], u[grid.at(2, 1, 0)]);
    }

    #[test]
    fn the_inlet_ramps_linearly_then_holds() {
        let f = Face::inlet([0.0, 0.0, 3.0], 2.0);
        assert_eq!(f.velocity(0.5), [0.0, 0.0, 0.75]);
        assert_eq!(f.velocity(5.0), [0.0, 0.0, 3.0]);
        assert_eq!(Face::inlet([1.0; 3], 0.0).velocity(0.0), [1.0; 3]);
    }

    #[test]
    fn a_schedule_holds_steps_up_and_holds_again() {
        // the Goldschmidt protocol: 0.8 m/s to 1.8 s, up to 1.15 m/s at 2.0 s
        let s = InletSchedule { points: vec![(0.0, [0.0, 0.0, 0.8]), (1.8, [0.0, 0.0, 0.8]), (2.0, [0.0, 0.0, 1.15])] };
        assert_eq!(s.at(-1.0), [0.0, 0.0, 0.8]);
        assert_eq!(s.at(1.0), [0.0, 0.0, 0.8]);
        assert!((s.at(1.9)[2] - 0.975).abs() < 1e-12);
        assert_eq!(s.at(2.0), [0.0, 0.0, 1.15]);
        assert_eq!(s.at(60.0), [0.0, 0.0, 1.15]);
    }
}
