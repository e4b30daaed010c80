//! Chung & Ooi 2011 test 8: a small sphere (R 0.1 m) onto a much larger free sphere
//! (R 0.5 m), obliquely, sliding throughout. Impulse theory: J_n = m_eff (1 + e) Vn,
//! J_t = mu J_n, and each sphere's spin changes by a_i J_t / I_i with the lever arm
//! a_i = (d² + r_i² − r_j²)/(2d) = r_i at touching. With MFIX-Exa's swapped arms the small
//! sphere spins 5× too fast and the large one 5× too slow.

mod common;
use common::*;
use polydem::DVec3;

const MU: f64 = 0.4;
const VN: f64 = 0.2;
const VT: f64 = 1.0;

/// Returns (measured spin of small, of large, theory small, theory large), w_y components
/// (a sphere sliding in +x over a surface below it spins with w_y > 0).
fn co8(arms: &str, e: f64) -> (f64, f64, f64, f64) {
    let mut t = fixture_table("co8_small_onto_large");
    set(&mut t, "contact.torque_arms", arms);
    set(&mut t, "contact.restitution", e);
    let probe = build_table(&t, "probe");
    let dt = probe.sim.config().dt;
    let (rs, rl) = (radius(&probe.sim, 0), radius(&probe.sim, 1));
    let gap = gap_for_phase(dt, VN, 3, 0.5);
    set(&mut t, "init.0.particles.0.position", v3(DVec3::new(0.0, 0.0, rs + rl + gap)));
    set(&mut t, "init.0.particles.0.velocity", v3(DVec3::new(VT, 0.0, -VN)));
    let mut built = build_table(&t, "co8");
    let sim = &mut built.sim;
    let (ms, ml) = (mass(sim, 0), mass(sim, 1));
    run_collision(sim, 1_000_000, |s| gap_pp(s, 0, 1));
    let (ws, wl) = (omega(sim, 0), omega(sim, 1));
    // with the correct arms the contact still slides at the end (the theory assumes gross
    // sliding throughout); with swapped arms the over-spun small sphere stops slipping early
    let vct = (vel(sim, 0).x - vel(sim, 1).x) - (rs * ws.y + rl * wl.y);
    eprintln!("{arms}, e = {e}: contact-point slip velocity after impact {vct:.4} m/s (before {VT})");
    if arms == "contact" {
        assert!(vct > 0.0, "the contact stopped sliding (contact-point velocity {vct})");
    }
    let (_, jt) = sliding_impulses(ms, ml, VN, e, MU);
    let (is, il) = (0.4 * ms * rs * rs, 0.4 * ml * rl * rl);
    (ws.y, wl.y, rs * jt / is, rl * jt / il)
}

#[test]
fn co8_spins_match_impulse_theory_within_1_percent_with_contact_arms() {
    let _t = Timer::start("co8 contact arms");
    for e in [1.0, 0.9] {
        let (ws, wl, ts, tl) = co8("contact", e);
        check_rel(&format!("e = {e}, contact arms: spin of the small sphere (rad/s)"), ws, ts, 1e-2);
        check_rel(&format!("e = {e}, contact arms: spin of the large sphere (rad/s)"), wl, tl, 1e-2);
    }
}

#[test]
fn co8_spins_are_more_than_20_percent_wrong_with_mfix_exa_swapped_arms() {
    let _t = Timer::start("co8 swapped arms");
    for e in [1.0, 0.9] {
        let (ws, wl, ts, tl) = co8("mfix-exa-swapped", e);
        let (es, el) = (rel_err(ws, ts), rel_err(wl, tl));
        eprintln!(
            "e = {e}, swapped arms: small {ws:.5} vs theory {ts:.5} (x{:.3}), large {wl:.6} vs {tl:.6} (x{:.3})",
            ws / ts,
            wl / tl
        );
        assert!(es > 0.2, "small sphere spin only {es:.3e} off with swapped arms");
        assert!(el > 0.2, "large sphere spin only {el:.3e} off with swapped arms");
    }
}
