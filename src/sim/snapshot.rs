//! A simulation's state between two steps as plain data, and its restore: everything the next
//! step needs, so that a run continued from a checkpoint ends in the same bits as one that
//! never stopped. The neighbor list is not part of it: the restore builds one, and a list
//! build changes no results (docs/ARCHITECTURE.md, invariant 1).

use super::{RunCounters, Simulation};
use crate::codec::{codec_struct, encode_enum, encode_struct, Codec, Encode, Reader, Writer};
use crate::contact::{ContactLaw, ContactStats, ContactTiming, HistoryKey, Tangential, TorqueArms, WallHistoryKey};
use crate::domain::Domain;
use crate::gas::boundary::{Boundaries, Face, InletSchedule};
use crate::gas::couple::CouplingState;
use crate::gas::drag::DragLaw;
use crate::gas::grid::Grid;
use crate::gas::GasConfig;
use crate::guard::EnergyHistory;
use crate::integrate::Integrator;
use crate::neighbor::BuildStats;
use crate::particles::Particles;
use crate::prescribed::{GroupState, Prescribed, RigidMotion, Rotation, Translation};
use crate::timers::{Stage, StageTimers};
use crate::wall::Wall;
use glam::DVec3;
use std::time::Duration;

/// The state of a [`Simulation`] after a full step.
#[derive(Clone, Debug)]
pub struct SimState {
    pub steps: u64,
    pub time: f64,
    pub drifts: u64,
    /// The integrator's phase: whether velocities are half-step ones, and whether the forces
    /// in `particles` are those of the current positions (velocity Verlet's next opening half
    /// kick uses them instead of evaluating them again).
    pub kicked: bool,
    pub forces_current: bool,
    pub max_speed: f64,
    /// Every particle field in stable-id order, forces and torques included (the resolved
    /// contact timing centres velocities with the last force).
    pub particles: Particles,
    pub pair_history: Vec<HistoryKey>,
    pub wall_history: Vec<WallHistoryKey>,
    pub prescribed: Vec<GroupState>,
    pub contact_stats: ContactStats,
    pub rebuilds: u64,
    pub displacement_checks: u64,
    pub candidate_tests: u64,
    pub last_build: BuildStats,
    /// Seconds per stage, in the order of [`Stage::ALL`].
    pub stage_seconds: [f64; 5],
    /// The stability guard's energy baseline, where it watches the energy.
    pub guard: Option<EnergyHistory>,
    /// The neighbor search's own state (a controller's binnings), with the search's name.
    pub search: Option<(String, Vec<u8>)>,
    /// The gas and the force it holds on each particle (stable-id order; empty before the
    /// first fluid step), in a scene with gas.
    pub gas: Option<(CouplingState, Vec<DVec3>)>,
}

/// A copy of `p` in stable-id order.
fn by_id(p: &Particles) -> Particles {
    let order: Vec<u32> = p.id_order().into_iter().map(|i| i as u32).collect();
    let mut q = p.clone();
    q.permute(&order);
    q
}

impl Simulation {
    /// The state now, for a checkpoint.
    pub fn snapshot(&self) -> SimState {
        SimState {
            steps: self.steps,
            time: self.time,
            drifts: self.drifts,
            kicked: self.kicked,
            forces_current: self.forces_current,
            max_speed: self.max_speed,
            particles: by_id(&self.particles),
            pair_history: self.contacts.export_history(&self.particles, &self.list),
            wall_history: self.contacts.export_wall_history(&self.particles),
            prescribed: self.prescribed.state(),
            contact_stats: self.contacts.stats,
            rebuilds: self.rebuild.rebuilds,
            displacement_checks: self.rebuild.displacement_checks,
            candidate_tests: self.counters.candidate_tests,
            last_build: self.counters.last_build,
            stage_seconds: Stage::ALL.map(|s| self.timers.seconds(s)),
            guard: self.guard.history(),
            search: self.neighbor.snapshot().map(|b| (self.neighbor.name().to_string(), b)),
            gas: self.gas.as_ref().map(|g| {
                let f = self.contacts.external();
                let held = if f.is_empty() {
                    Vec::new()
                } else {
                    self.particles.id_order().into_iter().map(|i| f[i]).collect()
                };
                (g.state(), held)
            }),
        }
    }

