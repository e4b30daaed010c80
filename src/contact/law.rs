//! Pure contact force laws: kinematics of one touching pair in, force and torques out.
//!
//! Every pair is evaluated in its canonical frame (`a` = the particle with the lower stable
//! id, `n` pointing from `a` to `b`), so the result never depends on storage order or on
//! which neighbor strategy found the pair.

use super::ContactLaw;
use crate::material::PairMaterial;
use glam::DVec3;

/// Tangential force model: the scene's `contact.model` (its name there in brackets).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tangential {
    /// MFIX-Exa (`mfix-exa`): pure Coulomb sliding, F_t = −mu |F_n| v_t/|v_t|; no spring.
    #[serde(rename = "mfix-exa")]
    Coulomb,
    /// MFIX classic (`spring-history`): tangential spring with history and a Coulomb cap; the history is
    /// rotated into the current tangent plane every step (magnitude kept).
    SpringHistory,
    /// LAMMPS `tangential linear_history` (`lammps-granular`, with LAMMPS's torque arms and
    /// sampled contact timing by default): the same spring, but when sliding the history is
    /// reset so that spring plus dashpot give exactly the Coulomb force along the trial force
    /// (LAMMPS 2021 `pair_style granular`, operation for operation, so that runs can be
    /// compared digit by digit).
    #[serde(rename = "lammps-granular")]
    LinearHistory,
}

/// Which lever arm multiplies the tangential force in the torque (`contact.torque_arms`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum TorqueArms {
    /// Physically correct: T_a = a_a (n × F_t), a_a = (d² + r_a² − r_b²)/(2d).
    Contact,
    /// MFIX-Exa since 2021: T_a = a_b (n × F_t). Wrong for unequal sizes; kept only to
    /// reproduce MFIX-Exa results for comparison.
    MfixExaSwapped,
    /// LAMMPS `pair_style granular`: the slip velocity uses the radii as arms, the torque
    /// uses r − delta/2 on each side.
    Lammps,
}

/// The geometry and velocities of one touching pair in its canonical frame.
#[derive(Clone, Copy, Debug)]
pub struct Kinematics {
    /// Unit normal from a to b.
    pub n: DVec3,
    /// Overlap r_a + r_b − d; with resolved crossings, the mean overlap over the part of the
    /// step in contact.
    pub delta: f64,
    /// Share of the step the pair is in contact: 1, except in the steps where a contact
    /// starts or ends when crossings are resolved (see [`super::crossing`]).
    pub fraction: f64,
    /// Distance from each centre to the contact plane.
    pub arm_a: f64,
    pub arm_b: f64,
    pub radius_a: f64,
    pub radius_b: f64,
    /// v_a − v_b.
    pub dv: DVec3,
    /// Rate of overlap growth (approach speed along n) used by the dashpot: (v_a − v_b)·n,
    /// time-centred with the resolved contact timing. (Sliding uses the stored velocities,
    /// which are the ones the positions move with.)
    pub normal_rate: f64,
    pub omega_a: DVec3,
    pub omega_b: DVec3,
    pub m_eff: f64,
}

/// Force on `a` (b receives its negative) and the torque on each body.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PairForce {
    pub force: DVec3,
    pub torque_a: DVec3,
    pub torque_b: DVec3,
}

