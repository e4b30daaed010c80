//! Time integrators, described as the passes they make over the particles: each pass is a
//! [`Kick`] (a velocity kick, applied once or twice, then optionally a drift). The step loop
//! asks the integrator for the pass that goes before the force evaluation and the one after;
//! the one after is fused into the contact stage's per-particle gather (the forces are still
//! in registers there), so a step makes no separate pass over the particles.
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

/// Where a pass sits relative to the force evaluation of a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Half {
    BeforeForces,
    /// The last step of a stretch: the state ends as a full step's.
    AfterForces,
    /// Velocity Verlet's closing half kick fused with the next step's opening half (nothing
    /// happens between them: the forces are the same). Bitwise the same as the two passes.
    Between,
}

/// One pass over the particles: `kicks` times v += h (F/m + g), w += h T/I, then, if `drift`
/// is given, x += drift v (wrapped into the periodic box).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kick {
    pub h: f64,
    pub kicks: u32,
    pub drift: Option<f64>,
    pub gravity: DVec3,
}

/// What an integration pass saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Every velocity and position is finite.
    pub finite: bool,
    /// The largest distance any particle moved in this pass (max |v| h), when it moved them.
    pub max_step: Option<f64>,
}

/// Running totals of a pass: Σ|v|² (finite iff every new velocity is — then so is every new
/// position —) and the largest |v|².
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MotionSums {
    pub v2_sum: f64,
    pub v2_max: f64,
}

impl MotionSums {
    pub fn merge(self, o: MotionSums) -> MotionSums {
        MotionSums { v2_sum: self.v2_sum + o.v2_sum, v2_max: self.v2_max.max(o.v2_max) }
    }

    pub fn motion(self, kick: &Kick) -> Motion {
        Motion { finite: self.v2_sum.is_finite(), max_step: kick.drift.map(|h| self.v2_max.sqrt() * h) }
    }
}

impl Integrator {
    /// The pass at `half` of a step, or none (symplectic Euler does nothing before forces).
    ///
    /// `leapfrog_start` makes symplectic Euler's first kick a half kick, so that its velocity
    /// becomes the half-step velocity of a leapfrog started from (x0, v0) and positions follow
    /// the trajectory to second order (MFIX-Exa kicks a whole step: it starts dt/2 late).
    pub fn pass(&self, half: Half, gravity: DVec3, dt: f64, leapfrog_start: bool) -> Option<Kick> {
        let kick = |h: f64, kicks: u32, drift: Option<f64>| Some(Kick { h, kicks, drift, gravity });
        match (self, half) {
            (Integrator::SymplecticEuler, Half::BeforeForces) => None,
            (Integrator::SymplecticEuler, _) => kick(if leapfrog_start { 0.5 * dt } else { dt }, 1, Some(dt)),
            (Integrator::VelocityVerlet, Half::BeforeForces) => kick(0.5 * dt, 1, Some(dt)),
            (Integrator::VelocityVerlet, Half::AfterForces) => kick(0.5 * dt, 1, None),
            (Integrator::VelocityVerlet, Half::Between) => kick(0.5 * dt, 2, Some(dt)),
        }
    }
}

/// The pass `kick` over every particle, on its own (not fused into the contact stage).
pub fn apply(p: &mut Particles, domain: &Domain, kick: &Kick) -> Motion {
    let (force, torque, inv_m, inv_i) = (&p.force, &p.torque, &p.inv_mass, &p.inv_inertia);
    let block = block_len(inv_m.len().div_ceil(CHUNK));
    p.vel
        .par_chunks_mut(CHUNK)
        .zip(p.omega.par_chunks_mut(CHUNK))
        .zip(p.pos.par_chunks_mut(CHUNK))
        .zip(force.par_chunks(CHUNK).zip(torque.par_chunks(CHUNK)))
        .zip(inv_m.par_chunks(CHUNK).zip(inv_i.par_chunks(CHUNK)))
        .with_min_len(block)
        .map(|((((v, w), x), (f, t)), (im, ii))| {
            let mut sums = MotionSums::default();
            for k in 0..v.len() {
                kick_one(kick, domain, &mut v[k], &mut w[k], &mut x[k], f[k], t[k], im[k], ii[k], &mut sums);
            }
            sums
        })
        .reduce(MotionSums::default, MotionSums::merge)
        .motion(kick)
}

/// The pass for one particle (fixed particles, inverse mass 0, never move).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub fn kick_one(
    kick: &Kick,
    domain: &Domain,
    v: &mut DVec3,
    w: &mut DVec3,
    x: &mut DVec3,
    f: DVec3,
    t: DVec3,
    inv_m: f64,
    inv_i: f64,
    sums: &mut MotionSums,
) {
    if inv_m == 0.0 {
        return;
    }
    for _ in 0..kick.kicks {
        *v += kick.h * (f * inv_m + kick.gravity);
        *w += kick.h * (t * inv_i);
    }
    let v2 = v.length_squared();
    sums.v2_sum += v2;
    // a plain compare (f64::max pays for NaN rules; a NaN shows in v2_sum anyway)
    sums.v2_max = if v2 > sums.v2_max { v2 } else { sums.v2_max };
    if let Some(h) = kick.drift {
        *x = domain.wrap_step(*x + h * *v);
    }
}
