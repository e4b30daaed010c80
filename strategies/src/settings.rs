//! The settings a strategy reads, declared by the strategy itself: the engine passes a scene's
//! keys through without knowing any strategy, and the strategy's declaration checks them.

use crate::strategy::REGISTRY;
use std::borrow::Cow;
use std::fmt;

/// A setting's value as a scene gives it.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Number(f64),
    /// Borrowed for declared defaults and examples (consts), owned for a scene's.
    List(Cow<'static, [f64]>),
    /// Anything else, by its type name ("a string"): no setting accepts it, but the setting
    /// that refuses it says what it wants.
    Other(&'static str),
}

impl fmt::Display for Value {
    /// As a TOML value, so that messages and tests can write it back into a scene.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Number(x) => write!(f, "{x}"),
            Value::List(xs) => write!(f, "[{}]", xs.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(", ")),
            Value::Other(what) => f.write_str(what),
        }
    }
}

/// What a setting is when the scene leaves it out.
#[derive(Clone, Debug, PartialEq)]
pub enum Unset {
    Default(Value),
    /// Refused: the strategy cannot work without it. The example shows the form in the error,
    /// and lets tests build the strategy.
    Required {
        example: Value,
    },
}

/// One setting of a strategy: its key in `[neighbor.controller]`, what it sets and which values
/// it takes.
#[derive(Clone, Debug)]
pub struct Param {
    pub name: &'static str,
    /// What it sets, a noun phrase ("size ratio between levels").
    pub what: &'static str,
    pub unset: Unset,
    pub valid: fn(&Value) -> bool,
    /// What `valid` demands, as an error says it ("must be above 1"); the value given follows.
    pub must: &'static str,
}

/// Most types a binning may have: every strategy reads it, and the engine caps every binning
/// at it (each type is one more grid to bin and to walk from every smaller particle).
pub const MAX_TYPES: Param = Param {
    name: "max_types",
    what: "most size classes a binning may have",
    unset: Unset::Default(Value::Number(4.0)),
    valid: |v| matches!(v, Value::Number(m) if m.fract() == 0.0 && (1.0..=16.0).contains(m)),
    must: "must be a whole number between 1 and 16",
};

/// A strategy's checked settings, every declared one present (given or its default).
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    values: Vec<(&'static str, Value)>,
}

impl Settings {
    /// [`MAX_TYPES`].
    pub fn max_types(&self) -> usize {
        self.number(MAX_TYPES.name) as usize
    }

    /// Panics when the strategy did not declare `name` as a number: a bug of its registration
    /// (the shared tests build every strategy), never of a scene.
    pub fn number(&self, name: &str) -> f64 {
        match self.get(name) {
            Value::Number(x) => *x,
            v => panic!("setting `{name}` is {v}, not a number: check the strategy's declaration"),
        }
    }

    /// Panics like [`Settings::number`].
    pub fn list(&self, name: &str) -> &[f64] {
        match self.get(name) {
            Value::List(xs) => xs,
            v => panic!("setting `{name}` is {v}, not a list: check the strategy's declaration"),
        }
    }

    fn get(&self, name: &str) -> &Value {
        let found = self.values.iter().find(|(n, _)| *n == name);
        &found.unwrap_or_else(|| panic!("`{name}` is no declared setting of this strategy")).1
    }
}

/// A refused setting: the key and what to do.
#[derive(Clone, Debug, PartialEq)]
pub struct SettingError {
    pub key: String,
    pub message: String,
}

/// One strategy: its name, what it does, the settings it reads and how it is built. The whole
/// registry is [`REGISTRY`]; nothing else names a strategy.
#[derive(Debug)]
pub struct Registration {
    pub name: &'static str,
    /// What it does, one line (for `--help` and errors).
    pub what: &'static str,
    /// Its own settings ([`MAX_TYPES`] comes with every strategy).
    pub params: &'static [Param],
    /// Whether it chooses by the cost model: a static binning then calibrates the model first.
    pub reads_cost: bool,
    pub build: fn(&Settings) -> Box<dyn crate::BinningStrategy>,
}

impl Registration {
    /// Every setting it reads, [`MAX_TYPES`] first.
    pub fn settings_read(&self) -> impl Iterator<Item = &'static Param> {
        std::iter::once(&MAX_TYPES).chain(self.params)
    }

    /// Checks the settings a scene gives (key, value) and fills in the defaults: an unknown
    /// key, a bad value or a missing required setting is an error naming the key.
    pub fn settings<'a>(&self, given: impl IntoIterator<Item = (&'a str, Value)>) -> Result<Settings, SettingError> {
        let mut given: Vec<(&str, Value)> = given.into_iter().collect();
        if let Some((key, _)) = given.iter().find(|(k, _)| !self.settings_read().any(|p| p.name == *k)) {
            return Err(SettingError { key: key.to_string(), message: self.unread(key) });
        }
        let mut values = Vec::new();
        for p in self.settings_read() {
            let value = match given.iter().position(|(k, _)| *k == p.name) {
                Some(i) => given.swap_remove(i).1,
                None => match &p.unset {
                    Unset::Default(v) => v.clone(),
                    Unset::Required { example } => {
                        let message =
                            format!("the `{}` binning needs its {}, e.g. {} = {example}", self.name, p.what, p.name);
                        return Err(SettingError { key: p.name.into(), message });
                    }
                },
            };
            if !(p.valid)(&value) {
                return Err(SettingError { key: p.name.into(), message: format!("{}, got {value}", p.must) });
            }
            values.push((p.name, value));
        }
        Ok(Settings { values })
    }

    /// Why `key` is refused, with the keys this strategy reads and the strategies that read it.
    fn unread(&self, key: &str) -> String {
        let quoted = |names: Vec<&str>| names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
        let reads = quoted(self.settings_read().map(|p| p.name).collect());
        let readers =
            quoted(REGISTRY.iter().filter(|r| r.params.iter().any(|p| p.name == key)).map(|r| r.name).collect());
        if readers.is_empty() {
            format!("unknown field `{key}`: the `{}` binning reads {reads}", self.name)
        } else {
            format!(
                "`{key}` is a setting of {readers}, not of the `{}` binning, which reads {reads}: drop it or change \
                 the binning",
                self.name
            )
        }
    }
}
