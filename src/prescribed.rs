//! Prescribed motion of wall particles and planar walls (a rotating drum's shell, a hopper
//! gate sliding open, a shaken floor). Their state is a function of time alone, computed from their positions at the start of the
//! motion, never integrated: no drift accumulates, and the state is the same whatever the step
//! count or thread count.

use crate::domain::Domain;
use crate::particles::Particles;
use glam::DVec3;

/// A rigid rotation at `omega` rad/s about the unit `axis` through `center` (right-handed),
/// at rest before `start` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation {
    pub axis: DVec3,
    pub center: DVec3,
    pub omega: f64,
    pub start: f64,
}

impl Rotation {
    /// Angle turned by time `t`.
    pub fn angle(&self, t: f64) -> f64 {
        self.omega * (t - self.start).max(0.0)
    }

    /// Where the point at `x0` at the start lies at time `t` (Rodrigues' formula).
    pub fn position(&self, x0: DVec3, t: f64) -> DVec3 {
        let (s, c) = self.angle(t).sin_cos();
        let (a, r) = (self.axis, x0 - self.center);
        self.center + r * c + a.cross(r) * s + a * (a.dot(r) * (1.0 - c))
    }

    /// Angular velocity at time `t` (zero before the start).
    pub fn angular_velocity(&self, t: f64) -> DVec3 {
        if t >= self.start {
            self.omega * self.axis
        } else {
            DVec3::ZERO
        }
    }
}

/// A translation at `velocity` (m/s) from `start` until `stop` seconds (`f64::INFINITY`: for
/// ever), at rest before and after.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Translation {
    pub velocity: DVec3,
    pub start: f64,
    pub stop: f64,
}

impl Translation {
    /// Seconds spent moving by time `t`.
    pub fn moving_time(&self, t: f64) -> f64 {
        t.clamp(self.start, self.stop) - self.start
    }

    /// Where the point at `x0` at the start lies at time `t`.
    pub fn position(&self, x0: DVec3, t: f64) -> DVec3 {
        x0 + self.velocity * self.moving_time(t)
    }

    /// Velocity at time `t`: `velocity` from the start (included) to the stop (excluded).
    pub fn velocity_at(&self, t: f64) -> DVec3 {
        if t >= self.start && t < self.stop {
            self.velocity
        } else {
            DVec3::ZERO
        }
    }
}

/// A sinusoidal translation along the unit `direction` from `start` seconds, at rest before:
/// the displacement is `amplitude · (sin(ω t' + phase) − sin phase)` with ω = 2π `frequency`
/// and t' = t − start, so that the moving body starts where it was put whatever the phase.
/// A floor shaken vertically this way reaches the peak acceleration Γ g with Γ = A ω² / g.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Oscillation {
    pub direction: DVec3,
    pub amplitude: f64,
    pub frequency: f64,
    pub phase: f64,
    pub start: f64,
}

impl Oscillation {
    /// Angular frequency ω = 2π f (rad/s).
    pub fn omega(&self) -> f64 {
        std::f64::consts::TAU * self.frequency
    }

    /// Seconds spent moving by time `t`.
    fn moving_time(&self, t: f64) -> f64 {
        (t - self.start).max(0.0)
    }

    /// Displacement along `direction` at time `t` (m).
    fn offset(&self, t: f64) -> f64 {
        self.amplitude * ((self.omega() * self.moving_time(t) + self.phase).sin() - self.phase.sin())
    }

    /// Where the point at `x0` at the start lies at time `t`.
    pub fn position(&self, x0: DVec3, t: f64) -> DVec3 {
        x0 + self.direction * self.offset(t)
    }

    /// Velocity at time `t`: A ω cos(ω t' + phase) along `direction` from the start (included).
    pub fn velocity_at(&self, t: f64) -> DVec3 {
        if t >= self.start {
            self.direction * (self.amplitude * self.omega() * (self.omega() * (t - self.start) + self.phase).cos())
        } else {
            DVec3::ZERO
        }
    }

    /// The peak speed A ω.
    pub fn peak_speed(&self) -> f64 {
        self.amplitude * self.omega()
    }
}

