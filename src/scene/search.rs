//! The neighbor search a scene asks for: a plain strategy, a multi-grid search with one binning
//! chosen by a strategy, or the dynamic controller, with its settings checked.

use super::spec;
use crate::controller::{Controlled, ControllerConfig};
use crate::error::SceneError;
use crate::neighbor::{self, NeighborSearch};

/// The neighbor search a scene asks for: a plain strategy, a multi-grid search with one
/// binning chosen by a strategy, or the dynamic controller.
pub(super) fn neighbor_search(
    method: &str,
    key: &str,
    binning: Option<&str>,
    binning_from_flag: bool,
    c: &spec::ControllerSpec,
) -> Result<Box<dyn NeighborSearch>, SceneError> {
    let bkey = if binning_from_flag { "--binning" } else { "neighbor.binning" };
    let ckey = |k: &str| format!("neighbor.controller.{k}");
    let config = match (method, binning) {
        ("dynamic", b) => ControllerConfig::dynamic(b.unwrap_or("optimal")),
        ("multi-grid", Some(b)) => ControllerConfig::fixed(b),
        (m, Some(_)) if neighbor::by_name(m).is_some() => {
            return Err(SceneError::new(
                bkey,
                format!("a binning applies to `multi-grid` and `dynamic`, not to `{m}`: drop it or change the method"),
            ))
        }
        (m, None) => {
            return neighbor::by_name(m).ok_or_else(|| {
                let known = neighbor::names().chain(["dynamic"]).collect::<Vec<_>>().join(", ");
                SceneError::new(key, format!("unknown neighbor search `{m}` (known: {known})"))
            })
        }
        (m, Some(_)) => {
            let known = neighbor::names().chain(["dynamic"]).collect::<Vec<_>>().join(", ");
            return Err(SceneError::new(key, format!("unknown neighbor search `{m}` (known: {known})")));
        }
    };
    let mut config = config;
    if let Some(e) = c.every {
        if e == 0 {
            return Err(SceneError::new(ckey("every"), "must be at least 1 list build"));
        }
        config.every = if config.is_dynamic() { e } else { 0 };
    }
    if let Some(h) = c.hysteresis {
        if !(h.is_finite() && (0.0..1.0).contains(&h)) {
            return Err(SceneError::new(
                ckey("hysteresis"),
                format!("must be in [0, 1) (a fraction of the cost), got {h}"),
            ));
        }
        config.hysteresis = h;
    }
    if let Some(m) = c.max_types {
        if !(1..=16).contains(&m) {
            return Err(SceneError::new(ckey("max_types"), format!("must be between 1 and 16, got {m}")));
        }
        config.params.max_types = m;
    }
    if let Some(b) = c.box_size {
        if !(b.is_finite() && b > 0.0) {
            return Err(SceneError::new(ckey("box_size"), format!("must be a positive length in metres, got {b}")));
        }
        if config.is_dynamic() {
            config.box_size = Some(b);
        }
    }
    if let Some(n) = c.histogram_bins {
        if !(1..=1024).contains(&n) {
            return Err(SceneError::new(ckey("histogram_bins"), format!("must be between 1 and 1024, got {n}")));
        }
        config.histogram_bins = n;
    }
    if let Some(cal) = c.calibrate {
        config.calibrate = cal;
    }
    config.always_per_box = c.grids == Some(spec::GridsName::PerBox);
    if let Some(e) = &c.edges {
        if e.iter().any(|x| !(x.is_finite() && *x > 0.0)) || e.windows(2).any(|w| w[1] <= w[0]) {
            return Err(SceneError::new(ckey("edges"), "must be positive radii (m) in strictly ascending order"));
        }
        config.params.edges = e.clone();
    } else if config.strategy == "fixed" {
        return Err(SceneError::new(ckey("edges"), "the `fixed` binning needs its radius edges (m), e.g. [2e-4]"));
    }
    if let Some(t) = c.litmus_threshold {
        if !(t.is_finite() && t >= 1.0) {
            return Err(SceneError::new(ckey("litmus_threshold"), format!("must be at least 1, got {t}")));
        }
        config.params.litmus_threshold = t;
    }
    if let Some(r) = c.ratio {
        if !(r.is_finite() && r > 1.0) {
            return Err(SceneError::new(ckey("ratio"), format!("must be a size ratio above 1, got {r}")));
        }
        config.params.ratio = r;
    }
    let name = config.strategy.clone();
    let search = Controlled::new(config).ok_or_else(|| {
        SceneError::new(
            bkey,
            format!("unknown binning strategy `{name}` (known: {})", polydem_strategies::NAMES.join(", ")),
        )
    })?;
    Ok(Box::new(search))
}