impl ContactLaw {
    /// Evaluates the law. `xi` is the pair's tangential history (spring-history only), in the
    /// canonical frame; it is updated in place.
    #[inline(always)]
    pub fn pair_force(&self, mat: &PairMaterial, k: &Kinematics, xi: &mut DVec3, dt: f64) -> PairForce {
        let n = k.n;
        let (slip_a, slip_b) = match self.arms {
            TorqueArms::Lammps => (k.radius_a, k.radius_b),
            TorqueArms::Contact | TorqueArms::MfixExaSwapped => (k.arm_a, k.arm_b),
        };
        let vt = {
            let vn = k.dv.dot(n) * n;
            k.dv - vn + (slip_a * k.omega_a + slip_b * k.omega_b).cross(n)
        };
        let eta_n = mat.eta_n(k.m_eff);
        // Normal force on a, along −n when repulsive. Not clipped (as MFIX-Exa and LAMMPS
        // without limit_damping): the analytic restitution assumes the unclipped law.
        let fn_mag = k.fraction * (mat.kn * k.delta + eta_n * k.normal_rate);
        let f_n = -fn_mag * n;
        let cap = mat.friction * fn_mag.abs();
        let f_t = match self.tangential {
            Tangential::Coulomb => {
                let vt2 = vt.length_squared();
                if vt2 > 0.0 {
                    -cap * vt / vt2.sqrt()
                } else {
                    DVec3::ZERO
                }
            }
            Tangential::SpringHistory => {
                let kt = mat.kt;
                let eta_t = mat.eta_t_ratio * eta_n;
                let old2 = xi.length_squared();
                if old2 > 0.0 {
                    let proj = *xi - xi.dot(n) * n;
                    let p2 = proj.length_squared();
                    *xi = if p2 > 0.0 { proj * (old2 / p2).sqrt() } else { DVec3::ZERO };
                }
                *xi += (k.fraction * dt) * vt;
                let mut ft = -kt * *xi - (k.fraction * eta_t) * vt;
                if ft.length_squared() > cap * cap {
                    let x2 = xi.length_squared();
                    if x2 > 0.0 {
                        let dir = *xi / x2.sqrt();
                        ft = -cap * dir;
                        *xi = (cap / kt) * dir;
                    } else {
                        ft = DVec3::ZERO;
                    }
                }
                ft
            }
            // in-contact share of the step as for the spring-history law (exactly 1 when sampled)
            Tangential::LinearHistory => {
                linear_history(mat.kt, k.fraction * (mat.eta_t_ratio * eta_n), cap, n, vt, xi, k.fraction * dt)
            }
        };
        let (lever_a, lever_b) = match self.arms {
            TorqueArms::Contact => (k.arm_a, k.arm_b),
            TorqueArms::MfixExaSwapped => (k.arm_b, k.arm_a),
            TorqueArms::Lammps => (k.radius_a - 0.5 * k.delta, k.radius_b - 0.5 * k.delta),
        };
        let nxf = n.cross(f_t);
        let mut torque_a = lever_a * nxf;
        let mut torque_b = lever_b * nxf;
        if mat.rolling_friction > 0.0 {
            // MFIX classic rolling resistance: a constant torque mu_r kn delta, with the
            // particle radius as the arm, opposing each body's own spin.
            let m = mat.rolling_friction * mat.kn * k.delta * k.fraction;
            torque_a -= m * k.radius_a * k.omega_a.normalize_or_zero();
            torque_b -= m * k.radius_b * k.omega_b.normalize_or_zero();
        }
        PairForce { force: f_n + f_t, torque_a, torque_b }
    }
}

/// LAMMPS's shear-history update and Coulomb cap (`pair_granular.cpp`, 29 Sep 2021), in the
/// same order of operations: rotate the history into the tangent plane only when its normal
/// part matters (relative 1e-10 of the Coulomb limit), add dt v_t, and when the trial force
/// exceeds mu |F_n| scale it back and reset the history to match it.
#[inline(always)]
fn linear_history(kt: f64, eta_t: f64, cap: f64, n: DVec3, vt: DVec3, xi: &mut DVec3, dt: f64) -> DVec3 {
    const EPSILON: f64 = 1e-10;
    let rsht = xi.dot(n);
    if rsht.abs() * kt > EPSILON * cap {
        let shrmag = xi.length();
        *xi -= rsht * n;
        let prjmag = xi.length();
        *xi *= if prjmag > 0.0 { shrmag / prjmag } else { 0.0 };
    }
    *xi += vt * dt;
    let mut fs = -eta_t * vt - kt * *xi;
    let fs_mag = fs.length();
    if fs_mag > cap {
        if xi.length() != 0.0 {
            *xi = -1.0 / kt * (cap * fs / fs_mag + eta_t * vt);
            fs *= cap / fs_mag;
        } else {
            fs = DVec3::ZERO;
        }
    }
    fs
}