/// The rigid motion of one group of wall particles, or of a planar wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RigidMotion {
    Rotate(Rotation),
    Translate(Translation),
    Oscillate(Oscillation),
}

impl RigidMotion {
    /// Where the point at `x0` at the start lies at time `t`.
    pub fn position(&self, x0: DVec3, t: f64) -> DVec3 {
        match self {
            RigidMotion::Rotate(r) => r.position(x0, t),
            RigidMotion::Translate(m) => m.position(x0, t),
            RigidMotion::Oscillate(o) => o.position(x0, t),
        }
    }

    /// Velocity and angular velocity at time `t` of the member now at `x` (unwrapped).
    pub fn velocities(&self, x: DVec3, t: f64) -> (DVec3, DVec3) {
        match self {
            RigidMotion::Rotate(r) => {
                let w = r.angular_velocity(t);
                (w.cross(x - r.center), w)
            }
            RigidMotion::Translate(m) => (m.velocity_at(t), DVec3::ZERO),
            RigidMotion::Oscillate(o) => (o.velocity_at(t), DVec3::ZERO),
        }
    }

    /// A bound on how far a member within `reach` of a rotation's axis moves from `t0` to `t1`.
    fn max_step(&self, reach: f64, t0: f64, t1: f64) -> f64 {
        match self {
            RigidMotion::Rotate(r) => reach * (r.angle(t1) - r.angle(t0)).abs(),
            RigidMotion::Translate(m) => m.velocity.length() * (m.moving_time(t1) - m.moving_time(t0)).abs(),
            // the path at the peak speed, and never more than the stroke 2A
            RigidMotion::Oscillate(o) => {
                (o.peak_speed() * (o.moving_time(t1) - o.moving_time(t0)).abs()).min(2.0 * o.amplitude)
            }
        }
    }

    /// The fastest member's speed at time `t`.
    fn max_speed(&self, reach: f64, t: f64) -> f64 {
        match self {
            RigidMotion::Rotate(r) => reach * r.angular_velocity(t).length(),
            RigidMotion::Translate(m) => m.velocity_at(t).length(),
            RigidMotion::Oscillate(o) => o.velocity_at(t).length(),
        }
    }

    /// The fastest member's speed at any time.
    pub fn peak_speed(&self, reach: f64) -> f64 {
        match self {
            RigidMotion::Rotate(r) => reach * r.omega.abs(),
            RigidMotion::Translate(m) => m.velocity.length(),
            RigidMotion::Oscillate(o) => o.peak_speed(),
        }
    }

    /// The largest distance of a point of `points` from a rotation's axis (0 for a translation
    /// or an oscillation).
    fn reach(&self, points: &[DVec3]) -> f64 {
        let RigidMotion::Rotate(r) = self else { return 0.0 };
        let radial = |&x: &DVec3| {
            let d = x - r.center;
            (d - r.axis * r.axis.dot(d)).length()
        };
        points.iter().map(radial).fold(0.0, f64::max)
    }
}

/// The particles of one species moving by one rigid motion.
#[derive(Clone, Debug)]
struct Group {
    motion: RigidMotion,
    /// Positions at the start of the motion (the initial ones), unwrapped.
    reference: Vec<DVec3>,
    /// Stable ids and current storage indices, in the order of `reference`.
    ids: Vec<u32>,
    index: Vec<u32>,
    /// The largest distance of a member from a rotation's axis.
    reach: f64,
}

/// Every prescribed-motion group of a simulation (none in most scenes).
#[derive(Clone, Debug, Default)]
pub struct Prescribed {
    groups: Vec<Group>,
}

/// What a group needs to resume after a restart: its motion and its members' positions at
/// the start, by stable id (their storage indices are the restarted run's business).
#[derive(Clone, Debug, PartialEq)]
pub struct GroupState {
    pub motion: RigidMotion,
    pub ids: Vec<u32>,
    pub reference: Vec<DVec3>,
}

