//! Gas–particle drag laws as MFIX-Exa codes them, pure functions.
//!
//! Each returns `f` (kg/(m³ s)) such that the drag coefficient of one particle is
//! beta_p = V_p f and its drag force beta_p (u_g − v_p); `eps` is the gas void fraction,
//! `slip` = |u_g − v_p|, `d` the particle diameter. Re = eps rho slip d / mu throughout.

/// Which correlation a scene uses (`gas.drag`, default `gidaspow`): one variant and its
/// function here is all a new law takes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DragLaw {
    WenYu,
    Ergun,
    #[default]
    /// MFIX-Exa's smooth blend of Ergun (dense) and Wen–Yu (dilute) around eps = 0.8.
    Gidaspow,
    /// Beetstra, van der Hoef & Kuipers (2007), with the polydisperse correction.
    Bvk,
}

/// The gas and particle state one drag evaluation needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DragInput {
    pub eps: f64,
    pub rho: f64,
    pub mu: f64,
    pub slip: f64,
    /// Particle diameter (m).
    pub d: f64,
    /// Sauter mean diameter <d> = 1/Σ_k (phi_k/phi)/d_k of the particles around (m); only
    /// BVK reads it (equal to `d` for a monodisperse bed).
    pub d_sauter: f64,
}

impl DragLaw {
    pub fn f(self, q: &DragInput) -> f64 {
        match self {
            DragLaw::WenYu => wen_yu(q),
            DragLaw::Ergun => ergun(q),
            DragLaw::Gidaspow => gidaspow(q),
            DragLaw::Bvk => bvk(q),
        }
    }
}

fn reynolds(q: &DragInput, d: f64) -> f64 {
    q.eps * q.rho * q.slip * d / q.mu
}

/// Schiller–Naumann single-sphere drag coefficient, 0.44 above Re = 1000.
pub fn cd_sphere(re: f64) -> f64 {
    if re <= 1000.0 {
        24.0 / re * (1.0 + 0.15 * re.powf(0.687))
    } else {
        0.44
    }
}

/// Wen–Yu: f = 0.75 Cd eps rho |u − v| eps^−2.65 / d (the single-sphere drag times the
/// Richardson–Zaki-like crowding factor). As Re → 0 it tends to 18 mu eps^−2.65 / d², written
/// out so that a particle at rest relative to the gas gets a finite coefficient.
pub fn wen_yu(q: &DragInput) -> f64 {
    let re = reynolds(q, q.d);
    let crowding = q.eps.powf(-2.65);
    if re > 0.0 {
        0.75 * cd_sphere(re) * q.eps * q.rho * q.slip * crowding / q.d
    } else {
        18.0 * q.mu * crowding / (q.d * q.d)
    }
}

/// Ergun: f = 150 (1 − eps) mu / (eps d²) + 1.75 rho |u − v| / d (per particle, i.e. the
/// bed correlation divided by the solid fraction).
pub fn ergun(q: &DragInput) -> f64 {
    150.0 * (1.0 - q.eps) * q.mu / (q.eps * q.d * q.d) + 1.75 * q.rho * q.slip / q.d
}

/// Gidaspow as MFIX-Exa codes it: (1 − phi) Ergun + phi Wen–Yu, phi = atan(262.5 (eps −
/// 0.8))/pi + 1/2 (MFIX classic switches hard at eps = 0.8 instead).
pub fn gidaspow(q: &DragInput) -> f64 {
    let phi = (262.5 * (q.eps - 0.8)).atan() / std::f64::consts::PI + 0.5;
    (1.0 - phi) * ergun(q) + phi * wen_yu(q)
}

