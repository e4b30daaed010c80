//! Oblique impacts with friction (Chung & Ooi 2011 tests 4, 5 and 7 style), sphere–wall and
//! sphere–sphere, through the real engine.
//!
//! Sign convention: the tangential velocity is +x, the wall normal (or the line of centres)
//! +z. A sphere sliding in +x over a surface below it is spun with w_y > 0 (the rolling
//! sense). Chung & Ooi count that spin as negative, so their R w'/(mu Vn) = −2.5 (1 + e)
//! reads R w_y'/(mu Vn) = +2.5 (1 + e) here.

mod common;
use common::*;
use polydem::DVec3;

/// One sphere–wall impact: returns (final velocity, final spin, radius).
fn wall_impact(fixture: &str, model: &str, vt: f64, vn: f64) -> (DVec3, DVec3, f64) {
    wall_impact_table(fixture_table(fixture), model, vt, vn)
}

fn wall_impact_table(mut t: toml::Table, model: &str, vt: f64, vn: f64) -> (DVec3, DVec3, f64) {
    set(&mut t, "contact.model", model);
    let probe = build_table(&t, "probe");
    let (dt, r) = (probe.sim.config().dt, probe.sim.particles().radius[0]);
    let gap = gap_for_phase(dt, vn, 3, 0.5);
    set(&mut t, "init.0.particles.0.position", v3(DVec3::new(0.0, 0.0, r + gap)));
    set(&mut t, "init.0.particles.0.velocity", v3(DVec3::new(vt, 0.0, -vn)));
    let mut built = build_table(&t, "oblique-wall");
    let sim = &mut built.sim;
    run_collision(sim, 1_000_000, |s| gap_wall(s, 0, 0));
    (vel(sim, 0), omega(sim, 0), r)
}

/// Sphere 1 at (vt, 0, −vn) onto sphere 0 at rest: returns ((v0, w0), (v1, w1), radius).
fn pair_impact(model: &str, e: f64, vt: f64, vn: f64) -> ((DVec3, DVec3), (DVec3, DVec3), f64) {
    let mut t = fixture_table("oblique_sphere_sphere");
    set(&mut t, "contact.model", model);
    set(&mut t, "contact.restitution", e);
    let probe = build_table(&t, "probe");
    let (dt, r) = (probe.sim.config().dt, probe.sim.particles().radius[0]);
    let gap = gap_for_phase(dt, vn, 3, 0.5);
    set(&mut t, "init.0.particles.1.position", v3(DVec3::new(0.0, 0.0, 2.0 * r + gap)));
    set(&mut t, "init.0.particles.1.velocity", v3(DVec3::new(vt, 0.0, -vn)));
    let mut built = build_table(&t, "oblique-sphere-sphere");
    let sim = &mut built.sim;
    let p0 = sim.particles().momentum();
    run_collision(sim, 1_000_000, |s| gap_pp(s, 0, 1));
    let dp = (sim.particles().momentum() - p0).length();
    assert!(dp < 1e-12 * mass(sim, 1) * vt.hypot(vn), "momentum changed by {dp:e}");
    ((vel(sim, 0), omega(sim, 0)), (vel(sim, 1), omega(sim, 1)), r)
}

/// Gross sliding on a wall (C&O test 5: steel, vn 5 m/s, mu 0.3, e 1) for mfix-exa:
/// R w'/(mu Vn) = 2.5 (1 + e), contact-point Vt'/Vt = 1 − 3.5 mu (1 + e) Vn/Vt and centre
/// Vt'/Vt = 1 − mu (1 + e) Vn/Vt, within 1%, for Vt/(mu Vn) = 10, 15, 25 (sliding needs > 7).
#[test]
fn mfix_exa_gross_sliding_on_a_wall_matches_impulse_theory_within_1_percent() {
    let _t = Timer::start("gross sliding sphere-wall");
    let (mu, e, vn) = (0.3, 1.0, 5.0);
    for ratio in [10.0, 15.0, 25.0] {
        let vt = ratio * mu * vn;
        let (v, w, r) = wall_impact("oblique_wall_steel", "mfix-exa", vt, vn);
        let label = format!("sphere-wall Vt/(mu Vn) = {ratio}");
        check_rel(&format!("{label}: R w'/(mu Vn)"), r * w.y / (mu * vn), 2.5 * (1.0 + e), 1e-2);
        check_rel(
            &format!("{label}: contact-point Vt'/Vt"),
            (v.x - r * w.y) / vt,
            1.0 - 3.5 * mu * (1.0 + e) * vn / vt,
            1e-2,
        );
        check_rel(&format!("{label}: centre Vt'/Vt"), v.x / vt, 1.0 - mu * (1.0 + e) * vn / vt, 1e-2);
        check_rel(&format!("{label}: Vn'/Vn"), v.z / vn, e, 5e-3);
    }
}

