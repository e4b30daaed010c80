//! Haff's law for a homogeneous cooling granular gas (e = 0.9, mu 0, phi 0.1) in a periodic
//! box: T(t) = T0 / (1 + t/tau)² with tau = d sqrt(pi) / (4 (1 − e²) phi g0 sqrt(T0)), where
//! T is the per-component velocity variance (mean removed) and g0 the Carnahan–Starling
//! contact value (PHYSICS.md). Checked within 5% until T has fallen to about T0/4.

mod common;
use common::*;
use polydem::DVec3;

/// Per-component velocity variance, mean removed (equal masses).
fn temperature(s: &polydem::sim::Simulation) -> f64 {
    let v = &s.particles().vel;
    let n = v.len() as f64;
    let mean = v.iter().copied().sum::<DVec3>() / n;
    v.iter().map(|&u| (u - mean).length_squared()).sum::<f64>() / (3.0 * n)
}

#[test]
fn haff_cooling_temperature_within_5_percent_until_it_falls_to_a_quarter() {
    let _t = Timer::start("haff");
    let mut built = build_fixture("haff_cooling_gas");
    let steps = built.plan.steps;
    let sim = &mut built.sim;
    let n = sim.particles().len();
    let d = 2.0 * radius(sim, 0);
    let e = 0.9;
    let phi = n as f64 * std::f64::consts::PI / 6.0 * d.powi(3) / sim.domain().volume();
    let g0 = (1.0 - phi / 2.0) / (1.0 - phi).powi(3);
    let t0 = temperature(sim);
    let tau = d * std::f64::consts::PI.sqrt() / (4.0 * (1.0 - e * e) * phi * g0 * t0.sqrt());
    eprintln!(
        "{n} particles, phi = {phi:.4}, g0 = {g0:.4}, T0 = {t0:.5e}, tau = {tau:.4} s, dt = {:.3e} s, {steps} steps",
        sim.config().dt
    );
    let samples = 20;
    let per = steps / samples;
    let mut worst = 0.0f64;
    let mut rows = vec![];
    for _ in 0..samples {
        run_steps(sim, per);
        let t = sim.time();
        let tm = temperature(sim);
        let th = t0 / (1.0 + t / tau).powi(2);
        let err = tm / th - 1.0;
        eprintln!(
            "t = {t:.4} s (t/tau {:.3}): T/T0 = {:.4}, Haff {:.4}, deviation {err:+.3e}",
            t / tau,
            tm / t0,
            th / t0
        );
        worst = worst.max(err.abs());
        rows.push((t, tm, th));
    }
    let (_, t_end, _) = rows.last().copied().unwrap();
    eprintln!("largest deviation from Haff's law {worst:.3e}; final T/T0 = {:.4}", t_end / t0);
    assert!(t_end < 0.3 * t0, "the gas only cooled to {:.3} T0", t_end / t0);
    assert!(worst < 0.05, "T deviates from Haff's law by up to {worst:.3e}");
}