    /// Continues from `s`, a state of this scene's simulation (the caller checks the
    /// [`Self::fingerprint`]); the error says what does not fit. The neighbor search's own
    /// state is taken when it was saved by a search of the same name.
    pub fn restore(&mut self, s: SimState) -> Result<(), String> {
        let n = self.particles.len();
        let q = &s.particles;
        if q.len() != n {
            return Err(format!("it holds {} particles, this scene {n}", q.len()));
        }
        if q.id.iter().enumerate().any(|(k, &id)| id as usize != k) {
            return Err(format!("its particle ids are not this scene's 0..{n}"));
        }
        let lengths = [
            q.vel.len(),
            q.omega.len(),
            q.force.len(),
            q.torque.len(),
            q.radius.len(),
            q.mass.len(),
            q.inv_mass.len(),
            q.inv_inertia.len(),
            q.species.len(),
            q.flags.len(),
        ];
        let finite = q.pos.iter().chain(&q.vel).chain(&q.omega).all(|v| v.is_finite());
        fn below(n: usize, mut ids: impl Iterator<Item = u32>) -> bool {
            ids.all(|id| (id as usize) < n)
        }
        let valid = lengths.iter().all(|&l| l == n)
            && finite
            && below(n, s.pair_history.iter().flat_map(|k| [k.id_a, k.id_b]))
            && below(n, s.wall_history.iter().map(|k| k.id))
            && below(n, s.prescribed.iter().flat_map(|g| g.ids.iter().copied()))
            && s.prescribed.iter().all(|g| g.ids.len() == g.reference.len())
            && (s.wall_history.is_empty() || self.contacts.law.needs_history())
            && s.wall_history.iter().all(|k| (k.wall as usize) < self.walls.len());
        if !valid {
            return Err("malformed: its particle arrays or histories do not fit this scene".into());
        }
        match (&mut self.gas, s.gas) {
            (Some(gas), Some((state, held))) => {
                if !(held.is_empty() || held.len() == n) {
                    return Err("malformed: its gas forces do not fit this scene's particles".into());
                }
                gas.restore(state)?;
                // the particles come back in stable-id order, the held forces too
                self.contacts.set_external(&held);
            }
            (None, None) => {}
            (Some(_), None) => return Err("it holds no gas state, and this scene has a [gas] table".into()),
            (None, Some(_)) => return Err("it holds a gas state, and this scene has no [gas] table".into()),
        }
        if let Some((name, bytes)) = &s.search {
            if name == self.neighbor.name() {
                self.neighbor.restore(bytes, q, &self.domain, self.config.skin)?;
            }
        }
        self.particles = s.particles;
        self.steps = s.steps;
        self.time = s.time;
        self.drifts = s.drifts;
        self.kicked = s.kicked;
        self.forces_current = s.forces_current;
        self.max_speed = s.max_speed;
        self.guard.resume(s.guard);
        let identity: Vec<usize> = (0..n).collect();
        self.prescribed = Prescribed::from_state(s.prescribed, &identity);
        self.contacts.import_wall_history(&s.wall_history, &self.particles);
        self.contacts.stats = s.contact_stats;
        self.counters = RunCounters { candidate_tests: s.candidate_tests, last_build: s.last_build };
        self.timers = StageTimers::default();
        for (stage, seconds) in Stage::ALL.into_iter().zip(s.stage_seconds) {
            self.timers.add(stage, Duration::try_from_secs_f64(seconds).unwrap_or_default());
        }
        self.rebuild.rebuilds = s.rebuilds;
        self.rebuild.displacement_checks = s.displacement_checks;
        self.rebuild_list();
        self.contacts.import_history(&s.pair_history, &self.list, &self.index_of_id);
        Ok(())
    }

    /// A hash of everything in the scene as built that changes results (time step, gravity,
    /// integrator, contact law, domain, walls, materials, prescribed motions, every
    /// particle's initial state, the gas and its drag law), telling whether a checkpoint
    /// belongs to it. Neighbor, output and guard settings and names are left out: they
    /// change no results. Hashed from the values' encoding, so that renaming a Rust field or
    /// upgrading a dependency keeps every checkpoint. Meaningful before the first step only.
    pub fn fingerprint(&self) -> u64 {
        let c = &self.config;
        let mut w = Writer::default();
        w.put(&c.dt).put(&c.gravity).put(&c.integrator).put(&c.law);
        w.put(&self.domain).put(&self.walls).put(&self.materials).put(&self.prescribed.state());
        w.put(&by_id(&self.particles));
        // last, so that a scene without gas hashes a strict prefix of one with gas
        if let Some(g) = &self.gas {
            w.put(g.gas.config()).put(&g.law);
        }
        crate::hash::fnv1a(&w.into_inner())
    }
}

