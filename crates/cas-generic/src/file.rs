//! `domain.ron` of a generic domain: the serde schema, as written.

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;

use cas_domain::ActionFilter;
use serde::Deserialize;
use serde::de::{Deserializer, MapAccess, Visitor};

/// A RON map read in file order (a key given twice is refused by `SourceFile::parse_all`).
#[derive(Debug, Clone, Default)]
pub(crate) struct Entries<V>(pub(crate) Vec<(String, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Entries<V> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Entries2<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for Entries2<V> {
            type Value = Entries<V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from names to values, e.g. {\"dock\": 0.9, \"hall\": 0.1}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, V>()? {
                    out.push((k, v));
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(Entries2(PhantomData))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DomainFile {
    /// `generic`, if given (the runner picks this loader by it).
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) kind: Option<String>,
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) features: Vec<FeatureFile>,
    pub(crate) actions: Vec<String>,
    pub(crate) states: Vec<StateFile>,
    pub(crate) transitions: Vec<TransitionFile>,
    pub(crate) start: Vec<String>,
    pub(crate) goal: Vec<String>,
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(crate) takeover: Option<Vec<TakeoverFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct FeatureFile {
    pub(crate) name: String,
    pub(crate) values: Vec<String>,
    #[serde(default)]
    pub(crate) hidden: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct StateFile {
    pub(crate) name: String,
    #[serde(default)]
    pub(crate) features: Entries<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TransitionFile {
    pub(crate) from: String,
    pub(crate) action: String,
    pub(crate) cost: f64,
    pub(crate) to: Entries<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct TakeoverFile {
    pub(crate) when: BTreeMap<String, Vec<String>>,
    pub(crate) actions: ActionFilter,
    pub(crate) to: Option<String>,
}