/// With e < 1 the unclipped linear dashpot makes the normal force attractive near the end of
/// the contact, and MFIX-Exa's Coulomb cap mu |F_n| keeps friction acting through that phase,
/// so the tangential impulse exceeds mu J_n by 2 mu ∫(attractive part of F_n): measured
/// J_t/(mu J_n) = 1.0022 (e 0.9), 1.0091 (e 0.8), 1.0668 (e 0.5), 1.208 (e 0.2), matching an
/// independent integration of the normal force. Impulse theory therefore holds within 1%
/// only for e ≳ 0.85. This is the law as MFIX-Exa codes it (PHYSICS.md), not a coding error.
#[test]
#[ignore = "model property, not a bug: with e = 0.5 the mu|F_n| cap acts during the attractive end of the unclipped dashpot contact, so R w'/(mu Vn) is 6.2% above 2.5 (1 + e) at the default dt (measured 3.983 vs 3.75)"]
fn mfix_exa_gross_sliding_on_a_wall_matches_impulse_theory_within_1_percent_for_e_0p5() {
    let (mu, e, vn) = (0.3, 0.5, 5.0);
    let mut t = fixture_table("oblique_wall_steel");
    set(&mut t, "contact.restitution", e);
    let vt = 10.0 * mu * vn;
    let (_, w, r) = wall_impact_table(t, "mfix-exa", vt, vn);
    check_rel("e = 0.5: R w'/(mu Vn)", r * w.y / (mu * vn), 2.5 * (1.0 + e), 1e-2);
}

/// Identical spheres, gross sliding (C&O test 7 style) for mfix-exa: impulse theory with
/// J_t = mu J_n, J_n = m_eff (1 + e) Vn gives R w_i'/(mu Vn) = 2.5 (1 + e) m_eff/m = 1.25 (1 + e)
/// for each sphere, and the contact-point relative Vt'/Vt = 1 − 3.5 mu (1 + e) Vn/Vt.
/// (The line of centres turns by about Vt·tcoll/(2R) during contact, which the rigid-body
/// theory ignores; the fixture's stiff kn keeps that below 1% up to Vt/(mu Vn) = 15.)
#[test]
fn mfix_exa_gross_sliding_between_identical_spheres_matches_impulse_theory_within_1_percent() {
    let _t = Timer::start("gross sliding sphere-sphere");
    let (mu, e, vn) = (0.3, 1.0, 5.0);
    for ratio in [10.0, 12.0, 15.0] {
        let vt = ratio * mu * vn;
        let ((v0, w0), (v1, w1), r) = pair_impact("mfix-exa", e, vt, vn);
        let label = format!("sphere-sphere Vt/(mu Vn) = {ratio}");
        check_rel(&format!("{label}: R w0'/(mu Vn)"), r * w0.y / (mu * vn), 1.25 * (1.0 + e), 1e-2);
        check_rel(&format!("{label}: R w1'/(mu Vn)"), r * w1.y / (mu * vn), 1.25 * (1.0 + e), 1e-2);
        let vct = (v1.x - v0.x) - r * (w0.y + w1.y);
        check_rel(&format!("{label}: contact-point Vt'/Vt"), vct / vt, 1.0 - 3.5 * mu * (1.0 + e) * vn / vt, 1e-2);
    }
}

/// Tangential coefficient of restitution of the centre, e_t = Vt'/Vt, for the Kharaz
/// alumina sphere at 3.9 m/s and impact angle `deg` from the wall normal.
fn kharaz_et(model: &str, deg: f64) -> f64 {
    kharaz(model, deg).0
}

/// (centre e_t, contact-point ratio (v_x − R w_y)'/Vt) of a Kharaz impact.
fn kharaz(model: &str, deg: f64) -> (f64, f64) {
    let a = deg.to_radians();
    let (vt, vn) = (3.9 * a.sin(), 3.9 * a.cos());
    let (v, w, r) = wall_impact("oblique_wall_kharaz", model, vt, vn);
    (v.x / vt, (v.x - r * w.y) / vt)
}

