//! The box, the planar walls and the prescribed motions of walls and wall particles, checked.

use super::init::SpeciesDef;
use super::spec::*;
use crate::domain::Domain;
use crate::error::SceneError;
use crate::prescribed::{Oscillation, RigidMotion, Rotation, Translation};
use crate::wall::Wall;
use glam::DVec3;

pub(super) fn vec3(v: [f64; 3], key: &str) -> Result<DVec3, SceneError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(DVec3::from(v))
    } else {
        Err(SceneError::new(key, "every component must be a finite number"))
    }
}

pub(super) fn build_domain(d: &DomainSpec) -> Result<Domain, SceneError> {
    let lo = vec3(d.lo, "domain.lo")?;
    let hi = vec3(d.hi, "domain.hi")?;
    for a in 0..3 {
        if hi[a] <= lo[a] {
            return Err(SceneError::new(
                format!("domain.hi[{a}]"),
                format!(
                    "domain.hi[{a}] = {} must exceed domain.lo[{a}] = {}: the box needs a positive \
                     length on every axis",
                    hi[a], lo[a]
                ),
            ));
        }
        if !(hi[a] - lo[a]).is_finite() {
            return Err(SceneError::new(
                format!("domain.hi[{a}]"),
                "the domain length along this axis overflows: use a box of a sensible size",
            ));
        }
    }
    Ok(Domain::new(lo, hi, d.periodic))
}

/// The prescribed motions of wall species, by species index.
pub(super) fn build_motions(list: &[SpeciesSpec]) -> Result<Vec<(u16, RigidMotion)>, SceneError> {
    let mut out = Vec::new();
    for (k, s) in list.iter().enumerate() {
        let Some(motion) = &s.motion else { continue };
        let key = format!("species[{k}].motion");
        if !s.fixed {
            return Err(SceneError::new(
                &key,
                format!(
                    "species `{}` is not fixed: only wall particles (`fixed = true`) follow a prescribed \
                     motion; free particles move by the forces on them",
                    s.name
                ),
            ));
        }
        out.push((k as u16, build_motion(motion, &key)?));
    }
    Ok(out)
}

/// One prescribed motion, checked; errors name the keys under `key`.
fn build_motion(motion: &MotionSpec, key: &str) -> Result<RigidMotion, SceneError> {
    let start_at = |start: f64| {
        if start.is_finite() && start >= 0.0 {
            Ok(start)
        } else {
            Err(SceneError::new(
                format!("{key}.start"),
                format!("must be a time ≥ 0 (s) at which the motion starts, got {start}"),
            ))
        }
    };
    let direction = |v: [f64; 3], name: &str, example: &str| {
        let v = vec3(v, &format!("{key}.{name}"))?;
        if v.length() > 0.0 && v.length().is_finite() {
            Ok(v.normalize())
        } else {
            Err(SceneError::new(
                format!("{key}.{name}"),
                format!("must not be the zero vector: give the direction of the {example}"),
            ))
        }
    };
    Ok(match *motion {
        MotionSpec::Rotate { axis, center, omega, start } => {
            let axis = direction(axis, "axis", "rotation axis, e.g. [0, 1, 0]")?;
            let center = vec3(center, &format!("{key}.center"))?;
            if !omega.is_finite() {
                return Err(SceneError::new(
                    format!("{key}.omega"),
                    format!("must be a finite angular speed (rad/s, right-handed about the axis), got {omega}"),
                ));
            }
            RigidMotion::Rotate(Rotation { axis, center, omega, start: start_at(start)? })
        }
        MotionSpec::Translate { velocity, start, end, distance } => {
            let velocity = vec3(velocity, &format!("{key}.velocity"))?;
            let start = start_at(start)?;
            let stop = match (end, distance) {
                (Some(_), Some(_)) => {
                    return Err(SceneError::new(
                        key,
                        "both `end` and `distance` are set: the motion stops at one of them, keep one",
                    ))
                }
                (None, None) => f64::INFINITY,
                (Some(end), None) if end.is_finite() && end > start => end,
                (Some(end), None) => {
                    return Err(SceneError::new(
                        format!("{key}.end"),
                        format!("must be a time (s) after the start {start}, got {end}"),
                    ))
                }
                (None, Some(d)) if d.is_finite() && d > 0.0 && velocity.length() > 0.0 => start + d / velocity.length(),
                (None, Some(d)) => {
                    return Err(SceneError::new(
                        format!("{key}.distance"),
                        format!(
                            "must be a positive length (m) travelled at a nonzero velocity, got {d} at speed {}",
                            velocity.length()
                        ),
                    ))
                }
            };
            RigidMotion::Translate(Translation { velocity, start, stop })
        }
        MotionSpec::Oscillate { direction: dir, amplitude, frequency, phase, start } => {
            let direction = direction(dir, "direction", "oscillation, e.g. [0, 0, 1] to shake vertically")?;
            let positive = |v: f64, name: &str, what: &str| {
                // the product A ω must stay finite too: it is the peak speed
                if v.is_finite() && v > 0.0 && (amplitude * frequency).is_finite() {
                    Ok(v)
                } else {
                    Err(SceneError::new(format!("{key}.{name}"), format!("must be a positive {what}, got {v}")))
                }
            };
            let amplitude = positive(amplitude, "amplitude", "length (m): the peak displacement A")?;
            let frequency = positive(frequency, "frequency", "frequency (Hz): ω = 2π f, and Γ = A ω² / g")?;
            if !phase.is_finite() {
                return Err(SceneError::new(
                    format!("{key}.phase"),
                    format!("must be a finite phase (rad) of the sine at the start, got {phase}"),
                ));
            }
            RigidMotion::Oscillate(Oscillation { direction, amplitude, frequency, phase, start: start_at(start)? })
        }
    })
}

