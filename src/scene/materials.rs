//! Species and the material of every pair (particle–particle and particle–wall), checked.

use super::geometry::WallDef;
use super::init::{RadiusLaw, SpeciesDef};
use super::spec::*;
use crate::error::SceneError;
use crate::material::{MaterialTable, PairMaterial};

pub(super) fn build_species(list: &[SpeciesSpec]) -> Result<Vec<SpeciesDef>, SceneError> {
    if list.is_empty() {
        return Err(SceneError::new("species", "define at least one [[species]]"));
    }
    if list.len() > u16::MAX as usize {
        return Err(SceneError::new("species", "too many species"));
    }
    let mut out: Vec<SpeciesDef> = Vec::new();
    for (k, s) in list.iter().enumerate() {
        let key = format!("species[{k}]");
        if s.name.trim().is_empty() {
            return Err(SceneError::new(format!("{key}.name"), "must not be empty"));
        }
        if let Some(o) = out.iter().find(|o| o.name == s.name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("`{}` is already the name of species[{}]: species names must be unique", s.name, o.index),
            ));
        }
        if !(s.density.is_finite() && s.density > 0.0) {
            return Err(SceneError::new(
                format!("{key}.density"),
                format!("must be positive (kg/m³), got {}", s.density),
            ));
        }
        let radius = RadiusLaw::from_spec(s.radius, &s.distribution, &key)?;
        out.push(SpeciesDef { index: k as u16, name: s.name.clone(), radius, density: s.density, fixed: s.fixed });
    }
    Ok(out)
}

pub(super) fn check_material(kn: f64, e: f64, mu: f64, mu_r: f64, key: &str) -> Result<(), SceneError> {
    if !(kn.is_finite() && kn > 0.0) {
        return Err(SceneError::new(format!("{key}.kn"), format!("must be a positive stiffness (N/m), got {kn}")));
    }
    if !(e.is_finite() && e > 0.0 && e <= 1.0) {
        return Err(SceneError::new(
            format!("{key}.restitution"),
            format!(
                "must be in (0, 1], got {e}: 1 is elastic; 0 (perfectly plastic) and values above 1 \
                 (energy gain) have no spring–dashpot"
            ),
        ));
    }
    if !(mu.is_finite() && mu >= 0.0) {
        return Err(SceneError::new(format!("{key}.friction"), format!("must be ≥ 0 (0 = frictionless), got {mu}")));
    }
    if !(mu_r.is_finite() && mu_r >= 0.0) {
        return Err(SceneError::new(
            format!("{key}.rolling_friction"),
            format!("must be ≥ 0 (0 disables rolling friction), got {mu_r}"),
        ));
    }
    Ok(())
}

/// How the scene sets kt: a share of each pair's kn, or one value for all pairs.
#[derive(Clone, Copy)]
pub(super) enum TangentialStiffness {
    Ratio(f64),
    Fixed(f64),
}

pub(super) fn check_eta_n(eta_n: Option<f64>, key: &str) -> Result<(), SceneError> {
    match eta_n {
        Some(eta) if !(eta.is_finite() && eta >= 0.0) => Err(SceneError::new(
            format!("{key}.eta_n"),
            format!("must be a normal damping coefficient ≥ 0 (N s/m), got {eta}"),
        )),
        _ => Ok(()),
    }
}