impl Prescribed {
    /// Groups the particles of each listed species (wall particles) under its motion, taking
    /// their current positions as the positions at the start.
    pub fn new(motions: &[(u16, RigidMotion)], p: &Particles) -> Self {
        let states = motions
            .iter()
            .map(|&(species, motion)| {
                let members = (0..p.len()).filter(|&i| p.species[i] == species);
                let (ids, reference) = members.map(|i| (p.id[i], p.pos[i])).unzip();
                GroupState { motion, ids, reference }
            })
            .collect();
        Self::from_state(states, &p.id_order())
    }

    /// The groups from their states; `index_of_id[id]` is each stable id's storage index.
    pub fn from_state(states: Vec<GroupState>, index_of_id: &[usize]) -> Self {
        let groups = states
            .into_iter()
            .map(|GroupState { motion, ids, reference }| {
                let reach = motion.reach(&reference);
                let index = ids.iter().map(|&id| index_of_id[id as usize] as u32).collect();
                Group { motion, reference, ids, index, reach }
            })
            .collect();
        Self { groups }
    }

    /// Every group's state, for a checkpoint.
    pub fn state(&self) -> Vec<GroupState> {
        let state = |g: &Group| GroupState { motion: g.motion, ids: g.ids.clone(), reference: g.reference.clone() };
        self.groups.iter().map(state).collect()
    }

    /// Sets position (wrapped into the periodic box), velocity and angular velocity of every
    /// member to their values at time `t`.
    pub fn set(&self, p: &mut Particles, domain: &Domain, t: f64) {
        for g in &self.groups {
            for (&i, &x0) in g.index.iter().zip(&g.reference) {
                let x = g.motion.position(x0, t);
                let i = i as usize;
                p.pos[i] = domain.wrap(x);
                (p.vel[i], p.omega[i]) = g.motion.velocities(x, t);
            }
        }
    }

    /// Follows a reordering of the particles: `index_of_id[id]` is each stable id's new index.
    pub fn reindex(&mut self, index_of_id: &[u32]) {
        for g in &mut self.groups {
            for (i, &id) in g.index.iter_mut().zip(&g.ids) {
                *i = index_of_id[id as usize];
            }
        }
    }

    /// A bound on how far any member moves from time `t0` to `t1` (a rotation's arc, at most
    /// the reach times the angle turned; a translation's path): the neighbor-list rebuild
    /// policy adds it to the integrator's bound, so moving walls never outrun the skin.
    pub fn max_step(&self, t0: f64, t1: f64) -> f64 {
        self.groups.iter().map(|g| g.motion.max_step(g.reach, t0, t1)).fold(0.0, f64::max)
    }

    /// The fastest member's speed at time `t`.
    pub fn max_speed(&self, t: f64) -> f64 {
        self.groups.iter().map(|g| g.motion.max_speed(g.reach, t)).fold(0.0, f64::max)
    }

    /// Whether no wall particle moves.
    pub fn is_empty(&self) -> bool {
        self.groups.is_empty()
    }

