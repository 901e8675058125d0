//! A RON map read as its list of entries, in file order.

use std::fmt;
use std::marker::PhantomData;

use serde::Deserialize;
use serde::de::{Deserializer, MapAccess, Visitor};

/// A RON map from names to values, read as its entries in file order.
///
/// Loaders read maps this way so that each entry's problems are located after the previous
/// entry's (a `BTreeMap` would reorder them) and so that a file's order is kept where it means
/// something (a legend, a table). A key given twice is kept twice here; it is refused when the
/// file is parsed ([`crate::SourceFile::parse_all`] checks every map of every file).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Entries<V>(pub Vec<(String, V)>);

impl<'de, V: Deserialize<'de>> Deserialize<'de> for Entries<V> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Entries<V>, D::Error> {
        struct InOrder<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for InOrder<V> {
            type Value = Entries<V>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a map from names to values")
            }
            fn visit_map<M: MapAccess<'de>>(self, mut map: M) -> Result<Entries<V>, M::Error> {
                let mut out = Vec::with_capacity(map.size_hint().unwrap_or(0));
                while let Some(entry) = map.next_entry::<String, V>()? {
                    out.push(entry);
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(InOrder(PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SourceFile;

    #[test]
    fn entries_keep_file_order_and_duplicates_until_the_source_check() {
        let e: Entries<f64> = ron::from_str(r#"{"b": 0.5, "a": 0.25, "b": 0.25}"#).unwrap();
        let keys: Vec<&str> = e.0.iter().map(|(k, _)| k.as_str()).collect();
        assert_eq!(keys, ["b", "a", "b"]);
        let nested: Entries<Entries<u8>> = ron::from_str(r#"{"x": {"z": 1, "y": 2}}"#).unwrap();
        assert_eq!(nested.0[0].1.0[1], ("y".to_string(), 2));
        let err = ron::from_str::<Entries<f64>>("[1.0]").unwrap_err();
        assert!(err.to_string().contains("Expected opening `{`"), "{err}");
        let twice = SourceFile::new("m.ron", "{\"b\": 0.5,\n \"b\": 0.25}");
        let errors = twice.parse_all::<Entries<f64>>().unwrap_err();
        assert_eq!(errors.len(), 1);
        assert!(
            errors[0].to_string().starts_with("m.ron:2:"),
            "{}",
            errors[0]
        );
    }
}
