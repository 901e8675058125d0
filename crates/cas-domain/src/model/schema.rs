//! [`FeatureSchema`]: the categorical features of a domain's states.

use super::error::DomainError;

/// Categorical state features: each has a name and a finite, ordered list of values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeatureSchema {
    names: Vec<String>,
    values: Vec<Vec<String>>,
    hidden: Vec<bool>,
}

impl FeatureSchema {
    /// A schema from `(name, values)` pairs, in that order.
    ///
    /// # Errors
    /// A repeated feature name, a feature without values, or a repeated value.
    pub fn new<N, V, I>(features: I) -> Result<FeatureSchema, DomainError>
    where
        N: Into<String>,
        V: IntoIterator,
        V::Item: Into<String>,
        I: IntoIterator<Item = (N, V)>,
    {
        let mut schema = FeatureSchema {
            names: Vec::new(),
            values: Vec::new(),
            hidden: Vec::new(),
        };
        for (name, values) in features {
            let name = name.into();
            let values: Vec<String> = values.into_iter().map(Into::into).collect();
            if schema.names.contains(&name) {
                return Err(DomainError::Schema(format!(
                    "feature `{name}` is declared twice"
                )));
            }
            if values.is_empty() {
                return Err(DomainError::Schema(format!(
                    "feature `{name}` has no values"
                )));
            }
            for (i, v) in values.iter().enumerate() {
                if values[..i].contains(v) {
                    return Err(DomainError::Schema(format!(
                        "feature `{name}` lists value `{v}` twice"
                    )));
                }
            }
            if values.len() > u16::MAX as usize {
                return Err(DomainError::Schema(format!(
                    "feature `{name}` has more than 65535 values"
                )));
            }
            schema.names.push(name);
            schema.values.push(values);
            schema.hidden.push(false);
        }
        Ok(schema)
    }

    /// Marks features as *hidden*: part of the world (a simulated human may judge by them) but
    /// not observable by the agent, so agent-side rules and estimators may not use them.
    ///
    /// # Errors
    /// An unknown feature name.
    pub fn with_hidden<'a>(
        mut self,
        names: impl IntoIterator<Item = &'a str>,
    ) -> Result<FeatureSchema, DomainError> {
        for name in names {
            let f = self.index(name).ok_or_else(|| {
                DomainError::Schema(format!("hidden feature `{name}` is not declared"))
            })?;
            self.hidden[f] = true;
        }
        Ok(self)
    }

    /// Whether feature `feature` (by index) is hidden from the agent.
    pub fn is_hidden(&self, feature: usize) -> bool {
        self.hidden[feature]
    }

    /// The number of features.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are no features.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The feature names, in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The index of feature `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// The values of feature `feature` (by index), in order.
    pub fn values(&self, feature: usize) -> &[String] {
        &self.values[feature]
    }

    /// The code of `value` for feature `feature`.
    pub fn code(&self, feature: usize, value: &str) -> Option<u16> {
        self.values[feature]
            .iter()
            .position(|v| v == value)
            .map(|c| c as u16)
    }
}