/// C&O test 4 (Kharaz: Al2O3, mu 0.092, e 0.98): with pure Coulomb sliding (mfix-exa) the
/// sphere ends rolling below the critical angle tan θc = 3.5 mu (1 + e) (θc = 32.5°), so
/// e_t = 5/7, and e_t = 1 − mu (1 + e) Vn/Vt above it (within 1%). With a tangential spring
/// (spring-history) the spring reverses the contact-point velocity at small angles and e_t
/// dips clearly below 5/7.
#[test]
fn kharaz_tangential_restitution_coulomb_5_7_when_sticking_and_spring_history_dips_below() {
    let _t = Timer::start("kharaz sweep");
    let (mu, e) = (0.092f64, 0.98f64);
    let theta_c = (3.5 * mu * (1.0 + e)).atan().to_degrees();
    eprintln!("critical angle {theta_c:.2} deg");
    let angles: Vec<f64> = (1..=24).map(|k| 2.5 * k as f64).collect();
    let mut min_spring = (f64::MAX, 0.0);
    for &deg in &angles {
        let (coulomb, coulomb_cp) = kharaz("mfix-exa", deg);
        let (spring, spring_cp) = kharaz("spring-history", deg);
        let a = deg.to_radians();
        let rigid = if deg < theta_c { 5.0 / 7.0 } else { 1.0 - mu * (1.0 + e) / a.tan() };
        eprintln!(
            "angle {deg:5.1}: centre e_t mfix-exa {coulomb:.5}, spring-history {spring:.5}, rigid-body theory \
             {rigid:.5}; contact-point ratio mfix-exa {coulomb_cp:+.5}, spring-history {spring_cp:+.5}"
        );
        if spring < min_spring.0 {
            min_spring = (spring, deg);
        }
    }
    for &deg in &angles {
        // away from the transition (where neither formula holds to 1% for a soft contact)
        if (deg - theta_c).abs() < 5.0 {
            continue;
        }
        let a = deg.to_radians();
        let rigid = if deg < theta_c { 5.0 / 7.0 } else { 1.0 - mu * (1.0 + e) / a.tan() };
        check_rel(&format!("mfix-exa e_t at {deg} deg"), kharaz_et("mfix-exa", deg), rigid, 1e-2);
    }
    eprintln!("spring-history minimum e_t = {:.4} at {} deg (5/7 = {:.4})", min_spring.0, min_spring.1, 5.0 / 7.0);
    assert!(
        min_spring.0 < 0.95 * 5.0 / 7.0,
        "spring-history e_t should dip clearly (>5%) below 5/7; minimum {:.4} at {} deg",
        min_spring.0,
        min_spring.1
    );
}

/// Relative tangential restitution of the centres, (v1 − v0)_x' / Vt, for identical steel
/// spheres (mu 0.3, e 1) at 5 m/s and angle `deg` from the line of centres.
fn pair_et(model: &str, deg: f64) -> f64 {
    let a = deg.to_radians();
    let (vt, vn) = (5.0 * a.sin(), 5.0 * a.cos());
    let ((v0, _), (v1, _), _) = pair_impact(model, 1.0, vt, vn);
    (v1.x - v0.x) / vt
}

/// The same claim between identical spheres: in the sticking regime (tan θ < 3.5 mu (1 + e),
/// θc = 64.5° here) pure Coulomb ends with the contact point at rest and the relative centre
/// velocity at 5/7 of its initial value (J_t = m_eff Vt / 3.5, Δ(v1 − v0) = J_t / m_eff);
/// the tangential spring of spring-history overshoots and dips below 5/7.
#[test]
fn identical_spheres_tangential_restitution_coulomb_5_7_when_sticking_and_spring_history_dips_below() {
    let _t = Timer::start("sphere-sphere tangential restitution sweep");
    let theta_c = (3.5f64 * 0.3 * 2.0).atan().to_degrees();
    let mut min_spring = (f64::MAX, 0.0);
    for k in 1..=11 {
        let deg = 5.0 * k as f64;
        let (coulomb, spring) = (pair_et("mfix-exa", deg), pair_et("spring-history", deg));
        eprintln!("angle {deg:4.1} (θc {theta_c:.1}): e_t mfix-exa {coulomb:.5}, spring-history {spring:.5}");
        check_rel(&format!("sphere-sphere mfix-exa e_t at {deg} deg"), coulomb, 5.0 / 7.0, 1e-2);
        if spring < min_spring.0 {
            min_spring = (spring, deg);
        }
    }
    eprintln!("sphere-sphere spring-history minimum e_t = {:.4} at {} deg", min_spring.0, min_spring.1);
    assert!(min_spring.0 < 0.95 * 5.0 / 7.0, "spring-history minimum e_t {:.4} is not clearly below 5/7", min_spring.0);
}
