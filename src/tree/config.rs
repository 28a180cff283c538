//! [`TreeConfig`]: how much history a tree keeps, and whether it can hold data.

use serde::Serialize;

use super::TreeError;

/// How much history the tree keeps.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TreeConfig {
    /// Samples older than an edge's newest sample by more than this are pruned, and older
    /// inserts refused (default 10 s, as tf2).
    pub cache_window_ns: i64,
    /// At most this many samples per edge (default: no cap beyond the window).
    pub max_samples_per_edge: Option<usize>,
}

impl Default for TreeConfig {
    fn default() -> Self {
        TreeConfig {
            cache_window_ns: 10_000_000_000,
            max_samples_per_edge: None,
        }
    }
}

impl TreeConfig {
    /// Whether a tree with this configuration can hold data: a negative window or a cap
    /// of zero samples would accept every insert and store nothing.
    ///
    /// # Errors
    ///
    /// [`TreeError::InvalidConfig`] naming the field and the value.
    ///
    /// # Examples
    ///
    /// ```
    /// use frame_audit::tree::{TreeConfig, TreeError};
    /// assert!(TreeConfig::default().validate().is_ok());
    /// let never_stores = TreeConfig { max_samples_per_edge: Some(0), ..TreeConfig::default() };
    /// assert!(matches!(never_stores.validate(), Err(TreeError::InvalidConfig { .. })));
    /// ```
    pub fn validate(&self) -> Result<(), TreeError> {
        if self.cache_window_ns < 0 {
            return Err(TreeError::InvalidConfig {
                field: "cache_window_ns",
                value: self.cache_window_ns.to_string(),
                reason: "a negative window is older than the newest sample itself",
            });
        }
        if self.max_samples_per_edge == Some(0) {
            return Err(TreeError::InvalidConfig {
                field: "max_samples_per_edge",
                value: "Some(0)".to_owned(),
                reason: "an edge capped at zero samples can hold no data",
            });
        }
        Ok(())
    }
}
