//! Time integrators. Both are split into a part before and a part after the force
//! evaluation, so the step loop reads the same for either.
//!
//! The drift also reports the fastest particle's speed (it touches the velocities anyway):
//! summed over steps it bounds how far any particle moved since the last neighbor build, so
//! the rebuild check needs a pass of its own only when that bound reaches half the skin.

use crate::contact::{block_len, CHUNK};
use crate::domain::Domain;
use crate::particles::Particles;
use glam::DVec3;
use rayon::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// MFIX-Exa: v' = v + dt a(x, v); x' = x + dt v'. First order in velocity, symplectic.
    SymplecticEuler,
    /// Kick–drift–kick velocity Verlet (second order; velocity-dependent forces see the
    /// half-step velocity).
    VelocityVerlet,
}

/// What an integration pass saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Every velocity and position is finite.
    pub finite: bool,
    /// The largest distance any particle moved in this pass (max |v| h), when it moved them.
    pub max_step: Option<f64>,
}

impl Integrator {
    /// Work before forces are evaluated at the new positions.
    pub fn before_forces(&self, p: &mut Particles, domain: &Domain, gravity: DVec3, dt: f64) -> Motion {
        match self {
            Integrator::SymplecticEuler => Motion { finite: true, max_step: None },
            Integrator::VelocityVerlet => advance(p, domain, gravity, 0.5 * dt, Some(dt)),
        }
    }

    /// Work after forces are evaluated.
    ///
    /// `leapfrog_start` makes symplectic Euler's first kick a half kick, so that its velocity
    /// becomes the half-step velocity of a leapfrog started from (x0, v0) and positions follow
    /// the trajectory to second order (MFIX-Exa kicks a whole step: it starts dt/2 late).
    pub fn after_forces(
        &self,
        p: &mut Particles,
        domain: &Domain,
        gravity: DVec3,
        dt: f64,
        leapfrog_start: bool,
    ) -> Motion {
        match self {
            Integrator::SymplecticEuler => {
                advance(p, domain, gravity, if leapfrog_start { 0.5 * dt } else { dt }, Some(dt))
            }
            Integrator::VelocityVerlet => advance(p, domain, gravity, 0.5 * dt, None),
        }
    }

    /// Velocity Verlet's closing half kick of one step and the opening half kick and drift of
    /// the next in one pass over the particles (nothing happens between them: the forces are
    /// the same). Bitwise the same as the two passes: each half kick is still added on its own.
    pub fn close_and_open(&self, p: &mut Particles, domain: &Domain, gravity: DVec3, dt: f64) -> Motion {
        debug_assert_eq!(*self, Integrator::VelocityVerlet);
        advance_with::<2>(p, domain, gravity, 0.5 * dt, Some(dt))
    }
}

/// Kick every mobile particle by `kick` (v += h (F/m + g), w += h T/I), then, if `drift` is
/// given, move it with the new velocity (x += drift v, wrapped into the periodic box).
fn advance(p: &mut Particles, domain: &Domain, gravity: DVec3, kick: f64, drift: Option<f64>) -> Motion {
    advance_with::<1>(p, domain, gravity, kick, drift)
}

/// [`advance`] with the kick applied `KICKS` times in a row.
fn advance_with<const KICKS: usize>(
    p: &mut Particles,
    domain: &Domain,
    gravity: DVec3,
    kick: f64,
    drift: Option<f64>,
) -> Motion {
    let (force, torque, inv_m, inv_i) = (&p.force, &p.torque, &p.inv_mass, &p.inv_inertia);
    let block = block_len(inv_m.len().div_ceil(CHUNK));
    let (check, vmax2) = p
        .vel
        .par_chunks_mut(CHUNK)
        .zip(p.omega.par_chunks_mut(CHUNK))
        .zip(p.pos.par_chunks_mut(CHUNK))
        .zip(force.par_chunks(CHUNK).zip(torque.par_chunks(CHUNK)))
        .zip(inv_m.par_chunks(CHUNK).zip(inv_i.par_chunks(CHUNK)))
        .with_min_len(block)
        .map(|((((v, w), x), (f, t)), (im, ii))| {
            let body = Chunk { v, w, x, f, t, inv_m: im, inv_i: ii };
            match drift {
                Some(h) => advance_chunk::<true, KICKS>(body, domain, gravity, kick, h),
                None => advance_chunk::<false, KICKS>(body, domain, gravity, kick, 0.0),
            }
        })
        .reduce(|| (0.0, 0.0f64), |a, b| (a.0 + b.0, a.1.max(b.1)));
    Motion { finite: check.is_finite(), max_step: drift.map(|h| vmax2.sqrt() * h) }
}

/// One chunk's slices of the particle arrays.
struct Chunk<'a> {
    v: &'a mut [DVec3],
    w: &'a mut [DVec3],
    x: &'a mut [DVec3],
    f: &'a [DVec3],
    t: &'a [DVec3],
    inv_m: &'a [f64],
    inv_i: &'a [f64],
}

/// Returns (Σ|v|², finite iff every new velocity is — then so is every new position —, and
/// the largest |v|²).
#[inline(never)]
fn advance_chunk<const DRIFT: bool, const KICKS: usize>(
    c: Chunk,
    domain: &Domain,
    gravity: DVec3,
    kick: f64,
    h: f64,
) -> (f64, f64) {
    let mut check = 0.0;
    let mut vmax2 = 0.0f64;
    let bodies =
        c.v.iter_mut()
            .zip(c.w.iter_mut())
            .zip(c.x.iter_mut())
            .zip(c.f.iter().zip(c.t))
            .zip(c.inv_m.iter().zip(c.inv_i));
    for ((((v, w), x), (f, t)), (&im, &ii)) in bodies {
        if im == 0.0 {
            continue; // fixed particle
        }
        for _ in 0..KICKS {
            *v += kick * (*f * im + gravity);
            *w += kick * (*t * ii);
        }
        let v2 = v.length_squared();
        check += v2;
        vmax2 = vmax2.max(v2);
        if DRIFT {
            *x = domain.wrap_step(*x + h * *v);
        }
    }
    (check, vmax2)
}
