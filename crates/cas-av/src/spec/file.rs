//! The schema of `domain.ron`, as read.

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::{Deserializer, MapAccess, Visitor};

use super::Takeover;

/// A RON map read in file order (a key given twice is refused by `SourceFile::parse`).
#[derive(Debug, Clone, Default)]
pub(crate) struct Entries<V>(pub(crate) Vec<(String, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Entries<V> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V2<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for V2<V> {
            type Value = Entries<V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map from names to values, e.g. {\"none\": 0.8, \"far\": 0.2}")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, V>()? {
                    out.push((k, v));
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(V2(PhantomData))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct DomainFile {
    /// `av-passing`, if given (the runner's bundle picks this loader by it).
    #[serde(default, deserialize_with = "cas_domain::present")]
    pub(super) kind: Option<String>,
    pub(super) name: String,
    pub(super) costs: CostsFile,
    pub(super) road: RoadFile,
    pub(super) oncoming: OncomingFile,
    pub(super) obstacles: Vec<ObstacleFile>,
    pub(super) locations: Vec<LocationFile>,
    #[serde(default)]
    pub(super) takeover: Takeover,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CostsFile {
    pub(super) step: f64,
    pub(super) crash: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RoadFile {
    pub(super) behind: String,
    pub(super) edged: String,
    pub(super) lane: Vec<String>,
    pub(super) passed: String,
    pub(super) crashed: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct OncomingFile {
    pub(super) unseen: String,
    pub(super) clear: String,
    pub(super) vehicles: Vec<String>,
    pub(super) waits_at: String,
    pub(super) wait: f64,
    pub(super) hits_at: String,
    pub(super) moves: Entries<Entries<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct ObstacleFile {
    pub(super) name: String,
    pub(super) advance: f64,
    pub(super) creep: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct LocationFile {
    pub(super) name: String,
    pub(super) obstacle: String,
    pub(super) reveal: Entries<f64>,
    pub(super) rear_fill: f64,
    #[serde(default)]
    pub(super) moves: Entries<Entries<f64>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_keep_file_order_and_duplicates() {
        let e: Entries<f64> = ron::from_str(r#"{"b": 0.5, "a": 0.25, "b": 0.25}"#).unwrap();
        let keys: Vec<&str> = e.0.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["b", "a", "b"]);
        let err = ron::from_str::<Entries<f64>>("[1.0]").unwrap_err();
        assert!(err.to_string().contains("Expected opening `{`"), "{err}");
    }
}
