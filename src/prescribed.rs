//! Prescribed motion of wall particles (a rotating drum's shell). Their state is a function of
//! time alone, computed from their positions at the start of the motion, never integrated: no
//! drift accumulates, and the state is the same whatever the step count or thread count.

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

/// The particles of one species moving by one rotation.
#[derive(Clone, Debug)]
struct Group {
    rotation: Rotation,
    /// Positions at the start of the motion (the initial ones), unwrapped.
    reference: Vec<DVec3>,
    /// Stable ids and current storage indices, in the order of `reference`.
    ids: Vec<u32>,
    index: Vec<u32>,
    /// The largest distance of a member from the axis.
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
    pub rotation: Rotation,
    pub ids: Vec<u32>,
    pub reference: Vec<DVec3>,
}

impl Prescribed {
    /// Groups the particles of each listed species (wall particles) under its rotation, taking
    /// their current positions as the positions at the start.
    pub fn new(rotations: &[(u16, Rotation)], p: &Particles) -> Self {
        let states = rotations
            .iter()
            .map(|&(species, rotation)| {
                let members = (0..p.len()).filter(|&i| p.species[i] == species);
                let (ids, reference) = members.map(|i| (p.id[i], p.pos[i])).unzip();
                GroupState { rotation, ids, reference }
            })
            .collect();
        Self::from_state(states, &p.id_order())
    }

    /// The groups from their states; `index_of_id[id]` is each stable id's storage index.
    pub fn from_state(states: Vec<GroupState>, index_of_id: &[usize]) -> Self {
        let groups = states
            .into_iter()
            .map(|GroupState { rotation, ids, reference }| {
                let reach = reference
                    .iter()
                    .map(|&x| {
                        let r = x - rotation.center;
                        (r - rotation.axis * rotation.axis.dot(r)).length()
                    })
                    .fold(0.0, f64::max);
                let index = ids.iter().map(|&id| index_of_id[id as usize] as u32).collect();
                Group { rotation, reference, ids, index, reach }
            })
            .collect();
        Self { groups }
    }

    /// Every group's state, for a checkpoint.
    pub fn state(&self) -> Vec<GroupState> {
        let state = |g: &Group| GroupState { rotation: g.rotation, ids: g.ids.clone(), reference: g.reference.clone() };
        self.groups.iter().map(state).collect()
    }

    /// Sets position (wrapped into the periodic box), velocity ω × (x − center) and angular
    /// velocity of every member to their values at time `t`.
    pub fn set(&self, p: &mut Particles, domain: &Domain, t: f64) {
        for g in &self.groups {
            let w = g.rotation.angular_velocity(t);
            for (&i, &x0) in g.index.iter().zip(&g.reference) {
                let x = g.rotation.position(x0, t);
                let i = i as usize;
                p.pos[i] = domain.wrap(x);
                p.vel[i] = w.cross(x - g.rotation.center);
                p.omega[i] = w;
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

    /// A bound on how far any member moves from time `t0` to `t1` (its arc, at most the
    /// reach times the angle turned): the neighbor-list rebuild policy adds it to the
    /// integrator's bound, so moving walls never outrun the skin.
    pub fn max_step(&self, t0: f64, t1: f64) -> f64 {
        self.groups.iter().map(|g| g.reach * (g.rotation.angle(t1) - g.rotation.angle(t0)).abs()).fold(0.0, f64::max)
    }

    /// The fastest member's speed at time `t`.
    pub fn max_speed(&self, t: f64) -> f64 {
        self.groups.iter().map(|g| g.reach * g.rotation.angular_velocity(t).length()).fold(0.0, f64::max)
    }

    /// Whether no wall particle moves.
    pub fn is_empty(&self) -> bool {
        self.groups.is_empty()
    }

    /// The fastest member's speed once every motion has started.
    pub fn top_speed(&self) -> f64 {
        self.max_speed(f64::INFINITY)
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
}