pub(super) struct WallDef {
    pub(super) wall: Wall,
    pub(super) kn: Option<f64>,
    pub(super) restitution: Option<f64>,
    pub(super) friction: Option<f64>,
    /// (Young's modulus, Poisson ratio); None: rigid.
    pub(super) elastic: (Option<f64>, Option<f64>),
}

pub(super) fn build_walls(list: &[WallSpec], species: &[SpeciesDef]) -> Result<Vec<WallDef>, SceneError> {
    let mut out: Vec<WallDef> = Vec::new();
    for (k, w) in list.iter().enumerate() {
        let key = format!("walls[{k}]");
        if w.name.trim().is_empty() {
            return Err(SceneError::new(format!("{key}.name"), "must not be empty"));
        }
        if out.iter().any(|o| o.wall.name == w.name) || species.iter().any(|s| s.name == w.name) {
            return Err(SceneError::new(
                format!("{key}.name"),
                format!("`{}` is already the name of a wall or species", w.name),
            ));
        }
        let point = vec3(w.point, &format!("{key}.point"))?;
        let normal = vec3(w.normal, &format!("{key}.normal"))?;
        if !(normal.length() > 0.0 && normal.length().is_finite()) {
            return Err(SceneError::new(
                format!("{key}.normal"),
                "must not be the zero vector: give the direction pointing into the domain, e.g. \
                 [0, 0, 1] for a floor",
            ));
        }
        let mut wall = Wall::fixed(w.name.clone(), point, normal.normalize());
        if let Some(motion) = &w.motion {
            let key = format!("{key}.motion");
            let motion = build_motion(motion, &key)?;
            if let RigidMotion::Rotate(_) = motion {
                return Err(SceneError::new(
                    format!("{key}.kind"),
                    "a planar wall translates or oscillates, it cannot rotate (its normal is fixed): turn wall \
                     particles (`fixed = true` species) instead",
                ));
            }
            wall.motion = Some((point, motion));
        }
        out.push(WallDef {
            wall,
            kn: w.kn,
            restitution: w.restitution,
            friction: w.friction,
            elastic: (w.young_modulus, w.poisson_ratio),
        });
    }
    Ok(out)
}
