//! The neighbor search a scene asks for: a plain strategy, a multi-grid search with one binning
//! chosen by a strategy, or the dynamic controller, with its settings checked.

use super::spec;
use crate::controller::{Calibration, Controlled, ControllerConfig};
use crate::error::SceneError;
use crate::neighbor::{self, NeighborSearch};
use std::collections::BTreeSet;
use std::path::Path;

/// The neighbor search a scene asks for: a plain strategy, a multi-grid search with one
/// binning chosen by a strategy, or the dynamic controller. `bkey` is where the binning was
/// named; the strategy checks its own settings among `c`'s keys.
pub(super) fn neighbor_search(
    method: &str,
    key: &str,
    binning: Option<&str>,
    bkey: &str,
    c: &spec::ControllerSpec,
    calibration: Option<Calibration>,
) -> Result<Box<dyn NeighborSearch>, SceneError> {
    let ckey = |k: &str| format!("neighbor.controller.{k}");
    let unknown_method = |m: &str| {
        let known = neighbor::names().chain(["dynamic"]).collect::<Vec<_>>().join(", ");
        SceneError::new(key, format!("unknown neighbor search `{m}` (known: {known})"))
    };
    // a key neither the controller nor any binning reads (one some binning reads but the
    // chosen one does not is refused by the chosen one, which names its own)
    let binning_keys: BTreeSet<&str> =
        polydem_strategies::REGISTRY.iter().flat_map(|r| r.settings_read()).map(|p| p.name).collect();
    if let Some(k) = c.strategy.keys().find(|k| !binning_keys.contains(k.as_str())) {
        let quoted = |keys: Vec<&str>| keys.iter().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", ");
        let (controller, binnings) =
            (quoted(spec::CONTROLLER_KEYS.to_vec()), quoted(binning_keys.into_iter().collect()));
        return Err(SceneError::new(
            ckey(k),
            format!("unknown field `{k}`: the controller reads {controller}, and a binning strategy {binnings}"),
        ));
    }
    let (config_of, name): (fn(_, _) -> ControllerConfig, _) = match (method, binning) {
        ("dynamic", b) => (ControllerConfig::dynamic, b.unwrap_or("optimal")),
        ("multi-grid", Some(b)) => (ControllerConfig::fixed, b),
        (m, Some(_)) if neighbor::by_name(m).is_some() => {
            return Err(SceneError::new(
                bkey,
                format!("a binning applies to `multi-grid` and `dynamic`, not to `{m}`: drop it or change the method"),
            ))
        }
        // without a binning its settings go unread, as the controller's keys do
        (m, None) if calibration.is_some() && neighbor::by_name(m).is_some() => {
            return Err(SceneError::new(
                "neighbor.controller.calibration",
                format!("a calibration is read by `multi-grid` with a binning and by `dynamic`, not by `{m}`: drop it or change the method"),
            ))
        }
        (m, None) => return neighbor::by_name(m).ok_or_else(|| unknown_method(m)),
        (m, Some(_)) => return Err(unknown_method(m)),
    };
    let strategy = polydem_strategies::by_name(name).ok_or_else(|| {
        SceneError::new(
            bkey,
            format!("unknown binning strategy `{name}` (known: {})", polydem_strategies::NAMES.join(", ")),
        )
    })?;
    let settings = strategy
        .settings(c.strategy.iter().map(|(k, v)| (k.as_str(), setting_value(v))))
        .map_err(|e| SceneError::new(ckey(&e.key), e.message))?;
    let mut config = config_of(strategy, settings);
    if let Some(e) = c.every {
        if e == 0 {
            return Err(SceneError::new(ckey("every"), "must be at least 1 list build"));
        }
        config.every = if config.is_dynamic() { e } else { 0 };
    }
    config.every_max = match c.every_max {
        Some(m) if config.is_dynamic() && m < config.every => {
            return Err(SceneError::new(
                ckey("every_max"),
                format!("must be at least `every` ({} list builds), got {m}", config.every),
            ))
        }
        Some(m) => m,
        None => crate::controller::DEFAULT_LONGEST_INTERVAL * config.every,
    };
    if let Some(h) = c.hysteresis {
        if !(h.is_finite() && (0.0..1.0).contains(&h)) {
            return Err(SceneError::new(
                ckey("hysteresis"),
                format!("must be in [0, 1) (a fraction of the cost), got {h}"),
            ));
        }
        config.hysteresis = h;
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
    config.grids = c.grids.unwrap_or_default();
    if calibration.is_some() && c.calibrate == Some(true) {
        return Err(SceneError::new(
            ckey("calibrate"),
            "a loaded calibration replaces the run's own: drop `calibrate = true` or the calibration file",
        ));
    }
    config.calibration = calibration;
    Ok(Box::new(Controlled::new(config)))
}

/// Reads and checks a calibration file (`key`: where it was named, for the error).
pub(super) fn load_calibration(path: &Path, key: &str) -> Result<Calibration, SceneError> {
    let shown = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        SceneError::new(
            key,
            format!("cannot read the calibration file `{shown}`: {e} (write one with `polydem calibrate`)"),
        )
    })?;
    let in_file = |k: &str, m: &str| SceneError::new(key, format!("calibration file `{shown}`, at `{k}`: {m}"));
    let cal: Calibration = super::de::parse_toml(&text, "calibration").map_err(|e| in_file(&e.key, &e.message))?;
    cal.check().map_err(|(k, m)| in_file(&k, &m))?;
    Ok(cal)
}

/// A `[neighbor.controller]` value as a strategy setting: numbers and lists of numbers, and
/// anything else by its type (refused by the setting, which says what it wants).
fn setting_value(v: &toml::Value) -> polydem_strategies::Value {
    use polydem_strategies::Value;
    let number = |v: &toml::Value| match v {
        toml::Value::Integer(i) => Some(*i as f64),
        toml::Value::Float(x) => Some(*x),
        _ => None,
    };
    match (v, number(v)) {
        (_, Some(x)) => Value::Number(x),
        (toml::Value::Array(a), _) => match a.iter().map(number).collect::<Option<Vec<f64>>>() {
            Some(xs) => Value::List(xs.into()),
            None => Value::Other("a list with something other than numbers"),
        },
        (toml::Value::String(_), _) => Value::Other("a string"),
        (toml::Value::Boolean(_), _) => Value::Other("a boolean"),
        _ => Value::Other("a table or a date"),
    }
}
