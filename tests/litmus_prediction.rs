//! The generalized Appendix A (papers/dynamic-mgns/derivation.md) against the list entries
//! that the paper-rule single and multi-grid builds really store, on the mixing layers of
//! the cross-code fixtures: per box (box-convolved densities) within 20%, where the seed's
//! homogeneous Eq. (3) misses the layering.

use polydem::controller::litmus;
use polydem::scene::{Overrides, Scene};

fn entries(path: &str, neighbor: &str) -> (usize, litmus::LitmusPrediction) {
    let built = Scene::from_file(std::path::Path::new(path))
        .and_then(|s| s.build(&Overrides { neighbor: Some(neighbor.into()), ..Default::default() }))
        .expect("fixture builds");
    let mut sim = built.sim;
    let predicted = litmus::predict(sim.particles(), sim.domain(), sim.config().skin);
    sim.step().expect("one step");
    (sim.neighbor_pairs(), predicted)
}

#[test]
fn per_box_prediction_is_within_20_percent_of_the_measured_list_entries() {
    for case in ["l4_N3k", "l8_N5k"] {
        let path = format!("tests/fixtures/lammps/{case}.toml");
        let (sg, p) = entries(&path, "single-grid-paper");
        let (mg, _) = entries(&path, "multi-grid-paper");
        let off = |pred: f64, measured: usize| pred / measured as f64 - 1.0;
        let ratio = (p.single_grid / p.multi_grid) / (sg as f64 / mg as f64) - 1.0;
        eprintln!(
            "{case}: N_SG {sg} (predicted {:+.1}%), N_MG {mg} ({:+.1}%), ratio {:+.1}%; homogeneous ratio {:+.1}%",
            100.0 * off(p.single_grid, sg),
            100.0 * off(p.multi_grid, mg),
            100.0 * ratio,
            100.0 * ((p.single_grid_homogeneous / p.multi_grid_homogeneous) / (sg as f64 / mg as f64) - 1.0)
        );
        assert!(off(p.single_grid, sg).abs() < 0.2, "{case}: N_SG");
        assert!(off(p.multi_grid, mg).abs() < 0.2, "{case}: N_MG");
        assert!(ratio.abs() < 0.2, "{case}: N_SG/N_MG");
    }
}