// Stored in a checkpoint and hashed into the fingerprint.
codec_struct!(Particles { pos, vel, omega, force, torque, radius, mass, inv_mass, inv_inertia, species, flags, id });
codec_struct!(GroupState { motion, ids, reference });
codec_struct!(Rotation { axis, center, omega, start });
codec_struct!(Translation { velocity, start, stop });

impl Encode for RigidMotion {
    fn put(&self, w: &mut Writer) {
        match self {
            RigidMotion::Rotate(r) => w.put(&0u8).put(r),
            RigidMotion::Translate(m) => w.put(&1u8).put(m),
        };
    }
}

impl Codec for RigidMotion {
    fn get(r: &mut Reader) -> Result<Self, String> {
        match r.get::<u8>()? {
            0 => Ok(RigidMotion::Rotate(r.get()?)),
            1 => Ok(RigidMotion::Translate(r.get()?)),
            t => Err(format!("malformed: prescribed motion kind {t}")),
        }
    }
}

// Hashed into the fingerprint only. A wall's name changes no result; the grid's strides
// follow from its cell counts.
encode_enum!(Integrator { SymplecticEuler = 0, VelocityVerlet = 1 });
encode_struct!(ContactLaw { tangential, arms, timing });
encode_enum!(Tangential { Coulomb = 0, SpringHistory = 1, LinearHistory = 2 });
encode_enum!(TorqueArms { Contact = 0, MfixExaSwapped = 1, Lammps = 2 });
encode_enum!(ContactTiming { Resolved = 0, Sampled = 1 });
encode_struct!(Domain { lo, hi, periodic });
encode_struct!(Wall { point, normal });
encode_struct!(GasConfig { grid, boundaries, density, viscosity, cfl, gravity, velocity, smoothing });
encode_struct!(Grid { n, h, lo, periodic });
encode_struct!(Boundaries { faces });
encode_struct!(InletSchedule { points });
encode_enum!(DragLaw { WenYu = 0, Ergun = 1, Gidaspow = 2, Bvk = 3 });

