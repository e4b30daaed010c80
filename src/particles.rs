//! Structure-of-arrays particle store: each hot field is its own contiguous array.

use glam::DVec3;

/// Particle flags (bit set).
pub mod flags {
    /// Never moved by the integrator (a wall particle); has zero inverse mass.
    pub const FIXED: u8 = 1;
}

/// One particle as the scene builder hands it over.
#[derive(Clone, Debug, PartialEq)]
pub struct ParticleInit {
    pub species: u16,
    pub radius: f64,
    pub density: f64,
    pub position: DVec3,
    pub velocity: DVec3,
    pub omega: DVec3,
    pub flags: u8,
}

/// All particles. Storage order is arbitrary (the engine sorts by cell for locality);
/// `id` is the stable identity used for canonical ordering, history keys and hashing.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub pos: Vec<DVec3>,
    pub vel: Vec<DVec3>,
    pub omega: Vec<DVec3>,
    pub force: Vec<DVec3>,
    pub torque: Vec<DVec3>,
    pub radius: Vec<f64>,
    pub mass: Vec<f64>,
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
    pub species: Vec<u16>,
    pub flags: Vec<u8>,
    pub id: Vec<u32>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// The particles of `inits` in order, their arrays reserved fallibly first so that an
    /// allocation past the memory estimate is an error, not an abort.
    pub fn try_from_inits(inits: &[ParticleInit]) -> Result<Self, std::collections::TryReserveError> {
        let n = inits.len();
        let mut p = Particles::default();
        for v in [&mut p.pos, &mut p.vel, &mut p.omega, &mut p.force, &mut p.torque] {
            v.try_reserve_exact(n)?;
        }
        for v in [&mut p.radius, &mut p.mass, &mut p.inv_mass, &mut p.inv_inertia] {
            v.try_reserve_exact(n)?;
        }
        p.species.try_reserve_exact(n)?;
        p.flags.try_reserve_exact(n)?;
        p.id.try_reserve_exact(n)?;
        for q in inits {
            p.push(q);
        }
        Ok(p)
    }

    /// Appends a particle; its stable id is its insertion index. Inertia is 0.4 m r²
    /// (solid sphere); fixed particles get zero inverse mass and inertia.
    pub fn push(&mut self, p: &ParticleInit) {
        let mass = p.density * 4.0 / 3.0 * std::f64::consts::PI * p.radius.powi(3);
        let fixed = p.flags & flags::FIXED != 0;
        self.pos.push(p.position);
        self.vel.push(p.velocity);
        self.omega.push(p.omega);
        self.force.push(DVec3::ZERO);
        self.torque.push(DVec3::ZERO);
        self.radius.push(p.radius);
        self.mass.push(mass);
        self.inv_mass.push(if fixed { 0.0 } else { 1.0 / mass });
        self.inv_inertia.push(if fixed { 0.0 } else { 1.0 / (0.4 * mass * p.radius * p.radius) });
        self.species.push(p.species);
        self.flags.push(p.flags);
        self.id.push(self.id.len() as u32);
    }

    /// Current storage index of the particle with stable id `id` (a linear scan: for
    /// probes and tests, not hot loops).
    pub fn index_of_id(&self, id: u32) -> Option<usize> {
        self.id.iter().position(|&x| x == id)
    }

    pub fn is_fixed(&self, i: usize) -> bool {
        self.flags[i] & flags::FIXED != 0
    }

    /// Reorders every array so that new index k holds old index `perm[k]`.
    pub fn permute(&mut self, perm: &[u32]) {
        fn apply<T: Copy>(v: &mut Vec<T>, perm: &[u32], scratch: &mut Vec<T>) {
            scratch.clear();
            scratch.extend(perm.iter().map(|&k| v[k as usize]));
            std::mem::swap(v, scratch);
        }
        let mut s3 = Vec::with_capacity(perm.len());
        let mut s1 = Vec::with_capacity(perm.len());
        apply(&mut self.pos, perm, &mut s3);
        apply(&mut self.vel, perm, &mut s3);
        apply(&mut self.omega, perm, &mut s3);
        apply(&mut self.force, perm, &mut s3);
        apply(&mut self.torque, perm, &mut s3);
        apply(&mut self.radius, perm, &mut s1);
        apply(&mut self.mass, perm, &mut s1);
        apply(&mut self.inv_mass, perm, &mut s1);
        apply(&mut self.inv_inertia, perm, &mut s1);
        let mut s16 = Vec::with_capacity(perm.len());
        apply(&mut self.species, perm, &mut s16);
        let mut s8 = Vec::with_capacity(perm.len());
        apply(&mut self.flags, perm, &mut s8);
        let mut s32 = Vec::with_capacity(perm.len());
        apply(&mut self.id, perm, &mut s32);
    }

    /// Translational kinetic energy, summed in storage-independent stable-id order.
    pub fn kinetic_energy(&self) -> f64 {
        self.sum_by_id(|i| 0.5 * self.mass[i] * self.vel[i].length_squared())
    }

    /// Rotational kinetic energy (I = 0.4 m r²).
    pub fn rotational_energy(&self) -> f64 {
        self.sum_by_id(|i| 0.5 * 0.4 * self.mass[i] * self.radius[i].powi(2) * self.omega[i].length_squared())
    }

    /// Total linear momentum of the mobile particles.
    pub fn momentum(&self) -> DVec3 {
        let mut order = self.id_order();
        order.retain(|&i| !self.is_fixed(i));
        order.iter().fold(DVec3::ZERO, |acc, &i| acc + self.mass[i] * self.vel[i])
    }

    /// Storage indices sorted by stable id: the canonical order for reductions.
    pub fn id_order(&self) -> Vec<usize> {
        let mut order = vec![0usize; self.len()];
        for (i, &id) in self.id.iter().enumerate() {
            order[id as usize] = i;
        }
        order
    }

    fn sum_by_id(&self, f: impl Fn(usize) -> f64) -> f64 {
        self.id_order().into_iter().filter(|&i| !self.is_fixed(i)).map(f).sum()
    }

    /// Largest radius present (0 when empty).
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }

    /// Smallest radius present (infinity when empty).
    pub fn min_radius(&self) -> f64 {
        self.radius.iter().copied().fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn init(r: f64, x: f64) -> ParticleInit {
        ParticleInit {
            species: 0,
            radius: r,
            density: 1000.0,
            position: DVec3::new(x, 0.0, 0.0),
            velocity: DVec3::new(1.0, 0.0, 0.0),
            omega: DVec3::ZERO,
            flags: 0,
        }
    }

    #[test]
    fn push_sets_mass_and_inertia_of_a_solid_sphere() {
        let mut p = Particles::default();
        p.push(&init(0.1, 0.0));
        let m = 1000.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-3;
        assert!((p.mass[0] - m).abs() < 1e-15);
        assert!((1.0 / p.inv_inertia[0] - 0.4 * m * 0.01).abs() < 1e-15);
    }

    #[test]
    fn permute_keeps_fields_together_and_energy_unchanged() {
        let mut p = Particles::default();
        for k in 0..5 {
            p.push(&init(0.1 + 0.01 * k as f64, k as f64));
        }
        let e = p.kinetic_energy();
        p.permute(&[4, 2, 0, 1, 3]);
        assert_eq!(p.id, vec![4, 2, 0, 1, 3]);
        assert_eq!(p.pos[0].x, 4.0);
        assert_eq!(p.radius[1], 0.1 + 0.01 * 2.0);
        assert_eq!(p.kinetic_energy().to_bits(), e.to_bits());
    }
}
