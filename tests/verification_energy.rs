//! Energy and momentum conservation of an elastic, frictionless granular gas (e = 1, mu 0)
//! in a periodic box: ~2000 spheres, 1e5 steps of symplectic Euler at dt = tcoll/50.
//!
//! The conserved quantity is the total mechanical energy: kinetic + rotational + the energy
//! stored in the normal springs, 0.5 kn delta² over touching pairs (computed here from the
//! positions). Kinetic energy alone is not conserved at the 1e-4 level: about 20 pairs are in
//! contact at any time, holding ~0.5% of the energy, and the fluctuation of their number
//! moves 2000-step window means of KE by ~3e-4 (the trend of KE is printed, not asserted).

mod common;
use common::*;

#[test]
fn elastic_gas_conserves_energy_to_1e_4_without_trend_and_momentum_to_round_off() {
    let _t = Timer::start("energy elastic gas");
    let mut built = build_fixture("energy_elastic_gas");
    let kn = 500.0;
    let steps = built.plan.steps;
    let sim = &mut built.sim;
    let n = sim.particles().len();
    assert!(n >= 2000, "only {n} particles");
    let p0 = sim.particles().momentum();
    let scale: f64 = (0..n).map(|i| sim.particles().mass[i] * sim.particles().vel[i].length()).sum();
    let energy = |s: &polydem::sim::Simulation| {
        s.particles().kinetic_energy() + s.particles().rotational_energy() + spring_energy(s, kn)
    };
    let e0 = energy(sim);
    let ke0 = sim.particles().kinetic_energy();
    let every = 20u64;
    let mut samples: Vec<(f64, f64, f64)> = Vec::new(); // (t, E, KE)
    let mut worst_dp = 0.0f64;
    let mut contacts = 0usize;
    while sim.steps() < steps {
        run_steps(sim, every);
        samples.push((sim.time(), energy(sim), sim.particles().kinetic_energy()));
        contacts += sim.contact_stats().contacts;
        worst_dp = worst_dp.max((sim.particles().momentum() - p0).length());
    }
    // window means over 50 windows of 2000 steps (each ~18 collision times)
    let windows = 50;
    let per = samples.len() / windows;
    let mut tw = vec![];
    let mut ew = vec![];
    let mut kw = vec![];
    for w in 0..windows {
        let s = &samples[w * per..(w + 1) * per];
        tw.push(s.iter().map(|x| x.0).sum::<f64>() / per as f64);
        ew.push(s.iter().map(|x| x.1).sum::<f64>() / per as f64);
        kw.push(s.iter().map(|x| x.2).sum::<f64>() / per as f64);
    }
    let duration = sim.time();
    let (slope_e, _) = fit_line(&tw, &ew);
    // kinetic energy alone: skip the first 5 windows, while the contact population (and so
    // the mean stored spring energy) builds up from the overlap-free lattice
    let (slope_k, _) = fit_line(&tw[5..], &kw[5..]);
    let max_dev = samples.iter().map(|x| (x.1 - e0).abs()).fold(0.0, f64::max) / e0;
    let max_dev_w = ew.iter().map(|x| (x - e0).abs()).fold(0.0, f64::max) / e0;
    let ke_min = samples.iter().map(|x| x.2).fold(f64::MAX, f64::min);
    eprintln!(
        "{n} particles, {} steps, dt = {:.4e} s, mean contacts per sample {:.1}",
        sim.steps(),
        sim.config().dt,
        contacts as f64 / samples.len() as f64
    );
    eprintln!(
        "E0 = {e0:.6e} J (KE0 {ke0:.6e}); instantaneous KE dips by up to {:.3e} relative (spring energy)",
        (ke0 - ke_min) / ke0
    );
    eprintln!("total energy: largest instantaneous deviation {max_dev:.3e}, largest window-mean deviation {max_dev_w:.3e} (relative)");
    eprintln!(
        "trend: total energy slope × duration = {:.3e} E0; kinetic energy (windows 5..50) slope × duration = {:.3e} KE0",
        slope_e * duration / e0,
        slope_k * duration / ke0
    );
    eprintln!(
        "first/last window: total {:.3e}, kinetic {:.3e} (from window 5: {:.3e}) (relative)",
        (ew[windows - 1] - ew[0]) / e0,
        (kw[windows - 1] - kw[0]) / ke0,
        (kw[windows - 1] - kw[5]) / ke0
    );
    eprintln!("largest |ΔP| = {worst_dp:.3e} kg m/s vs sum m|v| = {scale:.3e} (ratio {:.3e})", worst_dp / scale);
    assert!(
        (slope_e * duration).abs() < 1e-4 * e0,
        "total energy trend {:.3e} E0 over the run",
        slope_e * duration / e0
    );
    assert!(max_dev_w < 1e-4, "a window-mean total energy deviates by {max_dev_w:.3e} from E0");
    assert!(worst_dp < 1e-12 * scale, "momentum drifted by {worst_dp:.3e} (scale {scale:.3e})");
}
