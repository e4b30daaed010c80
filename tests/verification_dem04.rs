//! MFIX DEM04: a sphere sliding on a rough floor wall with an initial speed u0 and no spin.
//! Coulomb friction decelerates the centre (mu g) and spins the sphere up (2.5 mu g / r)
//! until the contact point stops slipping at t = 2 u0 / (7 mu g); it then rolls at
//! u = 5/7 u0, w r = 5/7 u0 (angular momentum about the contact point is conserved).

mod common;
use common::*;
use polydem::sim::Simulation;

const U0: f64 = 0.1;
const MU: f64 = 0.6;
const TOL: f64 = 1e-2;

/// Slip velocity of the contact point on the floor (normal +z): v_x − s w_y, s = height.
/// Contact-point slip speed.
fn slip(s: &Simulation) -> f64 {
    let (x, v, w) = (pos(s, 0), vel(s, 0), omega(s, 0));
    v.x - x.z * w.y
}

/// Steps while the slip speed falls (at the constant rate 3.5 mu g) and returns when it
/// reaches zero: interpolated if it crosses zero, else extrapolated from the last two falling
/// steps to where the fall stalls. Pure Coulomb friction
/// chatters once slipping stops (in the stored slip with MFIX-Exa's timing; in the
/// time-centred one with the resolved timing, which leaves the stored slip a hair above 0), so
/// the end of slipping is where the steady fall ends, not the first sign change.
fn end_of_slipping(sim: &mut Simulation, max_steps: u64) -> f64 {
    let (mut t0, mut s0) = (sim.time(), slip(sim));
    let (mut t1, mut s1) = (t0, s0);
    let initial = s0;
    for _ in 0..max_steps {
        step(sim);
        let (t2, s2) = (sim.time(), slip(sim));
        // (the tangential spring of spring-history loads during the first steps: only a stall
        // after most of the slip is gone counts)
        if s2 <= 0.0 {
            return t1 + s1 / (s1 - s2) * (t2 - t1); // crossed zero: interpolate
        }
        if s2 >= s1 - 1e-12 && s1 < 0.5 * initial {
            return t1 + s1 * (t1 - t0) / (s0 - s1);
        }
        (t0, s0, t1, s1) = (t1, s1, t2, s2);
    }
    panic!("slipping did not end within {max_steps} steps");
}

struct Dem04 {
    t_slip: f64,
    u_ratio: f64,
    w_ratio: f64,
    /// Largest |u/u0 − 5/7| over the last window (oscillation / chatter amplitude).
    u_spread: f64,
}

fn run_dem04(model: &str) -> Dem04 {
    let mut t = fixture_table("dem04_sliding");
    set(&mut t, "contact.model", model);
    let mut built = build_table(&t, "dem04");
    let sim = &mut built.sim;
    let r = radius(sim, 0);
    let end = built.plan.steps;
    let t_slip = end_of_slipping(sim, end);
    // let the rolling state settle (spring-history rings in the tangential spring), then
    // average u and w r over the last fifth of the run
    let n_rest = end - sim.steps();
    run_steps(sim, n_rest * 4 / 5);
    let (mut u, mut w, mut k, mut spread) = (0.0, 0.0, 0.0, 0.0f64);
    while sim.steps() < end {
        step(sim);
        let (v, om) = (vel(sim, 0), omega(sim, 0));
        u += v.x;
        w += om.y * r;
        k += 1.0;
        spread = spread.max((v.x / U0 - 5.0 / 7.0).abs());
    }
    Dem04 { t_slip, u_ratio: u / k / U0, w_ratio: w / k / U0, u_spread: spread }
}

fn check(model: &str) {
    let m = run_dem04(model);
    let t_slip = 2.0 * U0 / (7.0 * MU * G);
    eprintln!("{model}: spread of u/u0 around 5/7 over the last window {:.3e}", m.u_spread);
    check_rel(&format!("{model}: end of slipping (s)"), m.t_slip, t_slip, TOL);
    check_rel(&format!("{model}: u/u0"), m.u_ratio, 5.0 / 7.0, TOL);
    check_rel(&format!("{model}: w r/u0"), m.w_ratio, 5.0 / 7.0, TOL);
}

#[test]
fn dem04_mfix_exa_slip_ends_at_2u0_over_7mug_and_rolls_at_5_7_u0_within_1_percent() {
    let _t = Timer::start("dem04 mfix-exa");
    check("mfix-exa");
}

#[test]
fn dem04_spring_history_slip_ends_at_2u0_over_7mug_and_rolls_at_5_7_u0_within_1_percent() {
    let _t = Timer::start("dem04 spring-history");
    check("spring-history");
}

/// After slipping stops, the spring-history contact rings: the contact-point velocity
/// oscillates at w_t = sqrt(kt / m_t) with kt = 2/7 kn and 1/m_t = 1/m + r²/I = 3.5/m.
/// (e = 1, so no damping.) Returns measured / expected period.
fn tangential_period_ratio(integrator: &str) -> f64 {
    let mut t = fixture_table("dem04_sliding");
    set(&mut t, "contact.model", "spring-history");
    set(&mut t, "contact.restitution", 1.0);
    set(&mut t, "run.integrator", integrator);
    let mut built = build_table(&t, "dem04-ring");
    let sim = &mut built.sim;
    let times: Vec<f64> =
        (0..7).map(|_| step_until_sign_change(sim, 100_000, "slip sign change", slip, |_| vec![]).time).collect();
    // the first crossing ends the slipping phase; then two crossings per period
    let measured = (times[6] - times[2]) / 2.0;
    let (m, kn) = (sphere_mass(0.1, 2600.0), 1.0e8);
    let expected = 2.0 * std::f64::consts::PI / (3.5 * (2.0 / 7.0) * kn / m).sqrt();
    eprintln!(
        "{integrator}: tangential ringing period {measured:.6e} s, expected {expected:.6e} s (ratio {:.4})",
        measured / expected
    );
    measured / expected
}

#[test]
fn spring_history_tangential_spring_rings_at_sqrt_kt_over_mt_with_symplectic_euler() {
    let _t = Timer::start("dem04 ringing euler");
    let r = tangential_period_ratio("symplectic-euler");
    assert!((r - 1.0).abs() < 1e-2, "period ratio {r:.4}");
}

/// Guards the fix of a bug where velocity Verlet evaluated forces twice per step, advancing
/// the tangential history twice (effective kt doubled, period ratio 0.7071).
#[test]
fn spring_history_tangential_spring_rings_at_sqrt_kt_over_mt_with_velocity_verlet() {
    let r = tangential_period_ratio("velocity-verlet");
    assert!((r - 1.0).abs() < 1e-2, "period ratio {r:.4}");
}