    /// The fastest member's speed at any time.
    pub fn top_speed(&self) -> f64 {
        self.groups.iter().map(|g| g.motion.peak_speed(g.reach)).fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turn_about_y_is_right_handed() {
        let r = Rotation { axis: DVec3::Y, center: DVec3::new(1.0, 0.0, 1.0), omega: 2.0, start: 0.5 };
        // at rest before the start
        assert_eq!(r.position(DVec3::new(2.0, 3.0, 1.0), 0.25), DVec3::new(2.0, 3.0, 1.0));
        // +x turns towards −z about +y after a quarter turn (ω t = π/2)
        let x = r.position(DVec3::new(2.0, 3.0, 1.0), 0.5 + std::f64::consts::FRAC_PI_4);
        assert!((x - DVec3::new(1.0, 3.0, 0.0)).length() < 1e-15, "{x}");
        assert_eq!(r.angular_velocity(0.4), DVec3::ZERO);
        assert_eq!(r.angular_velocity(0.5), DVec3::new(0.0, 2.0, 0.0));
    }

    #[test]
    fn translation_moves_only_between_start_and_stop() {
        let m = RigidMotion::Translate(Translation { velocity: DVec3::new(-0.3, 0.0, 0.0), start: 1.0, stop: 1.5 });
        let x0 = DVec3::new(0.1, 0.2, 1.15);
        assert_eq!(m.position(x0, 0.5), x0);
        assert_eq!(m.velocities(x0, 0.999), (DVec3::ZERO, DVec3::ZERO));
        assert_eq!(m.velocities(x0, 1.0), (DVec3::new(-0.3, 0.0, 0.0), DVec3::ZERO));
        assert_eq!(m.position(x0, 1.25), x0 + DVec3::new(-0.3 * 0.25, 0.0, 0.0));
        assert_eq!(m.position(x0, 1.5), m.position(x0, 9.0));
        assert!((m.position(x0, 2.0) - (x0 - DVec3::new(0.15, 0.0, 0.0))).length() < 1e-15);
        assert_eq!(m.velocities(x0, 1.5).0, DVec3::ZERO);
        // the rebuild bound: the path in the window, nothing outside the motion
        assert!((m.max_step(0.0, 0.5, 1.25) - 0.075).abs() < 1e-15);
        assert_eq!(m.max_step(0.0, 1.6, 2.0), 0.0);
        assert_eq!((m.max_speed(0.0, 1.2), m.max_speed(0.0, 1.6), m.peak_speed(0.0)), (0.3, 0.0, 0.3));
    }

    #[test]
    fn oscillation_starts_in_place_and_its_velocity_is_the_derivative_of_its_position() {
        let o = Oscillation { direction: DVec3::Z, amplitude: 2e-3, frequency: 25.0, phase: 0.7, start: 0.1 };
        let m = RigidMotion::Oscillate(o);
        let x0 = DVec3::new(0.3, -0.2, 0.05);
        let w = std::f64::consts::TAU * 25.0;
        // at rest before the start, and in place at it whatever the phase
        assert_eq!(m.position(x0, 0.05), x0);
        assert_eq!(m.position(x0, 0.1), x0);
        assert_eq!(m.velocities(x0, 0.099), (DVec3::ZERO, DVec3::ZERO));
        for k in 0..40 {
            let t = 0.1 + 0.0013 * (k + 1) as f64;
            // the displacement A (sin(ω t' + φ) − sin φ), along the direction only
            let d = m.position(x0, t) - x0;
            assert!((d.z - 2e-3 * ((w * (t - 0.1) + 0.7).sin() - 0.7f64.sin())).abs() < 1e-15, "{t}");
            assert_eq!((d.x, d.y), (0.0, 0.0));
            // a central difference of the position is the velocity, to O(h²)
            let h = 1e-7;
            let fd = (m.position(x0, t + h) - m.position(x0, t - h)) / (2.0 * h);
            let (v, spin) = m.velocities(x0, t);
            assert!((fd - v).length() < 1e-7 * o.peak_speed(), "{t}: {fd} against {v}");
            assert_eq!(spin, DVec3::ZERO);
            assert!(v.length() <= o.peak_speed() * (1.0 + 1e-15));
            assert_eq!(m.max_speed(0.0, t), v.length());
        }
        // the peak speed A ω, reached where ω t' + φ = 2π
        assert!((m.peak_speed(0.0) - 2e-3 * w).abs() < 1e-15);
        let t_peak = 0.1 + (std::f64::consts::TAU - 0.7) / w;
        assert!((m.velocities(x0, t_peak).0.z - 2e-3 * w).abs() < 1e-12);
        // the rebuild bound covers the path, and never exceeds the stroke
        for (t0, t1) in [(0.0, 0.1), (0.1, 0.1001), (0.12, 0.125), (0.0, 5.0)] {
            let moved = (m.position(x0, t1) - m.position(x0, t0)).length();
            let bound = m.max_step(0.0, t0, t1);
            assert!(moved <= bound * (1.0 + 1e-12) && bound <= 4e-3, "{t0}..{t1}: {moved} > {bound}");
        }
        assert_eq!(m.max_step(0.0, 0.0, 0.1), 0.0);
    }
}
