//! The binning strategies, one per file, and [`REGISTRY`], the one table the engine picks
//! them from.

use crate::settings::Registration;
use crate::{Binning, CostModel, PsdSample};

/// Declares each strategy's module and lists its `REGISTRATION`, so that a strategy is
/// registered once, by one line of [`registry!`]'s call.
macro_rules! registry {
    ($($module:ident),+ $(,)?) => {
        $(mod $module;)+
        /// Every strategy, in the order `--help` lists them.
        pub static REGISTRY: &[Registration] = &[$($module::REGISTRATION),+];
        /// The names of [`REGISTRY`], in its order.
        pub const NAMES: &[&str] = &[$($module::REGISTRATION.name),+];
    };
}

registry! {
    single,
    per_species,
    fixed,
    geometric,
    equal_count,
    litmus_greedy,
    optimal,
    quantile,
}

pub use equal_count::EqualCount;
pub use fixed::Fixed;
pub use geometric::Geometric;
pub use litmus_greedy::Litmus;
pub use optimal::Optimal;
pub use per_species::PerSpecies;
pub use quantile::Quantile;
pub use single::Single;

/// Chooses the types of one region from its size distribution.
pub trait BinningStrategy: Send + Sync {
    /// Strictly ascending edges, every type non-empty for this sample. `cost` is the engine's
    /// current model; only cost-driven strategies read it.
    fn choose(&self, sample: &PsdSample, cost: &CostModel) -> Binning;
}

/// The registration of the strategy called `name`.
pub fn by_name(name: &str) -> Option<&'static Registration> {
    REGISTRY.iter().find(|r| r.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;
    use crate::settings::{Settings, Unset, Value, MAX_TYPES};

    /// The settings of `r` with its defaults, the examples of its required settings and `max_types`.
    fn settings(r: &Registration, max_types: usize) -> Settings {
        let mut given = vec![(MAX_TYPES.name, Value::Number(max_types as f64))];
        for p in r.params {
            if let Unset::Required { example } = &p.unset {
                given.push((p.name, example.clone()));
            }
        }
        r.settings(given).unwrap_or_else(|e| panic!("{}: {e:?}", r.name))
    }

    fn all(max_types: usize) -> Vec<(&'static str, Box<dyn BinningStrategy>)> {
        REGISTRY.iter().map(|r| (r.name, (r.build)(&settings(r, max_types)))).collect()
    }

    #[test]
    fn one_registration_per_name_with_valid_defaults() {
        for (i, r) in REGISTRY.iter().enumerate() {
            assert!(by_name(r.name).is_some_and(|f| std::ptr::eq(f, r)), "{} is registered twice", r.name);
            assert_eq!(NAMES[i], r.name);
            assert!(!r.what.is_empty() && r.params.iter().all(|p| !p.what.is_empty() && !p.must.is_empty()));
            let names: Vec<&str> = r.settings_read().map(|p| p.name).collect();
            assert!(names.iter().enumerate().all(|(k, n)| !names[..k].contains(n)), "{}: {names:?}", r.name);
        }
        // the declared defaults and examples are accepted, and build every strategy (a setting
        // read but not declared panics here)
        assert_eq!(all(4).len(), REGISTRY.len());
        assert!(by_name("nope").is_none());
    }

    #[test]
    fn every_strategy_gives_ascending_non_empty_types_on_any_sample() {
        let cost = CostModel::default();
        let samples = [
            PsdSample::default(),
            PsdSample::from_radii([], 1.0, 2.0, 8, 1.0, 0.1, vec![]),
            PsdSample::from_radii([1.0; 5], 1.0, 1.0, 8, 1.0, 0.1, vec![(1.0, 1.0)]),
            PsdSample::from_radii([1.0, 2.0], 1.0, 2.0, 8, 0.0, 0.0, vec![(2.0, 1.0)]),
            fixtures::bidisperse(4.0),
            fixtures::lognormal(1),
        ];
        for max_types in [1, 4, 6] {
            for (name, s) in all(max_types) {
                for sample in &samples {
                    let b = s.choose(sample, &cost);
                    assert!(b.edges.windows(2).all(|w| w[0] < w[1]), "{name} {b:?}");
                    assert_eq!(sample.binning(b.edges.iter().copied()), b, "{name} leaves a type empty");
                }
            }
        }
    }

    #[test]
    fn monodisperse_gives_one_type_everywhere() {
        let cost = CostModel::default();
        for (name, s) in all(4) {
            assert_eq!(s.choose(&fixtures::monodisperse(), &cost).types(), 1, "{name}");
        }
    }

    #[test]
    fn settings_are_checked_by_the_strategy_that_reads_them() {
        let geometric = by_name("geometric").unwrap();
        let got = |given: Vec<(&'static str, Value)>| geometric.settings(given).map(|s: Settings| s.number("ratio"));
        assert_eq!(got(vec![]), Ok(2.0));
        assert_eq!(got(vec![("ratio", Value::Number(3.0))]), Ok(3.0));
        let error = |given| got(given).unwrap_err();
        let bad = error(vec![("ratio", Value::Number(1.0))]);
        assert_eq!((bad.key.as_str(), bad.message.as_str()), ("ratio", "must be a size ratio above 1, got 1"));
        assert!(error(vec![("ratio", Value::Other("a string"))]).message.ends_with("got a string"));
        // another strategy's setting names its reader and what this one reads
        let other = error(vec![("edges", Value::List(vec![1e-4].into()))]);
        assert_eq!(other.key, "edges");
        assert!(other.message.contains("`fixed`") && other.message.contains("`max_types`, `ratio`"), "{other:?}");
        assert!(error(vec![("boxes", Value::Number(4.0))]).message.starts_with("unknown field `boxes`"));
        let max = error(vec![("max_types", Value::Number(2.5))]);
        assert_eq!(max.key, "max_types");
        let fixed = by_name("fixed").unwrap().settings([]).unwrap_err();
        assert_eq!(fixed.key, "edges");
        assert!(fixed.message.contains("needs its radius edges") && fixed.message.contains("edges = [0.0002]"));
    }
}