impl Encode for Face {
    fn put(&self, w: &mut Writer) {
        match self {
            Face::Periodic => w.put(&0u8),
            Face::Inlet(schedule) => w.put(&1u8).put(schedule),
            Face::Outlet { pressure } => w.put(&2u8).put(pressure),
            Face::NoSlip => w.put(&3u8),
            Face::FreeSlip => w.put(&4u8),
        };
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{Overrides, Scene};

    /// Every kind of setting the fingerprint covers: walls, a pair override, a rotating wall
    /// species, an inline particle list and a gas with inlet and outlet.
    const BASE: &str = r#"
name = "fingerprint"
gravity = [0.0, 0.0, -9.81]

[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.01, 0.01, 0.02]
periodic = [true, false, false]

[contact]
model = "spring-history"
kn = 1000.0
restitution = 0.9
friction = 0.3
rolling_friction = 0.01
kt_ratio = 0.3
eta_t_ratio = 0.5
pairs = [{ between = ["grain", "shell"], friction = 0.2 }]

[[species]]
name = "grain"
radius = 0.0005
density = 2500.0

[[species]]
name = "shell"
radius = 0.0004
density = 2400.0
fixed = true
motion = { kind = "rotate", axis = [1.0, 0.0, 0.0], center = [0.005, 0.005, 0.01], omega = 2.0, start = 0.0 }

[[walls]]
name = "floor"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
restitution = 0.7

[[init]]
kind = "particles"
particles = [
  { species = "grain", position = [0.002, 0.005, 0.004], velocity = [0.1, 0.0, 0.0] },
  { species = "grain", position = [0.006, 0.005, 0.004] },
  { species = "shell", position = [0.005, 0.005, 0.015] },
]

[run]
steps = 10
dt_ratio = 50
integrator = "symplectic-euler"

[neighbor]
method = "single-grid"

[output]
interval = 5

[gas]
density = 1.2
viscosity = 1.8e-5
cell_size = 2.5e-3
velocity = [0.0, 0.0, 0.0]
drag = "gidaspow"

[gas.boundary]
y_lo = "no-slip"
y_hi = "free-slip"
z_lo = { kind = "inlet", velocity = [0.0, 0.0, 0.1], ramp = 0.1 }
z_hi = { kind = "outlet", pressure = 101325.0 }
"#;

    fn fingerprint(text: &str) -> u64 {
        let scene = Scene::parse(text, ".".into(), "t").unwrap_or_else(|e| panic!("{e}"));
        scene.build(&Overrides::default()).unwrap_or_else(|e| panic!("{e}")).sim.fingerprint()
    }

    /// `BASE` with `from` replaced by `to` (which must be there).
    fn with(from: &str, to: &str) -> String {
        assert!(BASE.contains(from), "`{from}` is not in the scene");
        BASE.replacen(from, to, 1)
    }

    #[test]
    fn fingerprint_changes_with_every_physics_setting_only() {
        let base = fingerprint(BASE);
        assert_eq!(fingerprint(BASE), base, "the same scene twice");
        let physics = [
            ("dt_ratio = 50", "dt_ratio = 60"),
            ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -9.8]"),
            ("integrator = \"symplectic-euler\"", "integrator = \"velocity-verlet\""),
            ("model = \"spring-history\"", "model = \"mfix-exa\""),
            ("model = \"spring-history\"", "model = \"spring-history\"\ntorque_arms = \"mfix-exa-swapped\""),
            ("model = \"spring-history\"", "model = \"spring-history\"\ntiming = \"sampled\""),
            ("kn = 1000.0", "kn = 1100.0"),
            ("restitution = 0.9", "restitution = 0.8"),
            ("friction = 0.3", "friction = 0.4"),
            ("rolling_friction = 0.01", "rolling_friction = 0.02"),
            ("kt_ratio = 0.3", "kt_ratio = 0.35"),
            ("eta_t_ratio = 0.5", "eta_t_ratio = 0.4"),
            ("friction = 0.2 }", "friction = 0.25 }"),
            ("hi = [0.01, 0.01, 0.02]", "hi = [0.01, 0.01, 0.021]"),
            ("point = [0.0, 0.0, 0.0]", "point = [0.0, 0.0, 0.001]"),
            ("normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.6, 0.8]"),
            ("restitution = 0.7", "restitution = 0.6"),
            ("radius = 0.0005", "radius = 0.00051"),
            ("density = 2500.0", "density = 2600.0"),
            ("position = [0.002, 0.005, 0.004]", "position = [0.0021, 0.005, 0.004]"),
            ("velocity = [0.1, 0.0, 0.0]", "velocity = [0.2, 0.0, 0.0]"),
            ("omega = 2.0", "omega = 3.0"),
            ("start = 0.0", "start = 0.1"),
            (
                "kind = \"rotate\", axis = [1.0, 0.0, 0.0], center = [0.005, 0.005, 0.01], omega = 2.0, start = 0.0",
                "kind = \"translate\", velocity = [0.1, 0.0, 0.0], start = 0.0",
            ),
            ("density = 1.2", "density = 1.3"),
            ("viscosity = 1.8e-5", "viscosity = 1.9e-5"),
            ("cell_size = 2.5e-3", "cell_size = 2.0e-3"),
            ("drag = \"gidaspow\"", "drag = \"gidaspow\"\ncfl = 0.5"),
            ("velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 0.0, 0.01]"),
            ("drag = \"gidaspow\"", "drag = \"wen-yu\""),
            ("y_hi = \"free-slip\"", "y_hi = \"no-slip\""),
            ("velocity = [0.0, 0.0, 0.1], ramp = 0.1", "velocity = [0.0, 0.0, 0.2], ramp = 0.1"),
            ("ramp = 0.1", "ramp = 0.2"),
            ("pressure = 101325.0", "pressure = 101000.0"),
        ];
        for (from, to) in physics {
            assert_ne!(fingerprint(&with(from, to)), base, "`{from}` → `{to}` must change the fingerprint");
        }
        let walled = with("periodic = [true, false, false]", "periodic = [false, false, false]").replacen(
            "[gas.boundary]\n",
            "[gas.boundary]\nx_lo = \"no-slip\"\nx_hi = \"no-slip\"\n",
            1,
        );
        assert_ne!(fingerprint(&walled), base, "a periodic axis walled");
        let speed_and_output = [
            ("name = \"fingerprint\"", "name = \"renamed\""),
            ("name = \"floor\"", "name = \"bottom\""),
            ("steps = 10", "steps = 20"),
            ("method = \"single-grid\"", "method = \"multi-grid\""),
            ("method = \"single-grid\"", "method = \"brute-force\"\nskin = 1.0e-4"),
            ("method = \"single-grid\"", "method = \"single-grid\"\nrebuild = \"every\"\nevery = 3"),
            ("dt_ratio = 50", "dt_ratio = 50\nmax_overlap = 0.3\nenergy_every = 4"),
            ("interval = 5", "interval = 2\nvtk = false\ncsv = false\ncheckpoint_interval = 3"),
        ];
        for (from, to) in speed_and_output {
            assert_eq!(fingerprint(&with(from, to)), base, "`{from}` → `{to}` must keep the fingerprint");
        }
    }
}