/// BVK: f_i = 18 mu eps F(eps, Re_<d>) / d_i² · (eps y + phis y² + 0.064 eps y³), y = d_i/<d>,
/// phis = 1 − eps, with Beetstra et al.'s normalised drag
/// F = 10 phis/eps² + eps² (1 + 1.5 √phis)
///   + 0.413 Re/(24 eps²) (1/eps + 3 eps phis + 8.4 Re^−0.343) / (1 + 10^(3 phis) Re^−(1 + 4 phis)/2).
/// (The polydisperse factor is the paper's: at y = 1 it is 1 + 0.064 eps, not exactly 1.)
pub fn bvk(q: &DragInput) -> f64 {
    let (eps, phis) = (q.eps, 1.0 - q.eps);
    let re = reynolds(q, q.d_sauter);
    let mut f = 10.0 * phis / (eps * eps) + eps * eps * (1.0 + 1.5 * phis.sqrt());
    if re > 0.0 {
        f += 0.413 * re / (24.0 * eps * eps) * (1.0 / eps + 3.0 * eps * phis + 8.4 * re.powf(-0.343))
            / (1.0 + 10f64.powf(3.0 * phis) * re.powf(-(1.0 + 4.0 * phis) / 2.0));
    }
    let y = q.d / q.d_sauter;
    18.0 * q.mu * eps * f / (q.d * q.d) * (eps * y + phis * y * y + 0.064 * eps * y * y * y)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(eps: f64, slip: f64) -> DragInput {
        DragInput { eps, rho: 1.2, mu: 1.8e-5, slip, d: 1e-3, d_sauter: 1e-3 }
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs()
    }

    #[test]
    fn wen_yu_matches_hand_values() {
        // eps 0.6, slip 0.5 m/s, d 1 mm, air: Re = 0.6·1.2·0.5·1e-3/1.8e-5 = 20
        let re: f64 = 20.0;
        let cd = 24.0 / re * (1.0 + 0.15 * re.powf(0.687));
        assert!(close(cd, 2.60955, 1e-5), "Cd {cd}");
        let want = 0.75 * cd * 0.6 * 1.2 * 0.5 * 0.6f64.powf(-2.65) / 1e-3;
        assert!(close(wen_yu(&input(0.6, 0.5)), want, 1e-12));
        assert!(close(want, 2727.90, 1e-5), "f {want}");
        // Stokes limit: f → 18 mu/d² for a lone sphere
        assert!(close(wen_yu(&input(1.0, 1e-9)), 18.0 * 1.8e-5 / 1e-6, 1e-5));
        assert!(close(wen_yu(&input(1.0, 0.0)), 18.0 * 1.8e-5 / 1e-6, 1e-12));
        assert_eq!(cd_sphere(2000.0), 0.44);
    }

    #[test]
    fn ergun_and_the_gidaspow_blend_match_hand_values() {
        // 150·0.4·1.8e-5/(0.6·1e-6) + 1.75·1.2·0.5/1e-3 = 1800 + 1050
        assert!(close(ergun(&input(0.6, 0.5)), 2850.0, 1e-12));
        // far below 0.8 the blend is Ergun, far above Wen–Yu, at 0.8 the mean
        assert!(close(gidaspow(&input(0.4, 0.5)), ergun(&input(0.4, 0.5)), 3e-3));
        assert!(close(gidaspow(&input(0.99, 0.5)), wen_yu(&input(0.99, 0.5)), 3e-3));
        let q = input(0.8, 0.5);
        assert!(close(gidaspow(&q), 0.5 * (ergun(&q) + wen_yu(&q)), 1e-12));
    }

    #[test]
    fn bvk_matches_hand_values_and_its_limits() {
        // a lone sphere at Re → 0: F = 1, factor (1 + 0.064) at y = 1: f = 1.064 · 18 mu / d²
        assert!(close(bvk(&input(1.0, 0.0)), 1.064 * 18.0 * 1.8e-5 / 1e-6, 1e-12));
        // eps 0.6, Re = 20: F by hand
        let (eps, phis, re): (f64, f64, f64) = (0.6, 0.4, 20.0);
        let mut f = 10.0 * phis / (eps * eps) + eps * eps * (1.0 + 1.5 * phis.sqrt());
        assert!(close(f, 11.81264, 1e-6), "F0 {f}");
        f += 0.413 * re / (24.0 * eps * eps) * (1.0 / eps + 3.0 * eps * phis + 8.4 * re.powf(-0.343))
            / (1.0 + 10f64.powf(3.0 * phis) * re.powf(-(1.0 + 4.0 * phis) / 2.0));
        let want = 18.0 * 1.8e-5 * eps * f / 1e-6 * (eps + phis + 0.064 * eps);
        assert!(close(bvk(&input(0.6, 0.5)), want, 1e-12));
        // polydisperse: the drag per particle, beta_p ∝ d³ f, grows faster than d for a particle
        // larger than the local mean
        let big = DragInput { d: 2e-3, d_sauter: 1.5e-3, ..input(0.6, 0.5) };
        let small = DragInput { d: 1e-3, d_sauter: 1.5e-3, ..input(0.6, 0.5) };
        let per = |q: &DragInput| bvk(q) * q.d.powi(3);
        assert!(per(&big) / per(&small) > 2.0);
    }
}
