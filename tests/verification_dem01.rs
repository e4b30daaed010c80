//! MFIX DEM01: free fall of a sphere (d 0.2 m, rho 2600) from 0.5 m onto a floor wall
//! (kn 5e4, e 0.8, mu 0) and its rebound, through the real engine.
//!
//! Contact start and end are the sign changes of (height − r), interpolated linearly within
//! the step. The impact and rebound speeds are taken on the free-flight side of that step and
//! carried to the interpolated time along the free-flight line v(t) = v_k − g (t − t_k): only
//! gravity acts there, so this is exact, whereas a plain interpolation across the step would
//! mix in a whole step of contact force (the dashpot force jumps at contact start and end).

mod common;
use common::*;

/// PHYSICS.md targets (the exact continuous solution is 0.2856174 s, 2.800950 m/s,
/// 0.0482113 s, 2.202105 m/s).
const T_CONTACT: f64 = 0.28562;
const V_IMPACT: f64 = 2.80095;
const T_DURATION: f64 = 0.04821;
const V_REBOUND: f64 = 2.2021;
const TOL: f64 = 1e-3;

#[derive(Debug)]
struct Dem01 {
    t_start: f64,
    v_impact: f64,
    duration: f64,
    v_rebound: f64,
    dt: f64,
    tcoll_wall: f64,
}

fn run_dem01(integrator: &str, ratio: f64) -> Dem01 {
    let mut t = fixture_table("dem01_free_fall");
    set(&mut t, "run.integrator", integrator);
    set(&mut t, "run.dt_ratio", ratio);
    let mut built = build_table(&t, "dem01");
    let tcoll_wall = built.report.pairs.iter().find(|p| p.between[1] == "floor").expect("sphere–floor pair").tcoll;
    let sim = &mut built.sim;
    let r = radius(sim, 0);
    // (time, gap, vz) of every step until well after the rebound
    let mut track = vec![(sim.time(), pos(sim, 0).z - r, vel(sim, 0).z)];
    let mut seen_end = None;
    for _ in 0..1_000_000 {
        step(sim);
        track.push((sim.time(), pos(sim, 0).z - r, vel(sim, 0).z));
        let k = track.len() - 1;
        if seen_end.is_none() && track[k - 1].1 <= 0.0 && track[k].1 > 0.0 {
            seen_end = Some(k);
        }
        if seen_end.is_some_and(|e| k >= e + 3) {
            break;
        }
    }
    let end_k = seen_end.expect("the sphere rebounds");
    let start_k = (1..end_k).find(|&k| track[k - 1].1 > 0.0 && track[k].1 <= 0.0).expect("the sphere lands");
    let cross = |k: usize| {
        let ((t0, g0, _), (t1, g1, _)) = (track[k - 1], track[k]);
        t0 + g0 / (g0 - g1) * (t1 - t0)
    };
    let (t_start, t_end) = (cross(start_k), cross(end_k));
    // Speeds come from steps clear of the contact (two steps before it starts, two after it
    // ends), carried to the contact times along the free-flight line v(t) = v_k − g (t − t_k):
    // only gravity acts there, whereas the steps next to a crossing share a window with the
    // contact. Symplectic Euler (started as a leapfrog) stores the velocity of t_k − dt/2.
    let lag = if integrator == "symplectic-euler" { 0.5 * sim.config().dt } else { 0.0 };
    let (tb, _, vb) = track[start_k - 2];
    let (ta, _, va) = track[end_k + 2];
    Dem01 {
        t_start,
        v_impact: -(vb - G * (t_start - (tb - lag))),
        duration: t_end - t_start,
        v_rebound: va + G * ((ta - lag) - t_end),
        dt: sim.config().dt,
        tcoll_wall,
    }
}

fn print(label: &str, m: &Dem01) {
    eprintln!("{label}: dt = {:.4e} s = tcoll(sphere–floor)/{:.1}", m.dt, m.tcoll_wall / m.dt);
    for (what, x, target) in [
        ("contact start (s)", m.t_start, T_CONTACT),
        ("impact speed (m/s)", m.v_impact, V_IMPACT),
        ("contact duration (s)", m.duration, T_DURATION),
        ("rebound speed (m/s)", m.v_rebound, V_REBOUND),
    ] {
        eprintln!("  {what}: {x:.6} vs {target} (rel. error {:.3e})", rel_err(x, target));
    }
}

fn check_all(label: &str, m: &Dem01) {
    print(label, m);
    check_rel(&format!("{label} contact start"), m.t_start, T_CONTACT, TOL);
    check_rel(&format!("{label} impact speed"), m.v_impact, V_IMPACT, TOL);
    check_rel(&format!("{label} contact duration"), m.duration, T_DURATION, TOL);
    check_rel(&format!("{label} rebound speed"), m.v_rebound, V_REBOUND, TOL);
}

/// Velocity Verlet integrates free fall exactly, so contact start and impact speed meet the
/// targets at the default time step whatever the phase of the impact within a step.
#[test]
fn dem01_velocity_verlet_contact_start_and_impact_speed_within_0p1_percent_at_default_dt() {
    let _t = Timer::start("dem01 verlet default dt");
    let m = run_dem01("velocity-verlet", 50.0);
    print("velocity-verlet, dt_ratio 50", &m);
    check_rel("contact start", m.t_start, T_CONTACT, TOL);
    check_rel("impact speed", m.v_impact, V_IMPACT, TOL);
}

/// All four DEM01 figures within 0.1% with a time step 8× finer than the default, for both
/// integrators.
#[test]
fn dem01_all_four_targets_within_0p1_percent_at_dt_ratio_400_both_integrators() {
    let _t = Timer::start("dem01 dt_ratio 400");
    check_all("symplectic-euler, dt_ratio 400", &run_dem01("symplectic-euler", 400.0));
    check_all("velocity-verlet, dt_ratio 400", &run_dem01("velocity-verlet", 400.0));
}

/// All four DEM01 figures within 0.1% at the default time step (tcoll(sphere–floor)/50) for
/// both integrators, with the default resolved contact timing. (With `contact.timing =
/// "sampled"`, the MFIX-Exa scheme, the rebound is 0.15–0.37% off and Euler's contact start
/// 0.12% early: see the note in `tests/verification_restitution.rs`.)
#[test]
fn dem01_all_four_targets_within_0p1_percent_at_default_dt() {
    check_all("velocity-verlet, dt_ratio 50", &run_dem01("velocity-verlet", 50.0));
    check_all("symplectic-euler, dt_ratio 50", &run_dem01("symplectic-euler", 50.0));
}