pub(super) fn build_materials(
    c: &ContactSpec,
    species: &[SpeciesDef],
    walls: &[WallDef],
) -> Result<MaterialTable, SceneError> {
    check_material(c.kn, c.restitution, c.friction, c.rolling_friction, "contact")?;
    let kt_of = match (c.kt_ratio, c.kt) {
        (Some(_), Some(_)) => {
            return Err(SceneError::new("contact", "both `kt_ratio` and `kt` are set: keep one of them"))
        }
        (Some(r), None) if !(r.is_finite() && r > 0.0) => {
            return Err(SceneError::new("contact.kt_ratio", format!("must be positive, got {r}")))
        }
        (None, Some(kt)) if !(kt.is_finite() && kt > 0.0) => {
            return Err(SceneError::new("contact.kt", format!("must be a positive stiffness (N/m), got {kt}")))
        }
        (None, Some(kt)) => TangentialStiffness::Fixed(kt),
        (r, None) => TangentialStiffness::Ratio(r.unwrap_or(2.0 / 7.0)),
    };
    if !(c.eta_t_ratio.is_finite() && c.eta_t_ratio >= 0.0) {
        return Err(SceneError::new("contact.eta_t_ratio", "must be ≥ 0"));
    }
    check_eta_n(c.eta_n, "contact")?;
    let make = |kn: f64, e: f64, mu: f64, mu_r: f64, eta_n: Option<f64>| {
        let mut m = PairMaterial::new(kn, e, mu);
        m.rolling_friction = mu_r;
        m.kt = match kt_of {
            TangentialStiffness::Fixed(kt) => kt,
            TangentialStiffness::Ratio(r) => r * kn,
        };
        m.eta_t_ratio = c.eta_t_ratio;
        m.fixed_eta_n = eta_n;
        m
    };
    let ns = species.len();
    let base = make(c.kn, c.restitution, c.friction, c.rolling_friction, c.eta_n);
    let mut pairs = vec![base; ns * ns];
    let mut wall_mats = Vec::with_capacity(walls.len() * ns);
    for (k, w) in walls.iter().enumerate() {
        let (kn, e, mu) =
            (w.kn.unwrap_or(c.kn), w.restitution.unwrap_or(c.restitution), w.friction.unwrap_or(c.friction));
        check_material(kn, e, mu, c.rolling_friction, &format!("walls[{k}]"))?;
        wall_mats.extend(std::iter::repeat_n(make(kn, e, mu, c.rolling_friction, c.eta_n), ns));
    }
    let species_index = |name: &str| species.iter().position(|s| s.name == name);
    let wall_index = |name: &str| walls.iter().position(|w| w.wall.name == name);
    for (k, p) in c.pairs.iter().enumerate() {
        let key = format!("contact.pairs[{k}]");
        let apply = |m: &PairMaterial| -> Result<PairMaterial, SceneError> {
            let (kn, e, mu, mu_r) = (
                p.kn.unwrap_or(m.kn),
                p.restitution.unwrap_or(m.restitution),
                p.friction.unwrap_or(m.friction),
                p.rolling_friction.unwrap_or(m.rolling_friction),
            );
            check_material(kn, e, mu, mu_r, &key)?;
            check_eta_n(p.eta_n, &key)?;
            // an explicit restitution for the pair replaces an inherited fixed damping
            let eta_n = p.eta_n.or(if p.restitution.is_some() { None } else { m.fixed_eta_n });
            Ok(make(kn, e, mu, mu_r, eta_n))
        };
        let [x, y] = &p.between;
        match (species_index(x), species_index(y), wall_index(x), wall_index(y)) {
            (Some(a), Some(b), _, _) => {
                let m = apply(&pairs[a * ns + b])?;
                pairs[a * ns + b] = m;
                pairs[b * ns + a] = m;
            }
            (Some(a), None, _, Some(w)) | (None, Some(a), Some(w), _) => {
                let m = apply(&wall_mats[w * ns + a])?;
                wall_mats[w * ns + a] = m;
            }
            _ => {
                let names = |v: Vec<&str>| {
                    if v.is_empty() {
                        "none".to_string()
                    } else {
                        v.join(", ")
                    }
                };
                return Err(SceneError::new(
                    format!("{key}.between"),
                    format!(
                        "[`{x}`, `{y}`] must name two species, or a species and a wall (species: {}; \
                         walls: {})",
                        names(species.iter().map(|s| s.name.as_str()).collect()),
                        names(walls.iter().map(|w| w.wall.name.as_str()).collect())
                    ),
                ));
            }
        }
    }
    Ok(MaterialTable::new(ns, pairs, wall_mats))
}

pub(super) fn species_key(name: &str, species: &[SpeciesDef], key: &str) -> Result<usize, SceneError> {
    species.iter().position(|s| s.name == name).ok_or_else(|| {
        let known: Vec<&str> = species.iter().map(|s| s.name.as_str()).collect();
        SceneError::new(key, format!("unknown species `{name}` (defined: {})", known.join(", ")))
    })
}
