//! The `[[probe]]` tables, checked and turned into the probes the run reads.

use super::init::SpeciesDef;
use super::output::plain_name;
use super::placement::check_region;
use super::spec::*;
use crate::domain::Domain;
use crate::error::SceneError;
use crate::probe::{BinsProbe, PressureProbe, Probe, SegregationProbe};
use glam::DVec3;

/// The `[[probe]]` tables, checked: plain unique names; bins with ascending edges and a region
/// inside the domain; segregation between two free species; pressure planes inside the
/// domain of a scene with gas.
pub(super) fn build_probes(
    list: &[ProbeSpec],
    domain: &Domain,
    species: &[SpeciesDef],
    gas: bool,
) -> Result<Vec<Probe>, SceneError> {
    let mut out: Vec<Probe> = Vec::new();
    for (k, spec) in list.iter().enumerate() {
        let key = format!("probe[{k}]");
        let name = match spec {
            ProbeSpec::Bins { name, .. } | ProbeSpec::Segregation { name, .. } | ProbeSpec::Pressure { name, .. } => {
                name
            }
        };
        if !plain_name(name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("`{name}` cannot name the probe's file probe-<name>.csv: use a plain, non-empty name"),
            ));
        }
        if out.iter().any(|p| p.name() == name) {
            return Err(SceneError::new(format!("{key}.name"), format!("`{name}` is already the name of a probe")));
        }
        out.push(match spec {
            ProbeSpec::Bins { name, axis, edges, region } => {
                Probe::Bins(bins_probe(name, *axis, edges, region, domain, &key)?)
            }
            ProbeSpec::Segregation { name, small, large, axis, datum, s_max } => {
                let a = *axis;
                let free = |n: &str, field: &str| match species.iter().find(|d| d.name == n) {
                    Some(d) if !d.fixed => Ok(d.index),
                    Some(_) => Err(SceneError::new(
                        format!("{key}.{field}"),
                        format!("`{n}` is a species of wall particles: name a free species"),
                    )),
                    None => Err(SceneError::new(
                        format!("{key}.{field}"),
                        format!(
                            "no species is named `{n}` (the scene has {})",
                            species.iter().map(|d| format!("`{}`", d.name)).collect::<Vec<_>>().join(", ")
                        ),
                    )),
                };
                let (small, large) = (free(small, "small")?, free(large, "large")?);
                if small == large {
                    return Err(SceneError::new(format!("{key}.large"), "must be another species than `small`"));
                }
                let datum = datum.unwrap_or(domain.lo[a]);
                if !datum.is_finite() {
                    return Err(SceneError::new(format!("{key}.datum"), "must be a finite position (m)"));
                }
                if let Some(m) = s_max.filter(|m| !(m.is_finite() && *m > 1.0)) {
                    return Err(SceneError::new(
                        format!("{key}.s_max"),
                        format!("must be above 1 (s = (S − 1)/(S_max − 1)), got {m}"),
                    ));
                }
                Probe::Segregation(SegregationProbe { name: name.clone(), small, large, axis: a, datum, s_max: *s_max })
            }
            ProbeSpec::Pressure { name, axis, at } => {
                let a = *axis;
                if !gas {
                    return Err(SceneError::new(
                        format!("{key}.kind"),
                        "a pressure probe reads the gas: the scene has no [gas] table",
                    ));
                }
                if at.is_empty() {
                    return Err(SceneError::new(format!("{key}.at"), "give at least one plane position (m)"));
                }
                if let Some(i) = at.iter().position(|z| !(z.is_finite() && *z >= domain.lo[a] && *z <= domain.hi[a])) {
                    return Err(SceneError::new(
                        format!("{key}.at[{i}]"),
                        format!(
                            "{} is outside the domain along {} ({} .. {} m)",
                            at[i],
                            ["x", "y", "z"][a],
                            domain.lo[a],
                            domain.hi[a]
                        ),
                    ));
                }
                Probe::Pressure(PressureProbe { name: name.clone(), axis: a, at: at.clone() })
            }
        });
    }
    Ok(out)
}

/// A `bins` probe, checked: ascending edges, a region inside the domain.
pub(super) fn bins_probe(
    name: &str,
    axis: usize,
    edges: &[f64],
    region: &Option<RegionSpec>,
    domain: &Domain,
    key: &str,
) -> Result<BinsProbe, SceneError> {
    if edges.len() < 2 {
        return Err(SceneError::new(
            format!("{key}.edges"),
            format!("needs at least two edges (one bin), got {}", edges.len()),
        ));
    }
    if let Some(i) =
        (1..edges.len()).find(|&i| !(edges[i].is_finite() && edges[i - 1].is_finite() && edges[i] > edges[i - 1]))
    {
        return Err(SceneError::new(
            format!("{key}.edges[{i}]"),
            format!("edges must be finite and strictly ascending: {} follows {}", edges[i], edges[i - 1]),
        ));
    }
    let (lo, hi) = match region {
        Some(r) => {
            check_region(r, domain, key)?;
            (DVec3::from(r.lo), DVec3::from(r.hi))
        }
        None => (domain.lo, domain.hi),
    };
    Ok(BinsProbe { name: name.to_string(), axis, edges: edges.to_vec(), lo, hi })
}
