//! Planar walls: infinite mass, their own material per species, static or moving by a
//! prescribed translation (a shaken floor, a piston).

use crate::prescribed::RigidMotion;
use glam::DVec3;

/// A plane through `point` whose unit `normal` points into the domain. Particles touch it
/// when their centre is closer to the plane than their radius.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    pub name: String,
    /// A point of the plane now; a moving wall's follows its motion from `origin`.
    pub point: DVec3,
    pub normal: DVec3,
    /// The plane's velocity now: a contact's dashpot and sliding see the particle's velocity
    /// relative to it, so a moving wall does work on what touches it.
    pub velocity: DVec3,
    /// The point at the start and the motion (a translation or an oscillation, which keep the
    /// normal); None: static. Like the wall particles', the state is a function of time alone.
    pub motion: Option<(DVec3, RigidMotion)>,
}

impl Wall {
    /// A static wall.
    pub fn fixed(name: String, point: DVec3, normal: DVec3) -> Self {
        Self { name, point, normal, velocity: DVec3::ZERO, motion: None }
    }

    /// Signed distance of `x` from the plane (positive inside).
    #[inline(always)]
    pub fn distance(&self, x: DVec3) -> f64 {
        (x - self.point).dot(self.normal)
    }

    /// Moves a moving wall to its position and velocity at time `t`.
    pub fn set(&mut self, t: f64) {
        if let Some((origin, motion)) = self.motion {
            self.point = motion.position(origin, t);
            self.velocity = motion.velocities(self.point, t).0;
        }
    }

    /// The wall's top speed at any time (0 for a static wall).
    pub fn peak_speed(&self) -> f64 {
        self.motion.map_or(0.0, |(_, m)| m.peak_speed(0.0))
    }
}
