//! Reading TOML into the spec: errors that name the dotted key path and the line, and serde's
//! type names in plain words. Shared by scenes and the other TOML inputs (`polydem accuracy`
//! specs), and by the spec's hand-written tagged enums.

use crate::error::SceneError;
use serde::de::{self, DeserializeOwned, Deserializer};
use serde::Deserialize;

/// Parses a TOML file into `T`; errors name the dotted key path (`root` for the file as a
/// whole) and, where the TOML reader knows it, the line. Shared by scenes and the other TOML
/// inputs (`polydem accuracy` specs).
pub fn parse_toml<T: serde::de::DeserializeOwned>(text: &str, root: &str) -> Result<T, SceneError> {
    let de =
        toml::de::Deserializer::parse(text).map_err(|e| SceneError::new("<toml>", e.to_string().trim().to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let outer = e.path().to_string();
        let inner = e.into_inner();
        let (nested, msg) = split_path(inner.message());
        let mut key = join_path(&outer, nested.unwrap_or(""));
        if key.is_empty() || key == "." {
            key = root.to_string();
        }
        let mut message = friendly_serde_message(msg.trim());
        let located = !message.starts_with("missing field");
        if let (Some(span), true) = (inner.span(), located) {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            message.push_str(&format!(" (line {line})"));
        }
        SceneError::new(key, message)
    })
}

/// serde's type names in plain words.
pub(super) fn friendly_serde_message(msg: &str) -> String {
    let mut m = msg.to_string();
    for (from, to) in [
        ("expected f64", "expected a number"),
        ("expected u64", "expected a whole number ≥ 0"),
        ("expected usize", "expected a whole number ≥ 0"),
        ("expected a boolean", "expected true or false"),
        ("expected a string", "expected a string in quotes"),
    ] {
        m = m.replace(from, to);
    }
    if m.starts_with("invalid type: sequence") || m.starts_with("invalid length") {
        m.push_str(" (vectors are written [x, y, z])");
    }
    m
}

/// Separates a key path, relative to the value being read, from the message in errors raised
/// inside a `kind`-tagged table; [`split_path`] takes it apart again.
const PATH_MARK: char = '\u{1}';

pub(super) fn error_at<E: de::Error>(path: &str, msg: impl std::fmt::Display) -> E {
    E::custom(format!("{PATH_MARK}{path}{PATH_MARK}{msg}"))
}

/// Splits a message raised by [`error_at`] into (relative path, message).
pub(super) fn split_path(msg: &str) -> (Option<&str>, &str) {
    if let Some(rest) = msg.strip_prefix(PATH_MARK) {
        if let Some((path, m)) = rest.split_once(PATH_MARK) {
            return (Some(path), m);
        }
    }
    (None, msg)
}

/// Joins a key path and a path relative to it (`a` + `b` = `a.b`, `a` + `[0]` = `a[0]`).
pub(super) fn join_path(outer: &str, inner: &str) -> String {
    match (outer, inner) {
        ("" | ".", i) => i.to_string(),
        (o, "" | ".") => o.to_string(),
        (o, i) if i.starts_with('[') => format!("{o}{i}"),
        (o, i) => format!("{o}.{i}"),
    }
}

/// Reads a table and removes its `kind`, which must be one of `kinds`.
pub(super) fn tagged<'de, D: Deserializer<'de>>(
    d: D,
    what: &str,
    kinds: &[&str],
) -> Result<(String, toml::Table), D::Error> {
    let list = kinds.iter().map(|k| format!("\"{k}\"")).collect::<Vec<_>>().join(", ");
    let mut t = toml::Table::deserialize(d)?;
    match t.remove("kind") {
        None => Err(error_at("kind", format!("missing: every {what} needs `kind = ` one of {list}"))),
        Some(toml::Value::String(k)) if kinds.contains(&k.as_str()) => Ok((k, t)),
        Some(toml::Value::String(k)) => {
            Err(error_at("kind", format!("unknown {what} kind `{k}`: expected one of {list}")))
        }
        Some(v) => Err(error_at("kind", format!("must be a string, one of {list}; got a {}", v.type_str()))),
    }
}

/// Reads the rest of a tagged table into `T`, keeping the key path of any error.
pub(super) fn fields<'de, D: Deserializer<'de>, T: DeserializeOwned>(t: toml::Table) -> Result<T, D::Error> {
    serde_path_to_error::deserialize(toml::Value::Table(t)).map_err(|e| {
        let outer = e.path().to_string();
        let inner = e.into_inner();
        let (nested, msg) = split_path(inner.message());
        let path = join_path(&outer, nested.unwrap_or(""));
        error_at(&path, msg)
    })
}

/// Reads an axis name (`x`, `y` or `z`) as the axis index the engine uses.
pub(super) fn axis<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    const AXES: &[&str] = &["x", "y", "z"];
    let name = String::deserialize(d)?;
    AXES.iter().position(|a| *a == name).ok_or_else(|| de::Error::unknown_variant(&name, AXES))
}
